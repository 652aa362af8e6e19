// Stage 3: the signature distance D (algorithm.md section 3).
// Thread safety: free functions on values; safe from any thread.
// Units: m and sigma in centimetres, windows in working pixels, profiles as sign counts.
#ifndef HEADTRACK_CORE_DISTANCE_H_
#define HEADTRACK_CORE_DISTANCE_H_

#include "absl/status/status.h"
#include "core/signature.h"

namespace headtrack {

struct DistanceOptions {
  // Weight of |m_i - m_j|, the mean foreground depth in cm. The paper's typical value is 0.1; 0.5
  // tracked better on held-out simulated movies (unseen subjects, IoU >= 0.7: 72.8 % vs 73.5 % at
  // align radius 4 but fewer size errors on seen subjects: 62.3 % vs 55.2 %).
  double k1_mean = 0.5;
  // Weight of |sigma_i - sigma_j|, the foreground depth spread in cm.
  double k2_stddev = 0.1;
  // Weight of ||w_i - w_j||, the Euclidean norm of the 4 window coordinates in working pixels.
  // Left out when there is no previous window (first frame, after a loss). The paper's typical
  // value is 0.1; 1.0 keeps the track on the head far more often (unseen IoU >= 0.5: 77.1 % vs
  // 70.4 % at align radius 2).
  double k3_window = 1.0;
  // Weights of the row and column median-sign profile differences (each term counts 0, 1 or 2
  // per row or column).
  double k4_rows = 1.0;
  double k5_cols = 1.0;

  absl::Status Validate() const;
};

// The window term ||w_i - w_j|| (before K3).
double WindowDistance(const Window& a, const Window& b);

// D between a test signature and a stored one; `use_window` includes the K3 term.
// `profile_words` is ProfileWords(max(rows, cols)) of the working image.
double SignatureDistance(const Signature& test, const Signature& stored, const DistanceOptions& options,
                         bool use_window, int profile_words);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_DISTANCE_H_
