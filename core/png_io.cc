#include "core/png_io.h"

#include <png.h>

#include <csetjmp>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "core/file_util.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

// Larger pictures are refused before any allocation, so a corrupt header cannot exhaust memory.
constexpr png_uint_32 kMaxSidePx = 32768;
constexpr uint64_t kMaxPixels = uint64_t{1} << 27;

// libpng reports errors by calling our error function, which must not return: it records the message
// and longjmps back to the setjmp in the function that made the libpng call. Every function that calls
// setjmp below keeps only trivially destructible locals, so the jump skips no destructor.
struct PngState {
  // Reading: the encoded bytes and the read position.
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  // Writing: where encoded bytes go.
  std::string* out = nullptr;
  char error[200] = {0};
};

PngState* StateOf(png_structp png) {
  // Both the error pointer and the io pointer are the PngState.
  return static_cast<PngState*>(png_get_error_ptr(png));
}

[[noreturn]] void OnPngError(png_structp png, png_const_charp message) {
  PngState* state = StateOf(png);
  std::snprintf(state->error, sizeof(state->error), "%s", message != nullptr ? message : "libpng error");
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

void ReadFromMemory(png_structp png, png_bytep dst, size_t length) {
  PngState* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (length > state->size - state->pos) png_error(png, "file is truncated");
  std::memcpy(dst, state->data + state->pos, length);
  state->pos += length;
}

void WriteToString(png_structp png, png_bytep src, size_t length) {
  PngState* state = static_cast<PngState*>(png_get_io_ptr(png));
  state->out->append(reinterpret_cast<const char*>(src), length);
}

void FlushNothing(png_structp) {}

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, interlace = 0;
};

// Each returns false after a libpng error (message in the PngState).
bool ReadHeader(png_structp png, png_infop info, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  png_get_IHDR(png, info, &header->width, &header->height, &header->bit_depth, &header->color_type,
               &header->interlace, nullptr, nullptr);
  // Interlaced files are de-interlaced by png_read_image.
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool ReadRowsAndEnd(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

bool WriteImage(png_structp png, png_infop info, png_uint_32 width, png_uint_32 height, int bit_depth,
                int color_type, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

std::string ColorTypeName(int color_type) {
  switch (color_type) {
    case PNG_COLOR_TYPE_GRAY: return "grayscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grayscale+alpha";
    case PNG_COLOR_TYPE_RGB: return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "RGBA";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
    default: return absl::StrCat("colour type ", color_type);
  }
}

// Encodes `height` rows of already laid-out bytes (big-endian samples for 16-bit).
absl::StatusOr<std::string> Encode(int width, int height, int bit_depth, int color_type,
                                   const uint8_t* bytes, size_t row_bytes) {
  PngState state;
  std::string out;
  state.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return absl::InternalError("png_create_write_struct failed");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return absl::InternalError("png_create_info_struct failed");
  }
  png_set_write_fn(png, &state, WriteToString, FlushNothing);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) {
    rows[static_cast<size_t>(y)] = const_cast<png_bytep>(bytes + static_cast<size_t>(y) * row_bytes);
  }
  const bool ok = WriteImage(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                             bit_depth, color_type, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) return absl::InternalError(absl::StrCat("PNG encoding failed: ", state.error));
  return out;
}

absl::Status CheckEncodableSize(int width, int height) {
  if (width <= 0 || height <= 0 || static_cast<png_uint_32>(width) > kMaxSidePx ||
      static_cast<png_uint_32>(height) > kMaxSidePx) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot encode a ", width, "x", height, " PNG: each side must be in 1..", kMaxSidePx));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<DepthImage16> DecodePng16(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": not a PNG file (bad signature)"));
  }
  PngState state;
  state.data = reinterpret_cast<const uint8_t*>(bytes.data());
  state.size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return absl::InternalError("png_create_read_struct failed");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return absl::InternalError("png_create_info_struct failed");
  }
  png_set_read_fn(png, &state, ReadFromMemory);
  png_set_user_limits(png, kMaxSidePx, kMaxSidePx);

  PngHeader header;
  if (!ReadHeader(png, info, &header)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return absl::InvalidArgumentError(absl::StrCat(name, ": malformed PNG: ", state.error));
  }
  if (header.bit_depth != 16 || header.color_type != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    return absl::InvalidArgumentError(absl::StrCat(name, ": expected a 16-bit grayscale PNG, got ",
                                                   header.bit_depth, "-bit ", ColorTypeName(header.color_type)));
  }
  if (uint64_t{header.width} * header.height > kMaxPixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": PNG of ", header.width, "x", header.height, " pixels is too large"));
  }

  DepthImage16 image(static_cast<Eigen::Index>(header.height), static_cast<Eigen::Index>(header.width));
  // Rows are read straight into the image as big-endian byte pairs, then put into host order.
  std::vector<png_bytep> rows(header.height);
  for (png_uint_32 y = 0; y < header.height; ++y) {
    rows[y] = reinterpret_cast<png_bytep>(image.data() + static_cast<size_t>(y) * header.width);
  }
  const bool ok = ReadRowsAndEnd(png, info, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) return absl::InvalidArgumentError(absl::StrCat(name, ": malformed PNG: ", state.error));
  uint16_t* values = image.data();
  const size_t count = static_cast<size_t>(image.size());
  for (size_t i = 0; i < count; ++i) {
    uint8_t b[2];
    std::memcpy(b, &values[i], 2);
    values[i] = static_cast<uint16_t>((b[0] << 8) | b[1]);
  }
  return image;
}

absl::StatusOr<std::string> EncodePng16(const DepthImage16& image) {
  const int width = static_cast<int>(image.cols());
  const int height = static_cast<int>(image.rows());
  HT_RETURN_IF_ERROR(CheckEncodableSize(width, height));
  // PNG stores 16-bit samples big-endian.
  std::vector<uint8_t> bytes(static_cast<size_t>(image.size()) * 2);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const uint16_t v = image(y, x);
      const size_t i = (static_cast<size_t>(y) * width + x) * 2;
      bytes[i] = static_cast<uint8_t>(v >> 8);
      bytes[i + 1] = static_cast<uint8_t>(v & 0xff);
    }
  }
  return Encode(width, height, 16, PNG_COLOR_TYPE_GRAY, bytes.data(), static_cast<size_t>(width) * 2);
}

absl::StatusOr<std::string> EncodePngRgb(const RgbImage& image) {
  HT_RETURN_IF_ERROR(CheckEncodableSize(image.width, image.height));
  if (image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    return absl::InvalidArgumentError(absl::StrCat("RGB picture of ", image.width, "x", image.height, " holds ",
                                                   image.rgb.size(), " bytes instead of width*height*3"));
  }
  return Encode(image.width, image.height, 8, PNG_COLOR_TYPE_RGB, image.rgb.data(),
                static_cast<size_t>(image.width) * 3);
}

absl::StatusOr<DepthImage16> ReadPng16(const std::string& path) {
  HT_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(path));
  return DecodePng16(bytes, path);
}

absl::Status WritePng16(const std::string& path, const DepthImage16& image) {
  absl::StatusOr<std::string> bytes = EncodePng16(image);
  if (!bytes.ok()) return absl::Status(bytes.status().code(), absl::StrCat(path, ": ", bytes.status().message()));
  return WriteFileAtomically(path, *bytes);
}

absl::Status WritePngRgb(const std::string& path, const RgbImage& image) {
  absl::StatusOr<std::string> bytes = EncodePngRgb(image);
  if (!bytes.ok()) return absl::Status(bytes.status().code(), absl::StrCat(path, ": ", bytes.status().message()));
  return WriteFileAtomically(path, *bytes);
}

}  // namespace headtrack
