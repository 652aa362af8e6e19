// PNG encoding and decoding through libpng: 16-bit gray depth frames, 8-bit RGB pictures.
// Thread safety: free functions, no shared state; safe from any thread.
// Errors: InvalidArgument for a malformed or unexpected PNG (truncated, wrong bit depth or colour
// type), NotFound for a missing file; messages name the file.
#ifndef HEADTRACK_CORE_PNG_IO_H_
#define HEADTRACK_CORE_PNG_IO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

// An 8-bit RGB picture, row-major, 3 bytes per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // size width*height*3

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  void Set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    p[0] = r; p[1] = g; p[2] = b;
  }
};

// In-memory codecs. `name` labels errors (a path, or "frame 12").
absl::StatusOr<DepthImage16> DecodePng16(const std::string& bytes, const std::string& name);
absl::StatusOr<std::string> EncodePng16(const DepthImage16& image);
absl::StatusOr<std::string> EncodePngRgb(const RgbImage& image);

// File helpers.
absl::StatusOr<DepthImage16> ReadPng16(const std::string& path);
absl::Status WritePng16(const std::string& path, const DepthImage16& image);
absl::Status WritePngRgb(const std::string& path, const RgbImage& image);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_PNG_IO_H_
