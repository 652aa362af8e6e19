#include "core/sim/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace headtrack::sim {

const char* PartName(Part part) {
  switch (part) {
    case Part::kNone: return "none";
    case Part::kHead: return "head";
    case Part::kNeck: return "neck";
    case Part::kTorso: return "torso";
    case Part::kArm: return "arm";
    case Part::kHand: return "hand";
    case Part::kLeg: return "leg";
    case Part::kClutter: return "clutter";
  }
  return "none";
}

Rasterizer::Rasterizer(const CameraModel& camera, int supersample) : camera_(camera) {
  buf_.factor = std::clamp(supersample, 1, 8);
  buf_.width = camera.width * buf_.factor;
  buf_.height = camera.height * buf_.factor;
  const size_t n = static_cast<size_t>(buf_.width) * buf_.height;
  buf_.z_m.resize(n);
  buf_.albedo.resize(n);
  buf_.part.resize(n);
  buf_.head_cover.resize(n);
  Clear();
}

void Rasterizer::Clear() {
  std::fill(buf_.z_m.begin(), buf_.z_m.end(), std::numeric_limits<float>::infinity());
  std::fill(buf_.albedo.begin(), buf_.albedo.end(), 0.0f);
  std::fill(buf_.part.begin(), buf_.part.end(), static_cast<uint8_t>(Part::kNone));
  std::fill(buf_.head_cover.begin(), buf_.head_cover.end(), 0);
}

void Rasterizer::Draw(const Mesh& mesh, Part part, float reflectivity) {
  const float s = static_cast<float>(buf_.factor);
  const float fx = static_cast<float>(camera_.intrinsics.fx_px) * s;
  const float fy = static_cast<float>(camera_.intrinsics.fy_px) * s;
  // Sample (i, j) has its centre at sample coordinate (i, j).
  const float cx = static_cast<float>(camera_.intrinsics.cx_px) * s - 0.5f;
  const float cy = static_cast<float>(camera_.intrinsics.cy_px) * s - 0.5f;
  const int w = buf_.width, h = buf_.height;
  const bool is_head = part == Part::kHead;
  const uint8_t part_id = static_cast<uint8_t>(part);
  const bool per_tri = mesh.reflectivity.size() == mesh.triangles.size();

  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3f& p0 = mesh.vertices[tri[0]];
    const Eigen::Vector3f& p1 = mesh.vertices[tri[1]];
    const Eigen::Vector3f& p2 = mesh.vertices[tri[2]];
    if (p0.z() < kNearPlaneM || p1.z() < kNearPlaneM || p2.z() < kNearPlaneM) continue;
    const float u0 = fx * p0.x() / p0.z() + cx, v0 = fy * p0.y() / p0.z() + cy;
    const float u1 = fx * p1.x() / p1.z() + cx, v1 = fy * p1.y() / p1.z() + cy;
    const float u2 = fx * p2.x() / p2.z() + cx, v2 = fy * p2.y() / p2.z() + cy;
    const float area = (u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0);
    if (std::abs(area) < 1e-12f) continue;
    const int x_lo = std::max(0, static_cast<int>(std::ceil(std::min({u0, u1, u2}))));
    const int x_hi = std::min(w - 1, static_cast<int>(std::floor(std::max({u0, u1, u2}))));
    const int y_lo = std::max(0, static_cast<int>(std::ceil(std::min({v0, v1, v2}))));
    const int y_hi = std::min(h - 1, static_cast<int>(std::floor(std::max({v0, v1, v2}))));
    if (x_lo > x_hi || y_lo > y_hi) continue;

    // Reflectance: reflectivity times |cos| between the face normal and each sample's viewing ray.
    Eigen::Vector3f n = (p1 - p0).cross(p2 - p0);
    const float n_len = n.norm();
    if (!(n_len > 0)) continue;
    n /= n_len;
    const float refl = per_tri ? mesh.reflectivity[t] : reflectivity;

    // Edge functions, normalised so that inside is positive for either winding; 1/z is affine in
    // screen space, so interpolating it gives perspective-correct depth.
    const float inv_area = 1.0f / area;
    const float iz0 = 1.0f / p0.z(), iz1 = 1.0f / p1.z(), iz2 = 1.0f / p2.z();
    // e0 = weight of vertex 0 (edge 1->2), etc.
    const float a0 = (v1 - v2) * inv_area, b0 = (u2 - u1) * inv_area, c0 = (u1 * v2 - u2 * v1) * inv_area;
    const float a1 = (v2 - v0) * inv_area, b1 = (u0 - u2) * inv_area, c1 = (u2 * v0 - u0 * v2) * inv_area;
    const float a2 = (v0 - v1) * inv_area, b2 = (u1 - u0) * inv_area, c2 = (u0 * v1 - u1 * v0) * inv_area;
    constexpr float kEps = -1e-6f;
    for (int y = y_lo; y <= y_hi; ++y) {
      const float fyy = static_cast<float>(y);
      float w0 = a0 * x_lo + b0 * fyy + c0;
      float w1 = a1 * x_lo + b1 * fyy + c1;
      float w2 = a2 * x_lo + b2 * fyy + c2;
      const size_t row = static_cast<size_t>(y) * w;
      for (int x = x_lo; x <= x_hi; ++x, w0 += a0, w1 += a1, w2 += a2) {
        if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
        const size_t i = row + x;
        if (is_head) buf_.head_cover[i] = 1;
        const float z = 1.0f / (w0 * iz0 + w1 * iz1 + w2 * iz2);
        if (z < buf_.z_m[i]) {
          buf_.z_m[i] = z;
          // Viewing ray of the sample, (xn, yn, 1) in camera coordinates.
          const float xn = (x - cx) / fx, yn = (fyy - cy) / fy;
          buf_.albedo[i] = refl * std::abs(n.x() * xn + n.y() * yn + n.z()) / std::sqrt(xn * xn + yn * yn + 1.0f);
          buf_.part[i] = part_id;
        }
      }
    }
  }
}

}  // namespace headtrack::sim
