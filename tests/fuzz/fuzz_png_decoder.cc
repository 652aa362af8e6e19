// Fuzz target: the 16-bit grayscale PNG decoder (core/png_io.h DecodePng16), which reads every depth
// frame of a sequence directory and every PNG16 frame a client streams.
// Property: any bytes are either rejected with InvalidArgument or decode to an image that re-encodes
// (EncodePng16) and decodes back to the same pixels.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/png_io.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using headtrack::DepthImage16;
  const std::string bytes = headtrack::fuzz::AsString(data, size);
  const absl::StatusOr<DepthImage16> image = headtrack::DecodePng16(bytes, "input");
  if (!image.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(image.status()), image.status().ToString());
    return 0;
  }
  HT_FUZZ_CHECK(image->rows() >= 1 && image->cols() >= 1, "decoded an empty image");
  const absl::StatusOr<std::string> encoded = headtrack::EncodePng16(*image);
  HT_FUZZ_CHECK(encoded.ok(), encoded.status().ToString());
  const absl::StatusOr<DepthImage16> again = headtrack::DecodePng16(*encoded, "re-encoded");
  HT_FUZZ_CHECK(again.ok(), again.status().ToString());
  HT_FUZZ_CHECK(*again == *image, "re-encoding changed the pixels");
  return 0;
}
