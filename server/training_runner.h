// Runs training jobs one at a time on a dedicated thread, never on the threads that serve
// tracking: gathers the sequences (streamed files or directories under the data root), trains with
// core's TrainModel, and publishes the result as the model's next version.
// Thread safety: Submit(), CancelAll() and Stop() are thread-safe. A job's callbacks run on the
// runner's thread; on_done is called exactly once per submitted job.
// Errors: Submit() and CheckQueue() return ResourceExhausted when the queue is full and Unavailable
// after Stop(); CheckConfig() returns InvalidArgument for a configuration no job could run with.
// A job ends with InvalidArgument for a bad configuration or sequence, NotFound for a missing data
// root sequence, PermissionDenied for one that a symbolic link leads out of the data root,
// FailedPrecondition for data root sequences without a --data-root, Cancelled when cancelled, or
// core's training errors.
#ifndef HEADTRACK_SERVER_TRAINING_RUNNER_H_
#define HEADTRACK_SERVER_TRAINING_RUNNER_H_

#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "proto/headtrack.pb.h"
#include "server/metrics.h"
#include "server/model_repository.h"

namespace headtrack::server {

struct TrainJob {
  v1::TrainConfig config;
  // Streamed sequence directories: sequence name -> path inside the directory -> bytes.
  std::map<std::string, std::map<std::string, std::string>> files;
  std::atomic<bool> cancel{false};
  std::function<void(const v1::TrainProgress&)> on_progress;
  std::function<void(const absl::StatusOr<v1::TrainSummary>&)> on_done;
};

struct TrainingRunnerOptions {
  // Root that TrainConfig.data_root_sequences are relative to; empty refuses them.
  std::string data_root;
  // Trainer threads when the request asks for 0.
  int default_threads = 1;
  // Jobs waiting behind the running one.
  size_t max_queued = 4;
};

// True for a streamed file path a sequence directory may hold: sequence.json, labels.csv,
// depth/<digits>.png.
bool IsSequenceFilePath(const std::string& path);

class TrainingRunner {
 public:
  // `repository` and `metrics` (nullable) must outlive the runner. Uploads are unpacked in
  // <temp>/headtrackd-train-*; the runner first removes such directories over 6 hours old, left by
  // a server killed mid-training.
  TrainingRunner(TrainingRunnerOptions options, ModelRepository* repository, Metrics* metrics);
  ~TrainingRunner();  // Stop()

  absl::Status Submit(std::shared_ptr<TrainJob> job);
  // The checks of a job's configuration that need no sequence: a valid model_name, threads in
  // 0..default_threads, and trainer options that TrainerOptions::Validate() accepts. Returns the
  // error (same code and message) that the job itself would end with, so that a caller can refuse
  // a job before gathering its sequences.
  absl::Status CheckConfig(const v1::TrainConfig& config) const;
  // What Submit() would return now for the queue (OK when a job would be queued). A snapshot: the
  // queue may fill up or drain before the next Submit().
  absl::Status CheckQueue();
  // Cancels the running job and every queued one (they finish with Cancelled).
  void CancelAll();
  // CancelAll(), then waits for the thread.
  void Stop();

 private:
  void Loop();
  absl::Status CheckQueueLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<v1::TrainSummary> Run(TrainJob& job);

  const TrainingRunnerOptions options_;
  ModelRepository* const repository_;
  Metrics* const metrics_;
  absl::Mutex mu_;
  std::deque<std::shared_ptr<TrainJob>> queue_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<TrainJob> running_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_TRAINING_RUNNER_H_
