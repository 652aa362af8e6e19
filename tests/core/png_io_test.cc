#include "core/png_io.h"

#include <string>

#include "gtest/gtest.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::BuildPng;
using io_test::ScopedTempDir;
using io_test::StatusIs;

DepthImage16 TestImage() {
  DepthImage16 image(5, 7);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 7; ++x) image(y, x) = static_cast<uint16_t>(y * 9001 + x * 257);
  }
  image(0, 0) = 0;
  image(4, 6) = 65535;
  image(2, 3) = 1;
  return image;
}

TEST(Png16, RoundTripsANonSquareImageIncludingExtremeValues) {
  const DepthImage16 image = TestImage();
  absl::StatusOr<std::string> bytes = EncodePng16(image);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  absl::StatusOr<DepthImage16> back = DecodePng16(*bytes, "mem");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->rows(), 5);
  ASSERT_EQ(back->cols(), 7);
  EXPECT_EQ(*back, image);
}

TEST(Png16, StoresSamplesBigEndianInTheFile) {
  DepthImage16 image(1, 1);
  image(0, 0) = 0x1234;
  absl::StatusOr<std::string> bytes = EncodePng16(image);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  // One row: a filter byte, then the sample. For a single pixel every filter leaves it unchanged.
  const std::string data = io_test::InflatePngData(*bytes);
  ASSERT_EQ(data.size(), 3u);
  EXPECT_EQ(static_cast<uint8_t>(data[1]), 0x12);
  EXPECT_EQ(static_cast<uint8_t>(data[2]), 0x34);
}

TEST(Png16, DecodesAHandBuiltBigEndianFile) {
  const std::string scanlines("\x01\x02\xff\xfe\x00\x07\x80\x00", 8);  // 2x2
  absl::StatusOr<DepthImage16> image = DecodePng16(BuildPng(2, 2, 16, 0, scanlines), "hand.png");
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_EQ((*image)(0, 0), 0x0102);
  EXPECT_EQ((*image)(0, 1), 0xfffe);
  EXPECT_EQ((*image)(1, 0), 0x0007);
  EXPECT_EQ((*image)(1, 1), 0x8000);
}

TEST(Png16, RejectsEveryTruncationOfAValidFile) {
  absl::StatusOr<std::string> bytes = EncodePng16(TestImage());
  ASSERT_TRUE(bytes.ok());
  for (size_t n = 0; n < bytes->size(); ++n) {
    absl::StatusOr<DepthImage16> image = DecodePng16(bytes->substr(0, n), "cut.png");
    EXPECT_TRUE(StatusIs(image.status(), absl::StatusCode::kInvalidArgument, {"cut.png"})) << "length " << n;
  }
}

TEST(Png16, RejectsGarbageAfterAValidSignature) {
  std::string bytes("\x89PNG\r\n\x1a\n", 8);
  for (int i = 0; i < 200; ++i) bytes.push_back(static_cast<char>((i * 37 + 11) & 0xff));
  EXPECT_TRUE(StatusIs(DecodePng16(bytes, "junk.png").status(), absl::StatusCode::kInvalidArgument, {"junk.png"}));
  EXPECT_TRUE(StatusIs(DecodePng16("hello", "text.png").status(), absl::StatusCode::kInvalidArgument,
                       {"text.png", "not a PNG"}));
}

TEST(Png16, RejectsCorruptImageData) {
  absl::StatusOr<std::string> bytes = EncodePng16(TestImage());
  ASSERT_TRUE(bytes.ok());
  std::string corrupt = *bytes;
  const size_t idat = corrupt.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  corrupt[idat + 6] ^= 0x5a;  // inside the compressed data: the chunk CRC no longer matches
  EXPECT_TRUE(StatusIs(DecodePng16(corrupt, "flip.png").status(), absl::StatusCode::kInvalidArgument, {"flip.png"}));
}

TEST(Png16, RejectsAnEightBitGrayFile) {
  const std::string png = BuildPng(2, 1, 8, 0, std::string("\x10\x20", 2));
  EXPECT_TRUE(StatusIs(DecodePng16(png, "eight.png").status(), absl::StatusCode::kInvalidArgument,
                       {"eight.png", "16-bit grayscale", "8-bit grayscale"}));
}

TEST(Png16, RejectsAnRgbFile) {
  RgbImage rgb(3, 2);
  absl::StatusOr<std::string> png = EncodePngRgb(rgb);
  ASSERT_TRUE(png.ok()) << png.status();
  EXPECT_TRUE(StatusIs(DecodePng16(*png, "rgb.png").status(), absl::StatusCode::kInvalidArgument,
                       {"rgb.png", "8-bit RGB"}));
  const std::string rgb16 = BuildPng(1, 1, 16, 2, std::string(6, '\x01'));
  EXPECT_TRUE(StatusIs(DecodePng16(rgb16, "rgb16.png").status(), absl::StatusCode::kInvalidArgument,
                       {"rgb16.png", "16-bit RGB"}));
}

TEST(Png16, RejectsAnEmptyImageWhenEncoding) {
  EXPECT_EQ(EncodePng16(DepthImage16(0, 4)).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PngRgb, EncodesTheHeaderAndPixelBytes) {
  RgbImage one(1, 1);
  one.Set(0, 0, 200, 100, 50);
  absl::StatusOr<std::string> png = EncodePngRgb(one);
  ASSERT_TRUE(png.ok()) << png.status();
  ASSERT_GT(png->size(), 26u);
  EXPECT_EQ(png->substr(12, 4), "IHDR");
  EXPECT_EQ(static_cast<uint8_t>((*png)[24]), 8);  // bit depth
  EXPECT_EQ(static_cast<uint8_t>((*png)[25]), 2);  // colour type RGB
  const std::string data = io_test::InflatePngData(*png);
  ASSERT_EQ(data.size(), 4u);
  EXPECT_EQ(static_cast<uint8_t>(data[1]), 200);
  EXPECT_EQ(static_cast<uint8_t>(data[2]), 100);
  EXPECT_EQ(static_cast<uint8_t>(data[3]), 50);
}

TEST(PngRgb, RejectsABufferOfTheWrongSize) {
  RgbImage bad(4, 4);
  bad.rgb.resize(10);
  EXPECT_EQ(EncodePngRgb(bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PngFiles, WriteThenReadRoundTripsThroughAFile) {
  ScopedTempDir dir;
  const std::string path = dir.Sub("frame.png");
  ASSERT_TRUE(WritePng16(path, TestImage()).ok());
  absl::StatusOr<DepthImage16> back = ReadPng16(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, TestImage());
  ASSERT_TRUE(WritePngRgb(dir.Sub("picture.png"), RgbImage(2, 2)).ok());
  EXPECT_EQ(io_test::ReadFileBytes(dir.Sub("picture.png")).substr(1, 3), "PNG");
}

TEST(PngFiles, ReportsAMissingFileAsNotFoundNamingIt) {
  ScopedTempDir dir;
  EXPECT_TRUE(StatusIs(ReadPng16(dir.Sub("absent.png")).status(), absl::StatusCode::kNotFound, {"absent.png"}));
}

}  // namespace
}  // namespace headtrack
