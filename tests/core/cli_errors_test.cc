// Tests that the `headtrack` command line refuses bad flags before it does any work: an unknown
// command named after `help`, thread counts no machine has, montage flags that would only fail
// once every sequence had been written, and flags that the chosen mode would ignore.
#include <filesystem>
#include <string>

#include "gtest/gtest.h"
#include "tests/core/cli_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using cli_test::RunHeadtrack;
using io_test::ScopedTempDir;
using CliErrors = cli_test::CommandTest;

TEST_F(CliErrors, HelpForAnUnknownCommandSaysSoAndExitsWithTwo) {
  ScopedTempDir tmp;
  std::string out;
  EXPECT_EQ(RunHeadtrack("help bogus", tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("unknown command 'bogus'"), std::string::npos) << out;
  EXPECT_EQ(RunHeadtrack("help track", tmp.Sub("log"), &out), 0);
  EXPECT_NE(out.find("usage: headtrack track"), std::string::npos) << out;
}

TEST_F(CliErrors, ThreadCountsBeyond256AreRefusedWithoutStartingAThread) {
  ScopedTempDir tmp;
  std::string out;
  EXPECT_EQ(RunHeadtrack("simulate --preset quick --threads 100000 --out " + tmp.Sub("s"), tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("--threads must be in 1..256"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("s/seq00_s01")));
  EXPECT_EQ(RunHeadtrack("simulate --preset quick --frames 3 --sequences 1 --out " + tmp.Sub("m"), tmp.Sub("log"), &out), 0)
      << out;
  EXPECT_NE(RunHeadtrack("train --threads 100000 --out " + tmp.Sub("model.htm") + " " + tmp.Sub("m/seq00_s01"),
                         tmp.Sub("log"), &out),
            0);
  EXPECT_NE(out.find("threads must be in 0..256"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("model.htm")));
}

TEST_F(CliErrors, SimulateChecksItsMontageFlagsBeforeWritingAnySequence) {
  ScopedTempDir tmp;
  std::string out;
  const std::string base = "simulate --preset quick --frames 3 --sequences 1 --out " + tmp.Sub("s");
  EXPECT_EQ(RunHeadtrack(base + " --montage " + tmp.Sub("no/such/dir/m.png"), tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("does not exist"), std::string::npos) << out;
  EXPECT_EQ(RunHeadtrack(base + " --montage " + tmp.Sub("m.png") + " --montage-frames 0", tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("--montage-frames must be >= 1"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("s/seq00_s01")));
  // Repaired, the same run writes its sequence and montage.
  EXPECT_EQ(RunHeadtrack(base + " --montage " + tmp.Sub("m.png"), tmp.Sub("log"), &out), 0) << out;
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("s/seq00_s01/sequence.json")));
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("m.png")));
}

TEST_F(CliErrors, FlagsThatTheLocalOrRemoteModeWouldIgnoreAreRefused) {
  ScopedTempDir tmp;
  std::string out;
  EXPECT_EQ(RunHeadtrack("track --model m.htm --server 127.0.0.1:1 --out r.csv seq", tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("not both"), std::string::npos) << out;
  EXPECT_EQ(RunHeadtrack("track --model m.htm --tls --out r.csv seq", tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("--tls needs --server"), std::string::npos) << out;
  EXPECT_EQ(RunHeadtrack("train --token-file t --out m.htm seq", tmp.Sub("log"), &out), 2);
  EXPECT_NE(out.find("--token-file needs --server"), std::string::npos) << out;
}

TEST_F(CliErrors, TrainingOnAServerNeedsAModelNameAndRefusesAnOutputFile) {
  ScopedTempDir tmp;
  std::string out;
  // Both are refused before any connection (nothing listens on port 1).
  EXPECT_EQ(RunHeadtrack("train --server 127.0.0.1:1 seq", tmp.Sub("log"), &out), 1);
  EXPECT_NE(out.find("--model-name NAME is required with --server"), std::string::npos) << out;
  EXPECT_EQ(RunHeadtrack("train --server 127.0.0.1:1 --model-name m --out m.htm seq", tmp.Sub("log"), &out), 1);
  EXPECT_NE(out.find("--out has no effect with --server"), std::string::npos) << out;
}

}  // namespace
}  // namespace headtrack
