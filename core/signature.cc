#include "core/signature.h"

#include <algorithm>
#include <cmath>

namespace headtrack {

SignBits MedianSignBits(const std::vector<float>& profile) {
  SignBits bits;
  const size_t n = std::min<size_t>(profile.size(), kMaxWorkingSize);
  if (n == 0) return bits;
  float sorted[kMaxWorkingSize];
  std::copy(profile.begin(), profile.begin() + n, sorted);
  const size_t mid = n / 2;
  std::nth_element(sorted, sorted + mid, sorted + n);
  float median = sorted[mid];
  if (n % 2 == 0) median = 0.5f * (median + *std::max_element(sorted, sorted + mid));
  for (size_t k = 0; k < n; ++k) {
    const uint64_t bit = uint64_t{1} << (k % 64);
    if (profile[k] > median) bits.pos[k / 64] |= bit;
    if (profile[k] < median) bits.neg[k / 64] |= bit;
  }
  return bits;
}

int SignProfileDistance(const SignBits& a, const SignBits& b, int words) {
  int total = 0;
  for (int w = 0; w < words; ++w) {
    const uint64_t nz_a = a.pos[w] | a.neg[w], nz_b = b.pos[w] | b.neg[w];
    const uint64_t opposite = (a.pos[w] & b.neg[w]) | (a.neg[w] & b.pos[w]);
    // One side zero, the other not: |sign difference| is 1; opposite signs: 2.
    total += __builtin_popcountll(nz_a ^ nz_b) + 2 * __builtin_popcountll(opposite);
  }
  return total;
}

void ComputeSignature(const DepthImage& foreground, const Window& window, const SignatureOptions& options,
                      Signature* out) {
  const int rows = static_cast<int>(foreground.rows()), cols = static_cast<int>(foreground.cols());
  const float k = static_cast<float>(options.k_depth_m);
  out->rows.assign(rows, 0.f);
  out->cols.assign(cols, 0.f);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int r = 0; r < rows; ++r) {
    const float* p = foreground.data() + static_cast<Eigen::Index>(r) * cols;
    float row_sum = 0.f;
    for (int c = 0; c < cols; ++c) {
      const float d = p[c];
      if (d > 0.f) {
        const float w = k - d;
        row_sum += w;
        out->cols[c] += w;
        sum += d;
        sum2 += static_cast<double>(d) * d;
        ++n;
      }
    }
    out->rows[r] = row_sum;
  }
  if (n > 0) {
    const double mean = sum / n;
    const double var = std::max(0.0, sum2 / n - mean * mean);
    out->mean_cm = static_cast<float>(mean * 100.0);
    out->stddev_cm = static_cast<float>(std::sqrt(var) * 100.0);
  } else {
    out->mean_cm = 0.f;
    out->stddev_cm = 0.f;
  }
  out->window = window;
  out->row_bits = MedianSignBits(out->rows);
  out->col_bits = MedianSignBits(out->cols);
}

}  // namespace headtrack
