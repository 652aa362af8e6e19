#include "core/binary_io.h"

#include <zlib.h>

#include "absl/strings/str_cat.h"

namespace headtrack {

absl::Status ByteReader::Raw(void* p, size_t n) {
  if (n > remaining()) {
    return Error(absl::StrCat("truncated: wanted ", n, " bytes at offset ", pos_, ", ", remaining(), " left"));
  }
  // An empty std::vector's data() may be null, and memcpy with a null pointer is undefined even for
  // zero bytes.
  if (n == 0) return absl::OkStatus();
  std::memcpy(p, data_.data() + pos_, n);
  pos_ += n;
  return absl::OkStatus();
}

absl::Status ByteReader::Str(std::string* s, uint32_t max_len) {
  uint32_t n;
  if (auto st = U32(&n); !st.ok()) return st;
  if (n > max_len || n > remaining()) return Error(absl::StrCat("implausible string length ", n));
  s->assign(data_.data() + pos_, n);
  pos_ += n;
  return absl::OkStatus();
}

absl::Status ByteReader::Error(std::string_view what) const {
  return absl::InvalidArgumentError(absl::StrCat(source_, ": ", std::string(what)));
}

uint32_t Crc32(std::string_view data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths; feed in chunks.
  const char* p = data.data();
  size_t left = data.size();
  while (left > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(left, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(p), chunk);
    p += chunk;
    left -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

}  // namespace headtrack
