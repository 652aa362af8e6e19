#include "core/smoothing.h"

#include <cmath>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

// The constants the hand values below use.
OneEuroOptions Hand(double beta = 0.05) {
  OneEuroOptions o;
  o.min_cutoff_hz = 1.5;
  o.beta = beta;
  o.derivative_cutoff_hz = 1.0;
  return o;
}

TEST(Smoothing, FirstSamplePassesThroughUnchanged) {
  OneEuroFilter<3> f(Hand());
  const auto y = f.Filter({1.5, -2.0, 40.0}, 1.0 / 30);
  EXPECT_EQ(y[0], 1.5);
  EXPECT_EQ(y[1], -2.0);
  EXPECT_EQ(y[2], 40.0);
}

TEST(Smoothing, ConstantInputStaysConstant) {
  OneEuroFilter<2> f(Hand());
  for (int i = 0; i < 50; ++i) {
    const auto y = f.Filter({3.25, -7.0}, 1.0 / 30);
    EXPECT_NEAR(y[0], 3.25, 1e-12) << "sample " << i;
    EXPECT_NEAR(y[1], -7.0, 1e-12) << "sample " << i;
  }
}

TEST(Smoothing, SecondSampleMatchesAHandComputedStep) {
  // dt = 0.1 s, step 0 -> 1. Derivative alpha = 1 / (1 + tau/dt), tau = 1 / (2 pi 1 Hz):
  // 0.385870, so the smoothed speed is 3.858695. Cutoff 1.5 + 0.05 * 3.858695 = 1.692935 Hz,
  // alpha = 0.515434: the output is 0.515434.
  OneEuroFilter<1> f(Hand());
  f.Filter({0.0}, 0.1);
  EXPECT_NEAR(f.Filter({1.0}, 0.1)[0], 0.515434, 1e-6);
}

TEST(Smoothing, WithoutSpeedAdaptationIsAFirstOrderLowPass) {
  // beta = 0: a fixed cutoff of 1.5 Hz, alpha = 1 / (1 + 1 / (2 pi 1.5 * 0.1)) = 0.485194.
  OneEuroFilter<1> f(Hand(0.0));
  f.Filter({0.0}, 0.1);
  const double a = 0.485194;
  const double y1 = f.Filter({1.0}, 0.1)[0];
  EXPECT_NEAR(y1, a, 1e-6);
  EXPECT_NEAR(f.Filter({1.0}, 0.1)[0], y1 + a * (1 - y1), 1e-6);
}

TEST(Smoothing, ResetRePrimesTheFilter) {
  OneEuroFilter<1> f(Hand());
  f.Filter({0.0}, 1.0 / 30);
  const double smoothed = f.Filter({10.0}, 1.0 / 30)[0];
  EXPECT_GT(smoothed, 0.0);
  EXPECT_LT(smoothed, 10.0);
  f.Reset();
  EXPECT_EQ(f.Filter({10.0}, 1.0 / 30)[0], 10.0);
  // And the next sample is filtered relative to the new start, not the old history.
  EXPECT_NEAR(f.Filter({10.0}, 1.0 / 30)[0], 10.0, 1e-12);
}

TEST(Smoothing, NonPositiveTimeStepRePrimes) {
  OneEuroFilter<1> f(Hand());
  f.Filter({0.0}, 1.0 / 30);
  EXPECT_EQ(f.Filter({4.0}, 0.0)[0], 4.0);
}

TEST(Smoothing, MovesFurtherTowardAFastMoveThanASlowOne) {
  // The cutoff rises with speed, so a large step is followed more closely (relative to its size).
  OneEuroFilter<1> slow(Hand()), fast(Hand());
  slow.Filter({0.0}, 1.0 / 30);
  fast.Filter({0.0}, 1.0 / 30);
  const double s = slow.Filter({1.0}, 1.0 / 30)[0] / 1.0;
  const double q = fast.Filter({100.0}, 1.0 / 30)[0] / 100.0;
  EXPECT_GT(q, s);
  EXPECT_LT(q, 1.0);
}

}  // namespace
}  // namespace headtrack
