// Fuzz target: the model file loader (core/model.h Model::Parse), which headtrackd runs on every
// model version it finds in its repository.
// An input is parsed twice: as a whole model file, and with its payload (the bytes after the 20-byte
// header without the 4-byte checksum, or the whole input when it lacks the magic) framed with a
// correct header and checksum, so that mutations reach the payload decoder past the CRC.
// Properties: a bad file is rejected with InvalidArgument; a model that loads serializes to bytes that
// load again and serialize identically, and tracks two frames without failing.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "core/binary_io.h"
#include "core/model.h"
#include "core/tracker.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

constexpr char kMagic[8] = {'H', 'T', 'M', 'O', 'D', 'E', 'L', '\n'};
constexpr size_t kHeaderBytes = sizeof(kMagic) + 4 + 8;  // magic, version, payload size

std::string Framed(const std::string& payload) {
  headtrack::ByteWriter w;
  w.Raw(kMagic, sizeof(kMagic));
  w.U32(headtrack::Model::kFormatVersion);
  w.U64(payload.size());
  w.Raw(payload.data(), payload.size());
  w.U32(headtrack::Crc32(payload));
  return w.Release();
}

// A 32x32 frame from a camera with a 60 degree field of view: a 1 m wall with a nearer block.
headtrack::DepthImage TestFrame() {
  headtrack::DepthImage f = headtrack::DepthImage::Constant(32, 32, 2.0f);
  f.block(6, 10, 14, 12).setConstant(1.0f);
  f.block(20, 6, 12, 20).setConstant(1.1f);
  return f;
}

void Check(const std::string& bytes) {
  using headtrack::Model;
  const absl::StatusOr<std::shared_ptr<const Model>> model = Model::Parse(bytes, "model");
  if (!model.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(model.status()), model.status().ToString());
    return;
  }
  const std::string serialized = (*model)->Serialize();
  const absl::StatusOr<std::shared_ptr<const Model>> again = Model::Parse(serialized, "serialized");
  HT_FUZZ_CHECK(again.ok(), again.status().ToString());
  HT_FUZZ_CHECK((*again)->Serialize() == serialized, "serialize, parse, serialize is not stable");
  HT_FUZZ_CHECK(!(*model)->Describe().empty(), "empty description");
  HT_FUZZ_CHECK((*model)->MemoryBytes() > 0, "no memory accounted");

  headtrack::Tracker tracker(*model);
  const headtrack::Intrinsics camera{27.7, 27.7, 16.0, 16.0};
  const headtrack::DepthImage frame = TestFrame();
  for (int i = 0; i < 2; ++i) {
    const absl::StatusOr<headtrack::TrackResult> result = tracker.Track(frame, camera);
    HT_FUZZ_CHECK(result.ok(), result.status().ToString());
    HT_FUZZ_CHECK(result->confidence >= 0 && result->confidence <= 1, "confidence outside [0, 1]");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = headtrack::fuzz::AsString(data, size);
  Check(bytes);
  const bool has_magic = bytes.size() >= sizeof(kMagic) && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) == 0;
  if (!has_magic) {
    Check(Framed(bytes));
  } else if (bytes.size() >= kHeaderBytes + 4) {
    Check(Framed(bytes.substr(kHeaderBytes, bytes.size() - kHeaderBytes - 4)));
  }
  return 0;
}
