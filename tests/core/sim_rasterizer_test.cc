#include "core/sim/rasterizer.h"

#include <cmath>

#include "gtest/gtest.h"

namespace headtrack::sim {
namespace {

Mesh Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const Eigen::Vector3f& d) {
  Mesh m;
  m.vertices = {a, b, c, d};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(SimRasterizer, InterpolatesDepthPerspectiveCorrectlyOnATiltedPlane) {
  const CameraModel cam = CameraModel::FromHorizontalFov(64, 64, 60);
  Rasterizer r(cam, 1);
  // The plane z = 2 + 0.5 x, spanning well beyond the view.
  auto pt = [](float x, float y) { return Eigen::Vector3f(x, y, 2.0f + 0.5f * x); };
  r.Draw(Quad(pt(-3, -3), pt(3, -3), pt(3, 3), pt(-3, 3)), Part::kClutter, 0.5f);
  const SampleBuffer& s = r.samples();
  for (int row = 0; row < 64; row += 7) {
    for (int col = 0; col < 64; col += 7) {
      // Ray through the pixel centre: x = a z with a = (u - cx)/fx; z = 2 + 0.5 a z.
      const double a = (col + 0.5 - cam.intrinsics.cx_px) / cam.intrinsics.fx_px;
      const double z = 2.0 / (1.0 - 0.5 * a);
      EXPECT_NEAR(s.z_m[s.RepresentativeIndex(col, row)], z, 1e-4) << col << "," << row;
    }
  }
}

TEST(SimRasterizer, KeepsTheNearerSurfaceAndRecordsHeadCoverBehindIt) {
  const CameraModel cam = CameraModel::FromHorizontalFov(16, 16, 60);
  Rasterizer r(cam, 3);
  Mesh far_head = Quad({-2, -2, 3}, {2, -2, 3}, {2, 2, 3}, {-2, 2, 3});
  Mesh near_hand = Quad({-2, -2, 1}, {0, -2, 1}, {0, 2, 1}, {-2, 2, 1});  // left half of the view
  r.Draw(near_hand, Part::kHand, 0.5f);
  r.Draw(far_head, Part::kHead, 0.5f);
  const SampleBuffer& s = r.samples();
  const int left = s.RepresentativeIndex(2, 8), right = s.RepresentativeIndex(13, 8);
  EXPECT_EQ(s.part[left], static_cast<uint8_t>(Part::kHand));
  EXPECT_FLOAT_EQ(s.z_m[left], 1.0f);
  EXPECT_EQ(s.part[right], static_cast<uint8_t>(Part::kHead));
  EXPECT_EQ(s.head_cover[left], 1);
  EXPECT_EQ(s.head_cover[right], 1);
}

TEST(SimRasterizer, SkipsTrianglesBehindTheNearPlane) {
  const CameraModel cam = CameraModel::FromHorizontalFov(16, 16, 60);
  Rasterizer r(cam, 1);
  r.Draw(Quad({-1, -1, -1}, {1, -1, -1}, {1, 1, 0.01f}, {-1, 1, 0.01f}), Part::kClutter, 0.5f);
  for (uint8_t p : r.samples().part) EXPECT_EQ(p, static_cast<uint8_t>(Part::kNone));
}

}  // namespace
}  // namespace headtrack::sim
