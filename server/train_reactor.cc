#include "server/train_reactor.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/model_repository.h"
#include "server/status_util.h"

namespace headtrack::server {
namespace {

const grpc::Status kDraining(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");

}  // namespace

TrainReactor::TrainReactor(TrainingRunner* runner, Metrics* metrics, DrainRegistry* drain, int64_t max_upload_bytes,
                           StreamLimiter* streams)
    : runner_(runner), metrics_(metrics), drain_(drain), max_upload_bytes_(max_upload_bytes), streams_(streams) {
  // Every open Train stream may buffer up to max_upload_bytes of files, so their number is bounded
  // before anything is read.
  if (streams_ != nullptr) {
    holds_slot_ = streams_->TryAcquire();
    if (!holds_slot_) {
      FinishEarly(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                               absl::StrCat("the server's limit of ", streams_->max(), " open Train streams is reached")));
      return;
    }
  }
  registered_ = drain_->Add(this);
  if (!registered_) {
    FinishEarly(kDraining);
    return;
  }
  StartRead(&request_);
}

void TrainReactor::FinishCounted(const grpc::Status& status) {
  if (metrics_ != nullptr) metrics_->CountRpc(RpcMethod::kTrain, status.error_code());
  Finish(status);
}

void TrainReactor::FinishEarly(const grpc::Status& status) {
  {
    absl::MutexLock lock(&mu_);
    if (finished_ || submitted_) return;
    finished_ = true;
  }
  FinishCounted(status);
}

void TrainReactor::OnReadDone(bool ok) {
  ReadCompleted();
  if (!ok) {
    // The client half-closed (or went away): train on what arrived.
    if (!have_config_) {
      FinishEarly(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "the Train stream sent no TrainConfig"));
      return;
    }
    job_->on_progress = [this](const v1::TrainProgress& p) { OnProgress(p); };
    job_->on_done = [this](const absl::StatusOr<v1::TrainSummary>& r) { OnJobDone(r); };
    bool cancelled;
    bool draining;
    {
      absl::MutexLock lock(&mu_);
      if (finished_) return;  // a drain ended the call during the upload
      cancelled = job_->cancel;
      draining = draining_;
      finished_ = cancelled;
      submitted_ = !cancelled;
    }
    if (cancelled) {
      FinishCounted(draining ? kDraining : grpc::Status(grpc::StatusCode::CANCELLED, "training was cancelled"));
      return;
    }
    if (absl::Status s = runner_->Submit(job_); !s.ok()) {
      {
        absl::MutexLock lock(&mu_);
        submitted_ = false;
      }
      FinishEarly(ToGrpcStatus(s));
    }
    return;
  }
  if (metrics_ != nullptr) metrics_->AddReceivedBytes(static_cast<int64_t>(request_.ByteSizeLong()));
  upload_bytes_ += static_cast<int64_t>(request_.ByteSizeLong());
  if (upload_bytes_ > max_upload_bytes_) {
    FinishEarly(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                             absl::StrCat("the training upload exceeds ", max_upload_bytes_, " bytes")));
    return;
  }
  switch (request_.kind_case()) {
    case v1::TrainRequest::kConfig:
      if (have_config_) {
        FinishEarly(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "TrainConfig must be sent exactly once"));
        return;
      }
      have_config_ = true;
      job_->config = std::move(*request_.mutable_config());
      // What the configuration alone decides is refused now, before the client uploads anything.
      if (absl::Status s = runner_->CheckConfig(job_->config); !s.ok()) {
        FinishEarly(ToGrpcStatus(s));
        return;
      }
      if (absl::Status s = runner_->CheckQueue(); !s.ok()) {
        FinishEarly(ToGrpcStatus(s));
        return;
      }
      break;
    case v1::TrainRequest::kFile: {
      v1::SequenceFile* f = request_.mutable_file();
      if (!have_config_) {
        FinishEarly(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "the first Train message must be a TrainConfig"));
        return;
      }
      if (!ModelRepository::IsValidModelName(f->sequence_name()) || !IsSequenceFilePath(f->path())) {
        FinishEarly(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                 absl::StrCat("bad sequence file \"", f->sequence_name(), "/", f->path(), "\"")));
        return;
      }
      job_->files[f->sequence_name()][f->path()] = std::move(*f->mutable_contents());
      break;
    }
    default:
      FinishEarly(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "empty TrainRequest"));
      return;
  }
  request_.Clear();
  {
    absl::MutexLock lock(&mu_);
    if (finished_) return;  // a drain ended the call during the upload
  }
  StartRead(&request_);
}

void TrainReactor::OnProgress(const v1::TrainProgress& progress) {
  Next next;
  {
    absl::MutexLock lock(&mu_);
    if (write_failed_) return;
    v1::TrainResponse r;
    *r.mutable_progress() = progress;
    pending_progress_ = std::move(r);
    next = AdvanceLocked();
  }
  Do(next);
}

void TrainReactor::OnJobDone(const absl::StatusOr<v1::TrainSummary>& result) {
  Next next;
  {
    absl::MutexLock lock(&mu_);
    job_done_ = true;
    pending_progress_.reset();
    if (result.ok()) {
      v1::TrainResponse r;
      *r.mutable_summary() = *result;
      pending_summary_ = std::move(r);
      final_status_ = grpc::Status::OK;
    } else if (draining_ && absl::IsCancelled(result.status())) {
      final_status_ = kDraining;  // cancelled by the drain: the client may retry elsewhere
    } else {
      final_status_ = ToGrpcStatus(result.status());
    }
    next = AdvanceLocked();
  }
  // The runner is done with this reactor from here on.
  Do(next);
}

TrainReactor::Next TrainReactor::AdvanceLocked() {
  if (finished_ || writing_) return Next::kNothing;
  if (!write_failed_) {
    std::optional<v1::TrainResponse>* src = pending_summary_.has_value() ? &pending_summary_ : &pending_progress_;
    if (src->has_value()) {
      write_buf_ = std::move(**src);
      src->reset();
      writing_ = true;
      return Next::kWrite;
    }
  }
  if (job_done_) {
    finished_ = true;
    return Next::kFinish;
  }
  return Next::kNothing;
}

void TrainReactor::Do(Next next) {
  if (next == Next::kWrite) {
    StartWrite(&write_buf_);
  } else if (next == Next::kFinish) {
    grpc::Status status;
    {
      absl::MutexLock lock(&mu_);
      status = final_status_;
    }
    FinishCounted(status);
  }
}

void TrainReactor::OnWriteDone(bool ok) {
  WriteCompleted();
  Next next;
  {
    absl::MutexLock lock(&mu_);
    writing_ = false;
    if (!ok) {
      write_failed_ = true;
      job_->cancel = true;  // nobody is listening; stop wasting the trainer
    }
    next = AdvanceLocked();
  }
  Do(next);
}

void TrainReactor::OnCancel() { job_->cancel = true; }

void TrainReactor::BeginDrain() {
  {
    absl::MutexLock lock(&mu_);
    draining_ = true;
  }
  job_->cancel = true;
  // Still uploading: end now instead of when the client half-closes (the outstanding read then
  // completes with ok=false). A submitted job is cancelled and OnJobDone() ends the call.
  FinishEarly(kDraining);
}

void TrainReactor::OnDone() {
  AllCompleted();
  if (registered_) drain_->Remove(this);
  if (holds_slot_) streams_->Release();
  delete this;
}

}  // namespace headtrack::server
