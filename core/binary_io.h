// Little-endian binary encoding with bounds-checked reading, for the model file.
// Thread safety: a writer or reader is used by one thread at a time.
// Errors: ByteReader returns InvalidArgument (naming the source) when the input is truncated or a
// length is implausible; it never reads past the end.
#ifndef HEADTRACK_CORE_BINARY_IO_H_
#define HEADTRACK_CORE_BINARY_IO_H_

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace headtrack {

class ByteWriter {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) { Raw(&v, 4); }
  void U64(uint64_t v) { Raw(&v, 8); }
  void I32(int32_t v) { Raw(&v, 4); }
  void F32(float v) { Raw(&v, 4); }
  void F64(double v) { Raw(&v, 8); }
  void Str(std::string_view s) {
    U32(static_cast<uint32_t>(s.size()));
    out_.append(s.data(), s.size());
  }
  void Raw(const void* p, size_t n) { out_.append(static_cast<const char*>(p), n); }  // little-endian hosts
  const std::string& bytes() const { return out_; }
  std::string Release() { return std::move(out_); }

 private:
  std::string out_;
};

class ByteReader {
 public:
  ByteReader(std::string_view data, std::string source) : data_(data), source_(std::move(source)) {}

  absl::Status U8(uint8_t* v) { return Raw(v, 1); }
  absl::Status U32(uint32_t* v) { return Raw(v, 4); }
  absl::Status U64(uint64_t* v) { return Raw(v, 8); }
  absl::Status I32(int32_t* v) { return Raw(v, 4); }
  absl::Status F32(float* v) { return Raw(v, 4); }
  absl::Status F64(double* v) { return Raw(v, 8); }
  absl::Status Str(std::string* s, uint32_t max_len = 1 << 20);
  absl::Status Raw(void* p, size_t n);
  size_t remaining() const { return data_.size() - pos_; }
  size_t position() const { return pos_; }
  absl::Status Error(std::string_view what) const;

 private:
  std::string_view data_;
  std::string source_;
  size_t pos_ = 0;
};

// CRC-32 (the zlib polynomial) of `data`.
uint32_t Crc32(std::string_view data);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_BINARY_IO_H_
