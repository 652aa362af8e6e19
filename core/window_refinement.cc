#include "core/window_refinement.h"

#include <algorithm>
#include <cmath>

#include "core/head_position.h"

namespace headtrack {
namespace {

// The `rank`-th smallest of v[0..n) (the largest when n <= rank); n > 0.
double RankedSmallest(double* v, int n, int rank) {
  const int k = std::min(rank, n - 1);
  std::nth_element(v, v + k, v + n);
  return v[k];
}

}  // namespace

SilhouetteRows CountSilhouetteRows(const DepthImage& f, const Window& w, const WindowRefinementOptions& o) {
  SilhouetteRows out;
  if (w.empty()) return out;
  const int cols = static_cast<int>(f.cols()), rows = static_cast<int>(f.rows());
  constexpr double kFar = 1e6;
  for (const double v : {w.x0, w.y0, w.x1, w.y1}) {
    if (!(std::abs(v) < kFar)) return out;
  }
  const int cx = static_cast<int>(std::floor(w.center_x()));
  if (cx < 0 || cx >= cols) return out;
  const std::optional<float> surface = SurfaceDepth(f, w);
  if (!surface) return out;
  const float near = *surface - static_cast<float>(o.depth_band_m);
  const float far = *surface + static_cast<float>(o.depth_band_m);
  auto head = [&](int r, int c) {
    const float d = f(r, c);
    return d > 0.f && d >= near && d <= far;
  };
  const int r0 = std::max(0, static_cast<int>(std::floor(w.y0)));
  const int r1 = std::min(rows, static_cast<int>(std::ceil(w.y0 + o.side_rows_fraction * w.height())));
  for (int r = r0; r < r1; ++r) {
    if (!head(r, cx)) continue;
    int a = cx, b = cx;
    while (a > 0 && head(r, a - 1)) --a;
    while (b + 1 < cols && head(r, b + 1)) ++b;
    ++(b + 1 - a > o.max_run_widths * w.width() ? out.wider : out.head_wide);
  }
  return out;
}

Window RefineWindow(const DepthImage& f, const Window& w, const WindowRefinementOptions& o) {
  if (!o.enabled || w.empty()) return w;
  const int cols = static_cast<int>(f.cols()), rows = static_cast<int>(f.rows());
  // A window far outside the picture (or not finite) is left as it is, before any of its
  // coordinates is converted to int.
  constexpr double kFar = 1e6;
  for (const double v : {w.x0, w.y0, w.x1, w.y1}) {
    if (!(std::abs(v) < kFar)) return w;
  }
  const int cx = static_cast<int>(std::floor(w.center_x()));
  if (cx < 0 || cx >= cols) return w;
  const std::optional<float> surface = SurfaceDepth(f, w);
  if (!surface) return w;
  const float near = *surface - static_cast<float>(o.depth_band_m);
  const float far = *surface + static_cast<float>(o.depth_band_m);
  auto head = [&](int r, int c) {
    const float d = f(r, c);
    return d > 0.f && d >= near && d <= far;
  };

  const double width = w.width();
  const double left_lo = w.x0 - o.grow_fraction * width, right_hi = w.x1 + o.grow_fraction * width;
  const int r0 = std::max(0, static_cast<int>(std::floor(w.y0)));
  const int r1 = std::min(rows, static_cast<int>(std::ceil(w.y0 + o.side_rows_fraction * w.height())));
  constexpr int kMaxRows = 256;
  double lefts[kMaxRows], rights[kMaxRows];
  int nl = 0, nr = 0;
  for (int r = r0; r < r1 && r - r0 < kMaxRows; ++r) {
    // The run of head pixels through the window's centre column.
    if (!head(r, cx)) continue;
    int a = cx, b = cx;
    while (a > 0 && head(r, a - 1)) --a;
    while (b + 1 < cols && head(r, b + 1)) ++b;
    if (b + 1 - a > o.max_run_widths * width) continue;
    const double left = a - o.edge_margin_px, right = b + 1 + o.edge_margin_px;
    // A run reaching the picture's border ends there, not at the head's edge.
    if (a > 0 && left >= left_lo && left < w.x0) lefts[nl++] = left;
    if (b + 1 < cols && right <= right_hi && right > w.x1) rights[nr++] = -right;
  }
  Window out = w;
  if (nl > 0) out.x0 = RankedSmallest(lefts, nl, o.outlier_rank);
  if (nr > 0) out.x1 = -RankedSmallest(rights, nr, o.outlier_rank);
  return out;
}

}  // namespace headtrack
