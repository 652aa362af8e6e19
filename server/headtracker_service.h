// headtrack.v1.HeadTracker on gRPC's callback API: Track and Train streams get their own reactors;
// the quick unary calls run inline; LoadModel / UnloadModel run on the background loader.
// Thread safety: the service holds no per-call state; everything it points to is thread-safe.
// Errors: absl statuses from the repository and runner, mapped by status_util; UNAVAILABLE once the
// server drains.
#ifndef HEADTRACK_SERVER_HEADTRACKER_SERVICE_H_
#define HEADTRACK_SERVER_HEADTRACKER_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>

#include "core/tracker.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/background_loader.h"
#include "server/drain_registry.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "server/stream_limiter.h"
#include "server/training_runner.h"

namespace headtrack::server {

struct ServiceDeps {
  ModelRepository* repository = nullptr;
  Metrics* metrics = nullptr;  // may be null
  DrainRegistry* drain = nullptr;
  TrainingRunner* runner = nullptr;
  BackgroundLoader* loader = nullptr;
  // Largest total upload of one Train call.
  int64_t max_upload_bytes = int64_t{1} << 30;
  // Open Track streams beyond the limit end at once with RESOURCE_EXHAUSTED.
  StreamLimiter* streams = nullptr;
  // The same for open Train streams.
  StreamLimiter* train_streams = nullptr;
  // TrackerOptions::max_candidates of every Track stream and TrackFrame call.
  int max_candidates = TrackerOptions{}.max_candidates;
};

class HeadTrackerService final : public v1::HeadTracker::CallbackService {
 public:
  explicit HeadTrackerService(ServiceDeps deps) : deps_(deps) {}

  grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* Track(grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* TrackFrame(grpc::CallbackServerContext* context, const v1::TrackFrameRequest* request,
                                       v1::TrackResponse* response) override;
  grpc::ServerBidiReactor<v1::TrainRequest, v1::TrainResponse>* Train(grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* context, const v1::ListModelsRequest* request,
                                       v1::ListModelsResponse* response) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* context, const v1::GetModelRequest* request,
                                     v1::GetModelResponse* response) override;
  grpc::ServerUnaryReactor* LoadModel(grpc::CallbackServerContext* context, const v1::LoadModelRequest* request,
                                      v1::LoadModelResponse* response) override;
  grpc::ServerUnaryReactor* UnloadModel(grpc::CallbackServerContext* context, const v1::UnloadModelRequest* request,
                                        v1::UnloadModelResponse* response) override;

 private:
  grpc::ServerUnaryReactor* Done(grpc::CallbackServerContext* context, RpcMethod method, const grpc::Status& status);

  const ServiceDeps deps_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_HEADTRACKER_SERVICE_H_
