// The reactor of one Train call: collects the configuration and streamed sequence files, hands the
// job to the TrainingRunner, and streams its progress (coalesced: only the latest waits) and the
// final summary back.
// Thread safety: reactions and the runner's callbacks are serialized by mu_. The reactor finishes
// only after the runner is done with the job, then deletes itself in OnDone().
// Errors: INVALID_ARGUMENT for a malformed request stream, RESOURCE_EXHAUSTED beyond the upload
// limit, beyond the limit of open Train streams or for a full training queue, CANCELLED when the
// client cancels, UNAVAILABLE when the server drains (at once for a call still uploading; a
// submitted job is cancelled, and the call ends when the runner is done with it), the job's status
// otherwise. A configuration that TrainingRunner::CheckConfig()
// refuses, or a training queue that is full when the TrainConfig arrives, ends the call as soon as
// the TrainConfig is read, before any file is uploaded (a queue that fills up during the upload
// still ends it with RESOURCE_EXHAUSTED after the upload).
#ifndef HEADTRACK_SERVER_TRAIN_REACTOR_H_
#define HEADTRACK_SERVER_TRAIN_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <memory>
#include <optional>

#include "absl/synchronization/mutex.h"
#include "proto/headtrack.pb.h"
#include "server/drain_registry.h"
#include "server/metrics.h"
#include "server/ordered_reactor.h"
#include "server/stream_limiter.h"
#include "server/training_runner.h"

namespace headtrack::server {

class TrainReactor : public OrderedBidiReactor<v1::TrainRequest, v1::TrainResponse>, public Drainable {
 public:
  // `streams` (nullable): the slots of open Train streams; a stream that gets none ends at once.
  TrainReactor(TrainingRunner* runner, Metrics* metrics, DrainRegistry* drain, int64_t max_upload_bytes,
               StreamLimiter* streams = nullptr);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;
  void BeginDrain() override;

 private:
  ~TrainReactor() override = default;

  // Ends the call before any job was submitted; does nothing once the call is finished or its job
  // submitted (the runner still holds the reactor then).
  void FinishEarly(const grpc::Status& status);
  void OnProgress(const v1::TrainProgress& progress);
  void OnJobDone(const absl::StatusOr<v1::TrainSummary>& result);
  // Starts the next write or finishes, under mu_; returns what the caller must do outside the lock.
  enum class Next { kNothing, kWrite, kFinish };
  Next AdvanceLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Do(Next next);
  void FinishCounted(const grpc::Status& status);

  TrainingRunner* const runner_;
  Metrics* const metrics_;
  DrainRegistry* const drain_;
  const int64_t max_upload_bytes_;
  StreamLimiter* const streams_;
  bool holds_slot_ = false;
  bool registered_ = false;
  v1::TrainRequest request_;
  std::shared_ptr<TrainJob> job_ = std::make_shared<TrainJob>();
  bool have_config_ = false;
  int64_t upload_bytes_ = 0;

  absl::Mutex mu_;
  bool submitted_ ABSL_GUARDED_BY(mu_) = false;
  bool job_done_ ABSL_GUARDED_BY(mu_) = false;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool write_failed_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
  std::optional<v1::TrainResponse> pending_progress_ ABSL_GUARDED_BY(mu_);
  std::optional<v1::TrainResponse> pending_summary_ ABSL_GUARDED_BY(mu_);
  grpc::Status final_status_ ABSL_GUARDED_BY(mu_);
  v1::TrainResponse write_buf_ ABSL_GUARDED_BY(mu_);
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_TRAIN_REACTOR_H_
