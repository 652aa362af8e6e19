#include "core/matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace headtrack {

void MatchLinear(const Model& model, const Signature& test, bool use_window, int n, MatchResult* out) {
  const Model::ScanTable& t = model.scan();
  const DistanceOptions& k = model.config().distance;
  const int words = model.profile_words();
  const size_t count = t.mean_cm.size();
  const float k1 = static_cast<float>(k.k1_mean), k2 = static_cast<float>(k.k2_stddev),
              k3 = static_cast<float>(k.k3_window), k4 = static_cast<float>(k.k4_rows),
              k5 = static_cast<float>(k.k5_cols);
  const float tw[4] = {static_cast<float>(test.window.x0), static_cast<float>(test.window.y0),
                       static_cast<float>(test.window.x1), static_cast<float>(test.window.y1)};
  constexpr float kInf = std::numeric_limits<float>::infinity();
  out->best.clear();
  out->best_head_no_window = kInf;
  out->best_no_head = kInf;
  n = std::max(n, 1);
  float worst_kept = kInf;  // D of the n-th best so far
  for (size_t i = 0; i < count; ++i) {
    const uint64_t* b = &t.bits[4 * words * i];
    int rows = 0, cols = 0;
    for (int w = 0; w < words; ++w) {
      const uint64_t rp = b[w], rn = b[words + w], cp = b[2 * words + w], cn = b[3 * words + w];
      const uint64_t trp = test.row_bits.pos[w], trn = test.row_bits.neg[w];
      const uint64_t tcp = test.col_bits.pos[w], tcn = test.col_bits.neg[w];
      rows += __builtin_popcountll((rp | rn) ^ (trp | trn)) + 2 * __builtin_popcountll((rp & trn) | (rn & trp));
      cols += __builtin_popcountll((cp | cn) ^ (tcp | tcn)) + 2 * __builtin_popcountll((cp & tcn) | (cn & tcp));
    }
    const float d0 = k1 * std::abs(test.mean_cm - t.mean_cm[i]) + k2 * std::abs(test.stddev_cm - t.stddev_cm[i]) +
                     k4 * rows + k5 * cols;
    if (t.negative[i]) {
      out->best_no_head = std::min(out->best_no_head, d0);
      continue;
    }
    out->best_head_no_window = std::min(out->best_head_no_window, d0);
    float d = d0;
    if (use_window) {
      const float* w = &t.window[4 * i];
      const float a = tw[0] - w[0], bb = tw[1] - w[1], c = tw[2] - w[2], e = tw[3] - w[3];
      d += k3 * std::sqrt(a * a + bb * bb + c * c + e * e);
    }
    if (static_cast<int>(out->best.size()) == n && !(d < worst_kept)) continue;
    // Insertion into the sorted short list (n is small).
    Match m{static_cast<int>(i), d};
    auto pos = std::upper_bound(out->best.begin(), out->best.end(), m,
                                [](const Match& x, const Match& y) { return x.distance < y.distance; });
    out->best.insert(pos, m);
    if (static_cast<int>(out->best.size()) > n) out->best.pop_back();
    if (static_cast<int>(out->best.size()) == n) worst_kept = out->best.back().distance;
  }
}

}  // namespace headtrack
