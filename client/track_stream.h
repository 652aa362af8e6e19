// A Track stream: send frames, receive exactly one response per frame in order, either by
// Receive() or through a callback (for capture loops). With reconnection enabled, a stream that
// ends with UNAVAILABLE is re-opened (possibly on another replica), the configuration is re-sent
// and every unanswered frame is re-sent once, so no frame is lost or answered twice; a frame that
// cannot be delivered even then is answered locally with an UNAVAILABLE FrameError.
// Thread safety: Send()/Reconfigure() from one thread and Receive() from one (possibly other)
// thread; Close() from the sending thread. Callbacks run on the stream's reader thread, in order.
// Errors: Send() returns FailedPrecondition after Close() and the stream's status once it has
// failed; Receive() returns OutOfRange after the last response of a closed stream.
#ifndef HEADTRACK_CLIENT_TRACK_STREAM_H_
#define HEADTRACK_CLIENT_TRACK_STREAM_H_

#include <grpcpp/grpcpp.h>

#include <deque>
#include <functional>
#include <memory>
#include <thread>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "client/client_options.h"
#include "proto/headtrack.grpc.pb.h"

namespace headtrack::client {

class TrackStream {
 public:
  using ResponseCallback = std::function<void(const v1::TrackResponse&)>;
  using ChannelPicker = std::function<std::shared_ptr<grpc::Channel>()>;

  // Opens the stream and sends `config`. Without `on_response`, responses queue for Receive().
  // Unavailable when no connection comes up within options.connect_timeout.
  static absl::StatusOr<std::unique_ptr<TrackStream>> Open(ChannelPicker pick_channel, const ClientOptions& options,
                                                           const v1::StreamConfig& config,
                                                           ResponseCallback on_response = nullptr);
  ~TrackStream();  // cancels the stream when Close() was not called

  // Sends one frame; blocks while options.max_frames_in_flight frames are unanswered.
  absl::Status Send(v1::Frame frame);
  // Applies `config` to the frames sent after it.
  absl::Status Reconfigure(const v1::StreamConfig& config);
  // The next response, blocking. Not for streams opened with a callback.
  absl::StatusOr<v1::TrackResponse> Receive();
  // Half-closes, waits until every frame is answered and returns the stream's final status.
  absl::Status Close();

  // Times the stream was re-opened.
  int reconnects() const;

 private:
  struct Call;
  struct Pending {
    std::shared_ptr<const v1::TrackRequest> request;  // the frame, kept for a re-send
    std::shared_ptr<const v1::TrackRequest> config;   // the configuration it was sent under
    bool resent = false;
  };

  TrackStream(ChannelPicker pick_channel, const ClientOptions& options, ResponseCallback on_response);

  absl::StatusOr<std::shared_ptr<Call>> StartCall();
  void ReaderLoop();
  // Re-opens the stream and re-sends; false when it gave up (final_ then says why).
  bool Reconnect(const grpc::Status& why);
  void Deliver(std::vector<v1::TrackResponse> responses);
  // Marks the stream done with `status` and answers every unanswered frame locally: queued for
  // Receive() at once, or returned for the callback.
  std::vector<v1::TrackResponse> FailAllLocked(const absl::Status& status) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  static v1::TrackResponse LocalError(const v1::Frame& frame, const absl::Status& status);

  const ChannelPicker pick_channel_;
  const ClientOptions options_;
  const ResponseCallback on_response_;

  mutable absl::Mutex mu_;
  std::shared_ptr<Call> call_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<const v1::TrackRequest> config_ ABSL_GUARDED_BY(mu_);
  std::deque<Pending> unanswered_ ABSL_GUARDED_BY(mu_);
  std::deque<v1::TrackResponse> ready_ ABSL_GUARDED_BY(mu_);
  bool closing_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
  bool done_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status final_ ABSL_GUARDED_BY(mu_);
  int reconnects_ ABSL_GUARDED_BY(mu_) = 0;
  // Consecutive reconnection attempts without an answer since; the reader thread's alone.
  int failed_attempts_ = 0;
  std::thread reader_;
};

}  // namespace headtrack::client

#endif  // HEADTRACK_CLIENT_TRACK_STREAM_H_
