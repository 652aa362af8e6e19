// Stage 4: correlation C of normalized window patches (algorithm.md section 4).
// Thread safety: plain values and free functions; safe from any thread.
// Units: depths in metres; C is a mean absolute difference of normalized depths (unitless).
#ifndef HEADTRACK_CORE_CORRELATION_H_
#define HEADTRACK_CORE_CORRELATION_H_

#include <limits>
#include <vector>

#include "core/types.h"

namespace headtrack {

// The pixels of an image inside a window, on integer pixel bounds.
struct Patch {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  std::vector<float> depth_m;  // row-major, width*height; 0 is background
};

// Integer pixel bounds of `w` inside an image of cols x rows: [floor(x0), ceil(x1)) clipped.
void WindowPixelBounds(const Window& w, int cols, int rows, int* x0, int* y0, int* x1, int* y1);

// Cuts the patch of `image` covered by `w`.
Patch CutPatch(const DepthImage& image, const Window& w);

// C_ij = (1 / W_j) * sum over the patch of |N_i - N_j|, where N = I / mean(I over the patch) and
// the mean counts every pixel of the window, background included (choice: the mean division makes
// windows of different sizes comparable). Returns kNoCorrelation when either patch has no
// foreground, or the patch is empty.
inline constexpr float kNoCorrelation = 2.0f;
float PatchCorrelation(const DepthImage& image, const Patch& stored);

// A frame prepared for many correlations against it: the image and its summed-area table, so
// each shifted window's normalizer costs O(1). Holds a pointer to the image, which must outlive it.
class CorrelationFrame {
 public:
  CorrelationFrame() = default;
  explicit CorrelationFrame(const DepthImage& image) { Reset(image); }
  // Re-targets to `image`, reusing the table's memory.
  void Reset(const DepthImage& image);
  // Frees the table and forgets the image (until the next Reset()).
  void Release() {
    std::vector<double>().swap(table_);
    image_ = nullptr;
    cols_ = rows_ = 0;
  }
  // Sum of the image over [x0, x1) x [y0, y1), clipped to the frame.
  double SumIn(int x0, int y0, int x1, int y1) const;
  const DepthImage& image() const { return *image_; }

 private:
  const DepthImage* image_ = nullptr;
  int cols_ = 0, rows_ = 0;
  std::vector<double> table_;  // (rows+1) x (cols+1)
};

// The same with the stored patch shifted by (dx, dy) pixels over `image`. When part of the shifted
// patch lies outside the frame but at least kMinInsideFraction of its pixels lie inside, C compares
// the inside part alone, each side divided by its own mean there (the sums and W_j over those
// pixels only): a head that the picture's border cuts more than the stored one was cut is compared
// on what the picture shows of it. With less inside, image pixels outside the frame count as
// background. (Choice: on the paper experiment, seeds 1 to 7, against background everywhere
// outside, success at IoU >= 0.7 went from 82.2 to 82.4 % seen and 87.2 to 87.6 % unseen, and the
// unseen frames whose head the border cuts from 37.2 to 43.5 %; the seen no-head windows from 1.9
// to 2.0 %. Seeds 8 to 12: seen 81.9 -> 82.3 %, unseen 79.3 % both. Fractions of 0.5, 0.6 and 0.8
// gave 86.9, 87.4 and 87.4 % unseen, with 2.7, 2.2 and 1.9 % no-head windows.)
inline constexpr double kMinInsideFraction = 0.7;
float PatchCorrelationAt(const DepthImage& image, const Patch& stored, int dx, int dy);
// The order in which the correlations below add up a patch of `height` rows: the k-th row added
// (0 <= k < height). Blocks of four rows from the bottom up, each block's rows top down, then the
// height % 4 rows left at the top, bottom up. The bottom rows (chin, neck, shoulders) differ most
// between shifts, so a search abandons a shift that cannot win after fewer rows this way: 63 %
// of the 4-row blocks instead of 79 % on a held-out movie.
int PatchRowOrder(int height, int k);

// The same on a prepared frame; `stored_sum` is the sum of stored.depth_m. Its row sums are
// vectorized in one fixed order (four lanes, spelled out in correlation.cc) and its rows added in
// PatchRowOrder, so they may differ from the scalar loop in the last bits but are the same on
// every compiler, and the searches below give exactly the values this returns.
float PatchCorrelationAt(const CorrelationFrame& frame, const Patch& stored, double stored_sum, int dx, int dy);
// The plain scalar loop the vectorized one must agree with (up to float summation order); tests
// compare the two.
float PatchCorrelationAtScalar(const DepthImage& image, const Patch& stored, int dx, int dy);

// The shift within [-radius, radius]^2 with the smallest C (ties prefer the smaller shift).
struct Alignment {
  int dx = 0, dy = 0;
  float correlation = kNoCorrelation;
  // Sub-pixel refinement of the shift: a parabola through C at the best shift and its two
  // neighbours along each axis (0 at the search border or on a flat minimum); |sub| <= 0.5.
  float sub_dx = 0, sub_dy = 0;
  // Only with a finite `give_up_at`: no shift searched correlated below it, so the search stopped
  // (the other fields then hold their defaults).
  bool gave_up = false;
};
inline constexpr float kNoBound = std::numeric_limits<float>::infinity();
// The statistics of a stored patch that the searches below need and that depend on the patch
// alone: its sum, and the term its pixels add beyond the float row sums when the shifted patch
// lies wholly inside the image. A model keeps them per representative, so that no frame's search
// recomputes them; a search given them returns exactly what it returns without them.
struct PatchStats {
  double sum = 0;
  float inside_tail = 0;
};
PatchStats ComputePatchStats(const Patch& stored);

Alignment AlignPatch(const DepthImage& image, const Patch& stored, int radius);
// `give_up_at`: shifts are searched for a C below this only; when none has one, the result has
// gave_up set. Otherwise the result is the one without a bound, except that a shift whose C is
// within 1e-6 of the one it replaces may be ranked differently (both ignore smaller gains).
// `stats` (may be null: then they are computed): ComputePatchStats(stored).
Alignment AlignPatch(const CorrelationFrame& frame, const Patch& stored, int radius, float give_up_at = kNoBound,
                     const PatchStats* stats = nullptr);

// A faster search for the same: shifts on a grid of step 2 first, then the 8 neighbours of the
// best one. About 2.5x fewer evaluations at radius 4; it can miss a minimum narrower than 2 px.
// Both searches stop evaluating a shift once it can no longer beat the best one; what they return
// is what evaluating every shift to the end would give, bit for bit. With a finite `give_up_at`,
// this one gives up when no shift of the coarse grid correlates below it, without trying the fine
// step.
Alignment AlignPatchCoarseToFine(const DepthImage& image, const Patch& stored, int radius);
Alignment AlignPatchCoarseToFine(const CorrelationFrame& frame, const Patch& stored, int radius,
                                 float give_up_at = kNoBound, const PatchStats* stats = nullptr);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_CORRELATION_H_
