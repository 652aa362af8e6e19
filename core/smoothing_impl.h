// Template definitions for core/smoothing.h; include that header instead.
#ifndef HEADTRACK_CORE_SMOOTHING_IMPL_H_
#define HEADTRACK_CORE_SMOOTHING_IMPL_H_

#include <cmath>

namespace headtrack {

template <int N>
double OneEuroFilter<N>::Alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2.0 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

template <int N>
std::array<double, N> OneEuroFilter<N>::Filter(const std::array<double, N>& x, double dt_s) {
  if (!primed_ || !(dt_s > 0)) {
    x_ = x;
    dx_.fill(0.0);
    primed_ = true;
    return x_;
  }
  const double ad = Alpha(options_.derivative_cutoff_hz, dt_s);
  for (int i = 0; i < N; ++i) {
    const double dx = (x[i] - x_[i]) / dt_s;
    dx_[i] = ad * dx + (1 - ad) * dx_[i];
    const double cutoff = options_.min_cutoff_hz + options_.beta * std::abs(dx_[i]);
    const double a = Alpha(cutoff, dt_s);
    x_[i] = a * x[i] + (1 - a) * x_[i];
  }
  return x_;
}

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SMOOTHING_IMPL_H_
