#include "core/biwi.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "gtest/gtest.h"
#include "tests/core/biwi_test_util.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::BiwiDepthBytes;
using io_test::BiwiRun;
using io_test::ScopedTempDir;
using io_test::StatusIs;
using io_test::WriteFileBytes;

constexpr double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// ---- depth.bin ------------------------------------------------------------------------------------

TEST(BiwiDepth, DecodesRunsOfEmptyAndFullPixels) {
  // 4x3: row 0 = 0 0 500 501, row 1 = 502 0 0 0, row 2 = 0 0 0 1200 (the last run crosses rows).
  const std::string bytes = BiwiDepthBytes(4, 3, {{2, {500, 501, 502}}, {6, {1200}}});
  absl::StatusOr<DepthImage16> image = DecodeBiwiDepth(bytes, "d.bin");
  ASSERT_TRUE(image.ok()) << image.status();
  ASSERT_EQ(image->cols(), 4);
  ASSERT_EQ(image->rows(), 3);
  DepthImage16 expected(3, 4);
  expected << 0, 0, 500, 501, 502, 0, 0, 0, 0, 0, 0, 1200;
  EXPECT_EQ(*image, expected);
}

TEST(BiwiDepth, AcceptsAFinalRunWithoutDepthValues) {
  const std::string bytes = BiwiDepthBytes(3, 2, {{0, {7, 8}}, {4, {}}});
  absl::StatusOr<DepthImage16> image = DecodeBiwiDepth(bytes, "d.bin");
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_EQ((*image)(0, 0), 7);
  EXPECT_EQ((*image)(0, 1), 8);
  EXPECT_EQ((*image)(1, 2), 0);
}

TEST(BiwiDepth, RejectsARunThatOverflowsTheImage) {
  ScopedTempDir tmp;
  const std::string path = tmp.Sub("frame_00003_depth.bin");
  WriteFileBytes(path, BiwiDepthBytes(2, 2, {{1, {5, 6, 7, 8}}}));
  EXPECT_TRUE(StatusIs(ReadBiwiDepth(path).status(), absl::StatusCode::kInvalidArgument, {path, "overflows"}));
}

TEST(BiwiDepth, RejectsBytesAfterTheLastRun) {
  ScopedTempDir tmp;
  const std::string path = tmp.Sub("frame_00003_depth.bin");
  std::string bytes = BiwiDepthBytes(2, 2, {{2, {5, 6}}});
  bytes.append(2, '\0');
  WriteFileBytes(path, bytes);
  EXPECT_TRUE(StatusIs(ReadBiwiDepth(path).status(), absl::StatusCode::kInvalidArgument,
                       {path, "2 unexpected bytes", "end exactly"}));
}

TEST(BiwiDepth, RejectsEveryTruncation) {
  const std::string bytes = BiwiDepthBytes(4, 3, {{2, {500, 501, 502}}, {6, {1200}}});
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_TRUE(StatusIs(DecodeBiwiDepth(bytes.substr(0, n), "cut.bin").status(), absl::StatusCode::kInvalidArgument,
                         {"cut.bin", "truncated"}))
        << "length " << n;
  }
}

TEST(BiwiDepth, RejectsNegativeCountsAndDepths) {
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(BiwiDepthBytes(2, 2, {{-1, {1, 2, 3, 4, 5}}}), "neg.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"neg.bin", "negative count"}));
  std::string negative_full;
  io_test::AppendInt32Le(&negative_full, 2);
  io_test::AppendInt32Le(&negative_full, 1);
  io_test::AppendInt32Le(&negative_full, 0);
  io_test::AppendInt32Le(&negative_full, -3);
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(negative_full, "negfull.bin").status(), absl::StatusCode::kInvalidArgument,
                       {"negfull.bin", "negative count"}));
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(BiwiDepthBytes(2, 1, {{0, {10, -20}}}), "depth.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"depth.bin", "negative depth -20"}));
}

TEST(BiwiDepth, RejectsANonPositiveOrHugeSize) {
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(BiwiDepthBytes(0, 4, {}), "z.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"z.bin", "0x4"}));
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(BiwiDepthBytes(640, -480, {}), "n.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"n.bin"}));
  EXPECT_TRUE(StatusIs(DecodeBiwiDepth(BiwiDepthBytes(100000, 100000, {}), "h.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"h.bin"}));
}

TEST(BiwiDepth, ReportsAMissingFileAsNotFound) {
  ScopedTempDir tmp;
  EXPECT_TRUE(StatusIs(ReadBiwiDepth(tmp.Sub("frame_00000_depth.bin")).status(), absl::StatusCode::kNotFound,
                       {"frame_00000_depth.bin"}));
}

// ---- depth.cal ------------------------------------------------------------------------------------

TEST(BiwiCalibration, ReadsIntrinsicsAndSize) {
  absl::StatusOr<BiwiCalibration> cal = ParseBiwiCalibration(io_test::BiwiCalText(575.816, 320, 240, 640, 480), "c");
  ASSERT_TRUE(cal.ok()) << cal.status();
  EXPECT_DOUBLE_EQ(cal->intrinsics.fx_px, 575.816);
  EXPECT_DOUBLE_EQ(cal->intrinsics.fy_px, 575.816);
  EXPECT_DOUBLE_EQ(cal->intrinsics.cx_px, 320);
  EXPECT_DOUBLE_EQ(cal->intrinsics.cy_px, 240);
  EXPECT_EQ(cal->width_px, 640);
  EXPECT_EQ(cal->height_px, 480);
}

TEST(BiwiCalibration, RejectsTheWrongNumberOfValuesOrANonNumber) {
  std::string text = io_test::BiwiCalText(575.816, 320, 240, 640, 480);
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(text + " 7", "s/depth.cal").status(), absl::StatusCode::kInvalidArgument,
                       {"s/depth.cal", "expected 27 numbers", "found 28"}));
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(text.substr(0, text.rfind("480")), "s/depth.cal").status(),
                       absl::StatusCode::kInvalidArgument, {"s/depth.cal", "found 26"}));
  text.replace(text.find("320"), 3, "abc");
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(text, "s/depth.cal").status(), absl::StatusCode::kInvalidArgument,
                       {"s/depth.cal", "'abc' is not a number"}));
}

TEST(BiwiCalibration, RejectsAMatrixThatIsNotAnIntrinsicMatrix) {
  std::string text = io_test::BiwiCalText(575.816, 320, 240, 640, 480);
  text.replace(text.find("0 0 1"), 5, "0 0 2");
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(text, "depth.cal").status(), absl::StatusCode::kInvalidArgument,
                       {"depth.cal", "intrinsic matrix"}));
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(io_test::BiwiCalText(-5, 320, 240, 640, 480), "depth.cal").status(),
                       absl::StatusCode::kInvalidArgument, {"depth.cal", "positive"}));
  EXPECT_TRUE(StatusIs(ParseBiwiCalibration(io_test::BiwiCalText(500, 320, 240, 0, 480), "depth.cal").status(),
                       absl::StatusCode::kInvalidArgument, {"depth.cal", "image size"}));
}

TEST(BiwiCalibration, ReportsAMissingFileAsNotFound) {
  ScopedTempDir tmp;
  EXPECT_TRUE(StatusIs(ReadBiwiCalibration(tmp.Sub("depth.cal")).status(), absl::StatusCode::kNotFound,
                       {"depth.cal"}));
}

// ---- orientation ----------------------------------------------------------------------------------

TEST(BiwiOrientation, PositiveYawTurnsTheFaceTowardPlusX) {
  const Eigen::Vector3d face = RotationFromOrientation(Orientation{30, 0, 0}) * Eigen::Vector3d(0, 0, -1);
  EXPECT_NEAR(face.x(), std::sin(30 * M_PI / 180), 1e-12);
  EXPECT_NEAR(face.y(), 0, 1e-12);
  EXPECT_NEAR(face.z(), -std::cos(30 * M_PI / 180), 1e-12);
}

TEST(BiwiOrientation, PositivePitchTiltsTheFaceDownward) {
  const Eigen::Vector3d face = RotationFromOrientation(Orientation{0, 20, 0}) * Eigen::Vector3d(0, 0, -1);
  EXPECT_NEAR(face.x(), 0, 1e-12);
  EXPECT_GT(face.y(), 0.3);  // +y is down
}

TEST(BiwiOrientation, PositiveRollTiltsTheTopOfTheHeadTowardPlusX) {
  const Eigen::Vector3d top = RotationFromOrientation(Orientation{0, 0, 15}) * Eigen::Vector3d(0, -1, 0);
  EXPECT_NEAR(top.x(), std::sin(15 * M_PI / 180), 1e-12);
  EXPECT_LT(top.y(), 0);
}

TEST(BiwiOrientation, RecoversAnglesFromTheirRotation) {
  for (double yaw : {-150.0, -75.0, 0.0, 10.0, 89.0, 170.0}) {
    for (double pitch : {-80.0, -30.0, 0.0, 45.0, 85.0}) {
      for (double roll : {-120.0, -5.0, 0.0, 60.0}) {
        const Orientation o = OrientationFromRotation(RotationFromOrientation(Orientation{yaw, pitch, roll}));
        EXPECT_NEAR(o.yaw_deg, yaw, 1e-9) << yaw << " " << pitch << " " << roll;
        EXPECT_NEAR(o.pitch_deg, pitch, 1e-9);
        EXPECT_NEAR(o.roll_deg, roll, 1e-9);
      }
    }
  }
}

TEST(BiwiOrientation, PutsAllTurningIntoYawAtGimbalLock) {
  const Eigen::Matrix3d r = RotationFromOrientation(Orientation{20, 90, 15});
  const Orientation o = OrientationFromRotation(r);
  EXPECT_NEAR(o.pitch_deg, 90, 1e-6);
  EXPECT_NEAR(o.roll_deg, 0, 1e-9);
  EXPECT_TRUE(RotationFromOrientation(o).isApprox(r, 1e-6));
}

// ---- pose files -----------------------------------------------------------------------------------

TEST(BiwiPose, ReadsAnIdentityRotationAndTheCentreInMetres) {
  absl::StatusOr<BiwiPose> pose = ParseBiwiPoseText(io_test::BiwiPoseText(kIdentity, 38.5, -12, 878), "p.txt");
  ASSERT_TRUE(pose.ok()) << pose.status();
  EXPECT_NEAR(pose->head.x_m, 0.0385, 1e-12);
  EXPECT_NEAR(pose->head.y_m, -0.012, 1e-12);
  EXPECT_NEAR(pose->head.z_m, 0.878, 1e-12);
  EXPECT_NEAR(pose->orientation.yaw_deg, 0, 1e-9);
  EXPECT_NEAR(pose->orientation.pitch_deg, 0, 1e-9);
  EXPECT_NEAR(pose->orientation.roll_deg, 0, 1e-9);
}

TEST(BiwiPose, ReadsTheRotationRowsAsWritten) {
  const Eigen::Matrix3d r = RotationFromOrientation(Orientation{25, -10, 5});
  double rows[9];
  for (int i = 0; i < 9; ++i) rows[i] = r(i / 3, i % 3);
  absl::StatusOr<BiwiPose> pose = ParseBiwiPoseText(io_test::BiwiPoseText(rows, 0, 0, 900), "p.txt");
  ASSERT_TRUE(pose.ok()) << pose.status();
  EXPECT_NEAR(pose->orientation.yaw_deg, 25, 1e-6);
  EXPECT_NEAR(pose->orientation.pitch_deg, -10, 1e-6);
  EXPECT_NEAR(pose->orientation.roll_deg, 5, 1e-6);
}

TEST(BiwiPose, RejectsMalformedTextNamingTheFile) {
  const std::string good = io_test::BiwiPoseText(kIdentity, 1, 2, 900);
  const double scaled[9] = {2, 0, 0, 0, 1, 0, 0, 0, 1};
  const double mirrored[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
  const struct {
    std::string text;
    std::string expected;
  } cases[] = {
      {good.substr(0, good.find("\n\n")), "found 3"},
      {good + "1 2 3\n", "found 5"},
      {"1 0 0 0\n0 1 0\n0 0 1\n\n1 2 3\n", "has 4 numbers"},
      {"1 0 0\n0 1 0\n0 0 1\n\n1 2\n", "has 2 numbers"},
      {"1 0 0\n0 1 x\n0 0 1\n\n1 2 3\n", "'x' is not a number"},
      {io_test::BiwiPoseText(scaled, 1, 2, 900), "not a rotation"},
      {io_test::BiwiPoseText(mirrored, 1, 2, 900), "not a rotation"},
      {io_test::BiwiPoseText(kIdentity, 1, 2, -900), "not in front of the camera"},
      {"", "found 0"},
  };
  for (const auto& c : cases) {
    EXPECT_TRUE(StatusIs(ParseBiwiPoseText(c.text, "s/frame_00004_pose.txt").status(),
                         absl::StatusCode::kInvalidArgument, {"s/frame_00004_pose.txt", c.expected}))
        << c.text;
  }
}

TEST(BiwiPose, DecodesTheBinaryVariant) {
  ScopedTempDir tmp;
  const std::string path = tmp.Sub("frame_00000_pose.bin");
  WriteFileBytes(path, io_test::BiwiPoseBin(10, -20, 950, -4.5f, 30.25f, 2));
  absl::StatusOr<BiwiPose> pose = ReadBiwiPose(path);
  ASSERT_TRUE(pose.ok()) << pose.status();
  EXPECT_NEAR(pose->head.x_m, 0.010, 1e-7);
  EXPECT_NEAR(pose->head.y_m, -0.020, 1e-7);
  EXPECT_NEAR(pose->head.z_m, 0.950, 1e-7);
  EXPECT_DOUBLE_EQ(pose->orientation.pitch_deg, -4.5);
  EXPECT_DOUBLE_EQ(pose->orientation.yaw_deg, 30.25);
  EXPECT_DOUBLE_EQ(pose->orientation.roll_deg, 2);
}

TEST(BiwiPose, RejectsABinaryFileOfTheWrongLength) {
  const std::string bytes = io_test::BiwiPoseBin(10, -20, 950, 0, 0, 0);
  EXPECT_TRUE(StatusIs(DecodeBiwiPoseBin(bytes.substr(0, 20), "p.bin").status(), absl::StatusCode::kInvalidArgument,
                       {"p.bin", "20 bytes"}));
  EXPECT_TRUE(StatusIs(DecodeBiwiPoseBin(bytes + "xxxx", "p.bin").status(), absl::StatusCode::kInvalidArgument,
                       {"p.bin", "28 bytes"}));
  EXPECT_TRUE(StatusIs(DecodeBiwiPoseBin(io_test::BiwiPoseBin(0, 0, 950, NAN, 0, 0), "p.bin").status(),
                       absl::StatusCode::kInvalidArgument, {"p.bin", "non-finite"}));
}

// ---- head window ----------------------------------------------------------------------------------

TEST(BiwiHeadWindow, ProjectsTheHeadBoxAtTheCentresDepth) {
  const Intrinsics k{500, 400, 320, 240};
  // Box centre y = 0.02 - 0.02 = 0: the window is centred on cy.
  const Window w = BiwiHeadWindow(Point3{0.0, 0.02, 1.0}, k, 640, 480);
  EXPECT_DOUBLE_EQ(w.x0, 320 - 500 * 0.10);
  EXPECT_DOUBLE_EQ(w.x1, 320 + 500 * 0.10);
  EXPECT_DOUBLE_EQ(w.y0, 240 - 400 * 0.12);
  EXPECT_DOUBLE_EQ(w.y1, 240 + 400 * 0.12);
  // Twice as far: half the size.
  const Window far = BiwiHeadWindow(Point3{0.0, 0.02, 2.0}, k, 640, 480);
  EXPECT_NEAR(far.width(), 0.5 * w.width(), 1e-9);
  EXPECT_NEAR(far.height(), 0.5 * w.height(), 1e-9);
}

TEST(BiwiHeadWindow, ClipsToThePictureAndIsEmptyWhenOutside) {
  const Intrinsics k{500, 500, 320, 240};
  const Window edge = BiwiHeadWindow(Point3{-0.64, 0.02, 1.0}, k, 640, 480);  // centre at u = 0
  EXPECT_DOUBLE_EQ(edge.x0, 0);
  EXPECT_DOUBLE_EQ(edge.x1, 50);
  EXPECT_TRUE(BiwiHeadWindow(Point3{-2.0, 0.0, 1.0}, k, 640, 480).empty());
  EXPECT_TRUE(BiwiHeadWindow(Point3{0.0, 0.0, -1.0}, k, 640, 480).empty());
}

// ---- a folder -------------------------------------------------------------------------------------

TEST(BiwiFolder, ListsFramesByNumberWithGapsAndPrefersTextPoses) {
  ScopedTempDir tmp;
  const std::string depth = BiwiDepthBytes(1, 1, {{1, {}}});
  for (int n : {7, 3, 4}) WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(n, "depth.bin")), depth);
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(3, "pose.txt")), "x");
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(3, "pose.bin")), "x");
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(4, "pose.bin")), "x");
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(7, "pose.txt")), "x");
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(7, "rgb.png")), "x");
  WriteFileBytes(tmp.Sub("readme.txt"), "x");
  absl::StatusOr<std::vector<BiwiFrameFiles>> frames = ListBiwiFrames(tmp.path());
  ASSERT_TRUE(frames.ok()) << frames.status();
  ASSERT_EQ(frames->size(), 3u);
  EXPECT_EQ((*frames)[0].number, 3);
  EXPECT_EQ((*frames)[1].number, 4);
  EXPECT_EQ((*frames)[2].number, 7);
  EXPECT_EQ((*frames)[0].pose_path, tmp.Sub("frame_00003_pose.txt"));
  EXPECT_EQ((*frames)[1].pose_path, tmp.Sub("frame_00004_pose.bin"));
  EXPECT_EQ((*frames)[2].depth_path, tmp.Sub("frame_00007_depth.bin"));
}

TEST(BiwiFolder, ReportsADepthFrameWithoutAPoseAsNotFound) {
  ScopedTempDir tmp;
  WriteFileBytes(tmp.Sub(io_test::BiwiFrameName(5, "depth.bin")), "x");
  EXPECT_TRUE(StatusIs(ListBiwiFrames(tmp.path()).status(), absl::StatusCode::kNotFound,
                       {"frame_00005_pose.txt", "frame_00005_depth.bin"}));
}

TEST(BiwiFolder, ReportsAFolderWithoutFramesAsNotFound) {
  ScopedTempDir tmp;
  EXPECT_TRUE(StatusIs(ListBiwiFrames(tmp.path()).status(), absl::StatusCode::kNotFound, {tmp.path()}));
  EXPECT_EQ(ListBiwiFrames(tmp.Sub("absent")).status().code(), absl::StatusCode::kNotFound);
}

TEST(BiwiFolder, RejectsTwoFilesWithTheSameFrameNumber) {
  ScopedTempDir tmp;
  WriteFileBytes(tmp.Sub("frame_00005_depth.bin"), "x");
  WriteFileBytes(tmp.Sub("frame_005_depth.bin"), "x");
  EXPECT_TRUE(StatusIs(ListBiwiFrames(tmp.path()).status(), absl::StatusCode::kInvalidArgument,
                       {"same frame number"}));
}

}  // namespace
}  // namespace headtrack
