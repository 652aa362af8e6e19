#include "core/reduce.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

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
  // One working pixel from its footprint's statistics: the mean of the valid pixels, or of those
  // within edge_m of the nearest where the footprint straddles a depth edge. The sums run over the
  // footprint row by row, left to right, skipping invalid pixels (adding 0 for them is the same).
  auto finish = [&](int r, int c, int r0, int r1, int c0, int c1, float lo, float hi, float sum, int n) {
    const int area = (r1 - r0) * (c1 - c0);
    if (n == 0 || n < min_valid_fraction * area) return;
    if (hi - lo <= edge_m) {
      (*work)(r, c) = sum / n;
      return;
    }
    // Straddles a depth edge: keep the near surface only.
    const float near_limit = lo + edge_m;
    float s2 = 0.f;
    int n2 = 0;
    for (int y = r0; y < r1; ++y) {
      const float* row = input.data() + y * stride;
      for (int x = c0; x < c1; ++x) {
        const float d = row[x];
        const bool keep = (d > 0.f) & (d <= near_limit);
        s2 += keep ? d : 0.f;
        n2 += keep;
      }
    }
    (*work)(r, c) = s2 / n2;
  };
  for (int r = 0; r < work_h_; ++r) {
    const int r0 = row_begin_[r], r1 = row_end_[r];
    if (r1 <= r0) continue;
    int c = 0;
#if defined(__SSE2__)
    // Four working pixels at once, one per lane, each lane summing its own footprint in the same
    // order as the scalar loop below; lanes whose footprint is narrower than the widest mask the rest.
    const __m128 zero = _mm_setzero_ps(), big = _mm_set1_ps(1e30f), max_depth = _mm_set1_ps(1e6f);
    for (; c + 4 <= work_w_; c += 4) {
      int begin[4], width[4], widest = 0;
      for (int l = 0; l < 4; ++l) {
        width[l] = std::max(0, col_end_[c + l] - col_begin_[c + l]);
        begin[l] = width[l] > 0 ? col_begin_[c + l] : 0;
        widest = std::max(widest, width[l]);
      }
      const __m128i widths = _mm_setr_epi32(width[0], width[1], width[2], width[3]);
      __m128 lo = big, hi = zero, sum = zero;
      __m128i count = _mm_setzero_si128();
      for (int y = r0; y < r1; ++y) {
        const float* row = input.data() + y * stride;
        for (int k = 0; k < widest; ++k) {
          auto at = [&](int l) { return row[begin[l] + (k < width[l] ? k : 0)]; };
          const __m128 d = _mm_setr_ps(at(0), at(1), at(2), at(3));
          const __m128 in_lane = _mm_castsi128_ps(_mm_cmpgt_epi32(widths, _mm_set1_epi32(k)));
          const __m128 valid = _mm_and_ps(_mm_and_ps(_mm_cmpgt_ps(d, zero), _mm_cmplt_ps(d, max_depth)), in_lane);
          const __m128 kept = _mm_and_ps(valid, d);
          lo = _mm_min_ps(lo, _mm_or_ps(kept, _mm_andnot_ps(valid, big)));
          hi = _mm_max_ps(hi, kept);
          sum = _mm_add_ps(sum, kept);
          count = _mm_sub_epi32(count, _mm_castps_si128(valid));
        }
      }
      alignas(16) float lo_l[4], hi_l[4], sum_l[4];
      alignas(16) int32_t n_l[4];
      _mm_store_ps(lo_l, lo);
      _mm_store_ps(hi_l, hi);
      _mm_store_ps(sum_l, sum);
      _mm_store_si128(reinterpret_cast<__m128i*>(n_l), count);
      for (int l = 0; l < 4; ++l) {
        if (width[l] == 0) continue;
        finish(r, c + l, r0, r1, begin[l], begin[l] + width[l], lo_l[l], hi_l[l], sum_l[l], n_l[l]);
      }
    }
#endif
    for (; c < work_w_; ++c) {
      const int c0 = col_begin_[c], c1 = col_end_[c];
      if (c1 <= c0) continue;
      float lo = 1e30f, hi = 0.f, sum = 0.f;
      int n = 0;
      for (int y = r0; y < r1; ++y) {
        const float* row = input.data() + y * stride;
        for (int x = c0; x < c1; ++x) {
          const float d = row[x];
          const bool valid = (d > 0.f) & (d < 1e6f);  // rejects NaN and +inf too
          lo = std::min(lo, valid ? d : 1e30f);
          hi = std::max(hi, valid ? d : 0.f);
          sum += valid ? d : 0.f;
          n += valid;
        }
      }
      finish(r, c, r0, r1, c0, c1, lo, hi, sum, n);
    }
  }
}

}  // namespace headtrack
