#include "core/head_position.h"

#include <gtest/gtest.h>

namespace headtrack {
namespace {

TEST(HeadPosition, BackProjectMatchesAHandValue) {
  const Intrinsics k{50.0, 40.0, 32.0, 24.0};
  // X = (42 - 32) * 2 / 50 = 0.4, Y = (34 - 24) * 2 / 40 = 0.5.
  const Point3 p = BackProject(42.0, 34.0, 2.0, k);
  EXPECT_DOUBLE_EQ(p.x_m, 0.4);
  EXPECT_DOUBLE_EQ(p.y_m, 0.5);
  EXPECT_DOUBLE_EQ(p.z_m, 2.0);
  // The optical centre maps to the axis.
  const Point3 c = BackProject(32.0, 24.0, 1.3, k);
  EXPECT_DOUBLE_EQ(c.x_m, 0.0);
  EXPECT_DOUBLE_EQ(c.y_m, 0.0);
}

TEST(HeadPosition, ProjectMatchesAHandValue) {
  const Intrinsics k{50.0, 40.0, 32.0, 24.0};
  double u = 0, v = 0;
  // u = 50 * (-0.2) / 1.0 + 32 = 22, v = 40 * 0.1 / 1.0 + 24 = 28.
  Project(Point3{-0.2, 0.1, 1.0}, k, &u, &v);
  EXPECT_DOUBLE_EQ(u, 22.0);
  EXPECT_DOUBLE_EQ(v, 28.0);
}

TEST(HeadPosition, BackProjectAndProjectRoundTrip) {
  const Intrinsics k{55.4, 55.4, 31.5, 32.5};
  for (double u : {0.0, 10.25, 40.0, 63.9}) {
    for (double v : {0.5, 32.0, 60.0}) {
      for (double z : {0.6, 1.0, 1.8}) {
        const Point3 p = BackProject(u, v, z, k);
        double u2 = 0, v2 = 0;
        Project(p, k, &u2, &v2);
        EXPECT_NEAR(u2, u, 1e-9);
        EXPECT_NEAR(v2, v, 1e-9);
        EXPECT_DOUBLE_EQ(p.z_m, z);
      }
    }
  }
}

TEST(HeadPosition, SurfaceDepthIsTheMedianOfTheWindowsCentralSeventyPercent) {
  // A 10x10 window: the 15 % margins give [1.5, 8.5)^2, i.e. pixels 1..8 on whole pixels. Those
  // hold 1.0 m except two outliers; the border ring holds 2.0 m, which must not count.
  DepthImage img = DepthImage::Constant(10, 10, 2.0f);
  for (int r = 1; r < 9; ++r) {
    for (int c = 1; c < 9; ++c) img(r, c) = 1.0f;
  }
  img(1, 1) = 3.0f;
  img(8, 8) = 0.5f;
  const auto z = SurfaceDepth(img, Window{0, 0, 10, 10});
  ASSERT_TRUE(z.has_value());
  EXPECT_EQ(*z, 1.0f);
}

TEST(HeadPosition, SurfaceDepthFallsBackToTheWholeWindow) {
  // Nothing inside pixels 1..8: the median of the whole window's 7 foreground pixels on the
  // border ring (five at 1.5 m, two at 1.8 m) is 1.5 m.
  DepthImage img = DepthImage::Zero(10, 10);
  img(0, 0) = 1.5f;
  img(0, 9) = 1.5f;
  img(9, 0) = 1.5f;
  img(9, 9) = 1.5f;
  img(0, 4) = 1.5f;
  img(9, 4) = 1.8f;
  img(4, 0) = 1.8f;
  const auto z = SurfaceDepth(img, Window{0, 0, 10, 10});
  ASSERT_TRUE(z.has_value());
  EXPECT_EQ(*z, 1.5f);
}

TEST(HeadPosition, SurfaceDepthIsEmptyWithoutForeground) {
  DepthImage img = DepthImage::Zero(6, 6);
  img(0, 0) = 1.0f;  // outside the window below
  EXPECT_FALSE(SurfaceDepth(img, Window{2, 2, 6, 6}).has_value());
  EXPECT_FALSE(SurfaceDepth(DepthImage::Zero(4, 4), Window{0, 0, 4, 4}).has_value());
}

}  // namespace
}  // namespace headtrack
