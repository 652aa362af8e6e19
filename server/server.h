// A running headtrackd: the gRPC server (HeadTracker and Bench services, standard health), the
// metrics endpoint, the model repository with its poller, and the training runner. Optionally
// TLS or mutual TLS on the gRPC port (auth_tls.h), bearer tokens for tracking and for model
// management (auth.h), and a plaintext port that serves only grpc.health.v1 for probes that cannot
// speak TLS (Kubernetes' native gRPC probes).
// Thread safety: Start() and Shutdown() from one controlling thread; the accessors are thread-safe.
// Errors: Start() returns InvalidArgument for bad options or an unusable certificate, key or
// token file (naming it), Unavailable when an address cannot be bound; WaitUntilReady() returns
// the embedded model's training error.
#ifndef HEADTRACK_SERVER_SERVER_H_
#define HEADTRACK_SERVER_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "core/tracker.h"

namespace headtrack::server {

class AuthorizedBenchService;
class AuthorizedHeadTrackerService;
class BackgroundLoader;
class BenchService;
class DrainRegistry;
class HeadTrackerService;
class Metrics;
class ModelRepository;
class StallWatchdog;
class StreamLimiter;
class TokenAuthorizer;
class TrainingRunner;

// The longest --drain-timeout-s: a day.
inline constexpr double kMaxDrainTimeoutS = 24 * 3600;

struct ServerOptions {
  // gRPC listening address; port 0 picks a free port (see grpc_address()).
  std::string grpc_address = "0.0.0.0:50051";
  // Prometheus endpoint address; port 0 picks one; empty disables the endpoint.
  std::string metrics_address = "0.0.0.0:9464";
  // Repository root (<root>/<model>/<version>/model.htm); empty keeps models in memory.
  std::string model_repository;
  // With no repository, train and serve the built-in "default" model at startup.
  bool embedded_default = true;
  // Root for TrainConfig.data_root_sequences; empty refuses them.
  std::string data_root;
  // How often the repository is scanned for new versions; <= 0 disables polling.
  int poll_interval_ms = 1000;
  // Largest message received or sent; a larger one fails with RESOURCE_EXHAUSTED.
  int max_message_bytes = 8 << 20;
  // How long a graceful shutdown waits for calls in flight before cancelling them; 0..kMaxDrainTimeoutS.
  double drain_timeout_s = 10;
  // GRPC_ARG_MAX_CONNECTION_AGE_MS: connections are closed (gracefully) after this long so that
  // clients re-resolve and spread over replicas; 0 means no limit.
  int max_connection_age_ms = 0;
  // Highest versions of each model kept loaded; 0 keeps all.
  int max_versions = 3;
  // Trainer (and embedded simulator) threads.
  int training_threads = 1;
  // Simulator preset of the embedded default model (see embedded_model.h): "paper" or "quick".
  std::string embedded_preset = "paper";
  // Largest total upload of one Train call.
  int64_t max_upload_bytes = int64_t{1} << 30;
  // Open Track streams; the next one ends at once with RESOURCE_EXHAUSTED. 0 means no limit.
  int max_streams = 0;
  // Representatives each frame correlates and interpolates (TrackerOptions::max_candidates,
  // 1..256): fewer serve more frames per second, less accurately. (Choice: 48, half of local
  // tracking's 96. With the client on the same 2 cores, 4 unpaced streams got 8,151 to 8,359
  // frames/s from 48 and 6,487 to 6,750 from 96; at 200 streams x 30 fps, 96 barely kept up, with
  // p99 93 ms and 69.8 KB per stream, against 7.2 ms and 37.2 KB for 48 in the same run. 96 gains
  // about a point of success at IoU >= 0.7: README, "The number of candidates".)
  int max_candidates = 48;
  // Open Train streams (each may buffer up to max_upload_bytes); the next one ends at once with
  // RESOURCE_EXHAUSTED. 0 means no limit. The default covers the running job, the full training
  // queue and a few uploads in progress.
  int max_train_streams = 8;
  // A Track stream whose response has waited this long for the client to read it (the client
  // stopped reading; flow control holds the write) is cancelled, which frees its --max-streams
  // slot and its buffers. 0 disables.
  double write_stall_timeout_s = 60;
  // Inbound HTTP/2 flow-control window of each stream: the most a client can have in flight to
  // the server on one stream, and so the frames a stream that stops reading can park in it.
  // 0 lets gRPC grow windows without bound. The default holds 16 frames of 64x64 float32 metres.
  int stream_window_bytes = 256 << 10;
  // TLS on grpc_address: the PEM certificate chain and its unencrypted key; both empty serve
  // plaintext. With tls_client_ca_file (PEM CAs), clients must present a certificate they signed.
  std::string tls_cert_file;
  std::string tls_key_file;
  std::string tls_client_ca_file;
  // Files holding the bearer tokens (whitespace trimmed) of model management and of tracking; an
  // empty path leaves that role open. Which RPC takes which token: auth.h.
  std::string admin_token_file;
  std::string track_token_file;
  // Plaintext address serving nothing but grpc.health.v1 (same statuses as the main port); port 0
  // picks one; empty: none.
  std::string health_address;

  absl::Status Validate() const;
};

class HeadtrackServer {
 public:
  static absl::StatusOr<std::unique_ptr<HeadtrackServer>> Start(ServerOptions options);
  ~HeadtrackServer();  // Shutdown()

  // Blocks until the initial models are in: the first repository scan, or the embedded model.
  // Thread-safe. After a Shutdown() during startup it returns Unavailable, without waiting for the
  // embedded model's training (which Shutdown() cancels).
  absl::Status WaitUntilReady();

  // Actual bound addresses ("host:port"); metrics_address() is "" without an endpoint.
  const std::string& grpc_address() const { return grpc_address_; }
  const std::string& metrics_address() const;
  int grpc_port() const { return grpc_port_; }
  // "" without a health port.
  const std::string& health_address() const { return health_address_; }
  // "headtrackd ready grpc=HOST:PORT metrics=HOST:PORT|off [health=HOST:PORT] models=NAME:VERSION,...|none"
  // (health= only with a health port).
  std::string ReadyLine() const;

  ModelRepository& repository() { return *repository_; }
  Metrics& metrics() { return *metrics_; }
  grpc::Server& grpc_server() { return *server_; }

  // Graceful drain: health NOT_SERVING, new calls refused with UNAVAILABLE, open streams answer
  // what they have read and end with UNAVAILABLE, training is cancelled (also the embedded
  // model's, during startup); calls still open after drain_timeout_s are cancelled. Idempotent.
  // May be called while another thread waits in WaitUntilReady().
  void Shutdown();

 private:
  HeadtrackServer() = default;
  // Applies the repository's current versions to health and the served-versions metric. Notices
  // come from several threads (the loader, the trainer); each takes its snapshot under
  // changes_mu_, so the last one applied is always the newest.
  void OnModelsChanged();
  // Both health services (main and health port), for "" and headtrack.v1.HeadTracker.
  void SetHealth(bool serving);

  ServerOptions options_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<ModelRepository> repository_;
  std::unique_ptr<TrainingRunner> runner_;
  std::unique_ptr<DrainRegistry> drain_;
  std::unique_ptr<StreamLimiter> streams_;
  std::unique_ptr<StreamLimiter> train_streams_;
  std::unique_ptr<StallWatchdog> watchdog_;
  std::unique_ptr<BackgroundLoader> loader_;
  std::unique_ptr<HeadTrackerService> service_;
  std::unique_ptr<BenchService> bench_;
  std::unique_ptr<TokenAuthorizer> authorizer_;
  std::unique_ptr<AuthorizedHeadTrackerService> authorized_service_;
  std::unique_ptr<AuthorizedBenchService> authorized_bench_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<grpc::CallbackGenericService> health_only_;
  std::unique_ptr<grpc::Server> health_server_;
  std::string grpc_address_;
  int grpc_port_ = 0;
  std::string health_address_;

  absl::Notification ready_;
  // Set by Shutdown(): stops the embedded model's training.
  std::atomic<bool> stopping_{false};
  // Serializes OnModelsChanged(); taken before mu_ (and while the repository may hold its io_mu_).
  absl::Mutex changes_mu_;
  absl::Mutex mu_;
  absl::Status ready_status_ ABSL_GUARDED_BY(mu_);
  bool shut_down_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_SERVER_H_
