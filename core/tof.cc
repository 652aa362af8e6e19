#include "core/tof.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace headtrack {

absl::Status TofOptions::Validate() const {
  if (!(modulation_hz > 0) || !std::isfinite(modulation_hz)) {
    return absl::InvalidArgumentError(absl::StrCat("modulation frequency must be positive, got ", modulation_hz));
  }
  if (!(min_amplitude >= 0)) return absl::InvalidArgumentError("min_amplitude must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<DepthImage> PhaseToDepth(const DepthImage& phase_rad, const DepthImage& amplitude,
                                        const TofOptions& options) {
  if (auto s = options.Validate(); !s.ok()) return s;
  const bool masked = amplitude.size() > 0;
  if (masked && (amplitude.rows() != phase_rad.rows() || amplitude.cols() != phase_rad.cols())) {
    return absl::InvalidArgumentError(absl::StrCat("amplitude image is ", amplitude.cols(), "x", amplitude.rows(),
                                                   " but phase image is ", phase_rad.cols(), "x", phase_rad.rows()));
  }
  const double scale = kSpeedOfLightMps / (4.0 * M_PI * options.modulation_hz);
  DepthImage depth(phase_rad.rows(), phase_rad.cols());
  for (Eigen::Index i = 0; i < phase_rad.size(); ++i) {
    const float phi = phase_rad.data()[i];
    bool ok = std::isfinite(phi) && phi >= 0.f;
    if (masked) ok = ok && amplitude.data()[i] >= options.min_amplitude;
    depth.data()[i] = ok ? static_cast<float>(phi * scale) : 0.f;
  }
  return depth;
}

DepthImage DepthToPhase(const DepthImage& depth_m, double modulation_hz) {
  const double k = 4.0 * M_PI * modulation_hz / kSpeedOfLightMps;
  DepthImage phase(depth_m.rows(), depth_m.cols());
  for (Eigen::Index i = 0; i < depth_m.size(); ++i) {
    const float d = depth_m.data()[i];
    phase.data()[i] = (d > 0.f && std::isfinite(d)) ? static_cast<float>(std::fmod(k * d, 2.0 * M_PI)) : 0.f;
  }
  return phase;
}

}  // namespace headtrack
