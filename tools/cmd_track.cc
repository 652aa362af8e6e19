// headtrack track: track every frame of a sequence and write the results CSV (formats.md §2).
#include <cstdio>

#include "absl/strings/str_format.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "core/track_sequence.h"
#include "tools/cli_util.h"
#include "tools/cmd_remote.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/progress.h"
#include "tools/tracker_flags.h"

namespace headtrack::tools {

int RunRemoteTrack(const FlagParser& flags);

namespace {

constexpr char kUsage[] = R"(usage: headtrack track --model MODEL --out RESULTS.csv [flags] SEQ_DIR

Tracks the head in every frame of a headtrack-sequence and writes the results CSV.

flags:
  --model MODEL         model file from `headtrack train` (local tracking)
  --server HOST:PORT    track through a headtrackd server instead (--model-name selects its model)
  --model-name NAME     server-side model name (default "default")
  --out RESULTS.csv     results file to write (required)
  --smoothing           one-euro smoothing of the window and 3D centre
  --mode M              full (default), nearest or no-correlation (ablations)
  --candidates N        correlate and interpolate the N representatives nearest by D (1..256,
                        default 96); fewer are faster and less accurate (see BENCHMARKS.md)
  --drop-ratio R        drop candidates that cannot correlate within R times the best C before
                        them (default 2.5; 0 aligns every candidate to the end)
  --no-static-scene     forget still clutter (depths that held for 15 frames away from the
                        tracked head): keep candidates on it, and leave it in the picture when
                        starting a track
  --no-proposal         start tracks as the paper does, matching without a window term, instead
                        of with a head-sized window on the top of the foreground
  --no-border-edges     let the alignment move a candidate's window edge off the picture's
                        border, and a silhouette that reaches the border move no side, instead
                        of ending the window of a head that the border cuts on the border)" HT_REMOTE_SECURITY_USAGE;

int RunTrack(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("model").Value("out").Value("server").Value("model-name").Value("mode").Value("candidates").Value("drop-ratio").Bool("smoothing").Bool("no-static-scene").Bool("no-proposal").Bool("no-border-edges");
  DeclareRemoteSecurityFlags(flags);
  if (auto s = flags.Parse(args); !s.ok()) return Usage("track", std::string(s.message()), kUsage);
  if (!flags.Has("out")) return Usage("track", "--out RESULTS.csv is required", kUsage);
  if (flags.positionals().size() != 1) return Usage("track", "give exactly one SEQ_DIR", kUsage);
  if (flags.Has("server") && flags.Has("model")) {
    return Usage("track", "give --model MODEL to track here or --server HOST:PORT to track there, not both", kUsage);
  }
  if (flags.Has("server")) return RunRemoteTrack(flags);
  if (!flags.Has("model")) return Usage("track", "--model MODEL (or --server) is required", kUsage);
  if (const std::string f = FirstRemoteSecurityFlag(flags); !f.empty()) {
    return Usage("track", f + " needs --server: it secures the connection to a server", kUsage);
  }
  auto options = TrackerOptionsFromFlags(flags);
  if (!options.ok()) return Usage("track", std::string(options.status().message()), kUsage);
  auto model = Model::Load(flags.Get("model"));
  if (!model.ok()) return Fail("track", model.status());
  auto seq = LoadSequence(flags.positionals()[0]);
  if (!seq.ok()) return Fail("track", seq.status());
  Progress progress("track");
  const int total = static_cast<int>(seq->frames.size());
  int tracking = 0;
  auto results = TrackSequence(*model, *seq, *options, [&](int i, const TrackResult& r, const TrackDetail&) {
    tracking += r.status == TrackStatus::kTracking;
    progress.Update(i + 1, total);
  });
  progress.Finish();
  if (!results.ok()) return Fail("track", results.status());
  if (auto s = WriteFileAtomically(flags.Get("out"), FormatResultsCsv(*results)); !s.ok()) return Fail("track", s);
  std::printf("tracked %d frames of %s: %d tracking, %d lost or no person -> %s\n", total, seq->name.c_str(),
              tracking, total - tracking, flags.Get("out").c_str());
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kTrackCommand, "track", "track a sequence and write the results CSV", kUsage, RunTrack);

}  // namespace headtrack::tools
