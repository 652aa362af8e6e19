// headtrack render: a montage of tracked frames, the interpolated window thick and the candidate
// windows thin, like the paper's Figures 4 to 9.
#include <cstdio>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/dataset.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/track_montage.h"
#include "tools/tracker_flags.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] = R"(usage: headtrack render --model MODEL --out FILE.png [flags] SEQ_DIR

Tracks the sequence and draws a grid of frames: the segmented working image, the candidate windows
that carry weight thin (cyan), the interpolated window thick (red), and the labelled window (green) when labelled.

flags:
  --frames N      how many frames to show, evenly spaced (default 24)
  --first F       first frame to consider (default 0)
  --last L        last frame to consider (default: the sequence's last)
  --scale S       pixels per working pixel (default 4)
  --smoothing, --mode M, --candidates N, --drop-ratio R, --no-static-scene, --no-proposal,
  --no-border-edges   as for `headtrack track`)";

int RunRender(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("model").Value("out").Value("frames").Value("first").Value("last").Value("scale").Value("mode").Value("candidates").Value("drop-ratio").Bool("smoothing").Bool("no-static-scene").Bool("no-proposal").Bool("no-border-edges");
  if (auto s = flags.Parse(args); !s.ok()) return Usage("render", std::string(s.message()), kUsage);
  if (!flags.Has("model") || !flags.Has("out")) return Usage("render", "--model and --out are required", kUsage);
  if (flags.positionals().size() != 1) return Usage("render", "give exactly one SEQ_DIR", kUsage);
  auto count = flags.GetInt("frames", 24);
  auto first = flags.GetInt("first", 0);
  auto last = flags.GetInt("last", -1);
  auto scale = flags.GetInt("scale", 4);
  auto options = TrackerOptionsFromFlags(flags);
  for (const absl::Status& s : {count.status(), first.status(), last.status(), scale.status(), options.status()}) {
    if (!s.ok()) return Usage("render", std::string(s.message()), kUsage);
  }
  if (*count < 1) return Usage("render", absl::StrCat("--frames must be >= 1, got ", *count), kUsage);
  if (*scale < 1 || *scale > 16) return Usage("render", absl::StrCat("--scale must be in 1..16, got ", *scale), kUsage);
  if (*first < 0) return Usage("render", absl::StrCat("--first must be >= 0, got ", *first), kUsage);
  if (flags.Has("last") && *last < *first) {
    return Usage("render", absl::StrCat("--last (", *last, ") must be at least --first (", *first, ")"), kUsage);
  }
  auto model = Model::Load(flags.Get("model"));
  if (!model.ok()) return Fail("render", model.status());
  auto seq = LoadSequence(flags.positionals()[0]);
  if (!seq.ok()) return Fail("render", seq.status());
  MontageOptions mo;
  mo.frames = *count;
  mo.first = *first;
  mo.last = *last;
  mo.scale = *scale;
  std::vector<int> shown;
  auto picture = TrackMontage(*model, *seq, *options, mo, &shown);
  if (!picture.ok()) return Fail("render", picture.status());
  if (auto s = WritePngRgb(flags.Get("out"), *picture); !s.ok()) return Fail("render", s);
  std::printf("rendered %zu frames (%d to %d) of %s -> %s\n", shown.size(), shown.front(), shown.back(),
              seq->name.c_str(), flags.Get("out").c_str());
  return 0;
}
}  // namespace

HT_REGISTER_COMMAND(kRenderCommand, "render", "draw tracked frames with candidate and final windows", kUsage, RunRender);

}  // namespace headtrack::tools
