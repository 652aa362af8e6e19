#include "core/sim/presets.h"

#include <set>

#include "core/sim/simulator.h"
#include "gtest/gtest.h"

namespace headtrack::sim {
namespace {

int TotalFrames(const std::vector<SequenceSpec>& specs) {
  int n = 0;
  for (const auto& s : specs) n += s.num_frames;
  return n;
}

TEST(SimPresets, PaperHasTenMoviesOfEightSubjectsAndAbout2300Frames) {
  auto specs = PresetSpecs("paper", 1);
  ASSERT_TRUE(specs.ok());
  ASSERT_EQ(specs->size(), 10u);
  std::set<std::string> subjects, names;
  for (const auto& s : *specs) {
    subjects.insert(s.subject);
    names.insert(s.name);
    EXPECT_EQ(s.width, 64);
    EXPECT_EQ(s.height, 64);
  }
  EXPECT_EQ(subjects, (std::set<std::string>{"s01", "s02", "s03", "s04", "s05", "s06", "s07", "s08"}));
  EXPECT_EQ(names.size(), 10u);
  EXPECT_EQ((*specs)[0].name, "seq00_s01");
  EXPECT_NEAR(TotalFrames(*specs), 2300, 100);
}

TEST(SimPresets, PaperTestHoldsOneNewMoviePerSubjectS01ToS06) {
  auto test = PresetSpecs("paper-test", 1);
  auto paper = PresetSpecs("paper", 1);
  ASSERT_TRUE(test.ok() && paper.ok());
  ASSERT_EQ(test->size(), 6u);
  std::set<uint64_t> paper_seeds;
  for (const auto& s : *paper) paper_seeds.insert(s.seed);
  for (int i = 0; i < 6; ++i) {
    const SequenceSpec& s = (*test)[i];
    EXPECT_EQ(s.subject_index, i + 1);
    EXPECT_GE(s.num_frames, 150);
    EXPECT_LE(s.num_frames, 230);
    EXPECT_EQ(paper_seeds.count(s.seed), 0u) << "held-out movie reuses a training script";
  }
}

TEST(SimPresets, RejectsAnUnknownName) {
  EXPECT_EQ(PresetSpecs("huge", 1).status().code(), absl::StatusCode::kInvalidArgument);
  auto quick = PresetSpecs("quick", 1);
  ASSERT_TRUE(quick.ok());
  EXPECT_LE(TotalFrames(*quick), 300);
}

TEST(SimPresets, PaperPresetMeetsEveryDifficultyFloor) {
  auto specs = PresetSpecs("paper", 1);
  ASSERT_TRUE(specs.ok());
  std::vector<SimulatedSequence> sims;
  for (const auto& spec : *specs) {
    auto sim = Simulate(spec, 2);
    ASSERT_TRUE(sim.ok()) << sim.status();
    sims.push_back(std::move(*sim));
  }
  const DifficultyReport report = MeasureDifficulty(sims);
  EXPECT_EQ(report.frames, TotalFrames(*specs));
  EXPECT_TRUE(CheckDifficultyFloors(report).ok()) << FormatDifficulty(report);
  // ... without overshooting: most frames stay trackable.
  EXPECT_LT(report.yaw_over_45, 0.45) << FormatDifficulty(report);
  EXPECT_LT(report.yaw_over_120, 0.15);
  EXPECT_LT(report.hand_cover_20, 0.25);
  EXPECT_LT(report.border, 0.2);
  EXPECT_LT(report.not_visible, 0.1);

  // The montage of these frames draws green label windows.
  auto img = RenderMontage(sims, 12);
  ASSERT_TRUE(img.ok()) << img.status();
  int green = 0;
  for (size_t i = 0; i + 2 < img->rgb.size(); i += 3) {
    green += img->rgb[i] == 0 && img->rgb[i + 1] == 255 && img->rgb[i + 2] == 0;
  }
  EXPECT_GT(green, 100);
}

TEST(SimDifficulty, CountsEachConditionAndFlagsSharesBelowTheFloors) {
  std::vector<FrameStats> stats(10);
  for (auto& s : stats) s.visible = true;
  stats[0].yaw_deg = 50;
  stats[1].yaw_deg = -130;
  stats[2].hand_cover_frac = 0.25;
  stats[3].touches_border = true;
  stats[4].visible = false;
  const DifficultyReport r = MeasureDifficulty(stats);
  EXPECT_DOUBLE_EQ(r.yaw_over_45, 0.2);
  EXPECT_DOUBLE_EQ(r.yaw_over_120, 0.1);
  EXPECT_DOUBLE_EQ(r.hand_cover_20, 0.1);
  EXPECT_DOUBLE_EQ(r.border, 0.1);
  EXPECT_DOUBLE_EQ(r.not_visible, 0.1);
  EXPECT_TRUE(CheckDifficultyFloors(r).ok());
  stats[4].visible = true;
  EXPECT_EQ(CheckDifficultyFloors(MeasureDifficulty(stats)).code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace headtrack::sim
