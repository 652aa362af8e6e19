// The reactor of one Track stream: reads requests, answers each frame in order, and writes the
// responses with at most one read and one write outstanding and a small bounded outbound queue.
// Decision: frames are tracked inline in OnReadDone. A 64x64 frame costs about 0.2 ms of CPU in
// all (PNG decode ~80 us, segmentation and correlation ~60 us each, the scan ~6 us), pure
// computation that never waits; a worker pool would add two thread hops per frame and the same CPU
// on a 2-core machine. With one read outstanding a stream's work is naturally serialized. Move
// decoding to a pool if large (e.g. 640x480 PNG) frames become common.
// Thread safety: gRPC may run OnReadDone and OnWriteDone concurrently; shared state is under mu_.
// The reactor deletes itself in OnDone().
// Errors: per-frame failures are answered in-band; the stream ends with UNAVAILABLE on drain, and
// is cancelled when a response waits longer than the stall limit for its client (EndIfStalled()).
// Metrics: the call is counted in OnDone, under the code it finished with, or CANCELLED when it
// would have finished OK but the client cancelled it.
#ifndef HEADTRACK_SERVER_TRACK_REACTOR_H_
#define HEADTRACK_SERVER_TRACK_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <deque>
#include <functional>

#include "absl/synchronization/mutex.h"
#include "proto/headtrack.pb.h"
#include "server/drain_registry.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "server/ordered_reactor.h"
#include "server/stream_limiter.h"
#include "server/track_session.h"

namespace headtrack::server {

class TrackReactor : public OrderedBidiReactor<v1::TrackRequest, v1::TrackResponse>, public Drainable {
 public:
  // Responses waiting for the write in flight; reading pauses while this many are queued.
  static constexpr size_t kMaxQueuedResponses = 4;

  // Called in OnReadDone just before a frame is tracked; a seam for tests that act while a frame
  // is in progress (e.g. drain). The server passes none.
  using FrameHook = std::function<void()>;

  // `streams` may be null (no limit); a stream over its limit finishes with RESOURCE_EXHAUSTED.
  // `context` (may be null in tests) is cancelled by EndIfStalled(). `max_candidates`: the
  // session's (TrackSession). `before_frame` may be null.
  TrackReactor(const ModelRepository* repository, Metrics* metrics, DrainRegistry* drain, StreamLimiter* streams,
               grpc::CallbackServerContext* context = nullptr, int max_candidates = TrackerOptions{}.max_candidates,
               FrameHook before_frame = nullptr);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override {}
  void OnDone() override;
  void BeginDrain() override;
  void EndIfStalled(absl::Time now, absl::Duration limit) override;

 private:
  ~TrackReactor() override = default;

  // Decides, under mu_, whether the stream can finish now; the caller then calls Finish().
  bool ShouldFinishLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Finishes the call (once) and keeps its code for the metrics counted in OnDone().
  void FinishWith(const grpc::Status& status);

  Metrics* const metrics_;
  DrainRegistry* const drain_;
  StreamLimiter* const streams_;
  grpc::CallbackServerContext* const context_;
  const FrameHook before_frame_;
  bool holds_slot_ = false;
  bool registered_ = false;
  grpc::StatusCode finish_code_ = grpc::StatusCode::OK;  // set by FinishWith(), read in OnDone()
  TrackSession session_;  // touched only by OnReadDone (one read outstanding)
  v1::TrackRequest request_;

  absl::Mutex mu_;
  v1::TrackResponse write_buf_ ABSL_GUARDED_BY(mu_);  // the response being written
  std::deque<v1::TrackResponse> queue_ ABSL_GUARDED_BY(mu_);
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  absl::Time write_started_ ABSL_GUARDED_BY(mu_);  // of the write in flight
  bool stall_cancelled_ ABSL_GUARDED_BY(mu_) = false;
  bool reading_ ABSL_GUARDED_BY(mu_) = false;
  // OnReadDone is handling a request: a drain then waits for its answer instead of finishing.
  bool processing_ ABSL_GUARDED_BY(mu_) = false;
  bool reads_done_ ABSL_GUARDED_BY(mu_) = false;
  bool write_failed_ ABSL_GUARDED_BY(mu_) = false;
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_TRACK_REACTOR_H_
