// Stage 4: correlation C of normalized window patches (algorithm.md section 4).
// Thread safety: plain values and free functions; safe from any thread.
// Units: depths in metres; C is a mean absolute difference of normalized depths (unitless).
#ifndef HEADTRACK_CORE_CORRELATION_H_
#define HEADTRACK_CORE_CORRELATION_H_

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

}  // namespace headtrack

#endif  // HEADTRACK_CORE_CORRELATION_H_
