// Turns a stream configuration and a frame's bytes into a depth image in metres (all encodings of
// headtrack.proto: raw uint16, float32 metres, 16-bit PNG, time-of-flight phase).
// Thread safety: pure functions.
// Errors: InvalidArgument for an unusable configuration or bytes that do not match it.
#ifndef HEADTRACK_SERVER_FRAME_DECODER_H_
#define HEADTRACK_SERVER_FRAME_DECODER_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/types.h"
#include "proto/headtrack.pb.h"

namespace headtrack::server {

// Checks every field a frame decode or the tracker relies on.
absl::Status ValidateStreamConfig(const v1::StreamConfig& config);

// The frame in metres, width_px x height_px. `config` must have passed ValidateStreamConfig().
absl::StatusOr<DepthImage> DecodeFrame(const v1::StreamConfig& config, const v1::Frame& frame);

Intrinsics IntrinsicsFromProto(const v1::Intrinsics& intrinsics);

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_FRAME_DECODER_H_
