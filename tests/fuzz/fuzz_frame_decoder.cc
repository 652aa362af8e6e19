// Fuzz target: the request-to-core conversion of tracking (server/frame_decoder.h): a serialized
// TrackFrameRequest, as a TrackFrame call or a Track stream delivers its config and frame, goes
// through ValidateStreamConfig and, when that passes, DecodeFrame (raw uint16, float32 metres, PNG16
// and time-of-flight phase).
// Properties: bytes that are not a TrackFrameRequest, a bad config and a frame that does not match it
// are rejected (InvalidArgument for the last two); a decoded frame has the configured size.
#include <cstddef>
#include <cstdint>
#include <string>

#include "google/protobuf/stubs/logging.h"
#include "proto/headtrack.pb.h"
#include "server/frame_decoder.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Protobuf logs every string field that is not UTF-8; that is expected here and only slows the run.
  static const bool quiet = (google::protobuf::SetLogHandler(nullptr), true);
  (void)quiet;
  headtrack::v1::TrackFrameRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  const absl::Status valid = headtrack::server::ValidateStreamConfig(request.config());
  if (!valid.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(valid), valid.ToString());
    return 0;
  }
  const absl::StatusOr<headtrack::DepthImage> frame = headtrack::server::DecodeFrame(request.config(), request.frame());
  if (!frame.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(frame.status()), frame.status().ToString());
    return 0;
  }
  HT_FUZZ_CHECK(frame->cols() == request.config().width_px() && frame->rows() == request.config().height_px(),
                "decoded frame does not have the configured size");
  return 0;
}
