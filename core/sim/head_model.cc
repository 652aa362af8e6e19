#include "core/sim/head_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/sim/random.h"

namespace headtrack::sim {
namespace {

using Eigen::Vector3d;

struct Ellipsoid {
  Vector3d center;
  Vector3d radii;
};

// Distance along the unit ray `d` from the origin to the far surface of `e`; negative if missed.
double FarHit(const Ellipsoid& e, const Vector3d& d) {
  const Vector3d a = d.cwiseQuotient(e.radii);
  const Vector3d b = e.center.cwiseQuotient(e.radii);
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b);
  const double disc = ab * ab - aa * (bb - 1.0);
  if (disc < 0) return -1.0;
  return (ab + std::sqrt(disc)) / aa;
}

// Smooth maximum of the positive entries (log-sum-exp with sharpness k per metre).
double SmoothMax(const std::vector<double>& v, double k) {
  double m = -1.0;
  for (double x : v) m = std::max(m, x);
  double s = 0.0;
  for (double x : v) {
    if (x > 0) s += std::exp(k * (x - m));
  }
  return m + std::log(s) / k;
}

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

struct Bump {
  Vector3d dir;
  double amp_m;
  double width_rad;
};

double BumpSum(const std::vector<Bump>& bumps, const Vector3d& d) {
  double s = 0.0;
  for (const auto& b : bumps) {
    const double ang = std::acos(std::clamp(d.dot(b.dir), -1.0, 1.0));
    s += b.amp_m * std::exp(-0.5 * ang * ang / (b.width_rad * b.width_rad));
  }
  return s;
}

}  // namespace

HeadModel BuildProceduralHead(const HeadShape& s) {
  const double w = s.width, l = s.length, fl = s.face_length, jw = s.jaw_width;
  // Skin components, head frame, metres (before the overall scale).
  std::vector<Ellipsoid> skin = {
      {{0, 0.020, -0.010}, {0.074 * w, 0.088, 0.095 * l}},              // cranium
      {{0, -0.040 * fl, 0.020}, {0.058 * jw, 0.068 * fl, 0.075}},       // jaw and lower face
      {{0, -0.095 * fl, 0.060}, {0.022 * jw, 0.018, 0.022}},            // chin
      {{0, 0.030, 0.070 * l}, {0.055 * w, 0.016, 0.025}},               // brow ridge
      {{0.045 * jw, -0.010, 0.055}, {0.025, 0.022, 0.030}},             // cheekbones
      {{-0.045 * jw, -0.010, 0.055}, {0.025, 0.022, 0.030}},
      {{0, -0.055 * fl, 0.075}, {0.024, 0.011, 0.020}},                 // lips
  };
  if (s.nose_size > 0) {
    const double n = s.nose_size;
    skin.push_back({{0, -0.012, 0.092 + 0.004 * (n - 1)}, {0.012 * n, 0.028 * n, 0.022 * n}});
    skin.push_back({{0, -0.034 * fl, 0.100}, {0.016 * n, 0.010 * n, 0.014 * n}});  // nostrils
  }
  if (s.ear_size > 0) {
    const double e = s.ear_size;
    skin.push_back({{0.073 * w, -0.005, -0.010}, {0.014 * e, 0.030 * e, 0.020 * e}});
    skin.push_back({{-0.073 * w, -0.005, -0.010}, {0.014 * e, 0.030 * e, 0.020 * e}});
  }
  std::vector<Ellipsoid> hair;
  const double ht = std::max(0.0, s.hair_thickness_m);
  if (ht > 0) {
    hair.push_back({{0, 0.024 + 0.3 * ht, -0.014}, {0.074 * w + ht, 0.088 + ht, 0.095 * l + ht}});
    if (s.hair_length > 0) {
      const double hl = s.hair_length;
      hair.push_back({{0, -0.02 - 0.05 * hl, -0.055}, {0.070 * w + 0.6 * ht, 0.06 + 0.05 * hl, 0.06 + 0.4 * ht}});
    }
  }
  // Eye sockets and random bumps modulate the skin radius.
  std::vector<Bump> dents = {{Vector3d(0.032, 0.012, 0.085).normalized(), -0.007, 0.12},
                             {Vector3d(-0.032, 0.012, 0.085).normalized(), -0.007, 0.12}};
  Rng rng(MixSeed(s.bump_seed, 0x68656164));
  for (int i = 0; i < 8; ++i) {
    Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
    dents.push_back({d.normalized(), s.bump_m * rng.Uniform(-1, 1), rng.Uniform(0.3, 0.6)});
  }

  HeadModel model;
  Mesh sphere = MakeUnitSphere(s.rings, s.segments);
  std::vector<bool> is_hair(sphere.vertices.size(), false);
  std::vector<double> skin_r, hair_r;
  constexpr double kSharpness = 300.0;  // blends components over ~3 mm
  for (size_t i = 0; i < sphere.vertices.size(); ++i) {
    const Vector3d d = sphere.vertices[i].cast<double>().normalized();
    skin_r.clear();
    for (const auto& e : skin) skin_r.push_back(FarHit(e, d));
    double r = SmoothMax(skin_r, kSharpness) + BumpSum(dents, d);
    if (!hair.empty()) {
      hair_r.clear();
      for (const auto& e : hair) hair_r.push_back(FarHit(e, d));
      const double rh = SmoothMax(hair_r, kSharpness);
      // Hair covers the top, the back down to the nape (lower with long hair), and the front only
      // above the hairline; the sides stop above the ears.
      const double horiz = std::hypot(d.x(), d.z());
      const double front = horiz > 1e-9 ? std::max(0.0, d.z() / horiz) : 0.0;
      const double side = horiz > 1e-9 ? std::abs(d.x()) / horiz : 0.0;
      const double back_threshold = -0.35 - 0.45 * std::clamp(s.hair_length, 0.0, 1.0);
      double threshold = front * s.hairline + (1 - front) * back_threshold;
      threshold = std::max(threshold, side * 0.15 * (1 - front) + (1 - side) * threshold);
      const double mask = SmoothStep(threshold - 0.05, threshold + 0.05, d.y());
      const double extra = mask * std::max(0.0, rh - r);
      if (extra > 0.002) is_hair[i] = true;
      r += extra;
    }
    model.mesh.vertices.push_back((s.scale * r * d).cast<float>());
  }
  model.mesh.triangles = sphere.triangles;
  model.mesh.reflectivity.reserve(sphere.triangles.size());
  for (const auto& t : sphere.triangles) {
    const int hair_corners = is_hair[t[0]] + is_hair[t[1]] + is_hair[t[2]];
    model.mesh.reflectivity.push_back(
        static_cast<float>(hair_corners >= 2 ? s.hair_reflectivity : s.skin_reflectivity));
  }
  model.neck_pivot_m = Eigen::Vector3f(0, -0.075f, -0.02f) * static_cast<float>(s.scale);
  return model;
}

absl::StatusOr<HeadModel> HeadModelFromScan(const Mesh& scan, const ScanCutOptions& cut, double scale,
                                            double skin_reflectivity) {
  const double slope = (cut.nape_y_m - cut.chin_y_m) / (cut.nape_z_m - cut.chin_z_m);
  auto below = [&](const Eigen::Vector3f& p) {
    const double y_cut = cut.chin_y_m + slope * (p.z() - cut.chin_z_m);
    return p.y() < y_cut;
  };
  Mesh kept;
  std::vector<int> remap(scan.vertices.size(), -1);
  for (const auto& t : scan.triangles) {
    const Eigen::Vector3f c = (scan.vertices[t[0]] + scan.vertices[t[1]] + scan.vertices[t[2]]) / 3.0f;
    if (below(c)) continue;
    std::array<int, 3> nt;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[t[k]];
      if (r < 0) {
        r = static_cast<int>(kept.vertices.size());
        kept.vertices.push_back(scan.vertices[t[k]]);
      }
      nt[k] = r;
    }
    kept.triangles.push_back(nt);
  }
  if (kept.triangles.empty()) {
    return absl::InvalidArgumentError("head scan: no triangle lies above the chin cut");
  }
  const Eigen::Vector3f center = ComputeBounds(kept).center();
  for (auto& v : kept.vertices) v = (v - center) * static_cast<float>(scale);
  kept.reflectivity.assign(kept.triangles.size(), static_cast<float>(skin_reflectivity));
  HeadModel model;
  model.mesh = std::move(kept);
  model.neck_pivot_m = Eigen::Vector3f(0, -0.075f, -0.02f) * static_cast<float>(scale);
  return model;
}

}  // namespace headtrack::sim
