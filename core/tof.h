// Time-of-flight front end (paper section 2): raw phase frames to depth, with an amplitude mask.
// Thread safety: free functions; safe from any thread.
// Errors: InvalidArgument for mismatched sizes or a non-positive modulation frequency.
#ifndef HEADTRACK_CORE_TOF_H_
#define HEADTRACK_CORE_TOF_H_

#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

inline constexpr double kSpeedOfLightMps = 299792458.0;

struct TofOptions {
  // Modulation frequency f_m in Hz. The unambiguous range is c / (2 f_m): 7.49 m at 20 MHz.
  double modulation_hz = 20e6;
  // Pixels whose returned amplitude is below this are masked out (depth 0). Same unit as the
  // amplitude image; 0 keeps every pixel.
  double min_amplitude = 0.0;

  absl::Status Validate() const;
};

// d = c * phi / (4 pi f_m) for every pixel; phase in radians, [0, 2 pi). Non-finite or negative
// phase gives 0. `amplitude` may be empty (no mask); otherwise it must match `phase_rad` in size.
absl::StatusOr<DepthImage> PhaseToDepth(const DepthImage& phase_rad, const DepthImage& amplitude,
                                        const TofOptions& options);

// The inverse, for simulation and tests: phi = 4 pi f_m d / c, wrapped to [0, 2 pi). Invalid depth
// gives phase 0.
DepthImage DepthToPhase(const DepthImage& depth_m, double modulation_hz);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_TOF_H_
