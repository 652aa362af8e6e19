#include "client/track_stream.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "client/status_util.h"

namespace headtrack::client {

// One attempt of the stream. Writes are serialized by write_mu; once `closed` is set (half-closed
// or dead) no new write starts on it.
struct TrackStream::Call {
  grpc::ClientContext ctx;
  std::unique_ptr<v1::HeadTracker::Stub> stub;
  std::unique_ptr<grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>> rw;
  absl::Mutex write_mu;
  bool closed ABSL_GUARDED_BY(write_mu) = false;

  bool WriteLocked(const v1::TrackRequest& request) ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu) {
    return !closed && rw->Write(request);
  }
  bool Write(const v1::TrackRequest& request) {
    absl::MutexLock lock(&write_mu);
    return WriteLocked(request);
  }
  void WritesDoneLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu) {
    if (closed) return;
    closed = true;
    rw->WritesDone();
  }
  void WritesDone() {
    absl::MutexLock lock(&write_mu);
    WritesDoneLocked();
  }
  void MarkDead() {
    absl::MutexLock lock(&write_mu);
    closed = true;
  }
};

TrackStream::TrackStream(ChannelPicker pick_channel, const ClientOptions& options, ResponseCallback on_response)
    : pick_channel_(std::move(pick_channel)), options_(options), on_response_(std::move(on_response)) {}

absl::StatusOr<std::unique_ptr<TrackStream>> TrackStream::Open(ChannelPicker pick_channel, const ClientOptions& options,
                                                               const v1::StreamConfig& config,
                                                               ResponseCallback on_response) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::unique_ptr<TrackStream> stream(new TrackStream(std::move(pick_channel), options, std::move(on_response)));
  auto request = std::make_shared<v1::TrackRequest>();
  *request->mutable_config() = config;
  absl::StatusOr<std::shared_ptr<Call>> call = stream->StartCall();
  if (!call.ok()) return call.status();
  (*call)->Write(*request);  // a failure shows up as the reader's status, and is retried there
  {
    absl::MutexLock lock(&stream->mu_);
    stream->config_ = std::move(request);
    stream->call_ = *call;
  }
  TrackStream* self = stream.get();
  stream->reader_ = std::thread([self] { self->ReaderLoop(); });
  return stream;
}

TrackStream::~TrackStream() {
  if (!reader_.joinable()) return;
  std::shared_ptr<Call> call;
  {
    absl::MutexLock lock(&mu_);
    cancelled_ = true;
    call = call_;
  }
  if (call != nullptr) call->ctx.TryCancel();
  reader_.join();
}

absl::StatusOr<std::shared_ptr<TrackStream::Call>> TrackStream::StartCall() {
  std::shared_ptr<grpc::Channel> channel = pick_channel_();
  const auto deadline = std::chrono::system_clock::now() + absl::ToChronoMilliseconds(options_.connect_timeout);
  if (!channel->WaitForConnected(deadline)) {
    return absl::UnavailableError(
        absl::StrCat("no connection to the server within ", absl::FormatDuration(options_.connect_timeout)));
  }
  auto call = std::make_shared<Call>();
  call->stub = v1::HeadTracker::NewStub(channel);
  call->rw = call->stub->Track(&call->ctx);
  return call;
}

absl::Status TrackStream::Send(v1::Frame frame) {
  auto request = std::make_shared<v1::TrackRequest>();
  *request->mutable_frame() = std::move(frame);
  std::shared_ptr<Call> call;
  {
    absl::MutexLock lock(&mu_);
    const size_t limit = static_cast<size_t>(options_.max_frames_in_flight);
    auto can_send = [this, limit]()
                        ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return done_ || closing_ || unanswered_.size() < limit; };
    mu_.Await(absl::Condition(&can_send));
    if (done_) return final_.ok() ? absl::FailedPreconditionError("the stream has ended") : final_;
    if (closing_) return absl::FailedPreconditionError("Send() after Close()");
    unanswered_.push_back(Pending{request, config_, false});
    call = call_;
  }
  // A failed write is noticed by the reader, which re-sends the frame on the next attempt.
  call->Write(*request);
  return absl::OkStatus();
}

absl::Status TrackStream::Reconfigure(const v1::StreamConfig& config) {
  auto request = std::make_shared<v1::TrackRequest>();
  *request->mutable_config() = config;
  std::shared_ptr<Call> call;
  {
    absl::MutexLock lock(&mu_);
    if (done_) return final_.ok() ? absl::FailedPreconditionError("the stream has ended") : final_;
    if (closing_) return absl::FailedPreconditionError("Reconfigure() after Close()");
    config_ = request;
    call = call_;
  }
  call->Write(*request);
  return absl::OkStatus();
}

absl::StatusOr<v1::TrackResponse> TrackStream::Receive() {
  if (on_response_) return absl::FailedPreconditionError("this stream delivers responses to its callback");
  absl::MutexLock lock(&mu_);
  auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return done_ || !ready_.empty(); };
  mu_.Await(absl::Condition(&ready));
  if (!ready_.empty()) {
    v1::TrackResponse r = std::move(ready_.front());
    ready_.pop_front();
    return r;
  }
  return final_.ok() ? absl::OutOfRangeError("the stream is closed and every response was received") : final_;
}

absl::Status TrackStream::Close() {
  std::shared_ptr<Call> call;
  {
    absl::MutexLock lock(&mu_);
    closing_ = true;
    call = call_;
  }
  if (call != nullptr) call->WritesDone();
  if (reader_.joinable()) reader_.join();
  absl::MutexLock lock(&mu_);
  return final_;
}

int TrackStream::reconnects() const {
  absl::MutexLock lock(&mu_);
  return reconnects_;
}

v1::TrackResponse TrackStream::LocalError(const v1::Frame& frame, const absl::Status& status) {
  v1::TrackResponse r;
  r.set_frame_id(frame.frame_id());
  r.set_capture_time_us(frame.capture_time_us());
  r.mutable_error()->set_code(static_cast<int>(status.code()));
  r.mutable_error()->set_message(std::string(status.message()));
  return r;
}

std::vector<v1::TrackResponse> TrackStream::FailAllLocked(const absl::Status& status) {
  std::vector<v1::TrackResponse> out;
  for (const Pending& p : unanswered_) out.push_back(LocalError(p.request->frame(), status));
  unanswered_.clear();
  done_ = true;
  final_ = status;
  if (!on_response_) {
    // Queue the local answers in the same critical section that marks the stream done, so a
    // Receive() woken by done_ finds them instead of returning the final status early.
    for (v1::TrackResponse& r : out) ready_.push_back(std::move(r));
    out.clear();
  }
  return out;
}

void TrackStream::Deliver(std::vector<v1::TrackResponse> responses) {
  if (responses.empty()) return;
  if (on_response_) {
    for (const v1::TrackResponse& r : responses) on_response_(r);
    return;
  }
  absl::MutexLock lock(&mu_);
  for (v1::TrackResponse& r : responses) ready_.push_back(std::move(r));
}

void TrackStream::ReaderLoop() {
  for (;;) {
    std::shared_ptr<Call> call;
    {
      absl::MutexLock lock(&mu_);
      call = call_;
    }
    v1::TrackResponse response;
    while (call->rw->Read(&response)) {
      failed_attempts_ = 0;
      {
        // The server answers frames in the order this attempt received them, and every attempt
        // starts by re-sending the unanswered frames in order: the answer is for the oldest.
        absl::MutexLock lock(&mu_);
        if (!unanswered_.empty()) unanswered_.pop_front();
      }
      Deliver({std::move(response)});
      response.Clear();
    }
    call->MarkDead();
    const grpc::Status status = call->rw->Finish();
    std::vector<v1::TrackResponse> failed;
    bool stop = false;
    {
      absl::MutexLock lock(&mu_);
      if (cancelled_) {
        failed = FailAllLocked(absl::CancelledError("the stream was cancelled"));
        stop = true;
      } else if (closing_ && unanswered_.empty() &&
                 (status.ok() || status.error_code() == grpc::StatusCode::UNAVAILABLE)) {
        done_ = true;
        final_ = absl::OkStatus();
        stop = true;
      }
    }
    if (stop) {
      Deliver(std::move(failed));
      return;
    }
    if (!Reconnect(status)) return;
  }
}

bool TrackStream::Reconnect(const grpc::Status& why) {
  const absl::Status reason =
      why.ok() ? absl::UnavailableError("the server ended the stream early") : FromGrpcStatus(why);
  if (!options_.reconnect.enabled || reason.code() != absl::StatusCode::kUnavailable) {
    std::vector<v1::TrackResponse> failed;
    {
      absl::MutexLock lock(&mu_);
      failed = FailAllLocked(reason);
    }
    Deliver(std::move(failed));
    return false;
  }
  // Attempts that connected but ended before any answer still count as failed, so an endpoint
  // that accepts connections and fails every call backs off and is given up on in the end.
  absl::Duration backoff = options_.reconnect.initial_backoff;
  for (int i = 0; i < failed_attempts_; ++i) backoff = std::min(backoff * 2, options_.reconnect.max_backoff);
  absl::Status last = reason;
  for (int attempt = failed_attempts_ + 1;; ++attempt) {
    absl::Status give_up;
    if (options_.reconnect.max_attempts > 0 && attempt > options_.reconnect.max_attempts) {
      give_up = absl::UnavailableError(absl::StrCat("gave up reconnecting after ", attempt - 1,
                                                    " attempts: ", last.message()));
    }
    absl::StatusOr<std::shared_ptr<Call>> call = absl::UnknownError("not started");
    if (give_up.ok()) {
      bool cancelled;
      {
        // Waits out the backoff unless the stream is cancelled meanwhile.
        absl::MutexLock lock(&mu_);
        cancelled = mu_.AwaitWithTimeout(absl::Condition(&cancelled_), backoff);
      }
      backoff = std::min(backoff * 2, options_.reconnect.max_backoff);
      if (cancelled) {
        give_up = absl::CancelledError("the stream was cancelled");
      } else {
        call = StartCall();
        if (!call.ok()) {
          last = call.status();
          continue;
        }
      }
    }
    if (!give_up.ok()) {
      std::vector<v1::TrackResponse> failed;
      {
        absl::MutexLock lock(&mu_);
        failed = FailAllLocked(give_up);
      }
      Deliver(std::move(failed));
      return false;
    }

    std::vector<v1::TrackResponse> given_up;
    std::vector<Pending> resend;
    std::shared_ptr<const v1::TrackRequest> current;
    bool closing, cancel_now;
    // Lock order: the new attempt's write_mu, then mu_. The sender takes write_mu only after
    // releasing mu_, so anything it sends from now on queues behind the re-sends, in order.
    {
      absl::MutexLock write_lock(&(*call)->write_mu);
      {
        absl::MutexLock lock(&mu_);
        // Frames already re-sent once (always the oldest) are answered locally instead.
        while (!unanswered_.empty() && unanswered_.front().resent) {
          given_up.push_back(
              LocalError(unanswered_.front().request->frame(),
                         absl::UnavailableError("frame lost: the stream failed again after re-sending it")));
          unanswered_.pop_front();
        }
        for (Pending& p : unanswered_) {
          p.resent = true;
          resend.push_back(p);
        }
        current = config_;
        closing = closing_;
        // The destructor cancels whatever call_ holds once it has set cancelled_; a call that
        // comes up after that is cancelled here, so the reader's Read() ends instead of waiting
        // on a stream nobody will finish.
        cancel_now = cancelled_;
        call_ = *call;
        ++reconnects_;
      }
      const v1::TrackRequest* last_config = nullptr;
      for (const Pending& p : resend) {
        if (p.config.get() != last_config) {
          (*call)->WriteLocked(*p.config);
          last_config = p.config.get();
        }
        (*call)->WriteLocked(*p.request);
      }
      if (current.get() != last_config) (*call)->WriteLocked(*current);
      if (closing) (*call)->WritesDoneLocked();
    }
    if (cancel_now) (*call)->ctx.TryCancel();
    // Failed until the new call answers (ReaderLoop resets the count then).
    failed_attempts_ = attempt;
    // The given-up answers go out before any answer of the new attempt is read.
    Deliver(std::move(given_up));
    return true;
  }
}

}  // namespace headtrack::client
