#include "core/static_scene.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

// A 32x32 picture: the head at columns 2..7 (window 2..8), a still object at columns 24..29.
constexpr int kSize = 32;
const Window kHead{2, 4, 8, 12};
const Window kObject{24, 8, 30, 20};

DepthImage Scene(float object_m) {
  DepthImage f = DepthImage::Zero(kSize, kSize);
  f.block(4, 2, 8, 6).setConstant(1.0f);           // the head
  f.block(8, 24, 12, 6).setConstant(object_m);     // the object
  return f;
}

StaticSceneOptions Options() {
  StaticSceneOptions o;
  o.match_m = 0.06;
  o.stable_frames = 5;
  o.exclude_widths = 1.0;  // columns -4..13 are the head's
  o.max_static_fraction = 0.7;
  return o;
}

TEST(StaticScene, CountsAWindowAsStaticOnceItsDepthsHeldForTheStableFrames) {
  StaticScene scene(Options());
  const DepthImage frame = Scene(2.0f);
  EXPECT_EQ(scene.StaticFraction(frame, kObject), 0.0);  // nothing learned yet
  for (int i = 1; i < 5; ++i) {
    scene.Update(frame, kHead);
    EXPECT_FALSE(scene.IsStatic(frame, kObject)) << "after " << i << " updates";
  }
  scene.Update(frame, kHead);
  EXPECT_DOUBLE_EQ(scene.StaticFraction(frame, kObject), 1.0);
  EXPECT_TRUE(scene.IsStatic(frame, kObject));
}

TEST(StaticScene, NeverLearnsTheColumnsAroundTheTrackedHead) {
  StaticScene scene(Options());
  const DepthImage frame = Scene(2.0f);
  for (int i = 0; i < 20; ++i) scene.Update(frame, kHead);
  EXPECT_EQ(scene.StaticFraction(frame, kHead), 0.0);
  EXPECT_FALSE(scene.IsStatic(frame, kHead));
  // A wider band reaches the object too.
  StaticSceneOptions wide = Options();
  wide.exclude_widths = 4.0;  // columns -22..32
  StaticScene blind(wide);
  for (int i = 0; i < 20; ++i) blind.Update(frame, kHead);
  EXPECT_FALSE(blind.IsStatic(frame, kObject));
}

TEST(StaticScene, KeepsADepthThatJittersWithinTheMatchAndForgetsOneThatMoved) {
  StaticScene scene(Options());
  for (int i = 0; i < 10; ++i) scene.Update(Scene(i % 2 ? 2.03f : 1.98f), kHead);
  EXPECT_TRUE(scene.IsStatic(Scene(2.0f), kObject));
  // The object moves 20 cm nearer: its pixels start over, and it is not static where it is now.
  scene.Update(Scene(1.8f), kHead);
  EXPECT_EQ(scene.StaticFraction(Scene(1.8f), kObject), 0.0);
  // And the old depth is forgotten.
  EXPECT_EQ(scene.StaticFraction(Scene(2.0f), kObject), 0.0);
}

TEST(StaticScene, CountsOnlyTheWindowsForegroundAndTheFractionThatMatches) {
  StaticScene scene(Options());
  for (int i = 0; i < 5; ++i) scene.Update(Scene(2.0f), kHead);
  // Half the object's columns now hold something 30 cm nearer: half of the window matches.
  DepthImage half = Scene(2.0f);
  half.block(8, 27, 12, 3).setConstant(1.7f);
  EXPECT_DOUBLE_EQ(scene.StaticFraction(half, kObject), 0.5);
  EXPECT_FALSE(scene.IsStatic(half, kObject));
  // A window over background alone holds no foreground.
  EXPECT_EQ(scene.StaticFraction(half, Window{14, 24, 20, 30}), 0.0);
}

TEST(StaticScene, MissingDataWearsAPixelDownTwiceAsFastAsItWasLearned) {
  StaticScene scene(Options());
  for (int i = 0; i < 6; ++i) scene.Update(Scene(2.0f), kHead);  // held 6 times
  DepthImage gone = Scene(2.0f);
  gone.block(8, 24, 12, 6).setZero();
  scene.Update(gone, kHead);  // 6 - 2 = 4 < 5
  EXPECT_FALSE(scene.IsStatic(Scene(2.0f), kObject));
}

TEST(StaticScene, DisabledLearnsNothingAndResetForgets) {
  StaticSceneOptions off = Options();
  off.enabled = false;
  StaticScene disabled(off);
  for (int i = 0; i < 10; ++i) disabled.Update(Scene(2.0f), kHead);
  EXPECT_EQ(disabled.StaticFraction(Scene(2.0f), kObject), 0.0);

  StaticScene scene(Options());
  for (int i = 0; i < 10; ++i) scene.Update(Scene(2.0f), kHead);
  ASSERT_TRUE(scene.IsStatic(Scene(2.0f), kObject));
  scene.Reset();
  EXPECT_FALSE(scene.IsStatic(Scene(2.0f), kObject));
  // A picture of another size than the one learned is never static.
  for (int i = 0; i < 10; ++i) scene.Update(Scene(2.0f), kHead);
  EXPECT_EQ(scene.StaticFraction(DepthImage::Constant(16, 16, 2.0f), Window{0, 0, 16, 16}), 0.0);
}

TEST(StaticScene, SubtractsExactlyTheDepthsThatMatchTheStillOnes) {
  StaticScene scene(Options());
  DepthImage before = Scene(2.0f);
  EXPECT_EQ(scene.Subtract(&before), 0);  // nothing learned yet
  EXPECT_TRUE(before.isApprox(Scene(2.0f)));
  for (int i = 0; i < 4; ++i) scene.Update(Scene(2.0f), kHead);
  DepthImage early = Scene(2.0f);
  EXPECT_EQ(scene.Subtract(&early), 0) << "held 4 of the 5 stable frames";
  scene.Update(Scene(2.0f), kHead);

  // The object's left half is still there; on its right half something stands 30 cm nearer.
  DepthImage frame = Scene(2.0f);
  frame.block(8, 27, 12, 3).setConstant(1.7f);
  const DepthImage original = frame;
  EXPECT_EQ(scene.Subtract(&frame), 12 * 3);
  for (int r = 0; r < kSize; ++r) {
    for (int c = 0; c < kSize; ++c) {
      const bool still = r >= 8 && r < 20 && c >= 24 && c < 27;
      EXPECT_EQ(frame(r, c), still ? 0.f : original(r, c)) << "row " << r << ", column " << c;
    }
  }
  // A depth within the match counts as the still one; disabled, nothing is taken out.
  DepthImage jitter = Scene(2.05f);
  EXPECT_EQ(scene.Subtract(&jitter), 12 * 6);
  StaticSceneOptions off = Options();
  off.enabled = false;
  StaticScene disabled(off);
  for (int i = 0; i < 10; ++i) disabled.Update(Scene(2.0f), kHead);
  DepthImage kept = Scene(2.0f);
  EXPECT_EQ(disabled.Subtract(&kept), 0);
}

TEST(LearnStaticRow, GivesTheSameIntegersInLanesAsOneByOne) {
  // Depths near the match and around every edge case (none, negative, NaN, the 65.5 m limit),
  // memories and counts near their limits, and column ranges of every length and alignment.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.5f, 3.0f);
  std::uniform_int_distribution<int> pick(0, 15), count(0, 255), col(0, 37);
  const float odd[] = {0.f, -1.f, std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN(),
                       65.5f, 65.49f, 70.f, std::numeric_limits<float>::denorm_min(), -0.f, 1e30f};
  constexpr int kCols = 37;
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<float> in(kCols);
    std::vector<uint16_t> memory(kCols), columns(kCols);
    std::vector<uint8_t> counts(kCols);
    for (int c = 0; c < kCols; ++c) {
      const int k = pick(rng);
      const float d = depth(rng);
      in[c] = k < 10 ? odd[k] : d;
      memory[c] = static_cast<uint16_t>(pick(rng) < 8 ? std::lround(d * 1000) + pick(rng) * 5 - 40 : pick(rng) * 4000);
      const int n = count(rng);
      counts[c] = static_cast<uint8_t>(pick(rng) < 3 ? 255 - pick(rng) % 2 : n);
      columns[c] = static_cast<uint16_t>(300 + count(rng));
    }
    const int a = col(rng), b = col(rng);
    const int c0 = std::min(a, b), c1 = std::max(a, b);
    std::vector<uint16_t> memory2 = memory, columns2 = columns;
    std::vector<uint8_t> counts2 = counts;
    const int stable = 1 + pick(rng) * 16;
    LearnStaticRow(in.data(), memory.data(), counts.data(), columns.data(), c0, c1, 60, stable, true);
    LearnStaticRow(in.data(), memory2.data(), counts2.data(), columns2.data(), c0, c1, 60, stable, false);
    ASSERT_EQ(memory, memory2) << "trial " << trial;
    ASSERT_EQ(counts, counts2) << "trial " << trial;
    ASSERT_EQ(columns, columns2) << "trial " << trial;
    compared += c1 - c0;
  }
  EXPECT_GT(compared, 5000);
}

TEST(LearnStaticRow, HoldsAMatchingDepthStartsOverOnAMovedOneAndWearsDownWithoutData) {
  const float in[4] = {2.0f, 2.5f, 0.f, std::numeric_limits<float>::quiet_NaN()};
  uint16_t memory[4] = {2050, 2050, 2050, 2050};
  uint8_t counts[4] = {254, 7, 7, 1};
  uint16_t columns[4] = {1, 0, 0, 0};
  for (const bool lanes : {true, false}) {
    uint16_t m[4] = {memory[0], memory[1], memory[2], memory[3]};
    uint8_t n[4] = {counts[0], counts[1], counts[2], counts[3]};
    uint16_t s[4] = {columns[0], columns[1], columns[2], columns[3]};
    LearnStaticRow(in, m, n, s, 0, 4, 60, 8, lanes);
    EXPECT_EQ(m[0], 2050);  // held: 2000 is within 60 mm of 2050
    EXPECT_EQ(n[0], 255);
    EXPECT_EQ(m[1], 2500);  // moved: starts over
    EXPECT_EQ(n[1], 1);
    EXPECT_EQ(n[2], 5);     // no data: loses two
    EXPECT_EQ(n[3], 0);
    EXPECT_EQ(m[3], 2050);  // and keeps its memory
    EXPECT_EQ(s[0], 1);     // still static
    EXPECT_EQ(s[1], 0);
  }
}

TEST(StaticSceneOptions, RejectOutOfRangeValues) {
  EXPECT_TRUE(StaticSceneOptions{}.Validate().ok());
  StaticSceneOptions o;
  for (const double m : {0.0, -0.1, 1.0, std::nan("")}) {
    o = StaticSceneOptions{};
    o.match_m = m;
    EXPECT_FALSE(o.Validate().ok()) << m;
  }
  for (const int n : {0, 256}) {
    o = StaticSceneOptions{};
    o.stable_frames = n;
    EXPECT_FALSE(o.Validate().ok()) << n;
  }
  for (const double w : {-1.0, 65.0, std::nan("")}) {
    o = StaticSceneOptions{};
    o.exclude_widths = w;
    EXPECT_FALSE(o.Validate().ok()) << w;
  }
  for (const double f : {0.0, 1.1, std::nan("")}) {
    o = StaticSceneOptions{};
    o.max_static_fraction = f;
    EXPECT_FALSE(o.Validate().ok()) << f;
  }
}

}  // namespace
}  // namespace headtrack
