#include "server/bench_service.h"

#include "absl/synchronization/mutex.h"
#include "server/ordered_reactor.h"

namespace headtrack::server {
namespace {

class EchoReactor : public OrderedBidiReactor<v1::EchoMessage, v1::EchoMessage> {
 public:
  explicit EchoReactor(Metrics* metrics) : metrics_(metrics) { StartRead(&read_buf_); }

  void OnReadDone(bool ok) override {
    ReadCompleted();
    bool start_write = false, start_read = false, finish = false;
    {
      absl::MutexLock lock(&mu_);
      if (!ok) {
        reads_done_ = true;
        finish = !writing_ && !held_ && !finished_;
        finished_ = finished_ || finish;
      } else if (!writing_) {
        write_buf_.Swap(&read_buf_);
        writing_ = start_write = start_read = true;
      } else {
        held_ = true;  // resume reading when the write in flight completes
      }
    }
    if (start_write) StartWrite(&write_buf_);
    if (start_read) StartRead(&read_buf_);
    if (finish) Done(grpc::Status::OK);
  }

  void OnWriteDone(bool ok) override {
    WriteCompleted();
    bool start_write = false, start_read = false, finish = false;
    {
      absl::MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) {
        finish = !finished_;
        finished_ = true;
      } else if (held_) {
        held_ = false;
        write_buf_.Swap(&read_buf_);
        writing_ = start_write = start_read = true;
      } else if (reads_done_ && !finished_) {
        finish = finished_ = true;
      }
    }
    if (start_write) StartWrite(&write_buf_);
    if (start_read) StartRead(&read_buf_);
    if (finish) Done(ok ? grpc::Status::OK : grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
  }

  void OnDone() override {
    AllCompleted();
    delete this;
  }

 private:
  void Done(const grpc::Status& status) {
    if (metrics_ != nullptr) metrics_->CountRpc(RpcMethod::kEcho, status.error_code());
    Finish(status);
  }

  Metrics* const metrics_;
  v1::EchoMessage read_buf_;
  absl::Mutex mu_;
  v1::EchoMessage write_buf_;
  bool writing_ = false, held_ = false, reads_done_ = false, finished_ = false;
};

}  // namespace

grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* BenchService::Echo(grpc::CallbackServerContext*) {
  return new EchoReactor(metrics_);
}

}  // namespace headtrack::server
