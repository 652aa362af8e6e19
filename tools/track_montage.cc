#include "tools/track_montage.h"

#include "absl/strings/str_format.h"
#include "core/reduce.h"

namespace headtrack::tools {

absl::StatusOr<RgbImage> TrackMontage(const std::shared_ptr<const Model>& model, const LabelledSequence& seq,
                                      const TrackerOptions& tracker_options, const MontageOptions& o,
                                      std::vector<int>* shown) {
  const ModelConfig& cfg = model->config();
  auto mapping = CameraMapping::Create(seq.info.width, seq.info.height, seq.info.intrinsics, cfg.working_width,
                                       cfg.working_height, cfg.working_intrinsics);
  if (!mapping.ok()) return mapping.status();
  const int n = static_cast<int>(seq.frames.size());
  const int end = o.last < 0 ? n : o.last + 1;
  if (o.frames < 1) return absl::InvalidArgumentError(absl::StrFormat("cannot show %d frames", o.frames));
  if (o.first < 0 || o.first >= n) {
    return absl::InvalidArgumentError(
        absl::StrFormat("the first frame %d is not in the %d-frame sequence (frames 0..%d)", o.first, n, n - 1));
  }
  if (end > n || end <= o.first) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the last frame %d is not in the %d-frame sequence at or after the first (%d)", end - 1, n, o.first));
  }
  std::vector<int> pick;
  for (int i = 0; i < o.frames; ++i) {
    const int f = o.first + static_cast<int>(static_cast<int64_t>(i) * (end - o.first) / o.frames);
    if (pick.empty() || pick.back() != f) pick.push_back(f);
  }
  if (shown) *shown = pick;
  Tracker tracker(model, tracker_options);
  const double dt = seq.info.fps > 0 ? 1.0 / seq.info.fps : 1.0 / 30;
  TrackDetail detail;
  std::vector<RgbImage> tiles;
  size_t next = 0;
  for (int f = 0; f < n && next < pick.size(); ++f) {
    auto r = tracker.Track(seq.frames[f], seq.info.intrinsics, dt, &detail);
    if (!r.ok()) return r.status();
    if (f != pick[next]) continue;
    ++next;
    RgbImage tile = DepthToRgb(tracker.last_foreground(), o.scale);
    if (!seq.labels.empty() && seq.labels[f].visible) {
      DrawWindow(&tile, mapping->InputToWork(seq.labels[f].window), o.scale, Rgb{60, 220, 60}, 1);
    }
    for (const Candidate& c : detail.candidates) {
      if (c.weight >= o.min_candidate_weight) {
        DrawWindow(&tile, mapping->InputToWork(c.window), o.scale, Rgb{80, 200, 255}, 1);
      }
    }
    if (r->status == TrackStatus::kTracking) {
      DrawWindow(&tile, mapping->InputToWork(r->window), o.scale, Rgb{255, 40, 40}, std::max(2, o.scale / 2));
    }
    const std::string caption =
        r->status == TrackStatus::kTracking ? absl::StrFormat("%d", f) : absl::StrFormat("%d %s", f, TrackStatusName(r->status));
    DrawText(&tile, 3, 3, caption, Rgb{255, 255, 255}, std::max(1, o.scale / 3));
    tiles.push_back(std::move(tile));
  }
  return Grid(tiles, o.columns, 4);
}

}  // namespace headtrack::tools
