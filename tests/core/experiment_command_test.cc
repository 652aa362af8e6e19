// Tests the `headtrack experiment` command end to end on the quick preset: what it writes, the
// number of candidates it tracks with (--candidates), and the values it refuses.
#include <string>

#include "core/file_util.h"
#include "gtest/gtest.h"
#include "tests/core/cli_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::ScopedTempDir;

using cli_test::RunHeadtrack;
using ExperimentCommand = cli_test::CommandTest;

// The metrics.json object of one variant and test group, e.g. "unseen/full_method".
std::string GroupJson(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return "";
  const size_t end = json.find('}', at);
  return json.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

TEST_F(ExperimentCommand, WritesItsReportMetricsAndPicturesAndTracksWithTheCandidatesAsked) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out;
  const std::string run = "experiment --preset quick --threads 2 --out ";
  ASSERT_EQ(RunHeadtrack(run + tmp.Sub("default"), log, &out), 0) << out;
  for (const char* f : {"report.md", "metrics.json", "model.htm", "success_unseen.svg", "montage_unseen.png"}) {
    EXPECT_TRUE(PathExists(tmp.Sub("default/") + f)) << f;
  }
  const std::string report = io_test::ReadFileBytes(tmp.Sub("default/report.md"));
  EXPECT_NE(report.find("| unseen (not in training set) |"), std::string::npos) << report;
  EXPECT_NE(report.find("Tracking correlates and interpolates the 96 representatives nearest by D."),
            std::string::npos) << report;
  const std::string json = io_test::ReadFileBytes(tmp.Sub("default/metrics.json"));
  EXPECT_NE(json.find("\"candidates\": 96,"), std::string::npos) << json;

  ASSERT_EQ(RunHeadtrack(run + tmp.Sub("few") + " --candidates 2", log, &out), 0) << out;
  const std::string few = io_test::ReadFileBytes(tmp.Sub("few/metrics.json"));
  EXPECT_NE(few.find("\"candidates\": 2,"), std::string::npos) << few;
  // The same movies and model, interpolated from 2 candidates instead of 96.
  const std::string full = GroupJson(json, "unseen/full_method"), full_few = GroupJson(few, "unseen/full_method");
  ASSERT_FALSE(full.empty()) << json;
  EXPECT_NE(full, full_few);
  // The nearest-only ablation uses one candidate either way.
  EXPECT_EQ(GroupJson(json, "unseen/nearest_representative_only"), GroupJson(few, "unseen/nearest_representative_only"));
}

TEST_F(ExperimentCommand, RefusesACandidateCountOutsideOneTo256BeforeWritingAnything) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  std::string out;
  for (const char* bad : {"0", "257"}) {
    EXPECT_NE(RunHeadtrack("experiment --preset quick --out " + tmp.Sub("bad") + " --candidates " + bad, log, &out), 0);
    EXPECT_NE(out.find(std::string("--candidates must be in 1..256, got ") + bad), std::string::npos) << out;
    EXPECT_FALSE(PathExists(tmp.Sub("bad")));
  }
  EXPECT_NE(RunHeadtrack("experiment --preset quick --out " + tmp.Sub("bad") + " --candidates some", log, &out), 0);
  EXPECT_NE(out.find("--candidates take integers"), std::string::npos) << out;
  EXPECT_FALSE(PathExists(tmp.Sub("bad")));
}

}  // namespace
}  // namespace headtrack
