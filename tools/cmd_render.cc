// headtrack render: a montage of tracked frames, the interpolated window thick and the candidate
// windows thin, like the paper's Figures 4 to 9.
#include <cstdio>

#include "absl/strings/str_format.h"
#include "core/picture.h"
#include "core/reduce.h"
#include "core/track_sequence.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/tracker_flags.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] = R"(usage: headtrack render --model MODEL --out FILE.png [flags] SEQ_DIR

Tracks the sequence and draws a grid of frames: the segmented working image, the candidate windows
thin (cyan), the interpolated window thick (red), and the labelled window (green) when labelled.

flags:
  --frames N      how many frames to show, evenly spaced (default 24)
  --first F       first frame to consider (default 0)
  --scale S       pixels per working pixel (default 4)
  --smoothing, --mode M   as for `headtrack track`)";

int RunRender(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("model").Value("out").Value("frames").Value("first").Value("scale").Value("mode").Bool("smoothing");
  if (auto s = flags.Parse(args); !s.ok()) return Usage("render", std::string(s.message()), kUsage);
  if (!flags.Has("model") || !flags.Has("out")) return Usage("render", "--model and --out are required", kUsage);
  if (flags.positionals().size() != 1) return Usage("render", "give exactly one SEQ_DIR", kUsage);
  auto count = flags.GetInt("frames", 24);
  auto first = flags.GetInt("first", 0);
  auto scale = flags.GetInt("scale", 4);
  auto options = TrackerOptionsFromFlags(flags);
  for (const absl::Status& s : {count.status(), first.status(), scale.status(), options.status()}) {
    if (!s.ok()) return Usage("render", std::string(s.message()), kUsage);
  }
  if (*count < 1 || *scale < 1 || *scale > 16 || *first < 0) {
    return Usage("render", "--frames and --scale must be positive (scale at most 16)", kUsage);
  }
  auto model = Model::Load(flags.Get("model"));
  if (!model.ok()) return Fail("render", model.status());
  auto seq = LoadSequence(flags.positionals()[0]);
  if (!seq.ok()) return Fail("render", seq.status());
  const ModelConfig& cfg = (*model)->config();
  auto mapping = CameraMapping::Create(seq->info.width, seq->info.height, seq->info.intrinsics, cfg.working_width,
                                       cfg.working_height, cfg.working_intrinsics);
  if (!mapping.ok()) return Fail("render", mapping.status());
  const int n = static_cast<int>(seq->frames.size());
  if (*first >= n) return Fail("render", absl::InvalidArgumentError(absl::StrFormat("--first %d but the sequence has %d frames", *first, n)));
  std::vector<int> pick;
  for (int i = 0; i < *count; ++i) {
    const int f = *first + static_cast<int>(static_cast<int64_t>(i) * (n - *first) / *count);
    if (pick.empty() || pick.back() != f) pick.push_back(f);
  }
  std::vector<RgbImage> tiles;
  Tracker tracker(*model, *options);
  const double dt = seq->info.fps > 0 ? 1.0 / seq->info.fps : 1.0 / 30;
  size_t next = 0;
  TrackDetail detail;
  for (int f = 0; f < n && next < pick.size(); ++f) {
    auto r = tracker.Track(seq->frames[f], seq->info.intrinsics, dt, &detail);
    if (!r.ok()) return Fail("render", r.status());
    if (f != pick[next]) continue;
    ++next;
    RgbImage tile = DepthToRgb(tracker.last_foreground(), *scale);
    if (!seq->labels.empty() && seq->labels[f].visible) {
      DrawWindow(&tile, mapping->InputToWork(seq->labels[f].window), *scale, Rgb{60, 220, 60}, 1);
    }
    for (const Candidate& c : detail.candidates) {
      DrawWindow(&tile, mapping->InputToWork(c.window), *scale, Rgb{80, 200, 255}, 1);
    }
    if (r->status == TrackStatus::kTracking) {
      DrawWindow(&tile, mapping->InputToWork(r->window), *scale, Rgb{255, 40, 40}, std::max(2, *scale / 2));
    }
    DrawText(&tile, 3, 3, absl::StrFormat("%d %s", f, r->status == TrackStatus::kTracking ? "" : TrackStatusName(r->status)),
             Rgb{255, 255, 255}, std::max(1, *scale / 3));
    tiles.push_back(std::move(tile));
  }
  const int columns = std::min<int>(6, static_cast<int>(tiles.size()));
  if (auto s = WritePngRgb(flags.Get("out"), Grid(tiles, columns, 4)); !s.ok()) return Fail("render", s);
  std::printf("rendered %zu frames of %s -> %s\n", tiles.size(), seq->name.c_str(), flags.Get("out").c_str());
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kRenderCommand, "render", "draw tracked frames with candidate and final windows", kUsage, RunRender);

}  // namespace headtrack::tools
