// `headtrack convert`: turns a dataset folder in another format into a headtrack-sequence.
#include <cstdio>
#include <string>
#include <vector>

#include "core/biwi.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/progress.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] =
    "usage: headtrack convert --from biwi SRC_DIR --out SEQ_DIR\n"
    "\n"
    "Converts one Biwi Kinect Head Pose sequence folder (depth.cal, frame_NNNNN_depth.bin,\n"
    "frame_NNNNN_pose.txt or .bin) into a headtrack-sequence directory.\n"
    "\n"
    "  --from FORMAT   the input format; only 'biwi' is supported\n"
    "  --out SEQ_DIR   the sequence to create; must not exist or be empty\n"
    "\n"
    "Frames are renumbered 000000.. in Biwi order (the original numbers are kept in sequence.json as\n"
    "\"biwi_frame_numbers\"). Head windows are derived from the labelled head centre with a box\n"
    "0.20 m wide and 0.24 m tall, centred 0.02 m above it. Exits 1 on error, 2 on bad usage.";

int RunConvert(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("from").Value("out");
  if (absl::Status s = flags.Parse(args); !s.ok()) {
    std::fprintf(stderr, "headtrack convert: %s\n\n%s\n", std::string(s.message()).c_str(), kUsage);
    return 2;
  }
  if (flags.positionals().size() != 1 || !flags.Has("from") || !flags.Has("out")) {
    std::fprintf(stderr, "headtrack convert: need --from, --out and exactly one SRC_DIR\n\n%s\n", kUsage);
    return 2;
  }
  if (flags.Get("from") != "biwi") {
    std::fprintf(stderr, "headtrack convert: unknown --from '%s'; only 'biwi' is supported\n",
                 flags.Get("from").c_str());
    return 2;
  }
  const std::string src = flags.positionals()[0];
  const std::string out = flags.Get("out");
  Progress progress("convert");
  absl::StatusOr<BiwiConvertSummary> summary =
      ConvertBiwiSequence(src, out, [&progress](int done, int total) { progress.Update(done, total); });
  progress.Finish();
  if (!summary.ok()) {
    std::fprintf(stderr, "headtrack convert: %s\n", std::string(summary.status().message()).c_str());
    return 1;
  }
  std::printf("wrote %s: %d frames (Biwi frames %d..%d), head visible in %d, subject '%s'\n", out.c_str(),
              summary->frames, summary->first_biwi_frame, summary->last_biwi_frame, summary->visible_frames,
              summary->subject.c_str());
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kConvertCommand, "convert", "convert a Biwi Kinect Head Pose folder into a sequence",
                    kUsage, RunConvert);

}  // namespace headtrack::tools
