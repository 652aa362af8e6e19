// The one-euro filter (Casiez et al. 2012): an adaptive low-pass filter for noisy tracks that
// smooths hard when still and little when moving fast.
// Thread safety: a filter is state for one stream; not thread-safe.
#ifndef HEADTRACK_CORE_SMOOTHING_H_
#define HEADTRACK_CORE_SMOOTHING_H_

#include <array>

namespace headtrack {

struct OneEuroOptions {
  // Cutoff frequency at rest, Hz: lower smooths more. At 30 fps a head window jitters by a
  // fraction of a pixel; 8 Hz removes that without the lag that cost accuracy at 1.5 Hz.
  double min_cutoff_hz = 8.0;
  // How fast the cutoff rises with speed (per unit of the value's speed, e.g. px/s).
  double beta = 0.5;
  // Cutoff for the speed estimate, Hz.
  double derivative_cutoff_hz = 1.0;
};

// Filters N values sampled together.
template <int N>
class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions options = {}) : options_(options) {}

  void Reset() { primed_ = false; }

  // Filters `x` sampled `dt_s` seconds after the previous sample. The first sample after
  // construction or Reset() passes through unchanged.
  std::array<double, N> Filter(const std::array<double, N>& x, double dt_s);

 private:
  static double Alpha(double cutoff_hz, double dt_s);
  OneEuroOptions options_;
  bool primed_ = false;
  std::array<double, N> x_{}, dx_{};
};

}  // namespace headtrack

#include "core/smoothing_impl.h"

#endif  // HEADTRACK_CORE_SMOOTHING_H_
