#include "core/sim/sensor.h"

#include <cmath>

#include "core/sim/camera.h"
#include "core/sim/rasterizer.h"
#include "gtest/gtest.h"

namespace headtrack::sim {
namespace {

// A wall facing the camera at depth z covering x in [x0, x1] (metres at that depth).
Mesh Wall(float z, float x0 = -50, float x1 = 50) {
  Mesh m;
  m.vertices = {{x0, -50, z}, {x1, -50, z}, {x1, 50, z}, {x0, 50, z}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

SensorOptions AllOff() {
  SensorOptions o;
  o.noise = o.dropouts = o.flying_pixels = o.phase_wrap = false;
  o.max_range_m = 100;
  return o;
}

SampleBuffer RenderWall(float z, float reflectivity, int supersample = 3) {
  Rasterizer r(CameraModel::FromHorizontalFov(32, 32, 60), supersample);
  r.Draw(Wall(z), Part::kClutter, reflectivity);
  return r.samples();
}

double StdDev(const DepthImage& d) {
  const double mean = d.cast<double>().mean();
  return std::sqrt((d.cast<double>().array() - mean).square().mean());
}

TEST(SimSensor, RendersAFlatWallAtTheExactDepthWithAllEffectsOff) {
  const SensorFrame f = MeasureFrame(RenderWall(2.345f, 0.5f), AllOff(), 1);
  for (int i = 0; i < f.depth_m.size(); ++i) ASSERT_NEAR(f.depth_m.data()[i], 2.345f, 1e-5f);
  // Amplitude = reflectivity / z^2 for a wall facing the centre ray.
  EXPECT_NEAR(f.amplitude(16, 16), 0.5 / (2.345 * 2.345), 1e-3);
}

TEST(SimSensor, NoiseGrowsWithTheSquareOfDepthAndFallsWithReflectivity) {
  SensorOptions o = AllOff();
  o.noise = true;
  o.amplitude_noise = 0;
  const double near_sd = StdDev(MeasureFrame(RenderWall(1.0f, 0.5f), o, 7).depth_m);
  const double far_sd = StdDev(MeasureFrame(RenderWall(2.0f, 0.5f), o, 7).depth_m);
  const double dark_sd = StdDev(MeasureFrame(RenderWall(1.0f, 0.125f), o, 7).depth_m);
  EXPECT_NEAR(near_sd, o.noise_sigma_at_1m_m, 0.3 * o.noise_sigma_at_1m_m);
  EXPECT_NEAR(far_sd / near_sd, 4.0, 1.0);
  EXPECT_NEAR(dark_sd / near_sd, 4.0, 1.0);
}

TEST(SimSensor, DropsPixelsWhoseAmplitudeIsTooLow) {
  SensorOptions o = AllOff();
  o.dropouts = true;
  const SensorFrame dark = MeasureFrame(RenderWall(3.0f, 0.05f), o, 1);  // amplitude 0.0056 < 0.008
  EXPECT_EQ((dark.depth_m.array() > 0).count(), 0);
  EXPECT_GT(dark.amplitude(5, 5), 0.0f);
  const SensorFrame bright = MeasureFrame(RenderWall(3.0f, 0.5f), o, 1);
  EXPECT_EQ((bright.depth_m.array() > 0).count(), bright.depth_m.size());
}

TEST(SimSensor, WrapsPhaseBeyondTheUnambiguousRange) {
  SensorOptions o = AllOff();
  o.phase_wrap = true;
  const double wrap = o.WrapRangeM();
  EXPECT_NEAR(wrap, 7.4948, 1e-3);
  const SensorFrame f = MeasureFrame(RenderWall(9.0f, 0.9f), o, 1);
  EXPECT_NEAR(f.depth_m(10, 10), 9.0 - wrap, 1e-4);
  o.phase_wrap = false;
  EXPECT_NEAR(MeasureFrame(RenderWall(9.0f, 0.9f), o, 1).depth_m(10, 10), 9.0, 1e-4);
  // With flying pixels on, the phasor path wraps the same way.
  o.phase_wrap = true;
  o.flying_pixels = true;
  EXPECT_NEAR(MeasureFrame(RenderWall(9.0f, 0.9f), o, 1).depth_m(10, 10), 9.0 - wrap, 1e-3);
}

TEST(SimSensor, ReportsNothingBeyondTheMaximumRange) {
  SensorOptions o = AllOff();
  o.max_range_m = 2.0;
  EXPECT_EQ((MeasureFrame(RenderWall(2.5f, 0.9f), o, 1).depth_m.array() > 0).count(), 0);
}

TEST(SimSensor, MixesDepthsIntoFlyingPixelsAtEdgesOnlyWhenEnabled) {
  Rasterizer r(CameraModel::FromHorizontalFov(32, 32, 60), 3);
  r.Draw(Wall(3.0f), Part::kClutter, 0.9f);
  r.Draw(Wall(1.0f, -50, 0.013f), Part::kTorso, 0.5f);  // edge a third into pixel column 16
  SensorOptions o = AllOff();
  auto between = [](const DepthImage& d) {
    return ((d.array() > 1.05f) && (d.array() < 2.95f)).count();
  };
  EXPECT_EQ(between(MeasureFrame(r.samples(), o, 1).depth_m), 0);
  o.flying_pixels = true;
  EXPECT_GT(between(MeasureFrame(r.samples(), o, 1).depth_m), 10);
}

TEST(SimSensor, ComputesRawPhaseWrappedToZeroTwoPi) {
  DepthImage d(1, 4);
  d << 0.0f, 1.0f, 7.4948f + 1.0f, -1.0f;
  const DepthImage p = PhaseFromDepth(d, 20e6);
  const double k = 4 * M_PI * 20e6 / kSpeedOfLightMPerS;
  EXPECT_EQ(p(0, 0), 0.0f);
  EXPECT_NEAR(p(0, 1), k * 1.0, 1e-5);
  EXPECT_NEAR(p(0, 2), k * 1.0, 1e-3);
  EXPECT_EQ(p(0, 3), 0.0f);
  EXPECT_TRUE((p.array() >= 0).all() && (p.array() < 2 * M_PI).all());
}

TEST(SimSensor, RejectsBadOptions) {
  SensorOptions o;
  o.fmod_hz = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = SensorOptions();
  o.max_range_m = -1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(SensorOptions().Validate().ok());
}

}  // namespace
}  // namespace headtrack::sim
