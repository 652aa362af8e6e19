#include "core/correlation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace headtrack {

namespace {

// `v` clamped to [0, n] before the conversion, so that a window far outside the picture (or NaN,
// which goes to 0) never converts an out-of-range double to int.
int ClampToIndex(double v, int n) {
  if (!(v > 0)) return 0;
  if (v >= n) return n;
  return static_cast<int>(v);
}

}  // namespace

void WindowPixelBounds(const Window& w, int cols, int rows, int* x0, int* y0, int* x1, int* y1) {
  *x0 = ClampToIndex(std::floor(w.x0), cols);
  *y0 = ClampToIndex(std::floor(w.y0), rows);
  *x1 = ClampToIndex(std::ceil(w.x1), cols);
  *y1 = ClampToIndex(std::ceil(w.y1), rows);
  if (*x1 < *x0) *x1 = *x0;
  if (*y1 < *y0) *y1 = *y0;
}

Patch CutPatch(const DepthImage& image, const Window& w) {
  Patch p;
  int x1, y1;
  WindowPixelBounds(w, static_cast<int>(image.cols()), static_cast<int>(image.rows()), &p.x0, &p.y0, &x1, &y1);
  p.width = x1 - p.x0;
  p.height = y1 - p.y0;
  p.depth_m.resize(static_cast<size_t>(p.width) * p.height);
  for (int r = 0; r < p.height; ++r) {
    for (int c = 0; c < p.width; ++c) p.depth_m[r * p.width + c] = image(p.y0 + r, p.x0 + c);
  }
  return p;
}

float PatchCorrelation(const DepthImage& image, const Patch& stored) {
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0 || stored.x0 < 0 || stored.y0 < 0 || stored.x0 + stored.width > cols ||
      stored.y0 + stored.height > rows) {
    return kNoCorrelation;
  }
  float sum_i = 0.f, sum_j = 0.f;
  for (int r = 0; r < stored.height; ++r) {
    const float* pi = image.data() + static_cast<Eigen::Index>(stored.y0 + r) * cols + stored.x0;
    const float* pj = stored.depth_m.data() + r * stored.width;
    for (int c = 0; c < stored.width; ++c) {
      sum_i += pi[c];
      sum_j += pj[c];
    }
  }
  if (sum_i <= 0.f || sum_j <= 0.f) return kNoCorrelation;
  const float inv_i = n / sum_i, inv_j = n / sum_j;
  float total = 0.f;
  for (int r = 0; r < stored.height; ++r) {
    const float* pi = image.data() + static_cast<Eigen::Index>(stored.y0 + r) * cols + stored.x0;
    const float* pj = stored.depth_m.data() + r * stored.width;
    for (int c = 0; c < stored.width; ++c) total += std::abs(pi[c] * inv_i - pj[c] * inv_j);
  }
  return total / n;
}

void CorrelationFrame::Reset(const DepthImage& image) {
  image_ = &image;
  cols_ = static_cast<int>(image.cols());
  rows_ = static_cast<int>(image.rows());
  table_.assign(static_cast<size_t>(rows_ + 1) * (cols_ + 1), 0.0);
  const int stride = cols_ + 1;
  for (int r = 0; r < rows_; ++r) {
    double row = 0;
    const float* p = image.data() + static_cast<Eigen::Index>(r) * cols_;
    for (int c = 0; c < cols_; ++c) {
      row += p[c];
      table_[(r + 1) * stride + c + 1] = table_[r * stride + c + 1] + row;
    }
  }
}

double CorrelationFrame::SumIn(int x0, int y0, int x1, int y1) const {
  x0 = std::clamp(x0, 0, cols_);
  x1 = std::clamp(x1, 0, cols_);
  y0 = std::clamp(y0, 0, rows_);
  y1 = std::clamp(y1, 0, rows_);
  if (x1 <= x0 || y1 <= y0) return 0.0;
  const int stride = cols_ + 1;
  return table_[y1 * stride + x1] - table_[y0 * stride + x1] - table_[y1 * stride + x0] + table_[y0 * stride + x0];
}

namespace {

// The offset of the minimum of the parabola through (-1, lo), (0, mid), (1, hi), within +-0.5; 0
// when the three do not curve upward.
float ParabolaVertex(float lo, float mid, float hi) {
  const float curvature = lo - 2 * mid + hi;
  if (!(curvature > 1e-6f)) return 0.f;
  return std::clamp(0.5f * (lo - hi) / curvature, -0.5f, 0.5f);
}

double PatchSum(const Patch& p) {
  double s = 0;
  for (const float v : p.depth_m) s += v;
  return s;
}

}  // namespace

namespace {

// The correlation at (dx, dy), or kAbandoned as soon as the rows summed so far prove that it is at
// least `bound`. Every row adds a non-negative term and float addition and division are monotonic,
// so the final value is at least partial / n; partial >= bound * n (exact in double: a float
// times an int below 2^29) therefore rules out any value below `bound`. With an infinite bound it
// never abandons and is PatchCorrelationAt itself, so both give the same bits.
constexpr float kAbandoned = std::numeric_limits<float>::infinity();

float CorrelationBelow(const CorrelationFrame& frame, const Patch& stored, double stored_sum, int dx, int dy,
                       float bound) {
  const DepthImage& image = frame.image();
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0) return kNoCorrelation;
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy;
  const double sum_i = frame.SumIn(x0, y0, x0 + stored.width, y0 + stored.height);
  if (sum_i <= 0 || stored_sum <= 0) return kNoCorrelation;
  const float inv_i = static_cast<float>(n / sum_i), inv_j = static_cast<float>(n / stored_sum);
  const double limit = static_cast<double>(bound) * n;
  // The part of the shifted patch that lies inside the image; outside it the image counts as 0, so
  // those stored pixels contribute inv_j * value each.
  const int c0 = std::max(0, -x0), c1 = std::min(stored.width, cols - x0);
  const int r0 = std::max(0, -y0), r1 = std::min(stored.height, rows - y0);
  float total = 0.f, overlap_stored = 0.f;
  for (int r = r0; r < r1; ++r) {
    const float* pi = image.data() + static_cast<Eigen::Index>(y0 + r) * cols + x0;
    const float* pj = stored.depth_m.data() + r * stored.width;
    float row_total = 0.f, row_stored = 0.f;
    // Order-free sums, so the compiler may vectorize them (-fopenmp-simd).
#pragma omp simd reduction(+ : row_total, row_stored)
    for (int c = c0; c < c1; ++c) {
      row_total += std::abs(pi[c] * inv_i - pj[c] * inv_j);
      row_stored += pj[c];
    }
    total += row_total;
    overlap_stored += row_stored;
    if (total >= limit) return kAbandoned;
  }
  total += inv_j * std::max(0.f, static_cast<float>(stored_sum) - overlap_stored);
  return total / n;
}

}  // namespace

float PatchCorrelationAt(const CorrelationFrame& frame, const Patch& stored, double stored_sum, int dx, int dy) {
  return CorrelationBelow(frame, stored, stored_sum, dx, dy, kAbandoned);
}

float PatchCorrelationAtScalar(const DepthImage& image, const Patch& stored, int dx, int dy) {
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0) return kNoCorrelation;
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy;
  auto at = [&](int r, int c) {
    const int y = y0 + r, x = x0 + c;
    return (x >= 0 && y >= 0 && x < cols && y < rows) ? image(y, x) : 0.f;
  };
  double sum_i = 0, sum_j = 0;
  for (int r = 0; r < stored.height; ++r) {
    for (int c = 0; c < stored.width; ++c) {
      sum_i += at(r, c);
      sum_j += stored.depth_m[r * stored.width + c];
    }
  }
  if (sum_i <= 0 || sum_j <= 0) return kNoCorrelation;
  double total = 0;
  for (int r = 0; r < stored.height; ++r) {
    for (int c = 0; c < stored.width; ++c) {
      total += std::abs(at(r, c) * (n / sum_i) - stored.depth_m[r * stored.width + c] * (n / sum_j));
    }
  }
  return static_cast<float>(total / n);
}

float PatchCorrelationAt(const DepthImage& image, const Patch& stored, int dx, int dy) {
  const CorrelationFrame frame(image);
  return PatchCorrelationAt(frame, stored, PatchSum(stored), dx, dy);
}

Alignment AlignPatch(const DepthImage& image, const Patch& stored, int radius) {
  const CorrelationFrame frame(image);
  return AlignPatch(frame, stored, radius);
}

Alignment AlignPatchCoarseToFine(const DepthImage& image, const Patch& stored, int radius) {
  const CorrelationFrame frame(image);
  return AlignPatchCoarseToFine(frame, stored, radius);
}

// Both searches below evaluate the shifts in the order of the plain search and keep a shift only
// when it beats the best so far by 1e-6, so an evaluation is abandoned once it cannot (see
// CorrelationBelow): the chosen shift and its correlation are those of evaluating every shift to the
// end. Abandoned values are never cached; the sub-pixel parabola gets exact ones.

Alignment AlignPatch(const CorrelationFrame& frame, const Patch& stored, int radius) {
  const double stored_sum = PatchSum(stored);
  const int side = 2 * radius + 1;
  float grid[33 * 33];
  Alignment best;
  best.correlation = PatchCorrelationAt(frame, stored, stored_sum, 0, 0);
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const float bound = best.correlation - 1e-6f;
      const float c = (dx == 0 && dy == 0) ? best.correlation
                                           : CorrelationBelow(frame, stored, stored_sum, dx, dy, bound);
      grid[(dy + radius) * side + dx + radius] = c;
      if (c < bound) {
        best.dx = dx;
        best.dy = dy;
        best.correlation = c;
      }
    }
  }
  auto exact = [&](int dx, int dy) {
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g == kAbandoned) g = PatchCorrelationAt(frame, stored, stored_sum, dx, dy);
    return g;
  };
  if (best.dx > -radius && best.dx < radius) {
    best.sub_dx = ParabolaVertex(exact(best.dx - 1, best.dy), best.correlation, exact(best.dx + 1, best.dy));
  }
  if (best.dy > -radius && best.dy < radius) {
    best.sub_dy = ParabolaVertex(exact(best.dx, best.dy - 1), best.correlation, exact(best.dx, best.dy + 1));
  }
  return best;
}

Alignment AlignPatchCoarseToFine(const CorrelationFrame& frame, const Patch& stored, int radius) {
  if (radius < 2) return AlignPatch(frame, stored, radius);
  const double stored_sum = PatchSum(stored);
  const int side = 2 * radius + 1;
  float grid[33 * 33];
  std::fill(grid, grid + side * side, -1.f);  // -1: not evaluated to the end yet
  auto at = [&](int dx, int dy) {
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g < 0.f) g = PatchCorrelationAt(frame, stored, stored_sum, dx, dy);
    return g;
  };
  Alignment best;
  best.correlation = at(0, 0);
  auto consider = [&](int dx, int dy) {
    if (dx < -radius || dx > radius || dy < -radius || dy > radius) return;
    const float bound = best.correlation - 1e-6f;
    float& g = grid[(dy + radius) * side + dx + radius];
    float c = g;
    if (c < 0.f) {
      c = CorrelationBelow(frame, stored, stored_sum, dx, dy, bound);
      if (c == kAbandoned) return;
      g = c;
    }
    if (c < bound) {
      best.dx = dx;
      best.dy = dy;
      best.correlation = c;
    }
  };
  for (int dy = -(radius / 2) * 2; dy <= radius; dy += 2) {
    for (int dx = -(radius / 2) * 2; dx <= radius; dx += 2) consider(dx, dy);
  }
  const int cx = best.dx, cy = best.dy;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) consider(cx + dx, cy + dy);
  }
  if (best.dx > -radius && best.dx < radius) {
    best.sub_dx = ParabolaVertex(at(best.dx - 1, best.dy), best.correlation, at(best.dx + 1, best.dy));
  }
  if (best.dy > -radius && best.dy < radius) {
    best.sub_dy = ParabolaVertex(at(best.dx, best.dy - 1), best.correlation, at(best.dx, best.dy + 1));
  }
  return best;
}

}  // namespace headtrack
