#include "core/reduce.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "absl/strings/str_cat.h"

namespace headtrack {

absl::StatusOr<CameraMapping> CameraMapping::Create(int input_width, int input_height, const Intrinsics& input,
                                                    int work_width, int work_height, const Intrinsics& work) {
  if (input_width <= 0 || input_height <= 0 || work_width <= 0 || work_height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("frame sizes must be positive: input ", input_width, "x",
                                                   input_height, ", working ", work_width, "x", work_height));
  }
  if (!(input.fx_px > 0 && input.fy_px > 0 && work.fx_px > 0 && work.fy_px > 0)) {
    return absl::InvalidArgumentError("focal lengths must be positive");
  }
  for (const Intrinsics* k : {&input, &work}) {
    if (!std::isfinite(k->fx_px) || !std::isfinite(k->fy_px) || !std::isfinite(k->cx_px) ||
        !std::isfinite(k->cy_px)) {
      return absl::InvalidArgumentError("intrinsics must be finite");
    }
  }
  const double ratios[] = {input.fx_px / work.fx_px, input.fy_px / work.fy_px, work.fx_px / input.fx_px,
                           work.fy_px / input.fy_px};
  for (double r : ratios) {
    if (!(r > 0) || !std::isfinite(r)) {
      return absl::InvalidArgumentError(absl::StrCat("the input focal lengths (", input.fx_px, ", ", input.fy_px,
                                                     " px) and the working ones (", work.fx_px, ", ", work.fy_px,
                                                     " px) are too far apart"));
    }
  }
  CameraMapping m;
  m.in_w_ = input_width;
  m.in_h_ = input_height;
  m.work_w_ = work_width;
  m.work_h_ = work_height;
  m.in_ = input;
  m.work_ = work;
  auto near = [](double a, double b) { return std::abs(a - b) < 1e-6; };
  m.identity_ = input_width == work_width && input_height == work_height && near(input.fx_px, work.fx_px) &&
                near(input.fy_px, work.fy_px) && near(input.cx_px, work.cx_px) && near(input.cy_px, work.cy_px);
  const double sx = input.fx_px / work.fx_px, sy = input.fy_px / work.fy_px;
  auto footprint = [](int n_work, int n_in, double c_work, double c_in, double s, std::vector<int>* b,
                      std::vector<int>* e) {
    b->resize(n_work);
    e->resize(n_work);
    for (int i = 0; i < n_work; ++i) {
      const double lo = (i - c_work) * s + c_in, hi = (i + 1 - c_work) * s + c_in;
      // Rounded in double and kept just outside [0, n_in] before the conversion: extreme intrinsics
      // put the ends beyond the range of int.
      auto round_index = [n_in](double v) {
        v = std::floor(v + 0.5);
        if (!(v > -1.0)) return -1;
        if (v > n_in + 1.0) return n_in + 1;
        return static_cast<int>(v);
      };
      int bi = round_index(lo), ei = round_index(hi);
      if (ei <= bi) ei = bi + 1;  // upsampling: nearest input pixel
      (*b)[i] = std::clamp(bi, 0, n_in);
      (*e)[i] = std::clamp(ei, 0, n_in);
    }
  };
  footprint(work_width, input_width, work.cx_px, input.cx_px, sx, &m.col_begin_, &m.col_end_);
  footprint(work_height, input_height, work.cy_px, input.cy_px, sy, &m.row_begin_, &m.row_end_);
  return m;
}

Window CameraMapping::WorkToInput(const Window& w) const {
  const double sx = in_.fx_px / work_.fx_px, sy = in_.fy_px / work_.fy_px;
  return Window{(w.x0 - work_.cx_px) * sx + in_.cx_px, (w.y0 - work_.cy_px) * sy + in_.cy_px,
                (w.x1 - work_.cx_px) * sx + in_.cx_px, (w.y1 - work_.cy_px) * sy + in_.cy_px};
}

Window CameraMapping::InputToWork(const Window& w) const {
  const double sx = work_.fx_px / in_.fx_px, sy = work_.fy_px / in_.fy_px;
  return Window{(w.x0 - in_.cx_px) * sx + work_.cx_px, (w.y0 - in_.cy_px) * sy + work_.cy_px,
                (w.x1 - in_.cx_px) * sx + work_.cx_px, (w.y1 - in_.cy_px) * sy + work_.cy_px};
}

namespace {

#if defined(__SSE2__)
// Statistics of 4 * kVectors adjacent columns over `rows` rows starting at `top`: the nearest and
// farthest valid depth, their sum and count (valid: 0 < d < 1e6). kVectors independent
// accumulators per statistic, so that the rows' dependency chains overlap.
template <int kVectors>
void ColumnStats(const float* top, Eigen::Index stride, int rows, float* lo_out, float* hi_out, float* sum_out,
                 int32_t* count_out) {
  const __m128 zero = _mm_setzero_ps(), big = _mm_set1_ps(1e30f), max_depth = _mm_set1_ps(1e6f);
  __m128 lo[kVectors], hi[kVectors], sum[kVectors];
  __m128i count[kVectors];
  for (int v = 0; v < kVectors; ++v) {
    lo[v] = big;
    hi[v] = sum[v] = zero;
    count[v] = _mm_setzero_si128();
  }
  for (int y = 0; y < rows; ++y) {
    const float* row = top + y * stride;
    for (int v = 0; v < kVectors; ++v) {
      const __m128 d = _mm_loadu_ps(row + 4 * v);
      const __m128 valid = _mm_and_ps(_mm_cmpgt_ps(d, zero), _mm_cmplt_ps(d, max_depth));
      const __m128 kept = _mm_and_ps(valid, d);
      lo[v] = _mm_min_ps(lo[v], _mm_or_ps(kept, _mm_andnot_ps(valid, big)));
      hi[v] = _mm_max_ps(hi[v], kept);
      sum[v] = _mm_add_ps(sum[v], kept);
      count[v] = _mm_sub_epi32(count[v], _mm_castps_si128(valid));
    }
  }
  for (int v = 0; v < kVectors; ++v) {
    _mm_storeu_ps(lo_out + 4 * v, lo[v]);
    _mm_storeu_ps(hi_out + 4 * v, hi[v]);
    _mm_storeu_ps(sum_out + 4 * v, sum[v]);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(count_out + 4 * v), count[v]);
  }
}
#endif

}  // namespace

void CameraMapping::Reduce(const DepthImage& input, DepthImage* work, float edge_m,
                           float min_valid_fraction) const {
  if (identity_) {
    *work = input;
    for (Eigen::Index i = 0; i < work->size(); ++i) {
      float& d = work->data()[i];
      if (!(d > 0.f) || !std::isfinite(d)) d = 0.f;
    }
    return;
  }
  work->setZero(work_h_, work_w_);
  const Eigen::Index stride = input.cols();
  // Column-first: for each working row, every input column of its footprint rows is reduced to
  // (nearest valid depth, farthest valid depth, sum, count) in one contiguous pass over those rows,
  // then each working pixel combines the columns of its footprint. Sums therefore run down each
  // column and then across the columns, not row by row; the result differs from a row-major sum
  // only by float rounding. Valid means 0 < d < 1e6: NaN, infinities, zeros and negative depths
  // are skipped.
  const int w = in_w_;
  std::vector<float> columns(static_cast<size_t>(w) * 5);
  std::vector<int32_t> counts(static_cast<size_t>(w) * 2);
  float* col_lo = columns.data();
  float* col_hi = col_lo + w;
  float* col_sum = col_hi + w;
  float* col_limit = col_sum + w;  // near-surface limit of the straddling pixel owning the column
  float* col_near_sum = col_limit + w;
  int32_t* col_near_count = counts.data() + w;
  // Neighbouring footprints share no input column unless the input is upsampled; only then can
  // one column pass serve every straddling pixel of a working row.
  bool disjoint = true;
  for (int c = 0, last_end = 0; c < work_w_; ++c) {
    if (col_end_[c] <= col_begin_[c]) continue;
    disjoint &= col_begin_[c] >= last_end;
    last_end = col_end_[c];
  }
  std::vector<int> straddling;
  straddling.reserve(work_w_);
  for (int r = 0; r < work_h_; ++r) {
    const int r0 = row_begin_[r], r1 = row_end_[r];
    // Ask for the next working row's input rows now, a row's worth of work ahead: a frame that
    // comes from memory rather than cache is read in parallel streams instead of one miss at a
    // time (BM_Reduce from memory: 299 -> 241 us at 640x480). Results do not depend on it.
    if (r + 1 < work_h_) {
      constexpr int kLine = 64;
      for (int y = row_begin_[r + 1]; y < row_end_[r + 1]; ++y) {
        const char* p = reinterpret_cast<const char*>(input.data() + y * stride);
        for (int b = 0; b < w * static_cast<int>(sizeof(float)); b += kLine) __builtin_prefetch(p + b);
      }
    }
    if (r1 <= r0) continue;
    int x = 0;
#if defined(__SSE2__)
    // Two vectors (8 columns) at a time: more accumulators than that no longer fit the 16 SSE
    // registers.
    const float* top = input.data() + r0 * stride;
    for (; x + 8 <= w; x += 8) {
      ColumnStats<2>(top + x, stride, r1 - r0, col_lo + x, col_hi + x, col_sum + x, counts.data() + x);
    }
    for (; x + 4 <= w; x += 4) {
      ColumnStats<1>(top + x, stride, r1 - r0, col_lo + x, col_hi + x, col_sum + x, counts.data() + x);
    }
#endif
    for (; x < w; ++x) {
      float lo = 1e30f, hi = 0.f, sum = 0.f;
      int32_t n = 0;
      for (int y = r0; y < r1; ++y) {
        const float d = input.data()[y * stride + x];
        const bool valid = (d > 0.f) & (d < 1e6f);
        lo = std::min(lo, valid ? d : 1e30f);
        hi = std::max(hi, valid ? d : 0.f);
        sum += valid ? d : 0.f;
        n += valid;
      }
      col_lo[x] = lo;
      col_hi[x] = hi;
      col_sum[x] = sum;
      counts[x] = n;
    }
    straddling.clear();
    for (int c = 0; c < work_w_; ++c) {
      const int c0 = col_begin_[c], c1 = col_end_[c];
      if (c1 <= c0) continue;
      float lo = 1e30f, hi = 0.f, sum = 0.f;
      int n = 0;
      for (int k = c0; k < c1; ++k) {
        lo = std::min(lo, col_lo[k]);
        hi = std::max(hi, col_hi[k]);
        sum += col_sum[k];
        n += counts[k];
      }
      const int area = (r1 - r0) * (c1 - c0);
      if (n == 0 || n < min_valid_fraction * area) continue;
      if (hi - lo <= edge_m) {
        (*work)(r, c) = sum / n;
        continue;
      }
      // Straddles a depth edge: keep the near surface only.
      const float near_limit = lo + edge_m;
      if (disjoint) {
        // Deferred to one column pass over the row's footprint for all such pixels (below).
        straddling.push_back(c);
        std::fill(col_limit + c0, col_limit + c1, near_limit);
        continue;
      }
      float s2 = 0.f;
      int n2 = 0;
      for (int y = r0; y < r1; ++y) {
        const float* row = input.data() + y * stride;
        for (int k = c0; k < c1; ++k) {
          const float d = row[k];
          const bool keep = (d > 0.f) & (d <= near_limit);
          s2 += keep ? d : 0.f;
          n2 += keep;
        }
      }
      (*work)(r, c) = s2 / n2;
    }
    if (straddling.empty()) continue;
    // The near surface of every straddling pixel of this row, column by column (the footprint
    // rows were just read, so they come from cache): per column, the sum and count of the valid
    // depths at most its pixel's limit, then per pixel the sum over its columns, in the order of
    // the main pass. Neighbouring straddling pixels form one run of columns, passed over at once.
    for (size_t i = 0; i < straddling.size();) {
      const int xa = col_begin_[straddling[i]];
      size_t j = i + 1;
      while (j < straddling.size() && col_begin_[straddling[j]] == col_end_[straddling[j - 1]]) ++j;
      const int xb = col_end_[straddling[j - 1]];
      i = j;
      for (int x = xa; x < xb; ++x) {
        col_near_sum[x] = 0.f;
        col_near_count[x] = 0;
      }
      for (int y = r0; y < r1; ++y) {
        const float* row = input.data() + y * stride;
        for (int x = xa; x < xb; ++x) {
          const float d = row[x];
          const bool keep = (d > 0.f) & (d <= col_limit[x]);
          col_near_sum[x] += keep ? d : 0.f;
          col_near_count[x] += keep;
        }
      }
    }
    for (const int c : straddling) {
      float s2 = 0.f;
      int n2 = 0;
      for (int k = col_begin_[c]; k < col_end_[c]; ++k) {
        s2 += col_near_sum[k];
        n2 += col_near_count[k];
      }
      (*work)(r, c) = s2 / n2;
    }
  }
}

}  // namespace headtrack
