// Pictures for people: depth images as colours, windows drawn on them, grids of frames, and a tiny
// built-in font for captions.
// Thread safety: free functions on values; safe from any thread.
#ifndef HEADTRACK_CORE_PICTURE_H_
#define HEADTRACK_CORE_PICTURE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/png_io.h"
#include "core/types.h"

namespace headtrack {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// Renders depth at `scale` pixels per depth pixel: invalid pixels dark blue-grey, valid ones by a
// perceptual ramp from near (bright yellow) to far (dark purple) over [near_m, far_m].
RgbImage DepthToRgb(const DepthImage& depth_m, int scale, float near_m = 0.4f, float far_m = 3.0f);

// Draws the outline of `w` (in depth pixels, scaled by `scale`) with the given thickness.
void DrawWindow(RgbImage* image, const Window& w, int scale, Rgb color, int thickness);

// Writes `text` (digits, letters, space, '.', '-', ':', '%') in a 3x5 pixel font scaled by `size`.
void DrawText(RgbImage* image, int x, int y, const std::string& text, Rgb color, int size = 1);

// Tiles equally sized tiles into a grid with `columns` columns and a `gap` pixel border.
RgbImage Grid(const std::vector<RgbImage>& tiles, int columns, int gap = 2, Rgb background = {24, 24, 24});

}  // namespace headtrack

#endif  // HEADTRACK_CORE_PICTURE_H_
