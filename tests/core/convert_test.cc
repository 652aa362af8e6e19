// Tests ConvertBiwiSequence() (core/biwi.h) and the `headtrack convert` command built on it.
#include <string>
#include <utility>
#include <vector>

#include "core/biwi.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "gtest/gtest.h"
#include "tests/core/biwi_test_util.h"
#include "tests/core/cli_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::BiwiDepthBytes;
using io_test::BiwiFrameName;
using io_test::ScopedTempDir;
using io_test::StatusIs;
using io_test::WriteFileBytes;

constexpr double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
constexpr int kWidth = 8;
constexpr int kHeight = 6;

// A Biwi folder `dir` with 8x6 frames numbered 3, 4 and 7; frame n has depth 1000 + n mm at pixel
// (row 1, column 2) and nothing else, and its head centre at x = n mm. Frame 4 ships a pose.bin.
void WriteBiwiFolder(const std::string& dir) {
  WriteFileBytes(dir + "/depth.cal", io_test::BiwiCalText(10, 4, 3, kWidth, kHeight));
  for (int n : {3, 4, 7}) {
    const int16_t mm = static_cast<int16_t>(1000 + n);
    WriteFileBytes(dir + "/" + BiwiFrameName(n, "depth.bin"),
                   BiwiDepthBytes(kWidth, kHeight, {{kWidth + 2, {mm}}, {kWidth * kHeight - kWidth - 3, {}}}));
    if (n == 4) {
      WriteFileBytes(dir + "/" + BiwiFrameName(n, "pose.bin"), io_test::BiwiPoseBin(4, 20, 1000, 5, -10, 2));
    } else {
      WriteFileBytes(dir + "/" + BiwiFrameName(n, "pose.txt"), io_test::BiwiPoseText(kIdentity, n, 20, 1000));
    }
  }
}

TEST(ConvertBiwi, WritesASequenceRenumberedInBiwiOrder) {
  ScopedTempDir tmp;
  const std::string src = tmp.Sub("07");
  WriteBiwiFolder(src);
  std::vector<std::pair<int, int>> calls;
  absl::StatusOr<BiwiConvertSummary> summary =
      ConvertBiwiSequence(src, tmp.Sub("out"), [&calls](int done, int total) { calls.emplace_back(done, total); });
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->frames, 3);
  EXPECT_EQ(summary->visible_frames, 3);
  EXPECT_EQ(summary->first_biwi_frame, 3);
  EXPECT_EQ(summary->last_biwi_frame, 7);
  EXPECT_EQ(summary->subject, "07");
  EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{1, 3}, {2, 3}, {3, 3}}));

  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(tmp.Sub("out"));
  ASSERT_TRUE(reader.ok()) << reader.status();
  const SequenceInfo& info = reader->info();
  EXPECT_EQ(info.width, kWidth);
  EXPECT_EQ(info.height, kHeight);
  EXPECT_EQ(info.sensor, "biwi-kinect");
  EXPECT_EQ(info.subject, "07");
  EXPECT_DOUBLE_EQ(info.depth_unit_m, 0.001);
  EXPECT_DOUBLE_EQ(info.intrinsics.fx_px, 10);
  EXPECT_DOUBLE_EQ(info.intrinsics.cy_px, 3);
  ASSERT_EQ(info.extra_json.count("biwi_frame_numbers"), 1u);
  EXPECT_EQ(info.extra_json.at("biwi_frame_numbers"), "[3,4,7]");

  ASSERT_EQ(reader->num_frames(), 3);
  const int biwi_numbers[] = {3, 4, 7};
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<DepthImage16> raw = reader->ReadFrameRaw(i);
    ASSERT_TRUE(raw.ok()) << raw.status();
    EXPECT_EQ((*raw)(1, 2), 1000 + biwi_numbers[i]);
    EXPECT_EQ(raw->sum(), 1000 + biwi_numbers[i]);
  }
  ASSERT_TRUE(reader->has_labels());
  const std::vector<FrameLabel>& labels = reader->labels();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(labels[static_cast<size_t>(i)].frame, i);
    EXPECT_TRUE(labels[static_cast<size_t>(i)].visible);
    ASSERT_TRUE(labels[static_cast<size_t>(i)].head.has_value());
    EXPECT_NEAR(labels[static_cast<size_t>(i)].head->x_m, biwi_numbers[i] / 1000.0, 1e-5);
    EXPECT_NEAR(labels[static_cast<size_t>(i)].head->z_m, 1.0, 1e-5);
  }
  // Frame 7, identity pose: box centre (0.007, 0) m at 1 m, 0.2 x 0.24 m at f = 10 px, clipped to 8x6.
  EXPECT_NEAR(labels[2].window.x0, 10 * (0.007 - 0.10) + 4, 1e-4);
  EXPECT_NEAR(labels[2].window.x1, 10 * (0.007 + 0.10) + 4, 1e-4);
  EXPECT_NEAR(labels[2].window.y0, 3 - 10 * 0.12, 1e-4);
  EXPECT_NEAR(labels[2].window.y1, 3 + 10 * 0.12, 1e-4);
  ASSERT_TRUE(labels[1].orientation.has_value());
  EXPECT_NEAR(labels[1].orientation->yaw_deg, -10, 1e-3);
  EXPECT_NEAR(labels[1].orientation->pitch_deg, 5, 1e-3);
  EXPECT_NEAR(labels[1].orientation->roll_deg, 2, 1e-3);
  EXPECT_NEAR(labels[0].orientation->yaw_deg, 0, 1e-3);
}

TEST(ConvertBiwi, ReportsAMissingDepthCalAsNotFound) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("src"));
  ASSERT_EQ(std::remove(tmp.Sub("src/depth.cal").c_str()), 0);
  EXPECT_TRUE(StatusIs(ConvertBiwiSequence(tmp.Sub("src"), tmp.Sub("out")).status(), absl::StatusCode::kNotFound,
                       {"src/depth.cal"}));
  EXPECT_FALSE(PathExists(tmp.Sub("out")));
}

TEST(ConvertBiwi, RejectsAFrameWhoseSizeDisagreesWithDepthCal) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("src"));
  WriteFileBytes(tmp.Sub("src/" + BiwiFrameName(4, "depth.bin")), BiwiDepthBytes(4, 4, {{16, {}}}));
  EXPECT_TRUE(StatusIs(ConvertBiwiSequence(tmp.Sub("src"), tmp.Sub("out")).status(),
                       absl::StatusCode::kInvalidArgument, {"frame_00004_depth.bin", "4x4", "8x6"}));
  // The partial output is not a readable sequence.
  EXPECT_FALSE(SequenceReader::Open(tmp.Sub("out")).ok());
}

TEST(ConvertBiwi, RejectsACorruptDepthFileNamingIt) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("src"));
  const std::string path = tmp.Sub("src/" + BiwiFrameName(7, "depth.bin"));
  const std::string bytes = io_test::ReadFileBytes(path);
  WriteFileBytes(path, bytes.substr(0, bytes.size() - 3));
  EXPECT_TRUE(StatusIs(ConvertBiwiSequence(tmp.Sub("src"), tmp.Sub("out")).status(),
                       absl::StatusCode::kInvalidArgument, {"frame_00007_depth.bin"}));
}

TEST(ConvertBiwi, RefusesANonEmptyOutputDirectory) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("src"));
  WriteFileBytes(tmp.Sub("out/precious.txt"), "keep");
  EXPECT_TRUE(StatusIs(ConvertBiwiSequence(tmp.Sub("src"), tmp.Sub("out")).status(),
                       absl::StatusCode::kAlreadyExists, {"out"}));
  EXPECT_EQ(io_test::ReadFileBytes(tmp.Sub("out/precious.txt")), "keep");
}

// ---- the command line -----------------------------------------------------------------------------

using cli_test::RunHeadtrack;
using ConvertCommand = cli_test::CommandTest;

TEST_F(ConvertCommand, ConvertsAFolderAndExitsZero) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("12"));
  const std::string log = tmp.Sub("log.txt");
  ASSERT_EQ(RunHeadtrack("convert --from biwi " + tmp.Sub("12") + " --out " + tmp.Sub("seq"), log), 0)
      << io_test::ReadFileBytes(log);
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(tmp.Sub("seq"));
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ(reader->num_frames(), 3);
  EXPECT_EQ(reader->info().subject, "12");
}

TEST_F(ConvertCommand, PrintsTheErrorAndExitsOneOnBadInput) {
  ScopedTempDir tmp;
  WriteBiwiFolder(tmp.Sub("src"));
  ASSERT_EQ(std::remove(tmp.Sub("src/depth.cal").c_str()), 0);
  const std::string log = tmp.Sub("log.txt");
  EXPECT_EQ(RunHeadtrack("convert --from biwi " + tmp.Sub("src") + " --out " + tmp.Sub("seq"), log), 1);
  EXPECT_NE(io_test::ReadFileBytes(log).find("depth.cal"), std::string::npos) << io_test::ReadFileBytes(log);
}

TEST_F(ConvertCommand, ShowsUsageForHelpAndRejectsBadFlags) {
  ScopedTempDir tmp;
  const std::string log = tmp.Sub("log.txt");
  EXPECT_EQ(RunHeadtrack("convert --help", log), 0);
  EXPECT_NE(io_test::ReadFileBytes(log).find("usage: headtrack convert --from biwi"), std::string::npos);
  EXPECT_EQ(RunHeadtrack("convert --from kitti a --out b", log), 2);
  EXPECT_NE(io_test::ReadFileBytes(log).find("only 'biwi'"), std::string::npos);
  EXPECT_EQ(RunHeadtrack("convert --from biwi", log), 2);
}

}  // namespace
}  // namespace headtrack
