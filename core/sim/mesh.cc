#include "core/sim/mesh.h"

#include <algorithm>
#include <cmath>

namespace headtrack::sim {
namespace {

constexpr float kPi = 3.14159265358979f;

}  // namespace

void AppendMesh(const Mesh& src, Mesh* dst, float default_reflectivity) {
  const int base = static_cast<int>(dst->vertices.size());
  const bool keep_refl = !src.reflectivity.empty() || !dst->reflectivity.empty();
  if (keep_refl && dst->reflectivity.size() != dst->triangles.size()) {
    dst->reflectivity.resize(dst->triangles.size(), default_reflectivity);
  }
  dst->vertices.insert(dst->vertices.end(), src.vertices.begin(), src.vertices.end());
  for (const auto& t : src.triangles) dst->triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  if (keep_refl) {
    if (src.reflectivity.empty()) {
      dst->reflectivity.resize(dst->triangles.size(), default_reflectivity);
    } else {
      dst->reflectivity.insert(dst->reflectivity.end(), src.reflectivity.begin(), src.reflectivity.end());
    }
  }
}

Mesh TransformedMesh(const Mesh& mesh, const Eigen::Affine3f& pose) {
  Mesh out;
  TransformMeshInto(mesh, pose, &out);
  return out;
}

void TransformMeshInto(const Mesh& mesh, const Eigen::Affine3f& pose, Mesh* out) {
  out->vertices.resize(mesh.vertices.size());
  const Eigen::Matrix3f r = pose.linear();
  const Eigen::Vector3f t = pose.translation();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) out->vertices[i] = r * mesh.vertices[i] + t;
  out->triangles = mesh.triangles;
  out->reflectivity = mesh.reflectivity;
}

Bounds3 ComputeBounds(const Mesh& mesh) {
  Bounds3 b;
  for (const auto& v : mesh.vertices) {
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
  }
  return b;
}

Mesh MakeUnitSphere(int rings, int segments) {
  rings = std::max(rings, 2);
  segments = std::max(segments, 3);
  Mesh m;
  m.vertices.push_back({0, 1, 0});  // north pole (+y)
  for (int i = 1; i < rings; ++i) {
    const float theta = kPi * static_cast<float>(i) / rings;  // from +y
    for (int j = 0; j < segments; ++j) {
      const float phi = 2 * kPi * static_cast<float>(j) / segments;
      m.vertices.push_back({std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)});
    }
  }
  m.vertices.push_back({0, -1, 0});
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto idx = [&](int ring, int seg) { return 1 + (ring - 1) * segments + (seg % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, idx(1, j), idx(1, j + 1)});
  for (int i = 1; i < rings - 1; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
      m.triangles.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
    }
  }
  for (int j = 0; j < segments; ++j) m.triangles.push_back({idx(rings - 1, j), south, idx(rings - 1, j + 1)});
  return m;
}

Mesh MakeEllipsoid(const Eigen::Vector3f& center, const Eigen::Vector3f& radii, int rings, int segments) {
  Mesh m = MakeUnitSphere(rings, segments);
  for (auto& v : m.vertices) v = center + v.cwiseProduct(radii);
  return m;
}

Mesh MakeBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back({(i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()});
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

Mesh MakeLoft(const std::vector<LoftRing>& rings, int segments) {
  segments = std::max(segments, 3);
  Mesh m;
  if (rings.size() < 2) return m;
  for (const auto& r : rings) {
    for (int j = 0; j < segments; ++j) {
      const float phi = 2 * kPi * static_cast<float>(j) / segments;
      m.vertices.push_back({r.rx * std::sin(phi), r.y, r.cz + r.rz * std::cos(phi)});
    }
  }
  const int n = static_cast<int>(rings.size());
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      m.triangles.push_back({a, c, d});
      m.triangles.push_back({a, d, b});
    }
  }
  // End caps.
  m.vertices.push_back({0, rings.front().y, rings.front().cz});
  const int c0 = static_cast<int>(m.vertices.size()) - 1;
  m.vertices.push_back({0, rings.back().y, rings.back().cz});
  const int c1 = c0 + 1;
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({c0, (j + 1) % segments, j});
    m.triangles.push_back({c1, (n - 1) * segments + j, (n - 1) * segments + (j + 1) % segments});
  }
  return m;
}

Mesh MakeCapsule(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float ra, float rb, int segments) {
  const Eigen::Vector3f axis = b - a;
  const float len = axis.norm();
  std::vector<LoftRing> rings;
  constexpr int kCap = 3;
  for (int k = kCap; k >= 1; --k) {  // bottom cap around a
    const float ang = 0.5f * kPi * static_cast<float>(k) / (kCap + 1);
    rings.push_back({-ra * std::sin(ang), ra * std::cos(ang), ra * std::cos(ang), 0});
  }
  rings.push_back({0, ra, ra, 0});
  rings.push_back({len, rb, rb, 0});
  for (int k = 1; k <= kCap; ++k) {  // top cap around b
    const float ang = 0.5f * kPi * static_cast<float>(k) / (kCap + 1);
    rings.push_back({len + rb * std::sin(ang), rb * std::cos(ang), rb * std::cos(ang), 0});
  }
  Mesh m = MakeLoft(rings, segments);
  // Rotate local +y onto the axis.
  Eigen::Matrix3f rot = Eigen::Matrix3f::Identity();
  if (len > 1e-6f) {
    rot = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitY(), axis / len).toRotationMatrix();
  }
  for (auto& v : m.vertices) v = a + rot * v;
  return m;
}

Mesh MakeRoundedSlab(float hx, float hy, float hz, float exponent, int segments) {
  segments = std::max(segments, 8);
  // Three layers: the two faces (slightly shrunk, for a rounded rim) and the rim at mid-thickness.
  Mesh m;
  const float layer_z[3] = {-hz, 0, hz};
  const float layer_s[3] = {0.85f, 1.0f, 0.85f};
  for (int l = 0; l < 3; ++l) {
    for (int j = 0; j < segments; ++j) {
      const float phi = 2 * kPi * static_cast<float>(j) / segments;
      const float c = std::cos(phi), s = std::sin(phi);
      const float e = 2.0f / exponent;
      const float x = hx * std::copysign(std::pow(std::abs(c), e), c);
      const float y = hy * std::copysign(std::pow(std::abs(s), e), s);
      m.vertices.push_back({x * layer_s[l], y * layer_s[l], layer_z[l]});
    }
  }
  for (int l = 0; l < 2; ++l) {
    for (int j = 0; j < segments; ++j) {
      const int a = l * segments + j, b = l * segments + (j + 1) % segments;
      m.triangles.push_back({a, a + segments, b + segments});
      m.triangles.push_back({a, b + segments, b});
    }
  }
  m.vertices.push_back({0, 0, -hz});
  const int c0 = static_cast<int>(m.vertices.size()) - 1;
  m.vertices.push_back({0, 0, hz});
  const int c1 = c0 + 1;
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({c0, (j + 1) % segments, j});
    m.triangles.push_back({c1, 2 * segments + j, 2 * segments + (j + 1) % segments});
  }
  return m;
}

}  // namespace headtrack::sim
