// headtrackd: the head-tracking server. Prints one "headtrackd ready ..." line with the bound
// addresses once a model serves, and drains gracefully on SIGTERM or SIGINT, then exits 0. A
// signal during startup (before the ready line) stops it as promptly: it cancels the embedded
// model's training, drains, and exits 1 without a ready line.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "server/server.h"

namespace {

constexpr char kUsage[] = R"(usage: headtrackd [flags]

Serves head tracking over gRPC (headtrack.v1.HeadTracker, headtrack.v1.Bench, grpc.health.v1,
server reflection) and Prometheus metrics over HTTP.

flags:
  --grpc-address HOST:PORT      gRPC address (default 0.0.0.0:50051; port 0 picks one)
  --metrics-address HOST:PORT   metrics endpoint (default 0.0.0.0:9464; port 0 picks one; "off" disables)
  --model-repository DIR        serve DIR/<model>/<version>/model.htm, polling for new versions;
                                without it, a built-in "default" model is trained at startup
  --data-root DIR               root for sequences named in Train requests (an existing directory)
  --poll-interval-ms N          repository poll interval (default 1000; 0 disables polling)
  --max-message-bytes N         largest message in either direction (default 8388608)
  --drain-timeout-s S           graceful shutdown deadline (default 10; at most 86400)
  --max-connection-age-ms N     close connections after N ms so clients re-resolve (default 0: never)
  --max-versions N              versions of each model kept loaded (default 3; 0: all)
  --training-threads N          trainer threads (default 1)
  --max-streams N               open Track streams allowed; more get RESOURCE_EXHAUSTED (default 0: no limit)
  --max-train-streams N         open Train streams allowed, each buffering up to 1 GiB of upload
                                (default 8; 0: no limit)
  --write-stall-timeout-s S     cancel a Track stream whose client has not read a response for S
                                seconds, freeing its slot (default 60; 0: never)
  --stream-window-bytes N       inbound flow-control window per stream (default 262144; 0: grow freely)
  --candidates N                representatives each frame correlates and interpolates (1..256,
                                default 48; local tracking uses 96); fewer serve more frames/s, less accurately
  --embedded-preset P           simulator preset of the built-in default model: paper (default,
                                subjects s01-s06, a few seconds) or quick (under a second)

security (all optional; see README "Security"):
  --tls-cert FILE --tls-key FILE  serve TLS with this PEM certificate chain and unencrypted key
  --tls-client-ca FILE          mutual TLS: require client certificates signed by these PEM CAs
  --admin-token-file FILE       bearer token for Train, LoadModel, UnloadModel, ListModels, GetModel
  --track-token-file FILE       bearer token for Track, TrackFrame and Bench.Echo (ListModels and
                                GetModel take it too); tokens are read from files, never flags
  --health-address HOST:PORT    plaintext port serving only grpc.health.v1 (for probes without TLS)

Once serving it prints one line:
  headtrackd ready grpc=HOST:PORT metrics=HOST:PORT|off [health=HOST:PORT] models=NAME:VERSION,...|none
SIGTERM or SIGINT drains and exits 0; one before that line stops the startup and exits 1.)";

int UsageError(const std::string& message) {
  std::fprintf(stderr, "headtrackd: %s\n\n%s\n", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> value_flags = {
      "grpc-address",      "metrics-address", "model-repository",      "data-root",    "poll-interval-ms",
      "max-message-bytes", "drain-timeout-s", "max-connection-age-ms", "max-versions", "training-threads",
      "embedded-preset",   "max-streams",     "max-train-streams", "tls-cert",              "tls-key",      "tls-client-ca",
      "admin-token-file",  "track-token-file", "health-address",
      "stream-window-bytes", "write-stall-timeout-s", "candidates"};
  std::map<std::string, std::string> flags;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s\n", kUsage);
      return 0;
    }
    if (arg.rfind("--", 0) != 0) return UsageError(absl::StrCat("unexpected argument \"", arg, "\""));
    arg = arg.substr(2);
    std::string value;
    const size_t eq = arg.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    bool known = false;
    for (const std::string& f : value_flags) known = known || f == arg;
    if (!known) return UsageError(absl::StrCat("unknown flag --", arg));
    if (!inline_value) {
      if (i + 1 >= argc) return UsageError(absl::StrCat("--", arg, " needs a value"));
      value = argv[++i];
    }
    flags[arg] = value;
  }

  headtrack::server::ServerOptions options;
  auto get_int = [&](const std::string& name, int* out) {
    if (flags.count(name) == 0) return true;
    return absl::SimpleAtoi(flags[name], out);
  };
  if (flags.count("grpc-address") > 0) options.grpc_address = flags["grpc-address"];
  if (flags.count("metrics-address") > 0) {
    options.metrics_address = flags["metrics-address"] == "off" ? "" : flags["metrics-address"];
  }
  if (flags.count("model-repository") > 0) options.model_repository = flags["model-repository"];
  if (flags.count("data-root") > 0) options.data_root = flags["data-root"];
  if (flags.count("embedded-preset") > 0) options.embedded_preset = flags["embedded-preset"];
  for (const auto& [name, field] : std::vector<std::pair<std::string, std::string*>>{
           {"tls-cert", &options.tls_cert_file},
           {"tls-key", &options.tls_key_file},
           {"tls-client-ca", &options.tls_client_ca_file},
           {"admin-token-file", &options.admin_token_file},
           {"track-token-file", &options.track_token_file},
           {"health-address", &options.health_address}}) {
    if (flags.count(name) > 0) *field = flags[name];
  }
  if (flags.count("drain-timeout-s") > 0 && !absl::SimpleAtod(flags["drain-timeout-s"], &options.drain_timeout_s)) {
    return UsageError("--drain-timeout-s needs a number");
  }
  if (flags.count("write-stall-timeout-s") > 0 &&
      !absl::SimpleAtod(flags["write-stall-timeout-s"], &options.write_stall_timeout_s)) {
    return UsageError("--write-stall-timeout-s needs a number");
  }
  for (const auto& [name, field] :
       std::vector<std::pair<std::string, int*>>{{"poll-interval-ms", &options.poll_interval_ms},
                                                 {"max-message-bytes", &options.max_message_bytes},
                                                 {"max-connection-age-ms", &options.max_connection_age_ms},
                                                 {"max-versions", &options.max_versions},
                                                 {"training-threads", &options.training_threads},
                                                 {"max-streams", &options.max_streams},
                                                 {"max-train-streams", &options.max_train_streams},
                                                 {"stream-window-bytes", &options.stream_window_bytes},
                                                 {"candidates", &options.max_candidates}}) {
    if (!get_int(name, field)) return UsageError(absl::StrCat("--", name, " needs an integer"));
  }

  if ((!options.admin_token_file.empty() || !options.track_token_file.empty()) && options.tls_cert_file.empty()) {
    std::fprintf(stderr, "headtrackd: warning: bearer tokens without --tls-cert cross the network in plaintext\n");
  }
  if (!options.track_token_file.empty() && options.admin_token_file.empty()) {
    std::fprintf(stderr, "headtrackd: warning: --track-token-file without --admin-token-file leaves Train, "
                         "LoadModel and UnloadModel open\n");
  }

  // Signals are taken synchronously by one thread (below); every thread started later inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  auto server = headtrack::server::HeadtrackServer::Start(options);
  if (!server.ok()) {
    std::fprintf(stderr, "headtrackd: %s\n", server.status().ToString().c_str());
    return 1;
  }
  // Startup (training the embedded model, loading the repository) may take a while, so signals are
  // taken from the start, not only once ready: this thread acts on whichever comes first.
  absl::Mutex mu;
  int sig = 0;                // guarded by mu
  bool startup_done = false;  // guarded by mu
  absl::Status ready;         // guarded by mu
  std::thread signal_waiter([&] {
    int s = 0;
    sigwait(&signals, &s);
    absl::MutexLock lock(&mu);
    sig = s;
  });
  std::thread ready_waiter([&] {
    absl::Status s = (*server)->WaitUntilReady();
    absl::MutexLock lock(&mu);
    ready = std::move(s);
    startup_done = true;
  });
  auto signalled_or_started = [&]() ABSL_NO_THREAD_SAFETY_ANALYSIS { return sig != 0 || startup_done; };
  mu.LockWhen(absl::Condition(&signalled_or_started));
  const bool stopped_during_startup = !startup_done;
  const int startup_signal = sig;
  mu.Unlock();
  if (stopped_during_startup) {
    std::fprintf(stderr, "headtrackd: signal %d during startup, stopping\n", startup_signal);
    (*server)->Shutdown();  // cancels the embedded model's training; WaitUntilReady() returns
    ready_waiter.join();
    signal_waiter.join();
    server->reset();
    std::fprintf(stderr, "headtrackd: stopped before ready\n");
    return 1;
  }
  ready_waiter.join();
  if (!ready.ok()) {
    std::fprintf(stderr, "headtrackd: %s\n", ready.ToString().c_str());
    // Wakes the signal thread: the signal is blocked there too, so its sigwait() takes it.
    pthread_kill(signal_waiter.native_handle(), SIGTERM);
    signal_waiter.join();
    return 1;
  }
  std::printf("%s\n", (*server)->ReadyLine().c_str());
  std::fflush(stdout);

  signal_waiter.join();
  std::fprintf(stderr, "headtrackd: signal %d, draining (deadline %.1f s)\n", sig, options.drain_timeout_s);
  (*server)->Shutdown();
  server->reset();
  std::fprintf(stderr, "headtrackd: stopped\n");
  return 0;
}
