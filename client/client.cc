#include "client/client.h"

#include <grpcpp/support/client_interceptor.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/sequence_files.h"
#include "client/status_util.h"

namespace headtrack::client {
namespace {

// A sequence directory's base name made safe as a SequenceFile.sequence_name, unique in `used`.
std::string SequenceName(const std::string& dir, std::set<std::string>* used) {
  std::string base = dir;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  const size_t slash = base.rfind('/');
  if (slash != std::string::npos) base = base.substr(slash + 1);
  for (char& c : base) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  }
  if (base.empty() || base[0] == '.') base = "seq" + base;
  std::string name = base;
  for (int i = 2; used->count(name) > 0; ++i) name = absl::StrCat(base, "_", i);
  used->insert(name);
  return name;
}

// A file the client needs before it can connect; InvalidArgument naming it when unreadable or when
// it lacks `marker` (a PEM header).
absl::StatusOr<std::string> ReadSetupFile(const std::string& what, const std::string& path, absl::string_view marker) {
  absl::StatusOr<std::string> bytes = ReadWholeFile(path);
  if (!bytes.ok()) return absl::InvalidArgumentError(absl::StrCat("cannot read the ", what, " \"", path, "\""));
  if (!marker.empty() && !absl::StrContains(*bytes, marker)) {
    return absl::InvalidArgumentError(absl::StrCat("the ", what, " \"", path, "\" holds no \"", marker, "\""));
  }
  return bytes;
}

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeCredentials(const TlsOptions& tls) {
  if (!tls.active()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  if (!tls.root_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadSetupFile("TLS root CA file", tls.root_ca_file, "-----BEGIN CERTIFICATE-----");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *std::move(ca);
  }
  if (!tls.cert_file.empty()) {
    absl::StatusOr<std::string> cert =
        ReadSetupFile("TLS client certificate file", tls.cert_file, "-----BEGIN CERTIFICATE-----");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadSetupFile("TLS client key file", tls.key_file, "PRIVATE KEY-----");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = *std::move(cert);
    ssl.pem_private_key = *std::move(key);
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::SslCredentials(ssl);
  if (credentials == nullptr) return absl::InvalidArgumentError("gRPC refused the TLS options");
  return credentials;
}

// Adds "authorization: Bearer <token>" to the initial metadata of every call on its channel.
class BearerTokenInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(std::shared_ptr<const std::string> header) : header_(std::move(header)) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", *header_);
    }
    methods->Proceed();
  }

 private:
  const std::shared_ptr<const std::string> header_;
};

class BearerTokenInterceptorFactory : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenInterceptorFactory(std::shared_ptr<const std::string> header) : header_(std::move(header)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(grpc::experimental::ClientRpcInfo*) override {
    return new BearerTokenInterceptor(header_);
  }

 private:
  const std::shared_ptr<const std::string> header_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Client>> Client::Create(const std::string& target, const ClientOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::vector<std::string> targets;
  // gRPC's own address lists ("ipv4:a:1,b:2") keep their commas.
  if (absl::StartsWith(target, "ipv4:") || absl::StartsWith(target, "ipv6:")) {
    targets.push_back(target);
  } else {
    for (absl::string_view t : absl::StrSplit(target, ',', absl::SkipWhitespace())) {
      targets.emplace_back(absl::StripAsciiWhitespace(t));
    }
  }
  if (targets.empty()) return absl::InvalidArgumentError("no server target given");
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials = MakeCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  std::string token = options.bearer_token;
  if (!options.bearer_token_file.empty()) {
    absl::StatusOr<std::string> bytes = ReadSetupFile("bearer token file", options.bearer_token_file, "");
    if (!bytes.ok()) return bytes.status();
    token = std::string(absl::StripAsciiWhitespace(*bytes));
    if (token.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("the bearer token file \"", options.bearer_token_file,
                                                     "\" holds no token"));
    }
    for (char c : token) {
      if (static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7e) {
        return absl::InvalidArgumentError(absl::StrCat("the token in \"", options.bearer_token_file,
                                                       "\" must be printable ASCII without spaces"));
      }
    }
  }
  std::shared_ptr<const std::string> header;
  if (!token.empty()) header = std::make_shared<const std::string>(absl::StrCat("Bearer ", token));
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  args.SetServiceConfigJSON(absl::StrCat(R"({"loadBalancingConfig":[{")", options.load_balancing_policy, R"(":{}}]})"));
  // Reconnect to a restarted server about as quickly as the stream's own backoff asks.
  const int initial_ms =
      static_cast<int>(std::max<int64_t>(absl::ToInt64Milliseconds(options.reconnect.initial_backoff), 10));
  const int max_ms =
      static_cast<int>(std::max<int64_t>(absl::ToInt64Milliseconds(options.reconnect.max_backoff), initial_ms));
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, initial_ms);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, max_ms);
  if (!options.tls.server_name_override.empty()) args.SetSslTargetNameOverride(options.tls.server_name_override);
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (const std::string& t : targets) {
    std::shared_ptr<grpc::Channel> channel;
    if (header == nullptr) {
      channel = grpc::CreateCustomChannel(t, *credentials, args);
    } else {
      std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
      interceptors.push_back(std::make_unique<BearerTokenInterceptorFactory>(header));
      channel = grpc::experimental::CreateCustomChannelWithInterceptors(t, *credentials, args, std::move(interceptors));
    }
    if (channel == nullptr) return absl::InvalidArgumentError(absl::StrCat("bad target \"", t, "\""));
    channels.push_back(std::move(channel));
  }
  return std::unique_ptr<Client>(new Client(std::move(channels), options));
}

std::shared_ptr<grpc::Channel> Client::NextChannel() {
  return ring_->Next();
}

void Client::SetDeadline(grpc::ClientContext* context) const {
  context->set_deadline(absl::ToChronoTime(absl::Now() + options_.rpc_timeout));
}

absl::StatusOr<std::unique_ptr<TrackStream>> Client::OpenTrackStream(const v1::StreamConfig& config) {
  return OpenTrackStream(config, nullptr);
}

absl::StatusOr<std::unique_ptr<TrackStream>> Client::OpenTrackStream(const v1::StreamConfig& config,
                                                                     TrackStream::ResponseCallback on_response) {
  // The ring, not `this`: a stream may outlive its Client.
  return TrackStream::Open([ring = ring_] { return ring->Next(); }, options_, config, std::move(on_response));
}

absl::StatusOr<v1::TrackResponse> Client::TrackFrame(const v1::TrackFrameRequest& request) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::TrackResponse response;
  const grpc::Status status = v1::HeadTracker::NewStub(NextChannel())->TrackFrame(&context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

absl::StatusOr<v1::TrainSummary> Client::Train(const v1::TrainConfig& config,
                                               const std::vector<std::string>& local_sequence_dirs,
                                               const TrainProgressFn& on_progress) {
  // List (but do not read) everything first, so a missing directory fails before any upload.
  struct File {
    std::string sequence, path, local_path;
  };
  std::vector<File> files;
  std::set<std::string> used;
  for (const std::string& dir : local_sequence_dirs) {
    absl::StatusOr<std::vector<std::pair<std::string, std::string>>> listed = ListSequenceFiles(dir);
    if (!listed.ok()) return listed.status();
    const std::string name = SequenceName(dir, &used);
    for (auto& [path, local] : *listed) files.push_back(File{name, path, local});
  }

  grpc::ClientContext context;  // no deadline: training takes as long as it takes
  auto stub = v1::HeadTracker::NewStub(NextChannel());
  auto stream = stub->Train(&context);
  bool cancelled = false;
  v1::TrainRequest request;
  *request.mutable_config() = config;
  bool writing = stream->Write(request);
  v1::TrainProgress upload;
  upload.set_stage("upload");
  upload.set_total(static_cast<int64_t>(files.size()));
  for (size_t i = 0; writing && i < files.size(); ++i) {
    absl::StatusOr<std::string> bytes = ReadWholeFile(files[i].local_path);
    if (!bytes.ok()) {
      context.TryCancel();
      stream->Finish().ok();
      return bytes.status();
    }
    request.Clear();
    v1::SequenceFile* f = request.mutable_file();
    f->set_sequence_name(files[i].sequence);
    f->set_path(files[i].path);
    f->set_contents(*std::move(bytes));
    writing = stream->Write(request);
    upload.set_done(static_cast<int64_t>(i + 1));
    if (on_progress && !on_progress(upload)) {
      cancelled = true;
      context.TryCancel();
      break;
    }
  }
  if (writing && !cancelled) stream->WritesDone();
  v1::TrainResponse response;
  std::optional<v1::TrainSummary> summary;
  while (stream->Read(&response)) {
    if (response.has_summary()) {
      summary = response.summary();
    } else if (response.has_progress() && on_progress && !cancelled && !on_progress(response.progress())) {
      cancelled = true;
      context.TryCancel();
    }
  }
  const grpc::Status status = stream->Finish();
  if (cancelled) return absl::CancelledError("training was cancelled");
  if (!status.ok()) return FromGrpcStatus(status);
  if (!summary.has_value()) return absl::InternalError("the server ended training without a summary");
  return *summary;
}

absl::StatusOr<v1::ListModelsResponse> Client::ListModels() {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::ListModelsResponse response;
  const grpc::Status status =
      v1::HeadTracker::NewStub(NextChannel())->ListModels(&context, v1::ListModelsRequest(), &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

absl::StatusOr<v1::GetModelResponse> Client::GetModel(const std::string& name, int64_t version) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::GetModelRequest request;
  request.set_name(name);
  request.set_version(version);
  v1::GetModelResponse response;
  const grpc::Status status = v1::HeadTracker::NewStub(NextChannel())->GetModel(&context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

absl::StatusOr<v1::ModelStatus> Client::LoadModel(const std::string& name) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::LoadModelRequest request;
  request.set_name(name);
  v1::LoadModelResponse response;
  const grpc::Status status = v1::HeadTracker::NewStub(NextChannel())->LoadModel(&context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response.status();
}

absl::StatusOr<v1::ModelStatus> Client::UnloadModel(const std::string& name, int64_t version) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::UnloadModelRequest request;
  request.set_name(name);
  request.set_version(version);
  v1::UnloadModelResponse response;
  const grpc::Status status = v1::HeadTracker::NewStub(NextChannel())->UnloadModel(&context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response.status();
}

}  // namespace headtrack::client
