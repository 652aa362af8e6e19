// Tests the `headtrack track` command's tracker flags end to end: a quick simulated movie, a model
// trained on it, the --candidates and --drop-ratio values it accepts and refuses, --no-static-scene
// --no-proposal and --no-border-edges.
#include <string>

#include "core/file_util.h"
#include "gtest/gtest.h"
#include "tests/core/cli_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::ScopedTempDir;

using cli_test::RunHeadtrack;
using TrackCommand = cli_test::CommandTest;

TEST_F(TrackCommand, TracksWithoutDroppingAtADropRatioOfZeroAndRefusesOneBetweenZeroAndOne) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out, movie, model;
  ASSERT_TRUE(cli_test::SimulateAndTrainQuick(tmp.path(), log, &movie, &model)) << io_test::ReadFileBytes(log);
  const std::string track = "track --model " + model + " --out ";

  ASSERT_EQ(RunHeadtrack(track + tmp.Sub("exact.csv") + " --drop-ratio 0 " + movie, log, &out), 0) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("exact.csv")));

  EXPECT_NE(RunHeadtrack(track + tmp.Sub("bad.csv") + " --drop-ratio 0.5 " + movie, log, &out), 0);
  EXPECT_NE(out.find("--drop-ratio must be 0 (off) or at least 1, got 0.5"), std::string::npos) << out;
  EXPECT_FALSE(PathExists(tmp.Sub("bad.csv")));

  EXPECT_NE(RunHeadtrack(track + tmp.Sub("bad.csv") + " --drop-ratio many " + movie, log, &out), 0);
  EXPECT_NE(out.find("drop-ratio"), std::string::npos) << out;

  // A server tracks with its own options, so the flag is refused before connecting.
  EXPECT_NE(RunHeadtrack("track --server 127.0.0.1:1 --out " + tmp.Sub("bad.csv") + " --drop-ratio 3 " + movie, log, &out), 0);
  EXPECT_NE(out.find("--drop-ratio is not available with --server"), std::string::npos) << out;
}

TEST_F(TrackCommand, InterpolatesAsManyCandidatesAsAskedAndRefusesACountOutsideOneTo256) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out, movie, model;
  ASSERT_TRUE(cli_test::SimulateAndTrainQuick(tmp.path(), log, &movie, &model)) << io_test::ReadFileBytes(log);
  const std::string track = "track --model " + model + " --out ";

  ASSERT_EQ(RunHeadtrack(track + tmp.Sub("one.csv") + " --candidates 1 " + movie, log, &out), 0) << out;
  ASSERT_EQ(RunHeadtrack(track + tmp.Sub("default.csv") + " " + movie, log, &out), 0) << out;
  // One candidate proposes its own window; the default interpolates several.
  EXPECT_NE(io_test::ReadFileBytes(tmp.Sub("one.csv")), io_test::ReadFileBytes(tmp.Sub("default.csv")));

  for (const char* bad : {"0", "257"}) {
    EXPECT_NE(RunHeadtrack(track + tmp.Sub("bad.csv") + " --candidates " + bad + " " + movie, log, &out), 0);
    EXPECT_NE(out.find(std::string("--candidates must be in 1..256, got ") + bad), std::string::npos) << out;
    EXPECT_FALSE(PathExists(tmp.Sub("bad.csv")));
  }
  EXPECT_NE(RunHeadtrack(track + tmp.Sub("bad.csv") + " --candidates many " + movie, log, &out), 0);
  EXPECT_NE(out.find("candidates"), std::string::npos) << out;
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("one.png") + " --candidates 1 " + movie, log,
                         &out), 0) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("one.png")));

  EXPECT_NE(RunHeadtrack("track --server 127.0.0.1:1 --out " + tmp.Sub("bad.csv") + " --candidates 8 " + movie, log, &out), 0);
  EXPECT_NE(out.find("--candidates is not available with --server"), std::string::npos) << out;
}

TEST_F(TrackCommand, TracksWithoutTheStillSceneOnRequestButNotThroughAServer) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out, movie, model;
  ASSERT_TRUE(cli_test::SimulateAndTrainQuick(tmp.path(), log, &movie, &model)) << io_test::ReadFileBytes(log);
  ASSERT_EQ(RunHeadtrack("track --model " + model + " --out " + tmp.Sub("blind.csv") + " --no-static-scene " + movie,
                         log, &out), 0) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("blind.csv")));
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("blind.png") + " --no-static-scene " + movie,
                         log, &out), 0) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("blind.png")));

  EXPECT_NE(RunHeadtrack("track --server 127.0.0.1:1 --out " + tmp.Sub("bad.csv") + " --no-static-scene " + movie, log,
                         &out), 0);
  EXPECT_NE(out.find("--no-static-scene is not available with --server"), std::string::npos) << out;
  EXPECT_FALSE(PathExists(tmp.Sub("bad.csv")));
}

TEST_F(TrackCommand, StartsTracksWithoutTheHeadProposalUnderNoProposalAndRefusesItWithAServer) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  // The whole quick preset (3 movies of 60 frames): a model trained on the 12 frames of
  // SimulateAndTrainQuick starts its one movie's tracks the same way either way.
  std::string out;
  ASSERT_EQ(RunHeadtrack("simulate --preset quick --out " + tmp.Sub("movies"), log), 0) << io_test::ReadFileBytes(log);
  const std::string movie = tmp.Sub("movies/seq00_s01"), model = tmp.Sub("model.htm");
  ASSERT_EQ(RunHeadtrack("train --out " + model + " " + tmp.Sub("movies/seq00_s01") + " " + tmp.Sub("movies/seq01_s02") +
                             " " + tmp.Sub("movies/seq02_s03"),
                         log),
            0)
      << io_test::ReadFileBytes(log);
  ASSERT_EQ(RunHeadtrack("track --model " + model + " --out " + tmp.Sub("paper.csv") + " --no-proposal " + movie, log,
                         &out), 0) << out;
  ASSERT_EQ(RunHeadtrack("track --model " + model + " --out " + tmp.Sub("proposal.csv") + " " + movie, log, &out), 0)
      << out;
  // Tracks start from other candidates, so some windows differ.
  EXPECT_NE(io_test::ReadFileBytes(tmp.Sub("paper.csv")), io_test::ReadFileBytes(tmp.Sub("proposal.csv")));
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("paper.png") + " --no-proposal " + movie, log,
                         &out), 0) << out;
  EXPECT_TRUE(PathExists(tmp.Sub("paper.png")));

  EXPECT_NE(RunHeadtrack("track --server 127.0.0.1:1 --out " + tmp.Sub("bad.csv") + " --no-proposal " + movie, log,
                         &out), 0);
  EXPECT_NE(out.find("--no-proposal is not available with --server"), std::string::npos) << out;
  EXPECT_FALSE(PathExists(tmp.Sub("bad.csv")));
}

}  // namespace
TEST_F(TrackCommand, LetsWindowEdgesLeaveThePicturesBorderUnderNoBorderEdgesAndRefusesItWithAServer) {
  // The paper preset's first two movies: their people leave the picture and come back, so on
  // 51 of their 457 frames the head is cut by the picture's border, where the two settings
  // give other windows. (The quick preset's heads touch the border on too few frames for every
  // build to differ there.)
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out;
  ASSERT_EQ(RunHeadtrack("simulate --preset paper --sequences 2 --out " + tmp.Sub("movies"), log), 0)
      << io_test::ReadFileBytes(log);
  const std::string movie = tmp.Sub("movies/seq00_s01"), model = tmp.Sub("model.htm");
  ASSERT_EQ(RunHeadtrack("train --out " + model + " " + movie + " " + tmp.Sub("movies/seq01_s02"), log), 0)
      << io_test::ReadFileBytes(log);
  ASSERT_EQ(RunHeadtrack("track --model " + model + " --out " + tmp.Sub("free.csv") + " --no-border-edges " + movie,
                         log, &out),
            0)
      << out;
  ASSERT_EQ(RunHeadtrack("track --model " + model + " --out " + tmp.Sub("border.csv") + " " + movie, log, &out), 0)
      << out;
  EXPECT_NE(io_test::ReadFileBytes(tmp.Sub("free.csv")), io_test::ReadFileBytes(tmp.Sub("border.csv")));
  ASSERT_EQ(RunHeadtrack("render --model " + model + " --out " + tmp.Sub("free.png") +
                             " --frames 4 --last 20 --no-border-edges " + movie,
                         log, &out),
            0)
      << out;
  EXPECT_TRUE(PathExists(tmp.Sub("free.png")));

  EXPECT_NE(RunHeadtrack("track --server 127.0.0.1:1 --out " + tmp.Sub("bad.csv") + " --no-border-edges " + movie, log,
                         &out),
            0);
  EXPECT_NE(out.find("--no-border-edges is not available with --server"), std::string::npos) << out;
  EXPECT_FALSE(PathExists(tmp.Sub("bad.csv")));
}

}  // namespace headtrack
