#include "server/auth.h"

#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace headtrack::server {
namespace {

constexpr char kBearer[] = "bearer ";

// A stream call refused before it started: finishes at once and deletes itself.
template <typename Request, typename Response>
class RefusedStream : public grpc::ServerBidiReactor<Request, Response> {
 public:
  explicit RefusedStream(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

void Count(Metrics* metrics, RpcMethod method) {
  if (metrics != nullptr) metrics->CountRpc(method, grpc::StatusCode::UNAUTHENTICATED);
}

grpc::ServerUnaryReactor* Refuse(grpc::CallbackServerContext* context, Metrics* metrics, RpcMethod method,
                                 const grpc::Status& status) {
  Count(metrics, method);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

}  // namespace

absl::StatusOr<std::string> ReadTokenFile(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read \"", path, "\""));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read \"", path, "\""));
  const std::string token(absl::StripAsciiWhitespace(contents.str()));
  if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(flag, ": \"", path, "\" holds no token"));
  for (char c : token) {
    // What an HTTP/2 header value may carry; a newline inside would never match what clients send.
    if (static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7e) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": the token in \"", path, "\" must be printable ASCII without spaces"));
    }
  }
  return token;
}

bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  // Every byte of `a` is visited whatever `b` is; the lengths are not secret.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i) {
    const unsigned char other = b.empty() ? 0 : static_cast<unsigned char>(b[i % b.size()]);
    diff |= static_cast<unsigned char>(a[i]) ^ other;
  }
  return diff == 0;
}

grpc::Status TokenAuthorizer::Check(const grpc::CallbackServerContext& context, AuthRole role,
                                    absl::string_view method) const {
  const bool admin = role == AuthRole::kAdmin || role == AuthRole::kTrackOrAdmin;
  const bool track = role == AuthRole::kTrack || role == AuthRole::kTrackOrAdmin;
  // Open only when no role this method accepts has a token.
  if ((!admin || admin_token_.empty()) && (!track || track_token_.empty())) return grpc::Status::OK;
  const char* needs = role == AuthRole::kAdmin   ? "the admin token"
                      : role == AuthRole::kTrack ? "the track token"
                      : admin_token_.empty()     ? "the track token"
                      : track_token_.empty()     ? "the admin token"
                                                 : "the track or the admin token";
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        absl::StrCat(method, " needs ", needs, ": send \"authorization: Bearer <token>\" metadata"));
  }
  const absl::string_view value(it->second.data(), it->second.size());
  if (value.size() < sizeof(kBearer) - 1 || !absl::EqualsIgnoreCase(value.substr(0, sizeof(kBearer) - 1), kBearer)) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        absl::StrCat(method, ": the authorization metadata must be \"Bearer <token>\""));
  }
  const absl::string_view token = absl::StripAsciiWhitespace(value.substr(sizeof(kBearer) - 1));
  // Both comparisons always run.
  const bool admin_ok = admin && !admin_token_.empty() && ConstantTimeEquals(admin_token_, token);
  const bool track_ok = track && !track_token_.empty() && ConstantTimeEquals(track_token_, token);
  if (admin_ok || track_ok) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                      absl::StrCat(method, " needs ", needs, "; the bearer token sent is not it"));
}

grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* AuthorizedHeadTrackerService::Track(
    grpc::CallbackServerContext* context) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kTrack, "Track"); !s.ok()) {
    Count(metrics_, RpcMethod::kTrack);
    return new RefusedStream<v1::TrackRequest, v1::TrackResponse>(s);
  }
  return inner_->Track(context);
}

grpc::ServerUnaryReactor* AuthorizedHeadTrackerService::TrackFrame(grpc::CallbackServerContext* context,
                                                                   const v1::TrackFrameRequest* request,
                                                                   v1::TrackResponse* response) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kTrack, "TrackFrame"); !s.ok()) {
    return Refuse(context, metrics_, RpcMethod::kTrackFrame, s);
  }
  return inner_->TrackFrame(context, request, response);
}

grpc::ServerBidiReactor<v1::TrainRequest, v1::TrainResponse>* AuthorizedHeadTrackerService::Train(
    grpc::CallbackServerContext* context) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kAdmin, "Train"); !s.ok()) {
    Count(metrics_, RpcMethod::kTrain);
    return new RefusedStream<v1::TrainRequest, v1::TrainResponse>(s);
  }
  return inner_->Train(context);
}

grpc::ServerUnaryReactor* AuthorizedHeadTrackerService::ListModels(grpc::CallbackServerContext* context,
                                                                   const v1::ListModelsRequest* request,
                                                                   v1::ListModelsResponse* response) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kTrackOrAdmin, "ListModels"); !s.ok()) {
    return Refuse(context, metrics_, RpcMethod::kListModels, s);
  }
  return inner_->ListModels(context, request, response);
}

grpc::ServerUnaryReactor* AuthorizedHeadTrackerService::GetModel(grpc::CallbackServerContext* context,
                                                                 const v1::GetModelRequest* request,
                                                                 v1::GetModelResponse* response) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kTrackOrAdmin, "GetModel"); !s.ok()) {
    return Refuse(context, metrics_, RpcMethod::kGetModel, s);
  }
  return inner_->GetModel(context, request, response);
}

grpc::ServerUnaryReactor* AuthorizedHeadTrackerService::LoadModel(grpc::CallbackServerContext* context,
                                                                  const v1::LoadModelRequest* request,
                                                                  v1::LoadModelResponse* response) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kAdmin, "LoadModel"); !s.ok()) {
    return Refuse(context, metrics_, RpcMethod::kLoadModel, s);
  }
  return inner_->LoadModel(context, request, response);
}

grpc::ServerUnaryReactor* AuthorizedHeadTrackerService::UnloadModel(grpc::CallbackServerContext* context,
                                                                    const v1::UnloadModelRequest* request,
                                                                    v1::UnloadModelResponse* response) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kAdmin, "UnloadModel"); !s.ok()) {
    return Refuse(context, metrics_, RpcMethod::kUnloadModel, s);
  }
  return inner_->UnloadModel(context, request, response);
}

grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* AuthorizedBenchService::Echo(
    grpc::CallbackServerContext* context) {
  if (grpc::Status s = authorizer_->Check(*context, AuthRole::kTrack, "Echo"); !s.ok()) {
    Count(metrics_, RpcMethod::kEcho);
    return new RefusedStream<v1::EchoMessage, v1::EchoMessage>(s);
  }
  return inner_->Echo(context);
}

}  // namespace headtrack::server
