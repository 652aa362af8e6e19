#include "core/tof.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

TEST(Tof, PhaseOfPiAtTwentyMegahertzIsAQuarterWavelength) {
  // d = c * phi / (4 pi f_m); with phi = pi this is c / (4 f_m) = 299792458 / 8e7 = 3.7474057 m.
  DepthImage phase(1, 3);
  phase << static_cast<float>(M_PI), static_cast<float>(M_PI / 2), 1.0f;
  auto depth = PhaseToDepth(phase, DepthImage(), TofOptions{});
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_NEAR((*depth)(0, 0), 3.7474057, 1e-5);
  EXPECT_NEAR((*depth)(0, 1), 1.8737029, 1e-5);
  // One radian: 299792458 / (4 pi 2e7) = 1.1928363 m.
  EXPECT_NEAR((*depth)(0, 2), 1.1928363, 1e-5);
}

TEST(Tof, DepthScalesInverselyWithModulationFrequency) {
  DepthImage phase(1, 1);
  phase << 2.0f;
  TofOptions options;
  options.modulation_hz = 40e6;
  auto depth = PhaseToDepth(phase, DepthImage(), options);
  ASSERT_TRUE(depth.ok());
  // 2 * 299792458 / (4 pi 4e7) = 1.1928363 m.
  EXPECT_NEAR((*depth)(0, 0), 1.1928363, 1e-5);
}

TEST(Tof, AmplitudeMaskZeroesWeakPixelsOnly) {
  DepthImage phase(2, 2);
  phase << 1.0f, 1.0f, 1.0f, 1.0f;
  DepthImage amplitude(2, 2);
  amplitude << 5.0f, 10.0f, 9.99f, 100.0f;
  TofOptions options;
  options.min_amplitude = 10.0;
  auto depth = PhaseToDepth(phase, amplitude, options);
  ASSERT_TRUE(depth.ok());
  EXPECT_EQ((*depth)(0, 0), 0.0f);
  EXPECT_NEAR((*depth)(0, 1), 1.1928363, 1e-5);  // exactly at the threshold is kept
  EXPECT_EQ((*depth)(1, 0), 0.0f);
  EXPECT_NEAR((*depth)(1, 1), 1.1928363, 1e-5);
}

TEST(Tof, NegativeAndNonFinitePhaseGiveZeroDepth) {
  DepthImage phase(1, 4);
  phase << -0.1f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 0.0f;
  auto depth = PhaseToDepth(phase, DepthImage(), TofOptions{});
  ASSERT_TRUE(depth.ok());
  for (int c = 0; c < 4; ++c) EXPECT_EQ((*depth)(0, c), 0.0f) << "column " << c;
}

TEST(Tof, RejectsMismatchedAmplitudeAndBadFrequency) {
  DepthImage phase = DepthImage::Constant(2, 2, 1.0f);
  EXPECT_EQ(PhaseToDepth(phase, DepthImage::Constant(2, 3, 1.0f), TofOptions{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  TofOptions zero;
  zero.modulation_hz = 0;
  EXPECT_EQ(PhaseToDepth(phase, DepthImage(), zero).status().code(), absl::StatusCode::kInvalidArgument);
  TofOptions negative;
  negative.modulation_hz = -20e6;
  EXPECT_EQ(PhaseToDepth(phase, DepthImage(), negative).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Tof, DepthToPhaseRoundTripsWithinTheUnambiguousRange) {
  DepthImage depth(1, 4);
  depth << 0.5f, 1.25f, 3.0f, 7.0f;
  const DepthImage phase = DepthToPhase(depth, 20e6);
  // 4 pi f / c * 1.25 m = 1.0479 rad.
  EXPECT_NEAR(phase(0, 1), 4 * M_PI * 20e6 / kSpeedOfLightMps * 1.25, 1e-5);
  auto back = PhaseToDepth(phase, DepthImage(), TofOptions{});
  ASSERT_TRUE(back.ok());
  for (int c = 0; c < 4; ++c) EXPECT_NEAR((*back)(0, c), depth(0, c), 1e-5) << "column " << c;
}

TEST(Tof, DepthBeyondTheUnambiguousRangeWraps) {
  // The unambiguous range at 20 MHz is c / (2 f) = 7.4948 m; 8 m aliases to 0.5052 m.
  DepthImage depth(1, 2);
  depth << 8.0f, 0.0f;
  const DepthImage phase = DepthToPhase(depth, 20e6);
  EXPECT_GE(phase(0, 0), 0.0f);
  EXPECT_LT(phase(0, 0), 2 * M_PI);
  EXPECT_EQ(phase(0, 1), 0.0f);  // invalid depth gives phase 0
  auto back = PhaseToDepth(phase, DepthImage(), TofOptions{});
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR((*back)(0, 0), 8.0 - kSpeedOfLightMps / (2 * 20e6), 1e-4);
}

}  // namespace
}  // namespace headtrack
