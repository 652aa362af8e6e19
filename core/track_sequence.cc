#include "core/track_sequence.h"

#include "absl/strings/str_cat.h"

namespace headtrack {

absl::StatusOr<std::vector<TrackResult>> TrackSequence(const std::shared_ptr<const Model>& model,
                                                       const LabelledSequence& sequence,
                                                       const TrackerOptions& options,
                                                       const FrameCallback& on_frame) {
  if (auto s = options.Validate(); !s.ok()) return s;
  Tracker tracker(model, options);
  std::vector<TrackResult> out;
  out.reserve(sequence.frames.size());
  const double dt = sequence.info.fps > 0 ? 1.0 / sequence.info.fps : 1.0 / 30.0;
  TrackDetail detail;
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    auto r = tracker.Track(sequence.frames[i], sequence.info.intrinsics, dt, on_frame ? &detail : nullptr);
    if (!r.ok()) {
      return absl::Status(r.status().code(), absl::StrCat(sequence.name, " frame ", i, ": ", r.status().message()));
    }
    r->frame = sequence.labels.empty() ? static_cast<int>(i) : sequence.labels[i].frame;
    if (on_frame) on_frame(static_cast<int>(i), *r, detail);
    out.push_back(*r);
  }
  return out;
}

}  // namespace headtrack
