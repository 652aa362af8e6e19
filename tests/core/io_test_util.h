// Test helpers for the file-format tests: a per-test temporary directory, file writing, little-endian
// byte building and a hand-rolled PNG builder for files our encoder would never produce.
// Thread safety: ScopedTempDir is owned by one test; the functions are stateless.
// Errors: helpers report failures through GoogleTest (ADD_FAILURE), never by crashing.
#ifndef HEADTRACK_TESTS_CORE_IO_TEST_UTIL_H_
#define HEADTRACK_TESTS_CORE_IO_TEST_UTIL_H_

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"

namespace headtrack::io_test {

// A fresh directory under ::testing::TempDir(), removed with its contents on destruction.
class ScopedTempDir {
 public:
  ScopedTempDir() {
    std::string pattern = ::testing::TempDir();
    if (pattern.empty() || pattern.back() != '/') pattern += '/';
    pattern += "headtrack_io_XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) == nullptr) {
      ADD_FAILURE() << "mkdtemp failed for " << pattern;
    } else {
      path_ = buffer.data();
    }
  }
  ~ScopedTempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  // `path()/name`.
  std::string Sub(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void WriteFileBytes(const std::string& path, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) ADD_FAILURE() << "cannot write " << path;
}

inline std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << "cannot read " << path;
    return "";
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void AppendInt32Le(std::string* out, int32_t v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((u >> (8 * i)) & 0xff));
}

inline void AppendInt16Le(std::string* out, int16_t v) {
  uint16_t u;
  std::memcpy(&u, &v, 2);
  out->push_back(static_cast<char>(u & 0xff));
  out->push_back(static_cast<char>(u >> 8));
}

inline void AppendFloat32Le(std::string* out, float v) {
  int32_t i;
  std::memcpy(&i, &v, 4);
  AppendInt32Le(out, i);
}

inline void AppendUint32Be(std::string* out, uint32_t v) {
  for (int i = 3; i >= 0; --i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

inline void AppendPngChunk(std::string* out, const std::string& type, const std::string& data) {
  AppendUint32Be(out, static_cast<uint32_t>(data.size()));
  const std::string body = type + data;
  out->append(body);
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
  AppendUint32Be(out, static_cast<uint32_t>(crc));
}

// Builds a non-interlaced PNG from raw scanlines (without filter bytes; filter type 0 is added).
inline std::string BuildPng(uint32_t width, uint32_t height, int bit_depth, int color_type,
                            const std::string& scanlines) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  AppendUint32Be(&ihdr, width);
  AppendUint32Be(&ihdr, height);
  ihdr.push_back(static_cast<char>(bit_depth));
  ihdr.push_back(static_cast<char>(color_type));
  ihdr.append(3, '\0');  // compression, filter, interlace
  AppendPngChunk(&png, "IHDR", ihdr);
  const size_t row_bytes = height == 0 ? 0 : scanlines.size() / height;
  std::string filtered;
  for (uint32_t y = 0; y < height; ++y) {
    filtered.push_back('\0');
    filtered.append(scanlines, y * row_bytes, row_bytes);
  }
  uLongf compressed_size = compressBound(static_cast<uLong>(filtered.size()));
  std::string compressed(compressed_size, '\0');
  if (compress(reinterpret_cast<Bytef*>(&compressed[0]), &compressed_size,
               reinterpret_cast<const Bytef*>(filtered.data()), static_cast<uLong>(filtered.size())) != Z_OK) {
    ADD_FAILURE() << "zlib compress failed";
  }
  compressed.resize(compressed_size);
  AppendPngChunk(&png, "IDAT", compressed);
  AppendPngChunk(&png, "IEND", "");
  return png;
}

// The concatenated, inflated IDAT payload of a PNG (filter bytes included); empty on failure.
inline std::string InflatePngData(const std::string& png) {
  std::string idat;
  size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const uint32_t len = (uint32_t{static_cast<uint8_t>(png[pos])} << 24) |
                         (uint32_t{static_cast<uint8_t>(png[pos + 1])} << 16) |
                         (uint32_t{static_cast<uint8_t>(png[pos + 2])} << 8) | static_cast<uint8_t>(png[pos + 3]);
    const std::string type = png.substr(pos + 4, 4);
    if (type == "IDAT") idat += png.substr(pos + 8, len);
    pos += 12 + len;
  }
  std::string out(1 << 20, '\0');
  uLongf out_size = static_cast<uLongf>(out.size());
  if (uncompress(reinterpret_cast<Bytef*>(&out[0]), &out_size, reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK) {
    return "";
  }
  out.resize(out_size);
  return out;
}

// True when `status` has `code` and its message contains every piece of `parts`.
inline ::testing::AssertionResult StatusIs(const absl::Status& status, absl::StatusCode code,
                                           const std::vector<std::string>& parts) {
  if (status.code() != code) {
    return ::testing::AssertionFailure() << "expected code " << absl::StatusCodeToString(code) << ", got "
                                         << status;
  }
  for (const std::string& part : parts) {
    if (std::string(status.message()).find(part) == std::string::npos) {
      return ::testing::AssertionFailure() << "message '" << status.message() << "' lacks '" << part << "'";
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace headtrack::io_test

#endif  // HEADTRACK_TESTS_CORE_IO_TEST_UTIL_H_
