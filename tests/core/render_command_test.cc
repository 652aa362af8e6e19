// Tests the `headtrack render` command end to end: a quick simulated movie, a model trained on it,
// and the montage of a frame range.
#include <string>

#include "core/file_util.h"
#include "gtest/gtest.h"
#include "tests/core/cli_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::ScopedTempDir;

using cli_test::RunHeadtrack;
using RenderCommand = cli_test::CommandTest;

TEST_F(RenderCommand, SaysHowManyFramesItDrewAndWhichWhenTheRangeHoldsFewerThanAsked) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out, movie, model;
  ASSERT_TRUE(cli_test::SimulateAndTrainQuick(tmp.path(), log, &movie, &model)) << io_test::ReadFileBytes(log);

  // 24 frames asked of frames 3..5: three drawn.
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("a.png") +
                    " --first 3 --last 5 " + movie,
                log, &out),
            0)
      << out;
  EXPECT_NE(out.find("rendered 3 frames (3 to 5) of seq00_s01"), std::string::npos) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("a.png")));

  // 4 of the whole 12-frame movie: frames 0, 3, 6 and 9.
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("b.png") + " --frames 4 " + movie,
                log, &out),
            0)
      << out;
  EXPECT_NE(out.find("rendered 4 frames (0 to 9) of seq00_s01"), std::string::npos) << out;
}

TEST_F(RenderCommand, NamesTheFlagOrFrameThatIsOutOfRange) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out, movie, model;
  ASSERT_TRUE(cli_test::SimulateAndTrainQuick(tmp.path(), log, &movie, &model)) << io_test::ReadFileBytes(log);
  const std::string base = "render --model " + model + " --out " + tmp.Sub("a.png") + " ";
  const struct {
    std::string flags;
    int code;
    std::string message;
  } cases[] = {
      {"--frames 0", 2, "--frames must be >= 1, got 0"},
      {"--scale 17", 2, "--scale must be in 1..16, got 17"},
      {"--first -1", 2, "--first must be >= 0, got -1"},
      {"--first 5 --last 3", 2, "--last (3) must be at least --first (5)"},
      {"--first 100", 1, "the first frame 100 is not in the 12-frame sequence (frames 0..11)"},
      {"--last 40", 1, "the last frame 40 is not in the 12-frame sequence"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(RunHeadtrack(base + c.flags + " " + movie, log, &out), c.code) << c.flags << ": " << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.flags << ": " << out;
  }
  EXPECT_FALSE(PathExists(tmp.Sub("a.png")));
}

}  // namespace
}  // namespace headtrack
