#include "server/bench_service.h"

#include "absl/synchronization/mutex.h"
#include "server/ordered_reactor.h"

namespace headtrack::server {
namespace {

const grpc::Status kDraining(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");

class EchoReactor : public OrderedBidiReactor<v1::EchoMessage, v1::EchoMessage>, public Drainable {
 public:
  EchoReactor(Metrics* metrics, DrainRegistry* drain) : metrics_(metrics), drain_(drain) {
    if (drain_ != nullptr) {
      registered_ = drain_->Add(this);
      if (!registered_) {
        {
          absl::MutexLock lock(&mu_);
          finished_ = true;
        }
        Done(kDraining);
        return;
      }
    }
    StartRead(&read_buf_);
  }

  void OnReadDone(bool ok) override {
    ReadCompleted();
    bool start_write = false, start_read = false, finish = false;
    grpc::Status status;
    {
      absl::MutexLock lock(&mu_);
      if (!ok) {
        reads_done_ = true;
        finish = !writing_ && !held_ && !finished_;
        finished_ = finished_ || finish;
        status = end_status_;
      } else if (finished_) {
        // Finished (drained, or a write failed) while this read was outstanding: nothing is written.
      } else if (!writing_) {
        write_buf_.Swap(&read_buf_);
        writing_ = start_write = true;
        start_read = !draining_;
      } else {
        held_ = true;  // resume reading when the write in flight completes
      }
    }
    if (start_write) StartWrite(&write_buf_);
    if (start_read) StartRead(&read_buf_);
    if (finish) Done(status);
  }

  void OnWriteDone(bool ok) override {
    WriteCompleted();
    bool start_write = false, start_read = false, finish = false;
    grpc::Status status(grpc::StatusCode::CANCELLED, "the client went away");
    {
      absl::MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) {
        finish = !finished_;
        finished_ = true;
      } else if (held_) {
        held_ = false;
        write_buf_.Swap(&read_buf_);
        writing_ = start_write = true;
        start_read = !draining_;
      } else if ((reads_done_ || draining_) && !finished_) {
        finish = finished_ = true;
        status = end_status_;
      }
    }
    if (start_write) StartWrite(&write_buf_);
    if (start_read) StartRead(&read_buf_);
    if (finish) Done(status);
  }

  // Reads no more; the message in flight and a held one are still echoed, then the stream ends
  // with UNAVAILABLE (or OK when the client had already half-closed).
  void BeginDrain() override {
    bool finish = false;
    {
      absl::MutexLock lock(&mu_);
      draining_ = true;
      if (!reads_done_) end_status_ = kDraining;
      // With nothing to write, end now; the outstanding read then completes with ok=false.
      finish = !writing_ && !held_ && !finished_;
      finished_ = finished_ || finish;
    }
    if (finish) Done(kDraining);
  }

  void OnDone() override {
    AllCompleted();
    if (registered_) drain_->Remove(this);
    delete this;
  }

 private:
  void Done(const grpc::Status& status) {
    if (metrics_ != nullptr) metrics_->CountRpc(RpcMethod::kEcho, status.error_code());
    Finish(status);
  }

  Metrics* const metrics_;
  DrainRegistry* const drain_;
  bool registered_ = false;
  v1::EchoMessage read_buf_;
  absl::Mutex mu_;
  v1::EchoMessage write_buf_;
  bool writing_ = false, held_ = false, reads_done_ = false, draining_ = false, finished_ = false;
  // How the stream ends unless a write fails: OK, or UNAVAILABLE when drained before the client
  // half-closed.
  grpc::Status end_status_ ABSL_GUARDED_BY(mu_) = grpc::Status::OK;
};

}  // namespace

grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* BenchService::Echo(grpc::CallbackServerContext*) {
  return new EchoReactor(metrics_, drain_);
}

}  // namespace headtrack::server
