#include "server/metrics.h"

#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include <exception>
#include <set>

#include "absl/strings/str_cat.h"
#include "server/status_util.h"

namespace headtrack::server {
namespace {

// Frame stages take microseconds to milliseconds: 1 us .. 100 ms, roughly 1-2.5-5 per decade.
const prometheus::Histogram::BucketBoundaries& FrameBuckets() {
  static const auto* const kBuckets = new prometheus::Histogram::BucketBoundaries{
      1e-6, 2.5e-6, 5e-6, 1e-5, 2.5e-5, 5e-5, 1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3, 1e-2, 2.5e-2, 5e-2, 0.1};
  return *kBuckets;
}

const prometheus::Histogram::BucketBoundaries& TrainingBuckets() {
  static const auto* const kBuckets =
      new prometheus::Histogram::BucketBoundaries{0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300, 600, 1800};
  return *kBuckets;
}

int StatusIndex(bool error, TrackStatus status) {
  if (error) return 3;
  switch (status) {
    case TrackStatus::kTracking:
      return 0;
    case TrackStatus::kLost:
      return 1;
    case TrackStatus::kNoPerson:
      return 2;
  }
  return 3;
}

}  // namespace

const char* RpcMethodName(RpcMethod method) {
  switch (method) {
    case RpcMethod::kTrack:
      return "Track";
    case RpcMethod::kTrackFrame:
      return "TrackFrame";
    case RpcMethod::kTrain:
      return "Train";
    case RpcMethod::kListModels:
      return "ListModels";
    case RpcMethod::kGetModel:
      return "GetModel";
    case RpcMethod::kLoadModel:
      return "LoadModel";
    case RpcMethod::kUnloadModel:
      return "UnloadModel";
    case RpcMethod::kEcho:
      return "Echo";
  }
  return "unknown";
}

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()) {}

Metrics::~Metrics() { exposer_.reset(); }

absl::StatusOr<std::unique_ptr<Metrics>> Metrics::Create(const std::string& address) {
  std::unique_ptr<Metrics> m(new Metrics());
  try {
    prometheus::Registry& r = *m->registry_;
    auto& frames = prometheus::BuildCounter()
                       .Name("headtrack_frames_total")
                       .Help("Frames answered, by tracking status (error: answered with an in-band error).")
                       .Register(r);
    const char* kStatuses[] = {"tracking", "lost", "no_person", "error"};
    for (int i = 0; i < 4; ++i) m->frames_[i] = &frames.Add({{"status", kStatuses[i]}});

    auto& latency = prometheus::BuildHistogram()
                        .Name("headtrack_frame_latency_seconds")
                        .Help("Server-side processing time of one frame, by stage (total: all stages).")
                        .Register(r);
    const char* kStages[] = {"decode", "reduce", "segment", "match", "correlate", "total"};
    for (int i = 0; i < 6; ++i) m->frame_latency_[i] = &latency.Add({{"stage", kStages[i]}}, FrameBuckets());

    m->rpcs_ = &prometheus::BuildCounter()
                    .Name("headtrack_rpcs_total")
                    .Help("Finished RPCs by method and status code.")
                    .Register(r);
    m->received_bytes_ = &prometheus::BuildCounter()
                              .Name("headtrack_received_bytes_total")
                              .Help("Serialized request bytes received by Track, TrackFrame and Train.")
                              .Register(r)
                              .Add({});
    auto& loads = prometheus::BuildCounter()
                      .Name("headtrack_model_loads_total")
                      .Help("Model versions read from the repository, by outcome.")
                      .Register(r);
    m->loads_ok_ = &loads.Add({{"outcome", "ok"}});
    m->loads_failed_ = &loads.Add({{"outcome", "failed"}});
    m->training_runs_ = &prometheus::BuildCounter()
                             .Name("headtrack_training_runs_total")
                             .Help("Training runs by outcome (ok, failed, cancelled).")
                             .Register(r);
    m->training_duration_ = &prometheus::BuildHistogram()
                                 .Name("headtrack_training_duration_seconds")
                                 .Help("Wall time of training runs, including loading the sequences.")
                                 .Register(r)
                                 .Add({}, TrainingBuckets());
    m->active_streams_ = &prometheus::BuildGauge()
                              .Name("headtrack_active_streams")
                              .Help("Track streams currently open.")
                              .Register(r)
                              .Add({});
    m->stalled_streams_ = &prometheus::BuildCounter()
                               .Name("headtrack_stalled_streams_total")
                               .Help("Track streams cancelled because their client stopped reading responses.")
                               .Register(r)
                               .Add({});
    m->version_info_ = &prometheus::BuildGauge()
                            .Name("headtrack_model_version_info")
                            .Help("1 for every model version that is serving.")
                            .Register(r);
    if (!address.empty()) {
      m->exposer_ = std::make_unique<prometheus::Exposer>(address);
      m->exposer_->RegisterCollectable(m->registry_);
      const std::vector<int> ports = m->exposer_->GetListeningPorts();
      if (ports.empty()) return absl::UnavailableError(absl::StrCat("metrics endpoint ", address, " is not listening"));
      const size_t colon = address.rfind(':');
      m->bound_address_ = absl::StrCat(address.substr(0, colon), ":", ports.front());
    }
  } catch (const std::invalid_argument& e) {
    return absl::InvalidArgumentError(absl::StrCat("metrics: ", e.what()));
  } catch (const std::exception& e) {
    return absl::UnavailableError(absl::StrCat("metrics endpoint ", address, ": ", e.what()));
  }
  return m;
}

void Metrics::ObserveFrame(bool error, TrackStatus status, std::optional<double> decode_us, const StageTimes& times,
                           double total_us) {
  frames_[StatusIndex(error, status)]->Increment();
  if (decode_us.has_value()) frame_latency_[0]->Observe(*decode_us * 1e-6);
  if (!error) {
    frame_latency_[1]->Observe(times.reduce_us * 1e-6);
    frame_latency_[2]->Observe(times.segment_us * 1e-6);
    frame_latency_[3]->Observe(times.match_us * 1e-6);
    frame_latency_[4]->Observe(times.correlate_us * 1e-6);
  }
  frame_latency_[5]->Observe(total_us * 1e-6);
}

void Metrics::CountRpc(RpcMethod method, grpc::StatusCode code) {
  rpcs_->Add({{"method", RpcMethodName(method)}, {"code", GrpcCodeName(code)}}).Increment();
}

void Metrics::AddReceivedBytes(int64_t bytes) { received_bytes_->Increment(static_cast<double>(bytes)); }

void Metrics::CountModelLoad(bool ok) { (ok ? loads_ok_ : loads_failed_)->Increment(); }

void Metrics::ObserveTrainingRun(const std::string& outcome, double seconds) {
  training_runs_->Add({{"outcome", outcome}}).Increment();
  training_duration_->Observe(seconds);
}

void Metrics::StreamStarted() { active_streams_->Increment(); }
void Metrics::StreamEnded() { active_streams_->Decrement(); }

void Metrics::CountStalledStream() { stalled_streams_->Increment(); }

void Metrics::SetServedVersions(const std::vector<std::pair<std::string, int64_t>>& versions) {
  absl::MutexLock lock(&versions_mu_);
  const std::set<std::pair<std::string, int64_t>> wanted(versions.begin(), versions.end());
  for (auto it = version_gauges_.begin(); it != version_gauges_.end();) {
    if (wanted.count(it->first) == 0) {
      version_info_->Remove(it->second);
      it = version_gauges_.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& v : wanted) {
    if (version_gauges_.count(v) > 0) continue;
    prometheus::Gauge* g = &version_info_->Add({{"model", v.first}, {"version", absl::StrCat(v.second)}});
    g->Set(1);
    version_gauges_[v] = g;
  }
}

std::string Metrics::Serialize() const {
  prometheus::TextSerializer serializer;
  return serializer.Serialize(registry_->Collect());
}

}  // namespace headtrack::server
