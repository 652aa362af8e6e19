// headtrack train: learn a cluster model from labelled sequences.
#include <algorithm>
#include <cstdio>

#include "absl/strings/str_format.h"
#include "core/trainer.h"
#include "tools/cli_util.h"
#include "tools/cmd_remote.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/progress.h"

namespace headtrack::tools {

int RunRemoteTrain(const FlagParser& flags);

namespace {

constexpr char kUsage[] = R"(usage: headtrack train --out MODEL [flags] SEQ_DIR...

Learns representatives by knowledge-based clustering from labelled headtrack-sequence directories.

flags:
  --out MODEL              model file to write (required)
  --working-size WxH       working resolution (default 64x64)
  --exclude-subject S      skip sequences whose subject is S (repeatable)
  --grid-px N              location bucket size in working pixels (default 4)
  --depth-bin-m M          location bucket depth (default 0.15)
  --min-members N          smallest cluster kept (default 2)
  --no-mirror              do not also learn left-right mirrored frames
  --no-scale-augment       do not also learn copies of frames with the person 0.88 and 0.8 times as large
  --patch-margin F         correlation patches reach F of the head window's size beyond its sides
                           and top (default 0.15; 0: the window itself)
  --threads N              worker threads (default: all cores)
  --seed N                 k-means seed (default 1)
  --server HOST:PORT       train on a headtrackd server instead (sequence dirs are streamed); needs
                           --model-name NAME, whose new version the server publishes and serves)" HT_REMOTE_SECURITY_USAGE;

int RunTrain(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("out").Value("working-size").Value("exclude-subject", true).Value("grid-px").Value("depth-bin-m");
  flags.Value("min-members").Value("threads").Value("seed").Value("server").Value("model-name").Value("patch-margin").Bool("no-mirror").Bool("no-scale-augment");
  DeclareRemoteSecurityFlags(flags);
  if (auto s = flags.Parse(args); !s.ok()) return Usage("train", std::string(s.message()), kUsage);
  if (flags.Has("server")) {
    return RunRemoteTrain(flags);
  }
  if (const std::string f = FirstRemoteSecurityFlag(flags); !f.empty()) {
    return Usage("train", f + " needs --server: it secures the connection to a server", kUsage);
  }
  if (!flags.Has("out")) return Usage("train", "--out MODEL is required", kUsage);
  if (flags.positionals().empty()) return Usage("train", "give at least one SEQ_DIR", kUsage);
  TrainerOptions opt;
  auto size = flags.GetSize("working-size", {64, 64});
  auto grid = flags.GetDouble("grid-px", opt.clustering.grid_px);
  auto bin = flags.GetDouble("depth-bin-m", opt.clustering.depth_bin_m);
  auto minm = flags.GetInt("min-members", opt.clustering.min_members);
  auto threads = flags.GetInt("threads", 0);
  auto seed = flags.GetInt("seed", 1);
  auto margin = flags.GetDouble("patch-margin", opt.patch_margin_fraction);
  for (const absl::Status& s : {size.status(), grid.status(), bin.status(), minm.status(), threads.status(),
                                seed.status(), margin.status()}) {
    if (!s.ok()) return Usage("train", std::string(s.message()), kUsage);
  }
  opt.working_width = size->first;
  opt.working_height = size->second;
  opt.clustering.grid_px = *grid;
  opt.clustering.depth_bin_m = *bin;
  opt.clustering.min_members = *minm;
  opt.clustering.seed = static_cast<uint64_t>(*seed);
  opt.threads = *threads;
  opt.mirror = !flags.GetBool("no-mirror");
  if (flags.GetBool("no-scale-augment")) opt.scale_augment.clear();
  opt.patch_margin_fraction = *margin;
  if (auto s = opt.Validate(); !s.ok()) return Usage("train", std::string(s.message()), kUsage);

  auto loaded = LoadSequences(flags.positionals(), "load");
  if (!loaded.ok()) return Fail("train", loaded.status());
  const std::vector<std::string> excluded = flags.GetAll("exclude-subject");
  std::vector<const LabelledSequence*> use;
  for (const auto& s : *loaded) {
    if (std::find(excluded.begin(), excluded.end(), s.info.subject) != excluded.end()) {
      std::fprintf(stderr, "train: excluding %s (subject %s)\n", s.name.c_str(), s.info.subject.c_str());
      continue;
    }
    use.push_back(&s);
  }
  if (use.empty()) return Fail("train", absl::InvalidArgumentError("every sequence was excluded"));
  Progress progress("train");
  auto model = TrainModel(use, opt, [&](int64_t d, int64_t t, const std::string& stage) { progress.Update(d, t, stage); });
  progress.Finish();
  if (!model.ok()) return Fail("train", model.status());
  if (auto s = (*model)->Save(flags.Get("out")); !s.ok()) return Fail("train", s);
  const TrainingSummary& t = (*model)->summary();
  std::printf("trained %s\n  frames %lld (head visible %lld) from %lld sequences [%s]\n"
              "  location buckets %lld\n  representatives %lld (of which no-head %lld)\n  time %.2f s\n",
              flags.Get("out").c_str(), static_cast<long long>(t.frames), static_cast<long long>(t.visible_frames),
              static_cast<long long>(t.sequences), t.subjects.c_str(), static_cast<long long>(t.location_buckets),
              static_cast<long long>(t.representatives), static_cast<long long>(t.negative_representatives),
              t.train_seconds);
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kTrainCommand, "train", "learn a cluster model from labelled sequences", kUsage, RunTrain);

}  // namespace headtrack::tools
