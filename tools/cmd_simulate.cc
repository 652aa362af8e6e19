// headtrack simulate: render labelled time-of-flight depth movies of a seated person (formats.md
// section 1), print how hard they are, and optionally write a montage to check the labels by eye.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/dataset.h"
#include "core/sim/simulator.h"
#include "core/sim/random.h"
#include "core/sim/subjects.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/progress.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] = R"(usage: headtrack simulate --out DIR [flags]

Renders simulated time-of-flight depth movies with head labels, one headtrack-sequence directory per
movie under DIR (named like seq00_s01), then prints the share of hard frames.

flags:
  --out DIR              where to write the sequences (required)
  --preset NAME          paper (default: 10 movies of 8 subjects, 2,287 frames), paper-test (one held-out
                         movie for each of s01..s06), quick (3 x 60 frames)
  --seed N               seeds everything (default 1); same seed and flags give identical files
  --size WxH             image size (default 64x64); or --width W / --height H
  --fov-deg D            horizontal field of view (default 60)
  --frames N             frames per movie, overriding the preset
  --sequences N          number of movies (fewer: the first N; more: extra movies cycle the subjects)
  --subjects K           assign subjects s01..sK in turn instead of the preset's assignment
  --head-mesh FILE.obj   render this OBJ mesh (metres, +y up, face toward +z) as the head
  --supersample N        samples per pixel along each axis (default 3)
  --no-noise --no-dropouts --no-flying-pixels --no-wrap   switch sensor effects off
  --max-range-m M        farthest reported depth (default 7)
  --fmod-mhz F           modulation frequency (default 20; wraps at c/(2 f))
  --no-clutter           no room objects
  --montage FILE.png     also write a grid of frames with their label windows
  --montage-frames N     frames in the montage (default 48)
  --threads N            worker threads (default 2; output does not depend on it)
  --overwrite            replace existing sequence directories of the same names under DIR)";

int RunSimulate(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("out").Value("preset").Value("seed").Value("size").Value("width").Value("height")
      .Value("fov-deg").Value("frames").Value("sequences").Value("subjects").Value("head-mesh")
      .Value("supersample").Value("max-range-m").Value("fmod-mhz").Value("montage").Value("montage-frames")
      .Value("threads").Bool("no-noise").Bool("no-dropouts").Bool("no-flying-pixels").Bool("no-wrap")
      .Bool("no-clutter").Bool("overwrite");
  if (auto s = flags.Parse(args); !s.ok()) return Usage("simulate", std::string(s.message()), kUsage);
  if (!flags.Has("out")) return Usage("simulate", "--out DIR is required", kUsage);
  if (!flags.positionals().empty()) return Usage("simulate", "unexpected argument " + flags.positionals()[0], kUsage);

  uint64_t seed = 1;
  if (flags.Has("seed") && !absl::SimpleAtoi(flags.Get("seed"), &seed)) {
    return Usage("simulate", "--seed wants a non-negative integer", kUsage);
  }
  auto specs = sim::PresetSpecs(flags.Get("preset", "paper"), seed);
  if (!specs.ok()) return Usage("simulate", std::string(specs.status().message()), kUsage);

  auto size = flags.GetSize("size", {64, 64});
  auto width = size.ok() ? flags.GetInt("width", size->first) : size.status();
  auto height = size.ok() ? flags.GetInt("height", size->second) : size.status();
  auto fov = flags.GetDouble("fov-deg", 60.0);
  auto frames = flags.GetInt("frames", 0);
  auto sequences = flags.GetInt("sequences", static_cast<int>(specs->size()));
  auto subjects = flags.GetInt("subjects", 0);
  auto supersample = flags.GetInt("supersample", 3);
  auto max_range = flags.GetDouble("max-range-m", 7.0);
  auto fmod_mhz = flags.GetDouble("fmod-mhz", 20.0);
  auto montage_frames = flags.GetInt("montage-frames", 48);
  auto threads = flags.GetInt("threads", 2);
  for (const absl::Status& s : {size.status(), width.status(), height.status(), fov.status(), frames.status(),
                                sequences.status(), subjects.status(), supersample.status(), max_range.status(),
                                fmod_mhz.status(), montage_frames.status(), threads.status()}) {
    if (!s.ok()) return Usage("simulate", std::string(s.message()), kUsage);
  }
  if (*sequences < 1) return Usage("simulate", "--sequences must be >= 1", kUsage);
  if (*threads < 1 || *threads > sim::kMaxSimulationThreads) {
    return Usage("simulate", absl::StrCat("--threads must be in 1..", sim::kMaxSimulationThreads), kUsage);
  }
  // The montage's flags are checked before rendering, so that a bad one does not fail the run
  // after every sequence has been written.
  if (flags.Has("montage")) {
    if (*montage_frames < 1) return Usage("simulate", "--montage-frames must be >= 1", kUsage);
    const std::filesystem::path parent = std::filesystem::path(flags.Get("montage")).parent_path();
    std::error_code dir_ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, dir_ec)) {
      return Usage("simulate", absl::StrCat("--montage: directory ", parent.string(), " does not exist"), kUsage);
    }
  }
  if (flags.Has("subjects") && *subjects < 1) return Usage("simulate", "--subjects must be >= 1", kUsage);
  if (flags.Has("frames") && *frames < 1) return Usage("simulate", "--frames must be >= 1", kUsage);

  // Extend or cut the preset, then apply the overrides.
  const size_t preset_count = specs->size();
  for (int i = static_cast<int>(preset_count); i < *sequences; ++i) {
    sim::SequenceSpec extra = (*specs)[i % preset_count];
    extra.seed = sim::MixSeed(seed, 0x6578747261000000ull + i);
    specs->push_back(extra);
  }
  specs->resize(*sequences);
  for (size_t i = 0; i < specs->size(); ++i) {
    sim::SequenceSpec& s = (*specs)[i];
    if (flags.Has("subjects")) s.subject_index = static_cast<int>(i % *subjects) + 1;
    if (flags.Has("subjects") || i >= preset_count) {
      s.subject = sim::SubjectName(s.subject_index);
      const std::string prefix = s.name.substr(0, s.name.find_first_of("0123456789"));
      s.name = absl::StrCat(prefix, i < 10 ? "0" : "", i, "_", s.subject);
    }
    if (flags.Has("frames")) s.num_frames = *frames;
    s.width = *width;
    s.height = *height;
    s.hfov_deg = *fov;
    s.supersample = *supersample;
    s.head_mesh_path = flags.Get("head-mesh");
    s.clutter = !flags.GetBool("no-clutter");
    s.sensor.noise = !flags.GetBool("no-noise");
    s.sensor.dropouts = !flags.GetBool("no-dropouts");
    s.sensor.flying_pixels = !flags.GetBool("no-flying-pixels");
    s.sensor.phase_wrap = !flags.GetBool("no-wrap");
    s.sensor.max_range_m = *max_range;
    s.sensor.fmod_hz = *fmod_mhz * 1e6;
    if (auto st = s.Validate(); !st.ok()) return Usage("simulate", std::string(st.message()), kUsage);
  }

  const std::string out_dir = flags.Get("out");
  std::vector<sim::SimulatedSequence> rendered;
  int64_t total_frames = 0, done = 0;
  for (const auto& s : *specs) total_frames += s.num_frames;
  Progress progress("simulate");
  for (const auto& spec : *specs) {
    auto result = sim::Simulate(spec, *threads);
    if (!result.ok()) return Fail("simulate", result.status());
    const std::string dir = (std::filesystem::path(out_dir) / spec.name).string();
    std::error_code ec;
    if (flags.GetBool("overwrite") && std::filesystem::exists(std::filesystem::path(dir) / "sequence.json", ec)) {
      std::filesystem::remove_all(dir, ec);
      if (ec) return Fail("simulate", absl::InternalError(absl::StrCat(dir, ": cannot remove: ", ec.message())));
    }
    if (auto st = SaveSequence(result->seq, dir); !st.ok()) return Fail("simulate", st);
    done += spec.num_frames;
    progress.Update(done, total_frames, spec.name);
    rendered.push_back(std::move(*result));
  }
  progress.Finish();
  if (flags.Has("montage")) {
    if (auto st = sim::WriteMontage(rendered, flags.Get("montage"), *montage_frames); !st.ok()) {
      return Fail("simulate", st);
    }
  }
  std::printf("wrote %zu sequences, %lld frames, to %s\n", rendered.size(), static_cast<long long>(total_frames),
              out_dir.c_str());
  std::printf("%s", sim::FormatDifficulty(sim::MeasureDifficulty(rendered)).c_str());
  if (flags.Has("montage")) std::printf("montage: %s\n", flags.Get("montage").c_str());
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kSimulateCommand, "simulate", "render labelled simulated depth movies", kUsage, RunSimulate);

}  // namespace headtrack::tools
