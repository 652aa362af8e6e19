#include "core/distance.h"

#include <cmath>

namespace headtrack {

absl::Status DistanceOptions::Validate() const {
  for (double k : {k1_mean, k2_stddev, k3_window, k4_rows, k5_cols}) {
    if (!(k >= 0) || !std::isfinite(k)) return absl::InvalidArgumentError("distance constants K1..K5 must be >= 0");
  }
  return absl::OkStatus();
}

double WindowDistance(const Window& a, const Window& b) {
  const double d0 = a.x0 - b.x0, d1 = a.y0 - b.y0, d2 = a.x1 - b.x1, d3 = a.y1 - b.y1;
  return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3);
}

double SignatureDistance(const Signature& test, const Signature& stored, const DistanceOptions& o,
                         bool use_window, int profile_words) {
  double d = o.k1_mean * std::abs(test.mean_cm - stored.mean_cm) +
             o.k2_stddev * std::abs(test.stddev_cm - stored.stddev_cm) +
             o.k4_rows * SignProfileDistance(test.row_bits, stored.row_bits, profile_words) +
             o.k5_cols * SignProfileDistance(test.col_bits, stored.col_bits, profile_words);
  if (use_window) d += o.k3_window * WindowDistance(test.window, stored.window);
  return d;
}

}  // namespace headtrack
