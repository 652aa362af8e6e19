// The service's Prometheus metrics and, optionally, the HTTP endpoint that exposes them.
// Thread safety: every method may be called from any thread.
// Errors: Create() returns Unavailable when the metrics address cannot be bound and InvalidArgument
// for an address prometheus-cpp rejects; prometheus-cpp's exceptions never leave this class.
#ifndef HEADTRACK_SERVER_METRICS_H_
#define HEADTRACK_SERVER_METRICS_H_

#include <grpcpp/support/status.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/tracker.h"
#include "core/types.h"

namespace prometheus {
class Counter;
class Exposer;
class Gauge;
class Histogram;
class Registry;
template <typename T>
class Family;
}  // namespace prometheus

namespace headtrack::server {

// The RPC methods, a fixed label set.
enum class RpcMethod { kTrack, kTrackFrame, kTrain, kListModels, kGetModel, kLoadModel, kUnloadModel, kEcho };
const char* RpcMethodName(RpcMethod method);

class Metrics {
 public:
  // `address` ("host:port", port 0 picks one) starts an HTTP endpoint serving /metrics; empty means
  // metrics are collected but not exposed.
  static absl::StatusOr<std::unique_ptr<Metrics>> Create(const std::string& address);
  ~Metrics();  // stops the endpoint before the metrics it reads go away

  // "host:port" actually bound, or "" when not exposed.
  const std::string& bound_address() const { return bound_address_; }

  // One answered frame. `error` frames count under status="error". `decode_us` is the decode
  // stage's time, or nullopt for a frame that failed before it was decoded (no decode stage is
  // recorded then); `times` are recorded for frames without `error` only.
  void ObserveFrame(bool error, TrackStatus status, std::optional<double> decode_us, const StageTimes& times,
                    double total_us);
  void CountRpc(RpcMethod method, grpc::StatusCode code);
  void AddReceivedBytes(int64_t bytes);
  void CountModelLoad(bool ok);
  // outcome: "ok", "failed" or "cancelled".
  void ObserveTrainingRun(const std::string& outcome, double seconds);
  void StreamStarted();
  void StreamEnded();
  // A Track stream cancelled because its client stopped reading (--write-stall-timeout-s).
  void CountStalledStream();
  // Replaces the info-style gauge's series with one per (model, version) that is serving.
  void SetServedVersions(const std::vector<std::pair<std::string, int64_t>>& versions);

  // The text exposition of everything, as the endpoint would serve it (for tests and logs).
  std::string Serialize() const;

 private:
  Metrics();

  std::shared_ptr<prometheus::Registry> registry_;
  // status: tracking, lost, no_person, error.
  std::array<prometheus::Counter*, 4> frames_{};
  // stage: decode, reduce, segment, match, correlate, total.
  std::array<prometheus::Histogram*, 6> frame_latency_{};
  prometheus::Family<prometheus::Counter>* rpcs_ = nullptr;
  prometheus::Counter* received_bytes_ = nullptr;
  prometheus::Counter* loads_ok_ = nullptr;
  prometheus::Counter* loads_failed_ = nullptr;
  prometheus::Family<prometheus::Counter>* training_runs_ = nullptr;
  prometheus::Histogram* training_duration_ = nullptr;
  prometheus::Gauge* active_streams_ = nullptr;
  prometheus::Counter* stalled_streams_ = nullptr;
  prometheus::Family<prometheus::Gauge>* version_info_ = nullptr;

  absl::Mutex versions_mu_;
  std::map<std::pair<std::string, int64_t>, prometheus::Gauge*> version_gauges_ ABSL_GUARDED_BY(versions_mu_);

  std::string bound_address_;
  // Last member, and reset first in the destructor: the endpoint reads the registry.
  std::unique_ptr<prometheus::Exposer> exposer_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_METRICS_H_
