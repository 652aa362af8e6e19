#include "server/headtracker_service.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "server/status_util.h"
#include "server/track_reactor.h"
#include "server/track_session.h"
#include "server/train_reactor.h"

namespace headtrack::server {
namespace {

const grpc::Status kDraining(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");

v1::ModelState ToProto(ModelState s) {
  switch (s) {
    case ModelState::kLoading:
      return v1::MODEL_STATE_LOADING;
    case ModelState::kAvailable:
      return v1::MODEL_STATE_AVAILABLE;
    case ModelState::kFailed:
      return v1::MODEL_STATE_FAILED;
    case ModelState::kUnloading:
      return v1::MODEL_STATE_UNLOADING;
  }
  return v1::MODEL_STATE_UNSPECIFIED;
}

void ToProto(const ModelStatus& in, v1::ModelStatus* out) {
  out->set_name(in.name);
  out->set_latest_available_version(in.latest_available);
  for (const VersionStatus& v : in.versions) {
    v1::ModelVersionStatus* p = out->add_versions();
    p->set_version(v.version);
    p->set_state(ToProto(v.state));
    p->set_error(v.error);
  }
}

}  // namespace

grpc::ServerUnaryReactor* HeadTrackerService::Done(grpc::CallbackServerContext* context, RpcMethod method,
                                                   const grpc::Status& status) {
  if (deps_.metrics != nullptr) deps_.metrics->CountRpc(method, status.error_code());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* HeadTrackerService::Track(grpc::CallbackServerContext* context) {
  return new TrackReactor(deps_.repository, deps_.metrics, deps_.drain, deps_.streams, context, deps_.max_candidates);
}

grpc::ServerUnaryReactor* HeadTrackerService::TrackFrame(grpc::CallbackServerContext* context,
                                                         const v1::TrackFrameRequest* request,
                                                         v1::TrackResponse* response) {
  if (deps_.drain->draining()) return Done(context, RpcMethod::kTrackFrame, kDraining);
  if (deps_.metrics != nullptr) deps_.metrics->AddReceivedBytes(static_cast<int64_t>(request->ByteSizeLong()));
  // Inline like a stream's frame: tens of microseconds, nothing that blocks.
  TrackSession session(deps_.repository, deps_.metrics, deps_.max_candidates);
  if (absl::Status s = session.Configure(request->config()); !s.ok()) {
    return Done(context, RpcMethod::kTrackFrame, ToGrpcStatus(s));
  }
  *response = session.Process(request->frame(), request->has_previous_window() ? &request->previous_window() : nullptr);
  if (response->has_error()) {
    const grpc::Status status(static_cast<grpc::StatusCode>(response->error().code()), response->error().message());
    response->Clear();
    return Done(context, RpcMethod::kTrackFrame, status);
  }
  return Done(context, RpcMethod::kTrackFrame, grpc::Status::OK);
}

grpc::ServerBidiReactor<v1::TrainRequest, v1::TrainResponse>* HeadTrackerService::Train(grpc::CallbackServerContext*) {
  return new TrainReactor(deps_.runner, deps_.metrics, deps_.drain, deps_.max_upload_bytes, deps_.train_streams);
}

grpc::ServerUnaryReactor* HeadTrackerService::ListModels(grpc::CallbackServerContext* context,
                                                         const v1::ListModelsRequest*,
                                                         v1::ListModelsResponse* response) {
  for (const ModelStatus& m : deps_.repository->List()) ToProto(m, response->add_models());
  return Done(context, RpcMethod::kListModels, grpc::Status::OK);
}

grpc::ServerUnaryReactor* HeadTrackerService::GetModel(grpc::CallbackServerContext* context,
                                                       const v1::GetModelRequest* request,
                                                       v1::GetModelResponse* response) {
  absl::StatusOr<ServedModel> served = deps_.repository->Resolve(request->name(), request->version());
  if (!served.ok()) return Done(context, RpcMethod::kGetModel, ToGrpcStatus(served.status()));
  const Model& m = *served->model;
  response->set_name(served->name);
  response->set_version(served->version);
  response->set_state(v1::MODEL_STATE_AVAILABLE);
  response->set_working_width_px(m.config().working_width);
  response->set_working_height_px(m.config().working_height);
  v1::Intrinsics* k = response->mutable_working_intrinsics();
  k->set_fx_px(m.config().working_intrinsics.fx_px);
  k->set_fy_px(m.config().working_intrinsics.fy_px);
  k->set_cx_px(m.config().working_intrinsics.cx_px);
  k->set_cy_px(m.config().working_intrinsics.cy_px);
  response->set_representatives(m.summary().representatives);
  response->set_negative_representatives(m.summary().negative_representatives);
  response->set_has_orientation(m.config().has_orientation);
  response->set_memory_bytes(static_cast<int64_t>(m.MemoryBytes()));
  const TrainingSummary& t = m.summary();
  v1::TrainSummary* s = response->mutable_training();
  s->set_model_name(served->name);
  s->set_model_version(served->version);
  s->set_sequences(t.sequences);
  s->set_frames(t.frames);
  s->set_visible_frames(t.visible_frames);
  s->set_location_buckets(t.location_buckets);
  s->set_representatives(t.representatives);
  s->set_negative_representatives(t.negative_representatives);
  s->set_train_seconds(t.train_seconds);
  s->set_subjects(t.subjects);
  response->set_training_options_text(m.config().training_options_text);
  response->set_description(m.Describe());
  return Done(context, RpcMethod::kGetModel, grpc::Status::OK);
}

grpc::ServerUnaryReactor* HeadTrackerService::LoadModel(grpc::CallbackServerContext* context,
                                                        const v1::LoadModelRequest* request,
                                                        v1::LoadModelResponse* response) {
  if (deps_.drain->draining()) return Done(context, RpcMethod::kLoadModel, kDraining);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  const std::string name = request->name();
  ModelRepository* repository = deps_.repository;
  Metrics* metrics = deps_.metrics;
  deps_.loader->Post([reactor, name, repository, metrics, response](bool run) {
    grpc::Status status = kDraining;
    if (run) {
      absl::Status s = repository->LoadModel(name);
      if (s.ok()) {
        absl::StatusOr<ModelStatus> st = repository->GetStatus(name);
        if (st.ok()) ToProto(*st, response->mutable_status());
        s = st.status();
      }
      status = ToGrpcStatus(s);
    }
    if (metrics != nullptr) metrics->CountRpc(RpcMethod::kLoadModel, status.error_code());
    reactor->Finish(status);
  });
  return reactor;
}

grpc::ServerUnaryReactor* HeadTrackerService::UnloadModel(grpc::CallbackServerContext* context,
                                                          const v1::UnloadModelRequest* request,
                                                          v1::UnloadModelResponse* response) {
  if (deps_.drain->draining()) return Done(context, RpcMethod::kUnloadModel, kDraining);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  const std::string name = request->name();
  const int64_t version = request->version();
  ModelRepository* repository = deps_.repository;
  Metrics* metrics = deps_.metrics;
  deps_.loader->Post([reactor, name, version, repository, metrics, response](bool run) {
    grpc::Status status = kDraining;
    if (run) {
      absl::Status s = repository->UnloadModel(name, version);
      if (s.ok()) {
        absl::StatusOr<ModelStatus> st = repository->GetStatus(name);
        if (st.ok()) ToProto(*st, response->mutable_status());
      }
      status = ToGrpcStatus(s);
    }
    if (metrics != nullptr) metrics->CountRpc(RpcMethod::kUnloadModel, status.error_code());
    reactor->Finish(status);
  });
  return reactor;
}

}  // namespace headtrack::server
