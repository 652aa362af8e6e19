#include "core/correlation.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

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

// Row sums in one fixed order, the one GCC gives the vectorized `#pragma omp simd` loop this code
// used before (so results did not change): four lanes, lane k adding the terms 4g + k of every
// whole group of four in turn; the last count % 4 terms go into lane 0 one after another; the row
// sum is (((lane 0 + 0) + lane 1) + lane 2) + lane 3. The SSE path and the scalar one below
// compute exactly that.
//
// The term of column c: |image[c] * inv_i - scaled[c]|, where scaled[c] = stored[c] * inv_j.

#if defined(__SSE2__)
inline __m128 Terms(const float* pi, const float* pj, __m128 vi, __m128 vj, __m128 abs_mask) {
  return _mm_and_ps(_mm_sub_ps(_mm_mul_ps(_mm_loadu_ps(pi), vi), _mm_mul_ps(_mm_loadu_ps(pj), vj)), abs_mask);
}

// ((lane 0 + the `rem` last lanes of `tail`, in order) + 0 + lane 1) + lane 2) + lane 3.
inline float FinishRow(__m128 acc, __m128 tail, int rem) {
  alignas(16) float a[4], t[4];
  _mm_store_ps(a, acc);
  _mm_store_ps(t, tail);
  float lane0 = a[0];
  for (int k = 4 - rem; k < 4; ++k) lane0 += t[k];
  return (((lane0 + 0.f) + a[1]) + a[2]) + a[3];
}
#endif

// Sums the terms of columns [0, count) of one row (pj scaled by inv_j on the fly; pass inv_j = 1
// and pre-scaled values for the same bits), and, when `stored_sum` is given, the plain pj values
// in the same order.
inline float RowTerms(const float* pi, const float* pj, int count, float inv_i, float inv_j, float* stored_sum) {
#if defined(__SSE2__)
  if (count >= 4) {
    const __m128 vi = _mm_set1_ps(inv_i), vj = _mm_set1_ps(inv_j);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const int groups = count / 4, rem = count - 4 * groups;
    __m128 acc = _mm_setzero_ps(), acc_stored = _mm_setzero_ps();
    for (int g = 0; g < groups; ++g) {
      acc = _mm_add_ps(acc, Terms(pi + 4 * g, pj + 4 * g, vi, vj, abs_mask));
      if (stored_sum) acc_stored = _mm_add_ps(acc_stored, _mm_loadu_ps(pj + 4 * g));
    }
    // The last four columns, of which the last `rem` are the remainder.
    const float* ti = pi + count - 4;
    const float* tj = pj + count - 4;
    if (stored_sum) *stored_sum = FinishRow(acc_stored, _mm_loadu_ps(tj), rem);
    return FinishRow(acc, rem ? Terms(ti, tj, vi, vj, abs_mask) : _mm_setzero_ps(), rem);
  }
#endif
  float lane[4] = {0.f, 0.f, 0.f, 0.f}, lane_stored[4] = {0.f, 0.f, 0.f, 0.f};
  const int whole = count / 4 * 4;
  for (int c = 0; c < count; ++c) {
    const int k = c < whole ? c % 4 : 0;
    lane[k] += std::abs(pi[c] * inv_i - pj[c] * inv_j);
    lane_stored[k] += pj[c];
  }
  if (stored_sum) *stored_sum = (((lane_stored[0] + 0.f) + lane_stored[1]) + lane_stored[2]) + lane_stored[3];
  return (((lane[0] + 0.f) + lane[1]) + lane[2]) + lane[3];
}

#if defined(__SSE2__)
// The terms of four columns: |pi * vi - pj| lane by lane.
inline __m128 ScaledTerms(const float* pi, const float* pj, __m128 vi, __m128 abs_mask) {
  return _mm_and_ps(_mm_sub_ps(_mm_mul_ps(_mm_loadu_ps(pi), vi), _mm_loadu_ps(pj)), abs_mask);
}

// Lane 0 of `lanes` plus the last Rem lanes of `tail` in order, then + 0 and lanes 1, 2, 3: the row
// sum of RowTerms, here for four rows at once (lane k of the inputs belongs to row k after the
// caller's transposes) or for one (lane 0).
template <int Rem>
inline __m128 FinishRows(__m128 l0, __m128 l1, __m128 l2, __m128 l3, __m128 t1, __m128 t2, __m128 t3) {
  if (Rem >= 3) l0 = _mm_add_ps(l0, t1);
  if (Rem >= 2) l0 = _mm_add_ps(l0, t2);
  if (Rem >= 1) l0 = _mm_add_ps(l0, t3);
  return _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_add_ps(l0, _mm_setzero_ps()), l1), l2), l3);
}

// The rows of a shifted patch that lies wholly inside the image, against the pre-scaled stored
// values `pj`: RowTerms(pi, pj, width, inv_i, 1, nullptr) row after row in PatchRowOrder, added to
// *total in that order; false once *total >= limit (checked every few rows). Rem = width % 4,
// width >= 4. Four rows go through the lanes together and are transposed, so that their
// horizontal sums are vertical ones.
template <int Rem>
bool InsideRows(const float* pi, int cols, const float* pj, int width, int height, float inv_i, double limit,
                float* total) {
  const __m128 vi = _mm_set1_ps(inv_i);
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const int groups = width / 4;
  float t = *total;
  auto row_lanes = [&](const float* a, const float* b, __m128* acc, __m128* tail) {
    __m128 s = _mm_setzero_ps();
    for (int g = 0; g < groups; ++g) s = _mm_add_ps(s, ScaledTerms(a + 4 * g, b + 4 * g, vi, abs_mask));
    *acc = s;
    *tail = Rem > 0 ? ScaledTerms(a + width - 4, b + width - 4, vi, abs_mask) : _mm_setzero_ps();
  };
  const int blocks = height / 4, rem = height % 4;
  for (int k = 0; k < blocks; ++k) {
    const int r = height - 4 * (k + 1);
    const float* a = pi + static_cast<ptrdiff_t>(r) * cols;
    const float* b = pj + static_cast<ptrdiff_t>(r) * width;
    __m128 a0, a1, a2, a3, t0, t1, t2, t3;
    row_lanes(a, b, &a0, &t0);
    row_lanes(a + cols, b + width, &a1, &t1);
    row_lanes(a + 2 * cols, b + 2 * width, &a2, &t2);
    row_lanes(a + 3 * cols, b + 3 * width, &a3, &t3);
    _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
    if (Rem > 0) _MM_TRANSPOSE4_PS(t0, t1, t2, t3);
    alignas(16) float sums[4];
    _mm_store_ps(sums, FinishRows<Rem>(a0, a1, a2, a3, t1, t2, t3));
    t += sums[0];
    t += sums[1];
    t += sums[2];
    t += sums[3];
    if (t >= limit) return false;
  }
  for (int r = rem - 1; r >= 0; --r) {
    __m128 acc, tail;
    row_lanes(pi + static_cast<ptrdiff_t>(r) * cols, pj + static_cast<ptrdiff_t>(r) * width, &acc, &tail);
    const __m128 row = FinishRows<Rem>(acc, _mm_shuffle_ps(acc, acc, _MM_SHUFFLE(1, 1, 1, 1)),
                                       _mm_movehl_ps(acc, acc), _mm_shuffle_ps(acc, acc, _MM_SHUFFLE(3, 3, 3, 3)),
                                       _mm_shuffle_ps(tail, tail, _MM_SHUFFLE(1, 1, 1, 1)), _mm_movehl_ps(tail, tail),
                                       _mm_shuffle_ps(tail, tail, _MM_SHUFFLE(3, 3, 3, 3)));
    t += _mm_cvtss_f32(row);
    if (t >= limit) return false;
  }
  *total = t;
  return true;
}
#endif

// A stored patch prepared for many shifts: its statistics, inv_j, and the values scaled by inv_j.
struct PreparedPatch {
  const Patch* patch = nullptr;
  double sum = 0;
  float inv_j = 0;
  float inside_tail = 0;
  std::vector<float>* scaled = nullptr;
};

// `stats` may be null (then they are computed here); otherwise they must be the patch's own.
void Prepare(const Patch& stored, const PatchStats* stats, std::vector<float>* scratch, PreparedPatch* out) {
  const PatchStats own = stats ? PatchStats{} : ComputePatchStats(stored);
  if (!stats) stats = &own;
  out->patch = &stored;
  out->sum = stats->sum;
  out->inside_tail = stats->inside_tail;
  out->scaled = nullptr;
  const int n = stored.width * stored.height;
  if (n <= 0 || out->sum <= 0) return;
  out->inv_j = static_cast<float>(n / out->sum);
  scratch->resize(n);
  for (int i = 0; i < n; ++i) (*scratch)[i] = stored.depth_m[i] * out->inv_j;
  out->scaled = scratch;
}

// The correlation at (dx, dy), or kAbandoned as soon as the rows summed so far prove that it is at
// least `bound`. Every row adds a non-negative term and float addition and division are monotonic,
// so the final value is at least partial / n; partial >= bound * n (exact in double: a float
// times an int below 2^29) therefore rules out any value below `bound`. With an infinite bound it
// never abandons and is PatchCorrelationAt itself, so both give the same bits. `prepared` may be
// null (then the stored values are scaled on the fly, which gives the same bits).
constexpr float kAbandoned = std::numeric_limits<float>::infinity();

float CorrelationBelow(const CorrelationFrame& frame, const Patch& stored, double stored_sum,
                       const PreparedPatch* prepared, int dx, int dy, float bound) {
  const DepthImage& image = frame.image();
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0) return kNoCorrelation;
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy;
  const double sum_i = frame.SumIn(x0, y0, x0 + stored.width, y0 + stored.height);
  if (sum_i <= 0 || stored_sum <= 0) return kNoCorrelation;
  const float inv_i = static_cast<float>(n / sum_i), inv_j = static_cast<float>(n / stored_sum);
  const double limit = static_cast<double>(bound) * n;
  const bool inside = x0 >= 0 && y0 >= 0 && x0 + stored.width <= cols && y0 + stored.height <= rows;
  if (inside && prepared && prepared->scaled) {
    const float* pi = image.data() + static_cast<Eigen::Index>(y0) * cols + x0;
    const float* pj = prepared->scaled->data();
    float total = 0.f;
#if defined(__SSE2__)
    if (stored.width >= 4) {
      bool done = false;
      switch (stored.width % 4) {
        case 0: done = InsideRows<0>(pi, cols, pj, stored.width, stored.height, inv_i, limit, &total); break;
        case 1: done = InsideRows<1>(pi, cols, pj, stored.width, stored.height, inv_i, limit, &total); break;
        case 2: done = InsideRows<2>(pi, cols, pj, stored.width, stored.height, inv_i, limit, &total); break;
        default: done = InsideRows<3>(pi, cols, pj, stored.width, stored.height, inv_i, limit, &total); break;
      }
      if (!done) return kAbandoned;
      total += prepared->inside_tail;
      return total / n;
    }
#endif
    for (int k = 0; k < stored.height; ++k) {
      const int r = PatchRowOrder(stored.height, k);
      total += RowTerms(pi + static_cast<ptrdiff_t>(r) * cols, pj + r * stored.width, stored.width, inv_i, 1.f, nullptr);
      if (total >= limit) return kAbandoned;
    }
    total += prepared->inside_tail;
    return total / n;
  }
  // The part of the shifted patch that lies inside the image.
  const int c0 = std::max(0, -x0), c1 = std::min(stored.width, cols - x0);
  const int r0 = std::max(0, -y0), r1 = std::min(stored.height, rows - y0);
  const int n_in = std::max(0, c1 - c0) * std::max(0, r1 - r0);
  if (n_in < n && n_in >= kMinInsideFraction * n) {
    // Mostly inside: compare that part alone, each side normalized by its own mean there.
    double stored_in = 0;
    for (int r = r0; r < r1; ++r) {
      const float* pj = stored.depth_m.data() + r * stored.width;
      for (int c = c0; c < c1; ++c) stored_in += pj[c];
    }
    if (stored_in <= 0) return kNoCorrelation;
    const float in_i = static_cast<float>(n_in / sum_i), in_j = static_cast<float>(n_in / stored_in);
    const double in_limit = static_cast<double>(bound) * n_in;
    float total = 0.f;
    for (int k = 0; k < stored.height; ++k) {
      const int r = PatchRowOrder(stored.height, k);
      if (r < r0 || r >= r1) continue;
      const float* pi = image.data() + static_cast<Eigen::Index>(y0 + r) * cols + x0;
      const float* pj = stored.depth_m.data() + r * stored.width;
      total += RowTerms(pi + c0, pj + c0, c1 - c0, in_i, in_j, nullptr);
      if (total >= in_limit) return kAbandoned;
    }
    return total / n_in;
  }
  // Mostly outside: there the image counts as 0, so those stored pixels contribute inv_j * value
  // each.
  float total = 0.f, overlap_stored = 0.f;
  for (int k = 0; k < stored.height && c1 > c0; ++k) {
    const int r = PatchRowOrder(stored.height, k);
    if (r < r0 || r >= r1) continue;
    const float* pi = image.data() + static_cast<Eigen::Index>(y0 + r) * cols + x0;
    const float* pj = stored.depth_m.data() + r * stored.width;
    float row_stored = 0.f;
    total += RowTerms(pi + c0, pj + c0, c1 - c0, inv_i, inv_j, &row_stored);
    overlap_stored += row_stored;
    if (total >= limit) return kAbandoned;
  }
  total += inv_j * std::max(0.f, static_cast<float>(stored_sum) - overlap_stored);
  return total / n;
}

}  // namespace

int PatchRowOrder(int height, int k) {
  const int blocks = height / 4, rem = height % 4;
  if (k < 4 * blocks) return height - 4 * (k / 4 + 1) + k % 4;
  return rem - 1 - (k - 4 * blocks);
}

PatchStats ComputePatchStats(const Patch& stored) {
  PatchStats out;
  out.sum = PatchSum(stored);
  const int n = stored.width * stored.height;
  if (n <= 0 || out.sum <= 0) return out;
  const float inv_j = static_cast<float>(n / out.sum);
  float overlap = 0.f;
  for (int k = 0; k < stored.height; ++k) {
    float row_stored = 0.f;
    const float* pj = stored.depth_m.data() + PatchRowOrder(stored.height, k) * stored.width;
    RowTerms(pj, pj, stored.width, 0.f, 0.f, &row_stored);
    overlap += row_stored;
  }
  out.inside_tail = inv_j * std::max(0.f, static_cast<float>(out.sum) - overlap);
  return out;
}

float PatchCorrelationAt(const CorrelationFrame& frame, const Patch& stored, double stored_sum, int dx, int dy) {
  return CorrelationBelow(frame, stored, stored_sum, nullptr, dx, dy, kAbandoned);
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
  auto inside = [&](int r, int c) {
    const int y = y0 + r, x = x0 + c;
    return x >= 0 && y >= 0 && x < cols && y < rows;
  };
  int n_in = 0;
  double stored_in = 0;
  for (int r = 0; r < stored.height; ++r) {
    for (int c = 0; c < stored.width; ++c) {
      if (!inside(r, c)) continue;
      ++n_in;
      stored_in += stored.depth_m[r * stored.width + c];
    }
  }
  if (n_in < n && n_in >= kMinInsideFraction * n) {
    if (stored_in <= 0) return kNoCorrelation;
    double total = 0;
    for (int r = 0; r < stored.height; ++r) {
      for (int c = 0; c < stored.width; ++c) {
        if (!inside(r, c)) continue;
        total += std::abs(at(r, c) * (n_in / sum_i) - stored.depth_m[r * stored.width + c] * (n_in / stored_in));
      }
    }
    return static_cast<float>(total / n_in);
  }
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

Alignment AlignPatch(const CorrelationFrame& frame, const Patch& stored, int radius, float give_up_at,
                     const PatchStats* stats) {
  thread_local std::vector<float> scratch;
  PreparedPatch prepared;
  Prepare(stored, stats, &scratch, &prepared);
  const double stored_sum = prepared.sum;
  auto exact_at = [&](int dx, int dy) {
    return CorrelationBelow(frame, stored, stored_sum, &prepared, dx, dy, kAbandoned);
  };
  const int side = 2 * radius + 1;
  float grid[33 * 33];
  // Until a shift beats give_up_at, the bound is give_up_at itself; without one, the search starts
  // from no shift, whatever its C.
  Alignment best;
  const float unshifted = CorrelationBelow(frame, stored, stored_sum, &prepared, 0, 0, give_up_at);
  best.correlation = unshifted;
  bool found = give_up_at == kNoBound || unshifted < give_up_at;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const float bound = found ? best.correlation - 1e-6f : give_up_at;
      const float c = (dx == 0 && dy == 0) ? unshifted
                                           : CorrelationBelow(frame, stored, stored_sum, &prepared, dx, dy, bound);
      grid[(dy + radius) * side + dx + radius] = c;
      if (c < bound) {
        best.dx = dx;
        best.dy = dy;
        best.correlation = c;
        found = true;
      }
    }
  }
  if (!found) {
    Alignment none;
    none.gave_up = true;
    return none;
  }
  auto exact = [&](int dx, int dy) {
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g == kAbandoned) g = exact_at(dx, dy);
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

Alignment AlignPatchCoarseToFine(const CorrelationFrame& frame, const Patch& stored, int radius, float give_up_at,
                                 const PatchStats* stats) {
  if (radius < 2) return AlignPatch(frame, stored, radius, give_up_at, stats);
  thread_local std::vector<float> scratch;
  PreparedPatch prepared;
  Prepare(stored, stats, &scratch, &prepared);
  const double stored_sum = prepared.sum;
  auto exact_at = [&](int dx, int dy) {
    return CorrelationBelow(frame, stored, stored_sum, &prepared, dx, dy, kAbandoned);
  };
  const int side = 2 * radius + 1;
  // Not evaluated yet, or abandoned (which a shift stays, as the bound only falls).
  constexpr float kNotYet = -1.f, kGaveUp = -2.f;
  float grid[33 * 33];
  std::fill(grid, grid + side * side, kNotYet);
  auto at = [&](int dx, int dy) {
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g < 0.f) g = exact_at(dx, dy);
    return g;
  };
  // Until a shift beats give_up_at, the bound is give_up_at itself; without one, the search starts
  // from no shift, whatever its C.
  Alignment best;
  best.correlation = CorrelationBelow(frame, stored, stored_sum, &prepared, 0, 0, give_up_at);
  grid[radius * side + radius] = best.correlation == kAbandoned ? kGaveUp : best.correlation;
  bool found = give_up_at == kNoBound || best.correlation < give_up_at;
  auto consider = [&](int dx, int dy) {
    if (dx < -radius || dx > radius || dy < -radius || dy > radius) return;
    const float bound = found ? best.correlation - 1e-6f : give_up_at;
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g == kGaveUp) return;
    float c = g;
    if (c == kNotYet) {
      c = CorrelationBelow(frame, stored, stored_sum, &prepared, dx, dy, bound);
      if (c == kAbandoned) {
        g = kGaveUp;
        return;
      }
      g = c;
    }
    if (c < bound) {
      best.dx = dx;
      best.dy = dy;
      best.correlation = c;
      found = true;
    }
  };
  for (int dy = -(radius / 2) * 2; dy <= radius; dy += 2) {
    for (int dx = -(radius / 2) * 2; dx <= radius; dx += 2) consider(dx, dy);
  }
  if (!found) {
    Alignment none;
    none.gave_up = true;
    return none;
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
