#include "core/reduce.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

// A 320x240 camera and a 64x64 working camera with the same horizontal field of view: the input
// focal length is exactly 5 times the working one, so each working pixel covers 5x5 input pixels.
// Working column c covers input columns [5c, 5c+5); working row r covers input rows [5r-40, 5r-35),
// so working rows 0..7 and 56..63 lie above and below the input picture.
constexpr double kWorkFx = 55.4256;
const Intrinsics kInputK{5 * kWorkFx, 5 * kWorkFx, 160.0, 120.0};
const Intrinsics kWorkK{kWorkFx, kWorkFx, 32.0, 32.0};

CameraMapping VgaToWork() {
  auto m = CameraMapping::Create(320, 240, kInputK, 64, 64, kWorkK);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

// Sets the 5x5 input footprint of working pixel (r, c) from `values` (row-major, 25 values).
void SetFootprint(DepthImage* input, int r, int c, const float (&values)[25]) {
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 5; ++x) (*input)(5 * r - 40 + y, 5 * c + x) = values[5 * y + x];
  }
}

TEST(CameraMapping, IsIdentityForTheWorkingCameraItself) {
  const Intrinsics k{55.4, 55.4, 32, 32};
  auto m = CameraMapping::Create(64, 64, k, 64, 64, k);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->identity());
  const Window w{10.5, 11, 30, 40.25};
  const Window a = m->WorkToInput(w), b = m->InputToWork(w);
  EXPECT_DOUBLE_EQ(a.x0, 10.5);
  EXPECT_DOUBLE_EQ(a.y1, 40.25);
  EXPECT_DOUBLE_EQ(b.x1, 30);
  EXPECT_DOUBLE_EQ(b.y0, 11);
}

TEST(CameraMapping, IdentityReduceCopiesAndClearsInvalidPixels) {
  const Intrinsics k{55.4, 55.4, 32, 32};
  auto m = CameraMapping::Create(3, 1, k, 3, 1, k);
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(m->identity());
  DepthImage in(1, 3);
  in << 1.25f, std::numeric_limits<float>::quiet_NaN(), -2.0f;
  DepthImage work;
  m->Reduce(in, &work);
  ASSERT_EQ(work.cols(), 3);
  EXPECT_EQ(work(0, 0), 1.25f);
  EXPECT_EQ(work(0, 1), 0.0f);
  EXPECT_EQ(work(0, 2), 0.0f);
}

TEST(CameraMapping, IsNotIdentityWhenTheOpticalCentreDiffers) {
  auto m = CameraMapping::Create(64, 64, Intrinsics{55.4, 55.4, 31, 32}, 64, 64, Intrinsics{55.4, 55.4, 32, 32});
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(m->identity());
}

TEST(CameraMapping, RejectsEmptySizesAndNonPositiveFocalLengths) {
  const Intrinsics k;
  EXPECT_EQ(CameraMapping::Create(0, 64, k, 64, 64, k).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CameraMapping::Create(64, 64, k, 64, -1, k).status().code(), absl::StatusCode::kInvalidArgument);
  Intrinsics bad = k;
  bad.fx_px = 0;
  EXPECT_EQ(CameraMapping::Create(64, 64, bad, 64, 64, k).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(CameraMapping, MapsVgaWindowsToWorkingPixelsByHand) {
  const CameraMapping m = VgaToWork();
  EXPECT_FALSE(m.identity());
  // (100 - 160) / 5 + 32 = 20, (60 - 120) / 5 + 32 = 20, (140 - 160) / 5 + 32 = 28, 32.
  const Window w = m.InputToWork(Window{100, 60, 140, 120});
  EXPECT_NEAR(w.x0, 20, 1e-9);
  EXPECT_NEAR(w.y0, 20, 1e-9);
  EXPECT_NEAR(w.x1, 28, 1e-9);
  EXPECT_NEAR(w.y1, 32, 1e-9);
  // (8 - 32) * 5 + 160 = 40, (40 - 32) * 5 + 120 = 160.
  const Window v = m.WorkToInput(Window{8, 8, 40, 40});
  EXPECT_NEAR(v.x0, 40, 1e-9);
  EXPECT_NEAR(v.y0, 0, 1e-9);
  EXPECT_NEAR(v.x1, 200, 1e-9);
  EXPECT_NEAR(v.y1, 160, 1e-9);
}

TEST(CameraMapping, WindowsRoundTripBetweenTheCameras) {
  const CameraMapping m = VgaToWork();
  for (const Window& w : {Window{0, 0, 64, 64}, Window{12.25, 17.5, 30.75, 41}, Window{-3, 50, 2, 70}}) {
    const Window back = m.InputToWork(m.WorkToInput(w));
    EXPECT_NEAR(back.x0, w.x0, 1e-9);
    EXPECT_NEAR(back.y0, w.y0, 1e-9);
    EXPECT_NEAR(back.x1, w.x1, 1e-9);
    EXPECT_NEAR(back.y1, w.y1, 1e-9);
    // Areas scale by the square of the focal-length ratio.
    EXPECT_NEAR(m.WorkToInput(w).area(), 25 * w.area(), 1e-6);
  }
}

TEST(CameraMapping, ReduceAveragesOnlyTheValidPixelsOfAFootprint) {
  const CameraMapping m = VgaToWork();
  DepthImage in = DepthImage::Constant(240, 320, 1.5f);
  // 10 invalid, 10 at 1.00 m and 5 at 1.05 m: (10 * 1.00 + 5 * 1.05) / 15 = 1.016667 m.
  const float a = 0.f, b = 1.0f, c = 1.05f;
  SetFootprint(&in, 10, 10, {a, b, c, a, b,  //
                             b, a, b, c, a,  //
                             a, b, a, b, c,  //
                             c, a, b, a, b,  //
                             a, b, c, a, b});
  DepthImage work;
  m.Reduce(in, &work);
  ASSERT_EQ(work.rows(), 64);
  ASSERT_EQ(work.cols(), 64);
  EXPECT_NEAR(work(10, 10), 15.25f / 15.0f, 1e-6);
  EXPECT_NEAR(work(10, 11), 1.5f, 1e-6);
  EXPECT_NEAR(work(30, 0), 1.5f, 1e-6);
  EXPECT_NEAR(work(55, 63), 1.5f, 1e-6);
  // Rows outside the input picture have no footprint.
  EXPECT_EQ(work(7, 20), 0.0f);
  EXPECT_EQ(work(56, 20), 0.0f);
}

TEST(CameraMapping, ReduceNeedsAQuarterOfTheFootprintValid) {
  const CameraMapping m = VgaToWork();
  DepthImage in = DepthImage::Zero(240, 320);
  const float o = 0.f, v = 1.2f;
  // 6 of 25 valid is below 25 %: invalid. 7 of 25 is enough.
  SetFootprint(&in, 20, 20, {v, o, v, o, v, o, o, o, o, o, v, o, v, o, v, o, o, o, o, o, o, o, o, o, o});
  SetFootprint(&in, 20, 21, {v, o, v, o, v, o, o, o, o, o, v, o, v, o, v, o, o, o, o, o, o, o, v, o, o});
  DepthImage work;
  m.Reduce(in, &work);
  EXPECT_EQ(work(20, 20), 0.0f);
  EXPECT_NEAR(work(20, 21), 1.2f, 1e-6);
}

TEST(CameraMapping, ReduceKeepsTheNearSurfaceWhereAFootprintStraddlesAnEdge) {
  const CameraMapping m = VgaToWork();
  DepthImage in = DepthImage::Constant(240, 320, 2.5f);
  // A head edge: 7 pixels at 1.00 m and 6 at 1.05 m in front of a wall at 2.5 m. The spread
  // exceeds 0.10 m, so only pixels within 0.10 m of the nearest are averaged:
  // (7 * 1.00 + 6 * 1.05) / 13 = 1.023077 m, not the 1.78 m a plain mean would invent.
  const float n = 1.0f, f = 1.05f, w = 2.5f;
  SetFootprint(&in, 30, 30, {n, n, n, w, w,  //
                             n, f, n, w, w,  //
                             f, n, f, w, w,  //
                             f, f, n, w, w,  //
                             f, w, w, w, w});
  DepthImage work;
  m.Reduce(in, &work);
  EXPECT_NEAR(work(30, 30), 13.3f / 13.0f, 1e-5);
  EXPECT_NEAR(work(30, 31), 2.5f, 1e-6);
}

}  // namespace
}  // namespace headtrack
