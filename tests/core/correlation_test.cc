#include "core/correlation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace headtrack {
namespace {

Patch MakePatch(int x0, int y0, int w, int h, std::vector<float> depth) {
  Patch p;
  p.x0 = x0;
  p.y0 = y0;
  p.width = w;
  p.height = h;
  p.depth_m = std::move(depth);
  return p;
}

// A 12x12 image with a smooth, left-right and up-down symmetric bump centred on (5, 5).
DepthImage Bump(int cx, int cy) {
  DepthImage img = DepthImage::Zero(12, 12);
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c) {
      const int d2 = (r - cy) * (r - cy) + (c - cx) * (c - cx);
      if (d2 <= 9) img(r, c) = 1.0f + 0.02f * d2;
    }
  }
  return img;
}

TEST(Correlation, WindowPixelBoundsRoundOutwardAndClip) {
  int x0, y0, x1, y1;
  WindowPixelBounds(Window{1.5, 2.2, 4.1, 5.0}, 10, 10, &x0, &y0, &x1, &y1);
  EXPECT_EQ(x0, 1);
  EXPECT_EQ(y0, 2);
  EXPECT_EQ(x1, 5);
  EXPECT_EQ(y1, 5);
  WindowPixelBounds(Window{-2, -1, 12, 3}, 10, 8, &x0, &y0, &x1, &y1);
  EXPECT_EQ(x0, 0);
  EXPECT_EQ(y0, 0);
  EXPECT_EQ(x1, 10);
  EXPECT_EQ(y1, 3);
}

TEST(Correlation, CutPatchCopiesThePixelsUnderTheWindow) {
  DepthImage img(3, 4);
  img << 1, 2, 3, 4,  //
      5, 6, 7, 8,     //
      9, 10, 11, 12;
  const Patch p = CutPatch(img, Window{1.2, 0.5, 3.0, 2.0});
  EXPECT_EQ(p.x0, 1);
  EXPECT_EQ(p.y0, 0);
  EXPECT_EQ(p.width, 2);
  EXPECT_EQ(p.height, 2);
  EXPECT_EQ(p.depth_m, (std::vector<float>{2, 3, 6, 7}));
}

TEST(Correlation, IsZeroForIdenticalPatches) {
  const DepthImage img = Bump(5, 5);
  const Patch p = CutPatch(img, Window{2, 2, 9, 9});
  EXPECT_FLOAT_EQ(PatchCorrelation(img, p), 0.0f);
  EXPECT_FLOAT_EQ(PatchCorrelationAt(img, p, 0, 0), 0.0f);
}

TEST(Correlation, IsZeroForPatchesThatDifferOnlyInScale) {
  // N = I / mean(I) removes a common depth factor.
  const DepthImage img = Bump(5, 5);
  const Patch p = CutPatch(img, Window{2, 2, 9, 9});
  const DepthImage twice = 2.0f * img;
  EXPECT_NEAR(PatchCorrelation(twice, p), 0.0f, 1e-6);
}

TEST(Correlation, MatchesAHandComputedTwoByTwoCase) {
  DepthImage img(2, 2);
  img << 1, 2,  //
      3, 0;
  // Test mean over the window, background included: 6 / 4 = 1.5, so N_i = (2/3, 4/3, 2, 0).
  // Stored (2, 2, 2, 2): N_j = 1. C = (1/3 + 1/3 + 1 + 1) / 4 = 2/3.
  EXPECT_NEAR(PatchCorrelation(img, MakePatch(0, 0, 2, 2, {2, 2, 2, 2})), 2.0f / 3.0f, 1e-6);
  // Stored (1, 1, 2, 0): mean 1, N_j = (1, 1, 2, 0). C = (1/3 + 1/3 + 0 + 0) / 4 = 1/6.
  EXPECT_NEAR(PatchCorrelation(img, MakePatch(0, 0, 2, 2, {1, 1, 2, 0})), 1.0f / 6.0f, 1e-6);
}

TEST(Correlation, ReportsNoCorrelationWithoutForegroundOrOutsideTheImage) {
  const DepthImage img = DepthImage::Zero(4, 4);
  EXPECT_EQ(PatchCorrelation(img, MakePatch(0, 0, 2, 2, {1, 1, 1, 1})), kNoCorrelation);
  const DepthImage full = DepthImage::Constant(4, 4, 1.0f);
  EXPECT_EQ(PatchCorrelation(full, MakePatch(0, 0, 2, 2, {0, 0, 0, 0})), kNoCorrelation);
  EXPECT_EQ(PatchCorrelation(full, MakePatch(3, 3, 2, 2, {1, 1, 1, 1})), kNoCorrelation);
  EXPECT_EQ(PatchCorrelation(full, MakePatch(0, 0, 0, 0, {})), kNoCorrelation);
}

TEST(Correlation, ShiftedPatchCountsPixelsOutsideTheFrameAsBackground) {
  const DepthImage full = DepthImage::Constant(4, 4, 1.0f);
  const Patch p = MakePatch(2, 2, 2, 2, {1, 1, 1, 1});
  EXPECT_FLOAT_EQ(PatchCorrelationAt(full, p, 0, 0), 0.0f);
  // Shifted by (1, 0): the right column falls outside. Test pixels (1, 0, 1, 0), mean 0.5,
  // N_i = (2, 0, 2, 0) against N_j = 1: C = (1 + 1 + 1 + 1) / 4 = 1.
  EXPECT_FLOAT_EQ(PatchCorrelationAt(full, p, 1, 0), 1.0f);
}

TEST(Correlation, AlignPatchFindsAKnownShift) {
  const Patch p = CutPatch(Bump(5, 5), Window{1, 1, 10, 10});
  const DepthImage moved = Bump(7, 4);  // the bump moved by (+2, -1)
  const Alignment a = AlignPatch(moved, p, 3);
  EXPECT_EQ(a.dx, 2);
  EXPECT_EQ(a.dy, -1);
  EXPECT_NEAR(a.correlation, 0.0f, 1e-6);
  // The bump is symmetric, so the parabola through the neighbours peaks at the integer shift.
  EXPECT_NEAR(a.sub_dx, 0.0f, 1e-3);
  EXPECT_NEAR(a.sub_dy, 0.0f, 1e-3);
  EXPECT_GT(PatchCorrelationAt(moved, p, 0, 0), 0.1f);
}

TEST(Correlation, AlignPatchStopsAtTheSearchRadius) {
  const Patch p = CutPatch(Bump(5, 5), Window{1, 1, 10, 10});
  const Alignment a = AlignPatch(Bump(8, 5), p, 1);  // true shift +3, radius 1
  EXPECT_EQ(a.dx, 1);
  EXPECT_EQ(a.dy, 0);
  EXPECT_GT(a.correlation, 0.0f);
  EXPECT_EQ(a.sub_dx, 0.0f);  // at the search border: no refinement
}

TEST(Correlation, AlignPatchPrefersNoShiftOnATie) {
  const DepthImage flat = DepthImage::Constant(20, 20, 1.0f);
  const Patch p = MakePatch(8, 8, 3, 3, std::vector<float>(9, 1.0f));
  const Alignment a = AlignPatch(flat, p, 2);
  EXPECT_EQ(a.dx, 0);
  EXPECT_EQ(a.dy, 0);
  EXPECT_FLOAT_EQ(a.correlation, 0.0f);
  EXPECT_EQ(a.sub_dx, 0.0f);  // flat minimum
  EXPECT_EQ(a.sub_dy, 0.0f);
}

TEST(Correlation, AlignPatchRefinesTowardTheLowerNeighbour) {
  // A 6-pixel flat patch over a test row whose head extends half a pixel further right.
  // C at shifts -1, 0, +1: 1/3, 0, 1/6.6 = 0.1515; the parabola's vertex is at
  // 0.5 * (1/3 - 0.1515) / (1/3 + 0.1515) = 0.1875.
  DepthImage img = DepthImage::Zero(1, 12);
  for (int c = 3; c < 9; ++c) img(0, c) = 1.0f;
  img(0, 9) = 0.5f;
  const Patch p = MakePatch(3, 0, 6, 1, std::vector<float>(6, 1.0f));
  EXPECT_NEAR(PatchCorrelationAt(img, p, -1, 0), 1.0f / 3.0f, 1e-6);
  EXPECT_NEAR(PatchCorrelationAt(img, p, 1, 0), 1.0f / 6.6f, 1e-6);
  const Alignment a = AlignPatch(img, p, 2);
  EXPECT_EQ(a.dx, 0);
  EXPECT_NEAR(a.sub_dx, 0.5f * (1.0f / 3.0f - 1.0f / 6.6f) / (1.0f / 3.0f + 1.0f / 6.6f), 1e-5);
}

TEST(Correlation, CoarseToFineAlignmentFindsTheSameKnownShifts) {
  const Patch p = CutPatch(Bump(5, 5), Window{1, 1, 10, 10});
  const Alignment a = AlignPatchCoarseToFine(Bump(7, 4), p, 3);  // (+2, -1)
  EXPECT_EQ(a.dx, 2);
  EXPECT_EQ(a.dy, -1);
  EXPECT_NEAR(a.correlation, 0.0f, 1e-6);
  const Patch q = CutPatch(Bump(4, 4), Window{0, 0, 9, 9});
  const Alignment b = AlignPatchCoarseToFine(Bump(7, 7), q, 4);  // (+3, +3): an odd shift off the coarse grid
  EXPECT_EQ(b.dx, 3);
  EXPECT_EQ(b.dy, 3);
  EXPECT_NEAR(b.correlation, 0.0f, 1e-6);
  EXPECT_NEAR(b.sub_dx, 0.0f, 1e-3);
  const Alignment full = AlignPatch(Bump(7, 7), q, 4);
  EXPECT_EQ(full.dx, b.dx);
  EXPECT_EQ(full.dy, b.dy);
}

}  // namespace
}  // namespace headtrack

namespace headtrack {
namespace {

TEST(Correlation, VectorizedPathAgreesWithTheScalarLoopOnRandomPatchesAndShifts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.5f, 2.0f);
  std::uniform_int_distribution<int> coin(0, 3);
  DepthImage img(40, 48);
  for (Eigen::Index i = 0; i < img.size(); ++i) img.data()[i] = coin(rng) == 0 ? 0.f : depth(rng);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Patch p;
    p.width = 1 + coin(rng) * 5 + trial % 7;
    p.height = 1 + coin(rng) * 4 + trial % 5;
    p.x0 = std::uniform_int_distribution<int>(0, 48 - p.width)(rng);
    p.y0 = std::uniform_int_distribution<int>(0, 40 - p.height)(rng);
    p.depth_m.resize(p.width * p.height);
    for (float& v : p.depth_m) v = coin(rng) == 0 ? 0.f : depth(rng);
    const int dx = std::uniform_int_distribution<int>(-6, 6)(rng), dy = std::uniform_int_distribution<int>(-6, 6)(rng);
    const float fast = PatchCorrelationAt(img, p, dx, dy);
    const float slow = PatchCorrelationAtScalar(img, p, dx, dy);
    if (slow == kNoCorrelation) {
      EXPECT_EQ(fast, kNoCorrelation);
      continue;
    }
    EXPECT_NEAR(fast, slow, 1e-4f * std::max(1.f, slow)) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 150);
}

}  // namespace
}  // namespace headtrack
