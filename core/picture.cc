#include "core/picture.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace headtrack {
namespace {

// 3x5 glyphs, one row per 3-bit group, top row first.
struct Glyph {
  char c;
  uint8_t rows[5];
};
constexpr Glyph kGlyphs[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'-', {0, 0, 7, 0, 0}},
    {':', {0, 2, 0, 2, 0}}, {'%', {5, 1, 2, 4, 5}}, {'A', {2, 5, 7, 5, 5}}, {'B', {6, 5, 6, 5, 6}},
    {'C', {7, 4, 4, 4, 7}}, {'D', {6, 5, 5, 5, 6}}, {'E', {7, 4, 6, 4, 7}}, {'F', {7, 4, 6, 4, 4}},
    {'G', {7, 4, 5, 5, 7}}, {'H', {5, 5, 7, 5, 5}}, {'I', {7, 2, 2, 2, 7}}, {'J', {1, 1, 1, 5, 7}},
    {'K', {5, 5, 6, 5, 5}}, {'L', {4, 4, 4, 4, 7}}, {'M', {5, 7, 7, 5, 5}}, {'N', {6, 5, 5, 5, 5}},
    {'O', {7, 5, 5, 5, 7}}, {'P', {7, 5, 7, 4, 4}}, {'Q', {7, 5, 5, 7, 1}}, {'R', {7, 5, 6, 5, 5}},
    {'S', {7, 4, 7, 1, 7}}, {'T', {7, 2, 2, 2, 2}}, {'U', {5, 5, 5, 5, 7}}, {'V', {5, 5, 5, 5, 2}},
    {'W', {5, 5, 7, 7, 5}}, {'X', {5, 5, 2, 5, 5}}, {'Y', {5, 5, 2, 2, 2}}, {'Z', {7, 1, 2, 4, 7}},
};

const Glyph* FindGlyph(char c) {
  c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const Glyph& g : kGlyphs) {
    if (g.c == c) return &g;
  }
  return nullptr;
}

Rgb Ramp(float t) {
  // Dark purple -> magenta -> orange -> pale yellow, a perceptually ordered ramp.
  static const float kStops[5][3] = {{250, 240, 120}, {250, 150, 40}, {210, 60, 90}, {110, 30, 120}, {30, 15, 50}};
  t = std::clamp(t, 0.f, 1.f) * 4.f;
  const int i = std::min(3, static_cast<int>(t));
  const float f = t - i;
  Rgb c;
  c.r = static_cast<uint8_t>(kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0]));
  c.g = static_cast<uint8_t>(kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1]));
  c.b = static_cast<uint8_t>(kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2]));
  return c;
}

}  // namespace

RgbImage DepthToRgb(const DepthImage& depth_m, int scale, float near_m, float far_m) {
  scale = std::max(1, scale);
  const int w = static_cast<int>(depth_m.cols()), h = static_cast<int>(depth_m.rows());
  RgbImage out(w * scale, h * scale);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const float d = depth_m(r, c);
      const Rgb col = (d > 0.f && std::isfinite(d)) ? Ramp((d - near_m) / (far_m - near_m)) : Rgb{40, 44, 56};
      for (int y = 0; y < scale; ++y) {
        for (int x = 0; x < scale; ++x) out.Set(c * scale + x, r * scale + y, col.r, col.g, col.b);
      }
    }
  }
  return out;
}

void DrawWindow(RgbImage* image, const Window& w, int scale, Rgb color, int thickness) {
  if (w.empty()) return;
  const int x0 = static_cast<int>(std::lround(w.x0 * scale)), y0 = static_cast<int>(std::lround(w.y0 * scale));
  const int x1 = static_cast<int>(std::lround(w.x1 * scale)) - 1, y1 = static_cast<int>(std::lround(w.y1 * scale)) - 1;
  for (int t = 0; t < thickness; ++t) {
    for (int x = x0; x <= x1; ++x) {
      image->Set(x, y0 + t, color.r, color.g, color.b);
      image->Set(x, y1 - t, color.r, color.g, color.b);
    }
    for (int y = y0; y <= y1; ++y) {
      image->Set(x0 + t, y, color.r, color.g, color.b);
      image->Set(x1 - t, y, color.r, color.g, color.b);
    }
  }
}

void DrawText(RgbImage* image, int x, int y, const std::string& text, Rgb color, int size) {
  for (char ch : text) {
    if (const Glyph* g = FindGlyph(ch)) {
      for (int row = 0; row < 5; ++row) {
        for (int col = 0; col < 3; ++col) {
          if (!(g->rows[row] & (4 >> col))) continue;
          for (int dy = 0; dy < size; ++dy) {
            for (int dx = 0; dx < size; ++dx) image->Set(x + col * size + dx, y + row * size + dy, color.r, color.g, color.b);
          }
        }
      }
    }
    x += 4 * size;
  }
}

RgbImage Grid(const std::vector<RgbImage>& tiles, int columns, int gap, Rgb background) {
  if (tiles.empty()) return RgbImage(1, 1);
  columns = std::max(1, std::min<int>(columns, static_cast<int>(tiles.size())));
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  const int tw = tiles[0].width, th = tiles[0].height;
  RgbImage out(columns * (tw + gap) + gap, rows * (th + gap) + gap);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) out.Set(x, y, background.r, background.g, background.b);
  }
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int ox = gap + static_cast<int>(i % columns) * (tw + gap), oy = gap + static_cast<int>(i / columns) * (th + gap);
    const RgbImage& t = tiles[i];
    for (int y = 0; y < std::min(th, t.height); ++y) {
      for (int x = 0; x < std::min(tw, t.width); ++x) {
        const uint8_t* p = &t.rgb[(static_cast<size_t>(y) * t.width + x) * 3];
        out.Set(ox + x, oy + y, p[0], p[1], p[2]);
      }
    }
  }
  return out;
}

}  // namespace headtrack
