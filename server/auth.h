// Bearer-token authorization of headtrackd's RPCs, as wrappers around the real services.
//
// Two optional tokens, each read from a file: the admin token guards model management (Train,
// LoadModel, UnloadModel); the track token guards tracking (Track, TrackFrame) and the Echo
// baseline, so that `headtrack bench` compares like with like. ListModels and GetModel are
// read-only and take either token. A method is open only while none of the tokens it takes is
// configured: with just --admin-token-file, tracking is open and the four model calls need the
// admin token. The admin token does not open tracking (give both flags the same file to let one
// token do both). grpc.health.v1 and reflection are separate services and stay open, for probes.
//
// A client sends "authorization: Bearer <token>" metadata. A missing or wrong token ends the call
// with UNAUTHENTICATED before the real handler sees it; tokens are compared in constant time.
//
// Design: AuthorizedHeadTrackerService and AuthorizedBenchService are callback services that
// check the call's metadata and then hand the call to the wrapped service's handler (returning
// that handler's reactor), or answer it themselves. A grpc::AuthMetadataProcessor would be the
// transport-level alternative, but it is attached to secure ServerCredentials only (tokens would
// then require TLS), sees the method only as the ":path" string, and runs on a separate thread
// pool; the wrappers know the method statically, work with any credentials, and a method added to
// the proto later is UNIMPLEMENTED until a wrapper method decides its roles.
//
// Thread safety: everything here is immutable after construction and safe from any thread.
// Errors: ReadTokenFile() returns InvalidArgument naming the flag and the file when the file
// cannot be read or holds no token.
#ifndef HEADTRACK_SERVER_AUTH_H_
#define HEADTRACK_SERVER_AUTH_H_

#include <grpcpp/grpcpp.h>

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/metrics.h"

namespace headtrack::server {

// The file's contents without leading and trailing whitespace. `flag` (e.g. "--admin-token-file")
// names the source in errors.
absl::StatusOr<std::string> ReadTokenFile(const std::string& flag, const std::string& path);

// Equal contents, in time that depends on the lengths only.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b);

// Which tokens open a call.
enum class AuthRole { kTrack, kAdmin, kTrackOrAdmin };

class TokenAuthorizer {
 public:
  // An empty token leaves its role open.
  TokenAuthorizer(std::string admin_token, std::string track_token)
      : admin_token_(std::move(admin_token)), track_token_(std::move(track_token)) {}

  bool enabled() const { return !admin_token_.empty() || !track_token_.empty(); }
  // OK, or UNAUTHENTICATED saying what is missing. `method` names the RPC in the message.
  grpc::Status Check(const grpc::CallbackServerContext& context, AuthRole role, absl::string_view method) const;

 private:
  const std::string admin_token_;
  const std::string track_token_;
};

// headtrack.v1.HeadTracker with every method checked first. `inner` (never registered itself),
// `authorizer` and `metrics` (nullable; rejected calls are counted as UNAUTHENTICATED) must
// outlive this service.
class AuthorizedHeadTrackerService final : public v1::HeadTracker::CallbackService {
 public:
  AuthorizedHeadTrackerService(v1::HeadTracker::CallbackService* inner, const TokenAuthorizer* authorizer,
                               Metrics* metrics)
      : inner_(inner), authorizer_(authorizer), metrics_(metrics) {}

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
  v1::HeadTracker::CallbackService* const inner_;
  const TokenAuthorizer* const authorizer_;
  Metrics* const metrics_;
};

// headtrack.v1.Bench behind the track token; the same ownership rules.
class AuthorizedBenchService final : public v1::Bench::CallbackService {
 public:
  AuthorizedBenchService(v1::Bench::CallbackService* inner, const TokenAuthorizer* authorizer, Metrics* metrics)
      : inner_(inner), authorizer_(authorizer), metrics_(metrics) {}

  grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* Echo(grpc::CallbackServerContext* context) override;

 private:
  v1::Bench::CallbackService* const inner_;
  const TokenAuthorizer* const authorizer_;
  Metrics* const metrics_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_AUTH_H_
