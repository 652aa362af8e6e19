// One Track stream's state, independent of gRPC: its configuration and its Tracker. Turns frames
// into responses, resolving the model once per frame so a new version is picked up at the next frame,
// and an unloaded one is let go at the next frame (not when the stream closes).
// Thread safety: not thread-safe; one caller at a time (the stream's reactor).
// Errors: never fails a call; a frame's failure comes back inside its response (FrameError).
#ifndef HEADTRACK_SERVER_TRACK_SESSION_H_
#define HEADTRACK_SERVER_TRACK_SESSION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "core/tracker.h"
#include "proto/headtrack.pb.h"
#include "server/metrics.h"
#include "server/model_repository.h"

namespace headtrack::server {

class TrackSession {
 public:
  // `repository` must outlive the session; `metrics` may be null. Frames are tracked with the
  // default TrackerOptions but for `max_candidates` (1..256) and what the StreamConfig sets.
  TrackSession(const ModelRepository* repository, Metrics* metrics,
               int max_candidates = TrackerOptions{}.max_candidates);

  // Applies a configuration to the frames that follow, dropping the tracker's temporal state. On
  // InvalidArgument the session keeps no configuration: frames fail until a valid one arrives.
  absl::Status Configure(const v1::StreamConfig& config);

  // Answers one frame. `previous_window` (input pixels) seeds the tracker's temporal term.
  v1::TrackResponse Process(const v1::Frame& frame, const v1::Window* previous_window = nullptr);

 private:
  // `decode_us`: the time spent decoding the frame, nullopt when it failed before decoding.
  v1::TrackResponse Fail(v1::TrackResponse response, const absl::Status& status, double elapsed_us,
                         std::optional<double> decode_us = std::nullopt);

  const ModelRepository* const repository_;
  Metrics* const metrics_;
  const int max_candidates_;
  std::optional<v1::StreamConfig> config_;
  absl::Status config_error_ = absl::FailedPreconditionError("the stream has not sent a StreamConfig");
  Intrinsics intrinsics_;
  std::unique_ptr<Tracker> tracker_;
  int64_t tracker_version_ = 0;
  std::optional<Window> last_window_;  // the last tracked window, carried across a model swap
  std::optional<int64_t> last_capture_us_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_TRACK_SESSION_H_
