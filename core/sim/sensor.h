// A time-of-flight sensor model turning rendered samples into a measured depth and amplitude image:
// noise growing with z^2 and falling with reflectivity, low-amplitude dropouts, flying pixels from
// mixed returns at depth edges, phase wrapping at c / (2 f_mod), and a maximum reported range.
// Thread safety: pure functions; safe from any thread. Errors: SensorOptions::Validate() returns
// InvalidArgument naming the bad option.
#ifndef HEADTRACK_CORE_SIM_SENSOR_H_
#define HEADTRACK_CORE_SIM_SENSOR_H_

#include <cstdint>

#include "absl/status/status.h"
#include "core/sim/rasterizer.h"
#include "core/types.h"

namespace headtrack::sim {

inline constexpr double kSpeedOfLightMPerS = 299792458.0;

// The simulated sensor measures the distance along the optical axis (the calibrated z output), so
// the phase of a return at depth z is 4 pi f_mod z / c. Amplitude is in units where a surface of
// reflectivity 1 facing the camera at 1 m returns 1: amplitude = reflectivity * |cos| / z^2.
struct SensorOptions {
  // Gaussian depth noise with sigma = noise_sigma_at_1m_m * (0.5 / amplitude), i.e. growing with
  // z^2 and falling with reflectivity; capped at max_noise_sigma_m.
  bool noise = true;
  // Pixels whose amplitude is below min_amplitude read 0 (no measurement).
  bool dropouts = true;
  // A pixel straddling a depth edge returns the phasor mean of its samples, landing between the
  // surfaces. When off, a pixel shows its representative sample (the one at its centre).
  bool flying_pixels = true;
  // Depths wrap modulo c / (2 fmod_hz). When off, the unwrapped depth is reported.
  bool phase_wrap = true;
  double fmod_hz = 20e6;               // modulation frequency; 20 MHz wraps at ~7.49 m
  double max_range_m = 7.0;            // measured depths beyond this read 0; must be > 0
  double noise_sigma_at_1m_m = 0.005;  // sigma for reflectivity 0.5 facing the camera at 1 m
  double max_noise_sigma_m = 0.10;
  double min_amplitude = 0.008;        // dropout threshold (a reflectivity-0.5 wall drops at ~7.9 m)
  double amplitude_noise = 0.05;       // relative amplitude noise (only when `noise` is on)

  // The unambiguous range c / (2 f_mod).
  double WrapRangeM() const { return kSpeedOfLightMPerS / (2.0 * fmod_hz); }
  absl::Status Validate() const;
};

// One measured frame.
struct SensorFrame {
  DepthImage depth_m;    // 0 = no measurement
  DepthImage amplitude;  // returned amplitude, also where depth reads 0; 0 where nothing returns
};

// Measures `samples`. `seed` drives the noise; the same inputs and seed give the same frame.
SensorFrame MeasureFrame(const SampleBuffer& samples, const SensorOptions& options, uint64_t seed);

// The raw phase in radians, wrapped to [0, 2 pi), of each pixel of a depth frame:
// phi = 4 pi f_mod d / c with d the pixel's depth. Pixels without a measurement (<= 0 or NaN)
// get phase 0.
DepthImage PhaseFromDepth(const DepthImage& depth_m, double fmod_hz);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_SENSOR_H_
