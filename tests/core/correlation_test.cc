#include "core/correlation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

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

TEST(Correlation, AShiftedPatchMostlyInsideTheFrameIsComparedOnItsInsidePartAlone) {
  DepthImage row(1, 4);
  row << 1, 2, 3, 4;
  const Patch p = MakePatch(0, 0, 4, 1, {2, 4, 6, 8});
  // Shifted by (1, 0): 3 of its 4 pixels (0.75, at least kMinInsideFraction) lie inside. Image
  // (2, 3, 4) over mean 3 against stored (2, 4, 6) over mean 4: N_i = (2/3, 1, 4/3), N_j = (1/2, 1,
  // 3/2), C = (1/6 + 0 + 1/6) / 3 = 1/9. (With the outside pixel as background it would be 0.8.)
  EXPECT_NEAR(PatchCorrelationAt(row, p, 1, 0), 1.0f / 9, 1e-6);
  EXPECT_NEAR(PatchCorrelationAtScalar(row, p, 1, 0), 1.0f / 9, 1e-6);
  // Shifted by (2, 0): only half inside, so the outside counts as background. Image (3, 4, 0, 0)
  // over mean 7/4: N_i = (12/7, 16/7, 0, 0) against N_j = (2, 4, 6, 8) / 5: C = 1.4.
  EXPECT_NEAR(PatchCorrelationAt(row, p, 2, 0), 1.4f, 1e-5);
  EXPECT_NEAR(PatchCorrelationAtScalar(row, p, 2, 0), 1.4f, 1e-5);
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

TEST(Correlation, AlignPatchRefinesWithTheUnshiftedCorrelationWhenAnEarlierShiftWins) {
  // The test above moved one pixel left: now shift -1 matches exactly (C = 0) and comes before
  // shift 0 in the search, whose C (0.1515) the parabola needs: vertex 0.5 * (1/3 - 0.1515) /
  // (1/3 + 0.1515) = 0.1875 to the right of -1.
  DepthImage img = DepthImage::Zero(1, 12);
  for (int c = 2; c < 8; ++c) img(0, c) = 1.0f;
  img(0, 8) = 0.5f;
  const Patch p = MakePatch(3, 0, 6, 1, std::vector<float>(6, 1.0f));
  EXPECT_NEAR(PatchCorrelationAt(img, p, 0, 0), 1.0f / 6.6f, 1e-6);
  EXPECT_NEAR(PatchCorrelationAt(img, p, -2, 0), 1.0f / 3.0f, 1e-6);
  const Alignment a = AlignPatch(img, p, 2);
  EXPECT_EQ(a.dx, -1);
  EXPECT_NEAR(a.correlation, 0.0f, 1e-6);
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

namespace headtrack {
namespace {

// The searches as they were before evaluations could be abandoned: every shift evaluated to the
// end with PatchCorrelationAt and cached. The abandoning searches must give the same bits.
float ParabolaVertexReference(float lo, float mid, float hi) {
  const float curvature = lo - 2 * mid + hi;
  if (!(curvature > 1e-6f)) return 0.f;
  return std::clamp(0.5f * (lo - hi) / curvature, -0.5f, 0.5f);
}

double PatchSumReference(const Patch& p) {
  double s = 0;
  for (const float v : p.depth_m) s += v;
  return s;
}

Alignment AlignPatchReference(const CorrelationFrame& frame, const Patch& stored, int radius) {
  const double stored_sum = PatchSumReference(stored);
  const int side = 2 * radius + 1;
  std::vector<float> grid(side * side);
  Alignment best;
  const float unshifted = PatchCorrelationAt(frame, stored, stored_sum, 0, 0);
  best.correlation = unshifted;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const float c = (dx == 0 && dy == 0) ? unshifted : PatchCorrelationAt(frame, stored, stored_sum, dx, dy);
      grid[(dy + radius) * side + dx + radius] = c;
      if (c < best.correlation - 1e-6f) {
        best.dx = dx;
        best.dy = dy;
        best.correlation = c;
      }
    }
  }
  const int bx = best.dx + radius, by = best.dy + radius;
  if (bx > 0 && bx < side - 1) {
    best.sub_dx = ParabolaVertexReference(grid[by * side + bx - 1], grid[by * side + bx], grid[by * side + bx + 1]);
  }
  if (by > 0 && by < side - 1) {
    best.sub_dy = ParabolaVertexReference(grid[(by - 1) * side + bx], grid[by * side + bx], grid[(by + 1) * side + bx]);
  }
  return best;
}

Alignment AlignPatchCoarseToFineReference(const CorrelationFrame& frame, const Patch& stored, int radius) {
  if (radius < 2) return AlignPatchReference(frame, stored, radius);
  const double stored_sum = PatchSumReference(stored);
  const int side = 2 * radius + 1;
  std::vector<float> grid(side * side, -1.f);
  auto at = [&](int dx, int dy) {
    float& g = grid[(dy + radius) * side + dx + radius];
    if (g < 0.f) g = PatchCorrelationAt(frame, stored, stored_sum, dx, dy);
    return g;
  };
  Alignment best;
  best.correlation = at(0, 0);
  auto consider = [&](int dx, int dy) {
    if (dx < -radius || dx > radius || dy < -radius || dy > radius) return;
    const float c = at(dx, dy);
    if (c < best.correlation - 1e-6f) {
      best.dx = dx;
      best.dy = dy;
      best.correlation = c;
    }
  };
  for (int dy = -(radius / 2) * 2; dy <= radius; dy += 2) {
    for (int dx = -(radius / 2) * 2; dx <= radius; dx += 2) consider(dx, dy);
  }
  const int cx = best.dx, cy = best.dy;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) consider(cx + dx, cy + dy);
  }
  if (best.dx > -radius && best.dx < radius) {
    best.sub_dx = ParabolaVertexReference(at(best.dx - 1, best.dy), best.correlation, at(best.dx + 1, best.dy));
  }
  if (best.dy > -radius && best.dy < radius) {
    best.sub_dy = ParabolaVertexReference(at(best.dx, best.dy - 1), best.correlation, at(best.dx, best.dy + 1));
  }
  return best;
}

// A 48x40 scene of smooth blobs at different depths with noise and holes, and patches cut from a
// shifted, rescaled copy of it (so that the best shift is usually near the true one and its
// neighbours are close competitors) or from random places (so that most shifts are poor).
struct AlignmentCase {
  DepthImage image;
  Patch patch;
  int radius;
};

AlignmentCase RandomAlignmentCase(std::mt19937* rng, int trial) {
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  std::uniform_int_distribution<int> coin(0, 3);
  const int rows = 40, cols = 48;
  auto scene = [&](float ox, float oy, float noise) {
    DepthImage img = DepthImage::Zero(rows, cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const float x = c - ox, y = r - oy;
        float d = 0.f;
        if ((x - 24) * (x - 24) / 80.f + (y - 18) * (y - 18) / 120.f < 1.f) d = 1.0f + 0.002f * ((x - 24) * (x - 24) + (y - 18) * (y - 18));
        if (x < 8 && y > 20) d = 1.6f;
        if (d > 0.f) d += noise * (unit(*rng) - 0.5f);
        if (unit(*rng) < 0.03f) d = 0.f;
        img(r, c) = d;
      }
    }
    return img;
  };
  AlignmentCase k;
  k.radius = 1 + trial % 6;
  const int sx = std::uniform_int_distribution<int>(-k.radius, k.radius)(*rng);
  const int sy = std::uniform_int_distribution<int>(-k.radius, k.radius)(*rng);
  const float noise = trial % 3 == 0 ? 0.f : 0.02f * unit(*rng);
  k.image = scene(0.f, 0.f, noise);
  const DepthImage source = (trial % 4 == 3 ? 1.0f : 1.0f + 0.2f * unit(*rng)) * scene(-sx, -sy, noise);
  const int w = 4 + std::uniform_int_distribution<int>(0, 16)(*rng);
  const int h = 4 + std::uniform_int_distribution<int>(0, 16)(*rng);
  // Mostly around the blob; sometimes at the border, so that shifts leave the image.
  const int x0 = coin(*rng) == 0 ? std::uniform_int_distribution<int>(0, cols - w)(*rng)
                                 : std::clamp(24 - w / 2 + std::uniform_int_distribution<int>(-4, 4)(*rng), 0, cols - w);
  const int y0 = coin(*rng) == 0 ? std::uniform_int_distribution<int>(0, rows - h)(*rng)
                                 : std::clamp(18 - h / 2 + std::uniform_int_distribution<int>(-4, 4)(*rng), 0, rows - h);
  k.patch = CutPatch(source, Window{double(x0), double(y0), double(x0 + w), double(y0 + h)});
  return k;
}

void ExpectSameAlignment(const Alignment& got, const Alignment& want, int trial) {
  EXPECT_EQ(got.dx, want.dx) << "trial " << trial;
  EXPECT_EQ(got.dy, want.dy) << "trial " << trial;
  // Bit for bit: the weights of the interpolation use these values.
  EXPECT_EQ(std::memcmp(&got.correlation, &want.correlation, sizeof(float)), 0)
      << "trial " << trial << ": " << got.correlation << " vs " << want.correlation;
  EXPECT_EQ(std::memcmp(&got.sub_dx, &want.sub_dx, sizeof(float)), 0) << "trial " << trial;
  EXPECT_EQ(std::memcmp(&got.sub_dy, &want.sub_dy, sizeof(float)), 0) << "trial " << trial;
}

TEST(Correlation, AbandoningSearchesChooseTheSameShiftsAndValuesAsTheExhaustiveOnesOnRandomPatches) {
  std::mt19937 rng(11);
  int shifted = 0, refined = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const AlignmentCase k = RandomAlignmentCase(&rng, trial);
    const CorrelationFrame frame(k.image);
    const Alignment full = AlignPatch(frame, k.patch, k.radius);
    ExpectSameAlignment(full, AlignPatchReference(frame, k.patch, k.radius), trial);
    const Alignment coarse = AlignPatchCoarseToFine(frame, k.patch, k.radius);
    ExpectSameAlignment(coarse, AlignPatchCoarseToFineReference(frame, k.patch, k.radius), trial);
    // The image-only overloads too.
    ExpectSameAlignment(AlignPatchCoarseToFine(k.image, k.patch, k.radius), coarse, trial);
    shifted += full.dx != 0 || full.dy != 0;
    refined += full.sub_dx != 0.f && full.sub_dy != 0.f;
    if (HasFailure()) break;
  }
  // The cases exercise what they should: many non-zero shifts and sub-pixel refinements.
  EXPECT_GT(shifted, 1000);
  EXPECT_GT(refined, 500);
}

// The smallest C over the shifts a search tries first: every shift (step 1), or the coarse grid.
float SmallestOnGrid(const CorrelationFrame& frame, const Patch& stored, int radius, int step) {
  const double sum = PatchSumReference(stored);
  const int first = -(radius / step) * step;
  float best = PatchCorrelationAt(frame, stored, sum, 0, 0);
  for (int dy = first; dy <= radius; dy += step) {
    for (int dx = first; dx <= radius; dx += step) best = std::min(best, PatchCorrelationAt(frame, stored, sum, dx, dy));
  }
  return best;
}

TEST(Correlation, BoundedSearchesGiveUpBelowNoShiftAndOtherwiseMatchTheUnboundedOnesOnRandomPatches) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 2000; ++trial) {
    const AlignmentCase k = RandomAlignmentCase(&rng, trial);
    const CorrelationFrame frame(k.image);
    const float full_min = SmallestOnGrid(frame, k.patch, k.radius, 1);
    // Below radius 2 the coarse search is the full one.
    const float coarse_min = SmallestOnGrid(frame, k.patch, k.radius, k.radius < 2 ? 1 : 2);
    // No shift is below its own minimum: both give up.
    EXPECT_TRUE(AlignPatch(frame, k.patch, k.radius, full_min).gave_up) << "trial " << trial;
    EXPECT_TRUE(AlignPatchCoarseToFine(frame, k.patch, k.radius, coarse_min).gave_up) << "trial " << trial;
    // A bound above it changes nothing.
    const Alignment full = AlignPatch(frame, k.patch, k.radius);
    const Alignment full_bounded = AlignPatch(frame, k.patch, k.radius, 1.5f * full_min + 1e-3f);
    EXPECT_FALSE(full_bounded.gave_up) << "trial " << trial;
    ExpectSameAlignment(full_bounded, full, trial);
    const Alignment coarse = AlignPatchCoarseToFine(frame, k.patch, k.radius);
    const Alignment coarse_bounded =
        AlignPatchCoarseToFine(frame, k.patch, k.radius, 1.5f * coarse_min + 1e-3f);
    EXPECT_FALSE(coarse_bounded.gave_up) << "trial " << trial;
    ExpectSameAlignment(coarse_bounded, coarse, trial);
    if (HasFailure()) break;
  }
}

TEST(Correlation, SearchesGivenAPatchsStatsReturnExactlyWhatTheyReturnWithoutThem) {
  std::mt19937 rng(13);
  int changed_by_wrong_stats = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const AlignmentCase k = RandomAlignmentCase(&rng, trial);
    const CorrelationFrame frame(k.image);
    const PatchStats stats = ComputePatchStats(k.patch);
    const float bound = trial % 2 ? kNoBound : 0.2f;
    ExpectSameAlignment(AlignPatch(frame, k.patch, k.radius, bound, &stats), AlignPatch(frame, k.patch, k.radius, bound),
                        trial);
    const Alignment coarse = AlignPatchCoarseToFine(frame, k.patch, k.radius, bound);
    ExpectSameAlignment(AlignPatchCoarseToFine(frame, k.patch, k.radius, bound, &stats), coarse, trial);
    // The stats are what the search uses: a wrong sum changes the normalization.
    PatchStats wrong = stats;
    wrong.sum *= 1.5;
    const Alignment off = AlignPatchCoarseToFine(frame, k.patch, k.radius, bound, &wrong);
    changed_by_wrong_stats += off.gave_up != coarse.gave_up || off.correlation != coarse.correlation;
    if (HasFailure()) break;
  }
  EXPECT_GT(changed_by_wrong_stats, 500);
}

}  // namespace
}  // namespace headtrack

namespace headtrack {
namespace {

// When the shifted patch lies partly outside the image but kMinInsideFraction of it inside, the
// inside part alone is compared: its pixel count, and the stored values' sum over it (row-major,
// in double, as the kernel adds them). False, leaving both as they are, otherwise.
bool CroppedPart(const DepthImage& image, const Patch& stored, int dx, int dy, int* n_in, double* stored_in) {
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy, n = stored.width * stored.height;
  const int c0 = std::max(0, -x0), c1 = std::min(stored.width, cols - x0);
  const int r0 = std::max(0, -y0), r1 = std::min(stored.height, rows - y0);
  const int count = std::max(0, c1 - c0) * std::max(0, r1 - r0);
  if (!(count < n && count >= kMinInsideFraction * n)) return false;
  *n_in = count;
  *stored_in = 0;
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) *stored_in += stored.depth_m[r * stored.width + c];
  }
  return true;
}

// PatchCorrelationAt as it was, a `#pragma omp simd` reduction per row (with its rows now added in
// PatchRowOrder). Its summation order within a row is the compiler's; with GCC on x86-64 (SSE) it
// is the order the kernel spells out, so there the two must agree bit for bit.
float PatchCorrelationAtBefore(const CorrelationFrame& frame, const Patch& stored, double stored_sum, int dx, int dy) {
  const DepthImage& image = frame.image();
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0) return kNoCorrelation;
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy;
  const double sum_i = frame.SumIn(x0, y0, x0 + stored.width, y0 + stored.height);
  if (sum_i <= 0 || stored_sum <= 0) return kNoCorrelation;
  int n_in = n;
  double stored_in = stored_sum;
  const bool cropped = CroppedPart(image, stored, dx, dy, &n_in, &stored_in);
  if (cropped && stored_in <= 0) return kNoCorrelation;
  const float inv_i = static_cast<float>(n_in / sum_i), inv_j = static_cast<float>(n_in / stored_in);
  const int c0 = std::max(0, -x0), c1 = std::min(stored.width, cols - x0);
  const int r0 = std::max(0, -y0), r1 = std::min(stored.height, rows - y0);
  float total = 0.f, overlap_stored = 0.f;
  for (int k = 0; k < stored.height; ++k) {
    const int r = PatchRowOrder(stored.height, k);
    if (r < r0 || r >= r1) continue;
    const float* pi = image.data() + static_cast<Eigen::Index>(y0 + r) * cols + x0;
    const float* pj = stored.depth_m.data() + r * stored.width;
    float row_total = 0.f, row_stored = 0.f;
#pragma omp simd reduction(+ : row_total, row_stored)
    for (int c = c0; c < c1; ++c) {
      row_total += std::abs(pi[c] * inv_i - pj[c] * inv_j);
      row_stored += pj[c];
    }
    total += row_total;
    overlap_stored += row_stored;
  }
  if (cropped) return total / n_in;
  total += inv_j * std::max(0.f, static_cast<float>(stored_sum) - overlap_stored);
  return total / n;
}

// The documented order in plain scalar code: rows in PatchRowOrder; within a row, lane c % 4 for
// the whole groups of four, lane 0 for the
// rest, the row sum (((lane 0 + 0) + lane 1) + lane 2) + lane 3.
float PatchCorrelationAtInLaneOrder(const DepthImage& image, const Patch& stored, int dx, int dy) {
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  const int n = stored.width * stored.height;
  if (n <= 0) return kNoCorrelation;
  const int x0 = stored.x0 + dx, y0 = stored.y0 + dy;
  double sum_i = 0, stored_sum = 0;
  {
    const CorrelationFrame frame(image);
    sum_i = frame.SumIn(x0, y0, x0 + stored.width, y0 + stored.height);
  }
  for (const float v : stored.depth_m) stored_sum += v;
  if (sum_i <= 0 || stored_sum <= 0) return kNoCorrelation;
  int n_in = n;
  double stored_in = stored_sum;
  const bool cropped = CroppedPart(image, stored, dx, dy, &n_in, &stored_in);
  if (cropped && stored_in <= 0) return kNoCorrelation;
  const float inv_i = static_cast<float>(n_in / sum_i), inv_j = static_cast<float>(n_in / stored_in);
  const int c0 = std::max(0, -x0), c1 = std::min(stored.width, cols - x0);
  const int r0 = std::max(0, -y0), r1 = std::min(stored.height, rows - y0);
  float total = 0.f, overlap_stored = 0.f;
  for (int k = 0; k < stored.height; ++k) {
    const int r = PatchRowOrder(stored.height, k);
    if (r < r0 || r >= r1) continue;
    float lane[4] = {0, 0, 0, 0}, lane_stored[4] = {0, 0, 0, 0};
    const int count = c1 - c0, whole = count / 4 * 4;
    for (int k = 0; k < count; ++k) {
      const int c = c0 + k, l = k < whole ? k % 4 : 0;
      const float pi = image(y0 + r, x0 + c), pj = stored.depth_m[r * stored.width + c];
      const float scaled = pj * inv_j;
      lane[l] += std::abs(pi * inv_i - scaled);
      lane_stored[l] += pj;
    }
    total += (((lane[0] + 0.f) + lane[1]) + lane[2]) + lane[3];
    overlap_stored += (((lane_stored[0] + 0.f) + lane_stored[1]) + lane_stored[2]) + lane_stored[3];
  }
  if (cropped) return total / n_in;
  total += inv_j * std::max(0.f, static_cast<float>(stored_sum) - overlap_stored);
  return total / n;
}

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

TEST(Correlation, RowsAreAddedInBlocksOfFourFromTheBottomUpThenTheTopRowsBottomUp) {
  auto order = [](int height) {
    std::vector<int> rows;
    for (int k = 0; k < height; ++k) rows.push_back(PatchRowOrder(height, k));
    return rows;
  };
  EXPECT_EQ(order(10), (std::vector<int>{6, 7, 8, 9, 2, 3, 4, 5, 1, 0}));
  EXPECT_EQ(order(4), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(order(3), (std::vector<int>{2, 1, 0}));
  EXPECT_EQ(order(1), (std::vector<int>{0}));
  for (int height = 1; height <= 40; ++height) {
    std::vector<int> rows = order(height);
    std::sort(rows.begin(), rows.end());
    for (int r = 0; r < height; ++r) ASSERT_EQ(rows[r], r) << "height " << height;
  }
}

TEST(Correlation, KernelSumsInTheDocumentedLaneOrderBitForBitOnRandomPatchesAndShifts) {
  std::mt19937 rng(5);
  int inside = 0, clipped = 0, cropped = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const AlignmentCase k = RandomAlignmentCase(&rng, trial);
    Patch p = k.patch;
    // Widths 1 to 20, so every remainder and the narrow scalar path occur.
    p.width = 1 + trial % 20;
    p.depth_m.resize(p.width * p.height);
    std::uniform_real_distribution<float> depth(0.5f, 2.0f);
    for (float& v : p.depth_m) v = std::uniform_int_distribution<int>(0, 4)(rng) == 0 ? 0.f : depth(rng);
    p.x0 = std::min(p.x0, 48 - p.width);
    const CorrelationFrame frame(k.image);
    double stored_sum = 0;
    for (const float v : p.depth_m) stored_sum += v;
    const int dx = std::uniform_int_distribution<int>(-6, 6)(rng), dy = std::uniform_int_distribution<int>(-6, 6)(rng);
    const float want = PatchCorrelationAtInLaneOrder(k.image, p, dx, dy);
    // The single evaluation and the searches' prepared path (through a radius-0 search at the shift).
    EXPECT_TRUE(SameBits(PatchCorrelationAt(frame, p, stored_sum, dx, dy), want)) << "trial " << trial;
    Patch moved = p;
    moved.x0 += dx;
    moved.y0 += dy;
    const Alignment a = AlignPatch(frame, moved, 0);
    EXPECT_TRUE(SameBits(a.correlation, want)) << "trial " << trial << ": " << a.correlation << " vs " << want;
    const bool in = moved.x0 >= 0 && moved.y0 >= 0 && moved.x0 + p.width <= 48 && moved.y0 + p.height <= 40;
    (in ? inside : clipped) += 1;
    int n_in = 0;
    double stored_in = 0;
    cropped += CroppedPart(k.image, p, dx, dy, &n_in, &stored_in);
#if defined(__GNUC__) && !defined(__clang__) && defined(__SSE2__)
    EXPECT_TRUE(SameBits(PatchCorrelationAtBefore(frame, p, stored_sum, dx, dy), want)) << "trial " << trial;
#endif
    if (HasFailure()) break;
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(clipped, 100);
  EXPECT_GT(cropped, 50);  // of the clipped, those compared on their inside part
}

}  // namespace
}  // namespace headtrack
