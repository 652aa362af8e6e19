#include "server/track_reactor.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/status_util.h"

namespace headtrack::server {

TrackReactor::TrackReactor(const ModelRepository* repository, Metrics* metrics, DrainRegistry* drain,
                           StreamLimiter* streams, grpc::CallbackServerContext* context, int max_candidates,
                           FrameHook before_frame)
    : metrics_(metrics),
      drain_(drain),
      streams_(streams),
      context_(context),
      before_frame_(std::move(before_frame)),
      session_(repository, metrics, max_candidates) {
  if (metrics_ != nullptr) metrics_->StreamStarted();
  if (streams_ != nullptr) {
    holds_slot_ = streams_->TryAcquire();
    if (!holds_slot_) {
      {
        absl::MutexLock lock(&mu_);
        finished_ = true;
      }
      FinishWith(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                              absl::StrCat("the server's limit of ", streams_->max(), " open Track streams is reached")));
      return;
    }
  }
  registered_ = drain_->Add(this);
  if (!registered_) {
    {
      absl::MutexLock lock(&mu_);
      finished_ = true;
    }
    FinishWith(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
    return;
  }
  {
    absl::MutexLock lock(&mu_);
    reading_ = true;
  }
  StartRead(&request_);
}

void TrackReactor::FinishWith(const grpc::Status& status) {
  finish_code_ = status.error_code();
  Finish(status);
}

bool TrackReactor::ShouldFinishLocked() {
  if (finished_) return false;
  // Not while OnReadDone handles a request: its answer is not queued yet.
  const bool idle = !processing_ && !writing_ && queue_.empty();
  if (write_failed_ || ((reads_done_ || draining_) && idle)) {
    finished_ = true;
    return true;
  }
  return false;
}

void TrackReactor::OnReadDone(bool ok) {
  ReadCompleted();
  if (!ok) {
    bool finish;
    {
      absl::MutexLock lock(&mu_);
      reading_ = false;
      reads_done_ = true;
      finish = ShouldFinishLocked();
    }
    if (finish) FinishWith(grpc::Status::OK);
    return;
  }
  {
    absl::MutexLock lock(&mu_);
    processing_ = true;
  }
  if (metrics_ != nullptr) metrics_->AddReceivedBytes(static_cast<int64_t>(request_.ByteSizeLong()));
  bool have_response = false;
  v1::TrackResponse response;
  switch (request_.kind_case()) {
    case v1::TrackRequest::kConfig:
      // A rejected configuration is reported in-band on the frames that follow it.
      session_.Configure(request_.config()).IgnoreError();
      break;
    case v1::TrackRequest::kFrame:
      if (before_frame_) before_frame_();
      response = session_.Process(request_.frame());
      have_response = true;
      break;
    default:
      break;  // an empty message carries nothing to answer
  }
  request_.Clear();

  bool start_write = false, start_read = false, finish = false;
  grpc::Status status = grpc::Status::OK;
  {
    absl::MutexLock lock(&mu_);
    reading_ = false;
    processing_ = false;
    if (have_response && !finished_) {
      if (!writing_) {
        write_buf_ = std::move(response);
        writing_ = true;
        write_started_ = absl::Now();
        start_write = true;
      } else {
        queue_.push_back(std::move(response));
      }
    }
    if (!finished_ && !draining_ && !write_failed_ && queue_.size() < kMaxQueuedResponses) {
      reading_ = true;
      start_read = true;
    }
    finish = ShouldFinishLocked();
    if (finish) {
      status = write_failed_ ? grpc::Status(grpc::StatusCode::CANCELLED, "the client went away")
                             : grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
    }
  }
  if (start_write) StartWrite(&write_buf_);
  if (start_read) StartRead(&request_);
  if (finish) FinishWith(status);
}

void TrackReactor::OnWriteDone(bool ok) {
  WriteCompleted();
  bool start_write = false, start_read = false, finish = false;
  grpc::Status status = grpc::Status::OK;
  {
    absl::MutexLock lock(&mu_);
    writing_ = false;
    if (!ok) {
      write_failed_ = true;
      queue_.clear();
    } else if (!queue_.empty() && !finished_) {
      write_buf_ = std::move(queue_.front());
      queue_.pop_front();
      writing_ = true;
      write_started_ = absl::Now();
      start_write = true;
    }
    // Backpressure: a read paused for a full queue resumes once there is room.
    if (!finished_ && !reading_ && !reads_done_ && !draining_ && !write_failed_ &&
        queue_.size() < kMaxQueuedResponses) {
      reading_ = true;
      start_read = true;
    }
    finish = ShouldFinishLocked();
    if (finish) {
      if (write_failed_) {
        status = grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
      } else if (draining_ && !reads_done_) {
        status = grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
      }
    }
  }
  if (start_write) StartWrite(&write_buf_);
  if (start_read) StartRead(&request_);
  if (finish) FinishWith(status);
}

void TrackReactor::BeginDrain() {
  bool finish;
  {
    absl::MutexLock lock(&mu_);
    draining_ = true;
    // With nothing left to answer or write, end now; the outstanding read then completes with
    // ok=false. Otherwise OnReadDone or OnWriteDone ends the stream once the answers are out.
    finish = !reads_done_ && ShouldFinishLocked();
  }
  if (finish) FinishWith(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
}

void TrackReactor::EndIfStalled(absl::Time now, absl::Duration limit) {
  if (context_ == nullptr) return;
  {
    absl::MutexLock lock(&mu_);
    if (finished_ || !writing_ || stall_cancelled_ || now - write_started_ < limit) return;
    stall_cancelled_ = true;
  }
  if (metrics_ != nullptr) metrics_->CountStalledStream();
  // The write in flight then completes with ok=false and the stream finishes as CANCELLED.
  context_->TryCancel();
}

void TrackReactor::OnDone() {
  AllCompleted();
  if (metrics_ != nullptr) {
    // A client that cancels ends the reads like a half-close does; by OnDone, gRPC knows which.
    const bool cancelled = finish_code_ == grpc::StatusCode::OK && context_ != nullptr && context_->IsCancelled();
    metrics_->CountRpc(RpcMethod::kTrack, cancelled ? grpc::StatusCode::CANCELLED : finish_code_);
  }
  if (registered_) drain_->Remove(this);
  if (holds_slot_) streams_->Release();
  if (metrics_ != nullptr) metrics_->StreamEnded();
  delete this;
}

}  // namespace headtrack::server
