#include "core/sim/sensor.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/sim/random.h"

namespace headtrack::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// Below this depth spread a pixel's samples count as one surface (error < 1 micrometre).
constexpr double kFlatSpreadM = 0.01;

}  // namespace

absl::Status SensorOptions::Validate() const {
  if (!(fmod_hz >= 1e5 && fmod_hz <= 1e10)) {
    return absl::InvalidArgumentError(absl::StrCat("modulation frequency ", fmod_hz / 1e6,
                                                   " MHz is outside 0.1..10000 MHz"));
  }
  if (!(max_range_m > 0)) return absl::InvalidArgumentError("max_range_m must be positive");
  if (!(noise_sigma_at_1m_m >= 0) || !(max_noise_sigma_m >= 0)) {
    return absl::InvalidArgumentError("noise sigmas must be >= 0");
  }
  if (!(min_amplitude >= 0)) return absl::InvalidArgumentError("min_amplitude must be >= 0");
  if (!(amplitude_noise >= 0 && amplitude_noise < 1)) {
    return absl::InvalidArgumentError("amplitude_noise must be in [0, 1)");
  }
  return absl::OkStatus();
}

SensorFrame MeasureFrame(const SampleBuffer& s, const SensorOptions& o, uint64_t seed) {
  const int f = s.factor;
  const int out_w = s.width / f, out_h = s.height / f;
  SensorFrame out;
  out.depth_m = DepthImage::Zero(out_h, out_w);
  out.amplitude = DepthImage::Zero(out_h, out_w);
  const double wrap_m = o.WrapRangeM();
  const double k_phase = kTwoPi / wrap_m;  // phase per metre of depth: 4 pi f / c
  Rng rng(seed);
  const double inv_n = 1.0 / (f * f);
  for (int r = 0; r < out_h; ++r) {
    for (int c = 0; c < out_w; ++c) {
      double depth = 0, amp = 0;
      bool any = false;
      if (o.flying_pixels) {
        double wsum = 0, wdepth = 0, z_min = 1e30, z_max = -1e30;
        int hits = 0;
        for (int j = 0; j < f; ++j) {
          const size_t row = static_cast<size_t>(r * f + j) * s.width;
          for (int i = 0; i < f; ++i) {
            const size_t k = row + c * f + i;
            if (s.part[k] == static_cast<uint8_t>(Part::kNone)) continue;
            const double z = s.z_m[k];
            const double a = s.albedo[k] / (z * z);
            wsum += a;
            wdepth += a * z;
            z_min = std::min(z_min, z);
            z_max = std::max(z_max, z);
            ++hits;
          }
        }
        any = hits > 0;
        if (any && hits == f * f && z_max - z_min < kFlatSpreadM) {
          // One surface: the phasor mean equals the amplitude-weighted mean depth to well under
          // a micrometre, so skip the trigonometry.
          amp = wsum * inv_n;
          depth = wsum > 0 ? wdepth / wsum : z_min;
          if (o.phase_wrap) depth = std::fmod(depth, wrap_m);
        } else if (any) {
          double re = 0, im = 0;
          for (int j = 0; j < f; ++j) {
            const size_t row = static_cast<size_t>(r * f + j) * s.width;
            for (int i = 0; i < f; ++i) {
              const size_t k = row + c * f + i;
              if (s.part[k] == static_cast<uint8_t>(Part::kNone)) continue;
              const double z = s.z_m[k];
              const double a = s.albedo[k] / (z * z);
              re += a * std::cos(k_phase * z);
              im += a * std::sin(k_phase * z);
            }
          }
          amp = std::hypot(re, im) * inv_n;
          double phase = std::atan2(im, re);
          if (phase < 0) phase += kTwoPi;
          depth = phase / k_phase;  // in [0, wrap)
          if (!o.phase_wrap && wsum > 0) {
            // Unwrap to the period nearest the amplitude-weighted mean depth.
            const double mean = wdepth / wsum;
            depth += wrap_m * std::round((mean - depth) / wrap_m);
          }
        }
      } else {
        const int k = s.RepresentativeIndex(c, r);
        if (s.part[k] != static_cast<uint8_t>(Part::kNone)) {
          any = true;
          depth = s.z_m[k];
          amp = s.albedo[k] / (depth * depth);
          if (o.phase_wrap) depth = std::fmod(depth, wrap_m);
        }
      }
      if (!any) continue;
      if (o.noise) {
        const double sigma = std::min(o.max_noise_sigma_m,
                                      o.noise_sigma_at_1m_m * 0.5 / std::max(amp, 1e-9));
        depth += sigma * rng.Normal();
        amp *= std::max(0.0, 1.0 + o.amplitude_noise * rng.Normal());
        if (o.phase_wrap) {
          depth = std::fmod(depth, wrap_m);
          if (depth < 0) depth += wrap_m;
        }
      }
      out.amplitude(r, c) = static_cast<float>(amp);
      if (o.dropouts && amp < o.min_amplitude) continue;
      if (!(depth > 0) || depth > o.max_range_m) continue;
      out.depth_m(r, c) = static_cast<float>(depth);
    }
  }
  return out;
}

DepthImage PhaseFromDepth(const DepthImage& depth_m, double fmod_hz) {
  DepthImage phase = DepthImage::Zero(depth_m.rows(), depth_m.cols());
  const double k = 4.0 * 3.14159265358979323846 * fmod_hz / kSpeedOfLightMPerS;
  for (int r = 0; r < depth_m.rows(); ++r) {
    for (int c = 0; c < depth_m.cols(); ++c) {
      const float d = depth_m(r, c);
      if (!(d > 0)) continue;
      double p = std::fmod(k * d, kTwoPi);
      if (p < 0) p += kTwoPi;
      phase(r, c) = static_cast<float>(p >= kTwoPi ? 0.0 : p);
    }
  }
  return phase;
}

}  // namespace headtrack::sim
