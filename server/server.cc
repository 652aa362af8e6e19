#include "server/server.h"

#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/impl/server_builder_option.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "core/trainer.h"
#include "server/auth.h"
#include "server/auth_tls.h"
#include "server/background_loader.h"
#include "server/bench_service.h"
#include "server/drain_registry.h"
#include "server/embedded_model.h"
#include "server/headtracker_service.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "server/stall_watchdog.h"
#include "server/stream_limiter.h"
#include "server/training_runner.h"

namespace headtrack::server {
namespace {

// Drops every plugin (e.g. server reflection) from the builder it is set on.
class NoPluginsOption : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override { plugins->clear(); }
};

constexpr char kServiceName[] = "headtrack.v1.HeadTracker";

// "host:port" with the port replaced by the one actually bound.
std::string WithPort(const std::string& address, int port) {
  const size_t colon = address.rfind(':');
  return absl::StrCat(colon == std::string::npos ? address : address.substr(0, colon), ":", port);
}

// Everything on the health port but grpc.health.v1 (which gRPC registers by itself). Also what
// makes that server valid: gRPC refuses to build a server without any service of its own.
class HealthPortOnly final : public grpc::CallbackGenericService {
 public:
  grpc::ServerGenericBidiReactor* CreateReactor(grpc::GenericCallbackServerContext*) override {
    class Refused : public grpc::ServerGenericBidiReactor {
     public:
      Refused() { Finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "this port serves only grpc.health.v1")); }
      void OnDone() override { delete this; }
    };
    return new Refused;
  }
};

}  // namespace

namespace {

// OK when `address` is HOST:PORT with a HOST and a decimal PORT in 0..65535 (0: any free port).
// gRPC itself would take "host:99999" as port 34463 and "host:" as 443.
absl::Status CheckHostPort(absl::string_view flag, const std::string& address) {
  const size_t colon = address.rfind(':');
  const auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " must be HOST:PORT with a port in 0..65535, got \"",
                                                   address, "\" (", why, ")"));
  };
  if (colon == std::string::npos) return bad("no ':'");
  if (colon == 0) return bad("no host");
  const std::string port = address.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return bad("the port is not a number");
  }
  if (std::stoi(port) > 65535) return bad("the port is above 65535");
  return absl::OkStatus();
}

}  // namespace

absl::Status ServerOptions::Validate() const {
  HT_RETURN_IF_ERROR(CheckHostPort("--grpc-address", grpc_address));
  if (!metrics_address.empty()) HT_RETURN_IF_ERROR(CheckHostPort("--metrics-address", metrics_address));
  if (poll_interval_ms < 0) return absl::InvalidArgumentError("--poll-interval-ms must be >= 0 (0: no polling)");
  if (max_message_bytes < 1024) return absl::InvalidArgumentError("--max-message-bytes must be at least 1024");
  // At most a day: the deadline becomes whole milliseconds in an int (GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS).
  if (!(drain_timeout_s >= 0 && drain_timeout_s <= kMaxDrainTimeoutS)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--drain-timeout-s must be between 0 and ", kMaxDrainTimeoutS, " (a day), got ", drain_timeout_s));
  }
  if (max_connection_age_ms < 0) return absl::InvalidArgumentError("--max-connection-age-ms must be >= 0");
  if (max_versions < 0) return absl::InvalidArgumentError("--max-versions must be >= 0");
  if (training_threads < 1 || training_threads > kMaxTrainingThreads) {
    return absl::InvalidArgumentError(
        absl::StrCat("--training-threads must be in 1..", kMaxTrainingThreads, ", got ", training_threads));
  }
  if (max_upload_bytes < 1) return absl::InvalidArgumentError("max_upload_bytes must be positive");
  if (max_streams < 0) return absl::InvalidArgumentError("--max-streams must be >= 0");
  TrackerOptions tracker;
  tracker.max_candidates = max_candidates;
  if (!tracker.Validate().ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--candidates must be in 1..256, got ", max_candidates));
  }
  if (max_train_streams < 0) return absl::InvalidArgumentError("--max-train-streams must be >= 0");
  if (!(write_stall_timeout_s >= 0) || write_stall_timeout_s > 1e6) {
    return absl::InvalidArgumentError("--write-stall-timeout-s must be between 0 and 1e6");
  }
  if (stream_window_bytes != 0 && stream_window_bytes < 65535) {
    return absl::InvalidArgumentError("--stream-window-bytes must be 0 or at least 65535");
  }
  if (!health_address.empty()) HT_RETURN_IF_ERROR(CheckHostPort("--health-address", health_address));
  if (tls_cert_file.empty() != tls_key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key must be given together");
  }
  if (!tls_client_ca_file.empty() && tls_cert_file.empty()) {
    return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<HeadtrackServer>> HeadtrackServer::Start(ServerOptions options) {
  HT_RETURN_IF_ERROR(options.Validate());
  if (std::error_code ec; !options.data_root.empty() && !std::filesystem::is_directory(options.data_root, ec)) {
    return absl::InvalidArgumentError(absl::StrCat("--data-root ", options.data_root, " is not a directory"));
  }
  // Credentials and tokens first: a bad file stops the start before anything listens.
  HT_ASSIGN_OR_RETURN(
      std::shared_ptr<grpc::ServerCredentials> credentials,
      MakeServerCredentials(TlsFiles{options.tls_cert_file, options.tls_key_file, options.tls_client_ca_file}));
  std::string admin_token, track_token;
  if (!options.admin_token_file.empty()) {
    HT_ASSIGN_OR_RETURN(admin_token, ReadTokenFile("--admin-token-file", options.admin_token_file));
  }
  if (!options.track_token_file.empty()) {
    HT_ASSIGN_OR_RETURN(track_token, ReadTokenFile("--track-token-file", options.track_token_file));
  }
  std::unique_ptr<HeadtrackServer> s(new HeadtrackServer());
  s->options_ = options;
  HT_ASSIGN_OR_RETURN(s->metrics_, Metrics::Create(options.metrics_address));
  RepositoryOptions repo;
  repo.root = options.model_repository;
  repo.max_versions = options.max_versions;
  HT_ASSIGN_OR_RETURN(s->repository_, ModelRepository::Create(repo, s->metrics_.get()));
  TrainingRunnerOptions training;
  training.data_root = options.data_root;
  training.default_threads = options.training_threads;
  s->runner_ = std::make_unique<TrainingRunner>(training, s->repository_.get(), s->metrics_.get());
  s->drain_ = std::make_unique<DrainRegistry>();
  s->streams_ = std::make_unique<StreamLimiter>(options.max_streams);
  s->train_streams_ = std::make_unique<StreamLimiter>(options.max_train_streams);
  s->watchdog_ = std::make_unique<StallWatchdog>(s->drain_.get(), absl::Seconds(options.write_stall_timeout_s));
  // The loader polls right away, possibly before SetOnChange() below, so the ready task (below)
  // sets health itself. The loader also runs LoadModel/UnloadModel.
  s->loader_ = std::make_unique<BackgroundLoader>(s->repository_.get(),
                                                  options.model_repository.empty() || options.poll_interval_ms <= 0
                                                      ? absl::ZeroDuration()
                                                      : absl::Milliseconds(options.poll_interval_ms));
  ServiceDeps deps;
  deps.repository = s->repository_.get();
  deps.metrics = s->metrics_.get();
  deps.drain = s->drain_.get();
  deps.runner = s->runner_.get();
  deps.loader = s->loader_.get();
  deps.max_upload_bytes = options.max_upload_bytes;
  deps.streams = s->streams_.get();
  deps.max_candidates = options.max_candidates;
  deps.train_streams = s->train_streams_.get();
  s->service_ = std::make_unique<HeadTrackerService>(deps);
  s->bench_ = std::make_unique<BenchService>(s->metrics_.get(), s->drain_.get());
  s->authorizer_ = std::make_unique<TokenAuthorizer>(std::move(admin_token), std::move(track_token));
  grpc::Service* head_tracker = s->service_.get();
  grpc::Service* bench = s->bench_.get();
  if (s->authorizer_->enabled()) {
    s->authorized_service_ =
        std::make_unique<AuthorizedHeadTrackerService>(s->service_.get(), s->authorizer_.get(), s->metrics_.get());
    s->authorized_bench_ =
        std::make_unique<AuthorizedBenchService>(s->bench_.get(), s->authorizer_.get(), s->metrics_.get());
    head_tracker = s->authorized_service_.get();
    bench = s->authorized_bench_.get();
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.grpc_address, credentials, &s->grpc_port_);
  // gRPC sets SO_REUSEPORT by default, so a second server on a port in use would share it
  // instead of failing to start.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  // A fixed inbound window per stream instead of gRPC's window growth (BDP probing), which let a
  // client that stops reading answers park tens of MB of frames in the server per stream.
  if (options.stream_window_bytes > 0) {
    builder.AddChannelArgument(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, options.stream_window_bytes);
  }
  if (options.max_connection_age_ms > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, options.max_connection_age_ms);
    // Streams on an aged connection get the drain deadline to finish before it is closed.
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, static_cast<int>(options.drain_timeout_s * 1000));
  }
  builder.RegisterService(head_tracker);
  builder.RegisterService(bench);
  s->server_ = builder.BuildAndStart();
  if (s->server_ == nullptr || s->grpc_port_ == 0) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", options.grpc_address));
  }
  s->grpc_address_ = WithPort(options.grpc_address, s->grpc_port_);
  if (!options.health_address.empty()) {
    // A server of its own: gRPC adds the default health service; every other method is refused.
    s->health_only_ = std::make_unique<HealthPortOnly>();
    grpc::ServerBuilder health_builder;
    // No builder plugins on this port: server reflection registers itself for every server of a
    // process that links it (headtrackd does), and would describe the API here in plaintext.
    health_builder.SetOption(std::make_unique<NoPluginsOption>());
    int port = 0;
    health_builder.AddListeningPort(options.health_address, grpc::InsecureServerCredentials(), &port);
    health_builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
    health_builder.RegisterCallbackGenericService(s->health_only_.get());
    s->health_server_ = health_builder.BuildAndStart();
    if (s->health_server_ == nullptr || port == 0) {
      return absl::UnavailableError(absl::StrCat("cannot listen on ", options.health_address));
    }
    s->health_address_ = WithPort(options.health_address, port);
  }
  // Not ready until a model serves (the default health service would say SERVING for "").
  s->SetHealth(false);

  HeadtrackServer* self = s.get();
  s->repository_->SetOnChange([self] { self->OnModelsChanged(); });
  if (options.model_repository.empty() && options.embedded_default) {
    s->loader_->Post([self](bool run) {
      absl::Status status = absl::UnavailableError("the server shut down before the default model was trained");
      if (run) {
        absl::StatusOr<std::shared_ptr<const Model>> model = TrainEmbeddedModel(
            std::max(2, self->options_.training_threads), self->options_.embedded_preset, &self->stopping_);
        if (self->stopping_) {
          status = absl::UnavailableError("the server shut down before the default model was trained");
        } else {
          status = model.status();
          if (model.ok()) status = self->repository_->Publish(kEmbeddedModelName, *model).status();
        }
      }
      {
        absl::MutexLock lock(&self->mu_);
        self->ready_status_ = status;
      }
      self->ready_.Notify();
    });
  } else {
    s->loader_->Post([self](bool run) {
      absl::Status status = run ? self->repository_->Poll() : absl::UnavailableError("shut down");
      // Even when this scan finds nothing new: the loader's first poll may have loaded the models
      // before SetOnChange(), and its change notice was lost.
      if (run) self->OnModelsChanged();
      {
        absl::MutexLock lock(&self->mu_);
        self->ready_status_ = status;
      }
      self->ready_.Notify();
    });
  }
  return s;
}

HeadtrackServer::~HeadtrackServer() {
  Shutdown();
  // The exposer (inside metrics_) goes first, then the rest in reverse order of creation.
  watchdog_.reset();
  health_server_.reset();
  health_only_.reset();
  server_.reset();
  authorized_bench_.reset();
  authorized_service_.reset();
  authorizer_.reset();
  bench_.reset();
  service_.reset();
  loader_.reset();
  runner_.reset();
  drain_.reset();
  repository_.reset();
  metrics_.reset();
}

absl::Status HeadtrackServer::WaitUntilReady() {
  ready_.WaitForNotification();
  absl::MutexLock lock(&mu_);
  return ready_status_;
}

const std::string& HeadtrackServer::metrics_address() const { return metrics_->bound_address(); }

void HeadtrackServer::OnModelsChanged() {
  // Snapshot and apply under one lock: an older snapshot applied after a newer one would leave
  // health NOT_SERVING while a model serves (or SERVING with none).
  absl::MutexLock changes(&changes_mu_);
  const std::vector<std::pair<std::string, int64_t>> versions = repository_->AvailableVersions();
  metrics_->SetServedVersions(versions);
  bool shut;
  {
    absl::MutexLock lock(&mu_);
    shut = shut_down_;
  }
  if (shut || server_ == nullptr) return;
  SetHealth(!versions.empty());
}

void HeadtrackServer::SetHealth(bool serving) {
  for (grpc::Server* server : {server_.get(), health_server_.get()}) {
    if (server == nullptr) continue;
    grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
    health->SetServingStatus(serving);
    health->SetServingStatus(kServiceName, serving);
  }
}

std::string HeadtrackServer::ReadyLine() const {
  std::map<std::string, int64_t> latest;
  for (const auto& [name, version] : repository_->AvailableVersions()) {
    latest[name] = std::max(latest[name], version);
  }
  std::vector<std::string> models;
  for (const auto& [name, version] : latest) models.push_back(absl::StrCat(name, ":", version));
  const std::string& metrics = metrics_->bound_address();
  return absl::StrCat("headtrackd ready grpc=", grpc_address_, " metrics=", metrics.empty() ? "off" : metrics,
                      health_address_.empty() ? "" : absl::StrCat(" health=", health_address_),
                      " models=", models.empty() ? "none" : absl::StrJoin(models, ","));
}

void HeadtrackServer::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    if (shut_down_) return;
    shut_down_ = true;
  }
  stopping_ = true;
  if (server_ != nullptr) {
    // Health first, so probes and balancers stop sending here; it stays NOT_SERVING from now on.
    server_->GetHealthCheckService()->Shutdown();
    if (health_server_ != nullptr) health_server_->GetHealthCheckService()->Shutdown();
    drain_->DrainAll();
    runner_->CancelAll();
    const auto deadline = std::chrono::system_clock::now() +
                          std::chrono::milliseconds(static_cast<int64_t>(options_.drain_timeout_s * 1000));
    server_->Shutdown(deadline);
    if (health_server_ != nullptr) health_server_->Shutdown(deadline);
  }
  // A start that failed part-way may have returned before these were made.
  if (loader_ != nullptr) loader_->Stop();
  if (runner_ != nullptr) runner_->Stop();
}

}  // namespace headtrack::server
