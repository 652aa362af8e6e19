#include "core/correlation.h"

#include <algorithm>
#include <cmath>

namespace headtrack {

void WindowPixelBounds(const Window& w, int cols, int rows, int* x0, int* y0, int* x1, int* y1) {
  *x0 = std::clamp(static_cast<int>(std::floor(w.x0)), 0, cols);
  *y0 = std::clamp(static_cast<int>(std::floor(w.y0)), 0, rows);
  *x1 = std::clamp(static_cast<int>(std::ceil(w.x1)), 0, cols);
  *y1 = std::clamp(static_cast<int>(std::ceil(w.y1)), 0, rows);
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

}  // namespace headtrack
