#include "core/head_position.h"

#include <algorithm>
#include <vector>

#include "core/correlation.h"

namespace headtrack {
namespace {

std::optional<float> MedianIn(const DepthImage& f, int x0, int y0, int x1, int y1) {
  float buf[4096];
  std::vector<float> heap;
  float* v = buf;
  const size_t cap = static_cast<size_t>(std::max(0, x1 - x0)) * std::max(0, y1 - y0);
  if (cap > 4096) {
    heap.resize(cap);
    v = heap.data();
  }
  size_t n = 0;
  for (int r = y0; r < y1; ++r) {
    for (int c = x0; c < x1; ++c) {
      const float d = f(r, c);
      if (d > 0.f) v[n++] = d;
    }
  }
  if (n == 0) return std::nullopt;
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

}  // namespace

std::optional<float> SurfaceDepth(const DepthImage& foreground, const Window& w) {
  const int cols = static_cast<int>(foreground.cols()), rows = static_cast<int>(foreground.rows());
  const double qw = 0.15 * w.width(), qh = 0.15 * w.height();
  int x0, y0, x1, y1;
  WindowPixelBounds(Window{w.x0 + qw, w.y0 + qh, w.x1 - qw, w.y1 - qh}, cols, rows, &x0, &y0, &x1, &y1);
  if (auto d = MedianIn(foreground, x0, y0, x1, y1)) return d;
  WindowPixelBounds(w, cols, rows, &x0, &y0, &x1, &y1);
  return MedianIn(foreground, x0, y0, x1, y1);
}

Point3 BackProject(double u_px, double v_px, double z_m, const Intrinsics& k) {
  return Point3{(u_px - k.cx_px) * z_m / k.fx_px, (v_px - k.cy_px) * z_m / k.fy_px, z_m};
}

void Project(const Point3& p, const Intrinsics& k, double* u_px, double* v_px) {
  *u_px = k.fx_px * p.x_m / p.z_m + k.cx_px;
  *v_px = k.fy_px * p.y_m / p.z_m + k.cy_px;
}

}  // namespace headtrack
