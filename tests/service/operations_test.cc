// Operating the service: health, metrics, model management, the headtrackd binary (ready line,
// reflection, SIGTERM drain), the CLI against it, and reconnection across a server restart.
#include <grpcpp/grpcpp.h>
#include <signal.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

constexpr auto kTimeout = std::chrono::seconds(30);
using grpc::health::v1::HealthCheckResponse;

HealthCheckResponse::ServingStatus Health(const std::string& address, const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  return status.ok() ? response.status() : HealthCheckResponse::UNKNOWN;
}

// The value of the sample `series` (name and labels, as exposed) in a text exposition, or -1.
double SampleValue(const std::string& text, const std::string& series) {
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (!absl::StartsWith(line, series + " ")) continue;
    double value = -1;
    return absl::SimpleAtod(line.substr(series.size() + 1), &value) ? value : -1;
  }
  return -1;
}

TEST(OperationsTest, HealthSaysServingOnlyWhileAModelServes) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  const std::string address = (*server)->grpc_address();
  EXPECT_EQ(Health(address, ""), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(Health(address, "headtrack.v1.HeadTracker"), HealthCheckResponse::NOT_SERVING);
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  EXPECT_EQ(Health(address, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ(Health(address, "headtrack.v1.HeadTracker"), HealthCheckResponse::SERVING);

  auto c = client::Client::Create(address);
  ASSERT_TRUE(c.ok());
  auto unloaded = (*c)->UnloadModel("m");
  ASSERT_TRUE(unloaded.ok()) << unloaded.status();
  EXPECT_EQ(Health(address, ""), HealthCheckResponse::NOT_SERVING);
  auto loaded = (*c)->LoadModel("m");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->latest_available_version(), 1);
  EXPECT_EQ(Health(address, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ((*c)->LoadModel("absent").status().code(), absl::StatusCode::kNotFound);
}

TEST(OperationsTest, AServerStartedOnARepositoryThatAlreadyHoldsAModelIsServingOnceReady) {
  ScratchDir dir;
  ASSERT_TRUE(MakeDirs(dir.Sub("repo/m/1")).ok());
  ASSERT_TRUE(QuickModel()->Save(dir.Sub("repo/m/1/model.htm")).ok());
  // The loader's first scan races Start(): when it loads the model before Start() subscribes to
  // changes, only the ready-time scan can set health. The health port widens that window by a
  // second server build; the long poll interval keeps later scans from making up for it.
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.poll_interval_ms = 3600 * 1000;
  options.health_address = "127.0.0.1:0";
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->repository().Resolve("m", 1).ok());
  const std::string address = (*server)->grpc_address();
  EXPECT_EQ(Health(address, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ(Health(address, "headtrack.v1.HeadTracker"), HealthCheckResponse::SERVING);
  EXPECT_EQ(Health((*server)->health_address(), ""), HealthCheckResponse::SERVING);
  const std::string metrics = (*server)->metrics().Serialize();
  EXPECT_NE(metrics.find("headtrack_model_version_info{model=\"m\",version=\"1\"} 1"), std::string::npos) << metrics;
}

TEST(OperationsTest, ModelCallsReportVersionsStatesAndMetadata) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  auto list = (*c)->ListModels();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->models_size(), 1);
  EXPECT_EQ(list->models(0).name(), "m");
  EXPECT_EQ(list->models(0).latest_available_version(), 2);
  ASSERT_EQ(list->models(0).versions_size(), 2);
  EXPECT_EQ(list->models(0).versions(0).state(), v1::MODEL_STATE_AVAILABLE);
  auto meta = (*c)->GetModel("m", 1);
  ASSERT_TRUE(meta.ok());
  EXPECT_EQ(meta->version(), 1);
  EXPECT_EQ(meta->working_width_px(), 64);
  EXPECT_EQ(meta->representatives(), QuickModel()->summary().representatives);
  EXPECT_EQ(meta->training().frames(), 180);
  // Unloading one version leaves the other serving.
  auto st = (*c)->UnloadModel("m", 2);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->latest_available_version(), 1);
  EXPECT_EQ((*c)->UnloadModel("m", 9).status().code(), absl::StatusCode::kNotFound);
}

TEST(OperationsTest, AMetricsScrapePassesPromtoolAndCountsEveryFrameSent) {
  ASSERT_TRUE(OnPath("promtool")) << "promtool is missing: run scripts/install-deps.sh (Debian package prometheus)";
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.metrics_address = "127.0.0.1:0";
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  const int frames = static_cast<int>(seq.frames.size());
  int tracking = 0, lost = 0, no_person = 0;
  {
    auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "m"));
    ASSERT_TRUE(stream.ok());
    for (int i = 0; i < frames; ++i) ASSERT_TRUE((*stream)->Send(FrameOf(seq, i)).ok()) << i;
    // One bad frame, counted as an error.
    v1::Frame bad = FrameOf(seq, 0);
    bad.set_frame_id(frames);
    bad.mutable_depth()->resize(3);
    ASSERT_TRUE((*stream)->Send(bad).ok());
    for (int i = 0; i <= frames; ++i) {
      auto r = (*stream)->Receive();
      ASSERT_TRUE(r.ok());
      if (r->has_error()) continue;
      tracking += r->status() == v1::TRACK_STATUS_TRACKING;
      lost += r->status() == v1::TRACK_STATUS_LOST;
      no_person += r->status() == v1::TRACK_STATUS_NO_PERSON;
    }
    ASSERT_TRUE((*stream)->Close().ok());
  }
  // The client has its final status slightly before the server's reactor is gone.
  ASSERT_TRUE(WaitFor(
      [&] { return absl::StrContains((*server)->metrics().Serialize(), "headtrack_active_streams 0\n"); }, kTimeout));
  auto text = HttpGet((*server)->metrics_address(), "/metrics");
  ASSERT_TRUE(text.ok()) << text.status();
  auto checked = RunCommand({"promtool", "check", "metrics"}, *text);
  ASSERT_TRUE(checked.ok());
  EXPECT_EQ(checked->exit_code, 0) << checked->output << "\n" << *text;

  auto expect_line = [&](const std::string& line) {
    EXPECT_TRUE(absl::StrContains(*text, line + "\n")) << "missing \"" << line << "\" in\n" << *text;
  };
  expect_line(absl::StrCat("headtrack_frames_total{status=\"tracking\"} ", tracking));
  expect_line(absl::StrCat("headtrack_frames_total{status=\"lost\"} ", lost));
  expect_line(absl::StrCat("headtrack_frames_total{status=\"no_person\"} ", no_person));
  expect_line("headtrack_frames_total{status=\"error\"} 1");
  EXPECT_EQ(tracking + lost + no_person, frames);
  expect_line(absl::StrCat("headtrack_frame_latency_seconds_count{stage=\"total\"} ", frames + 1));
  expect_line(absl::StrCat("headtrack_frame_latency_seconds_count{stage=\"match\"} ", frames));
  expect_line("headtrack_rpcs_total{code=\"OK\",method=\"Track\"} 1");
  expect_line("headtrack_active_streams 0");
  expect_line("headtrack_model_version_info{model=\"m\",version=\"1\"} 1");
  EXPECT_TRUE(absl::StrContains(*text, "headtrack_received_bytes_total "));
  EXPECT_TRUE(absl::StrContains(*text, "# TYPE headtrack_training_duration_seconds histogram"));
}

TEST(OperationsTest, FramesThatFailBeforeDecodingRecordNoDecodeTimeAndFramesThatFailToDecodeRecordTheirOwn) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  const std::string decode_count = "headtrack_frame_latency_seconds_count{stage=\"decode\"}";
  const std::string decode_sum = "headtrack_frame_latency_seconds_sum{stage=\"decode\"}";
  const std::string total_count = "headtrack_frame_latency_seconds_count{stage=\"total\"}";
  // A model that is not served: the frames fail before they are decoded.
  constexpr int kUnserved = 20;
  v1::TrackFrameRequest unserved;
  *unserved.mutable_config() = ConfigFor(seq, "absent");
  *unserved.mutable_frame() = FrameOf(seq, 0);
  for (int i = 0; i < kUnserved; ++i) {
    EXPECT_EQ((*c)->TrackFrame(unserved).status().code(), absl::StatusCode::kNotFound);
  }
  std::string text = (*server)->metrics().Serialize();
  EXPECT_EQ(SampleValue(text, total_count), kUnserved) << text;
  EXPECT_EQ(SampleValue(text, decode_count), 0) << text;
  EXPECT_EQ(SampleValue(text, decode_sum), 0) << text;
  // Frames whose bytes do not decode: decoding ran, and its time is recorded.
  constexpr int kUndecodable = 3;
  v1::TrackFrameRequest undecodable;
  *undecodable.mutable_config() = ConfigFor(seq, "m");
  *undecodable.mutable_frame() = FrameOf(seq, 0);
  undecodable.mutable_frame()->mutable_depth()->resize(3);
  for (int i = 0; i < kUndecodable; ++i) {
    EXPECT_EQ((*c)->TrackFrame(undecodable).status().code(), absl::StatusCode::kInvalidArgument);
  }
  text = (*server)->metrics().Serialize();
  EXPECT_EQ(SampleValue(text, total_count), kUnserved + kUndecodable) << text;
  EXPECT_EQ(SampleValue(text, decode_count), kUndecodable) << text;
  EXPECT_GT(SampleValue(text, decode_sum), 0) << text;
}

TEST(OperationsTest, ATrackStreamThatItsClientCancelsWhileIdleIsCountedAsCancelled) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto stub =
      v1::HeadTracker::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kTimeout);
  auto stream = stub->Track(&context);
  v1::TrackRequest request;
  *request.mutable_config() = ConfigFor(QuickSequences()[0], "m");
  ASSERT_TRUE(stream->Write(request));
  // The stream is open on the server and waits for a frame; nothing is being written.
  ASSERT_TRUE(WaitFor(
      [&] { return absl::StrContains((*server)->metrics().Serialize(), "headtrack_active_streams 1\n"); }, kTimeout));
  context.TryCancel();
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  ASSERT_TRUE(WaitFor(
      [&] { return absl::StrContains((*server)->metrics().Serialize(), "headtrack_active_streams 0\n"); }, kTimeout));
  const std::string text = (*server)->metrics().Serialize();
  EXPECT_EQ(SampleValue(text, "headtrack_rpcs_total{code=\"CANCELLED\",method=\"Track\"}"), 1) << text;
  EXPECT_EQ(SampleValue(text, "headtrack_rpcs_total{code=\"OK\",method=\"Track\"}"), -1) << text;
}

TEST(OperationsTest, ReconnectionLosesAndDuplicatesNoFrameWhenTheServerRestartsMidStream) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  auto first = StartTestServer(options);
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE((*first)->repository().Publish("m", QuickModel()).ok());  // on disk: the restart serves it too
  const int port = (*first)->grpc_port();
  options.grpc_address = absl::StrCat("127.0.0.1:", port);

  client::ClientOptions client_options;
  client_options.reconnect.initial_backoff = absl::Milliseconds(20);
  client_options.reconnect.max_backoff = absl::Milliseconds(200);
  auto c = client::Client::Create(options.grpc_address, client_options);
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  constexpr int kFrames = 300;
  absl::Mutex mu;
  std::vector<v1::TrackResponse> got;
  auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "m"), [&](const v1::TrackResponse& r) {
    absl::MutexLock lock(&mu);
    got.push_back(r);
  });
  ASSERT_TRUE(stream.ok());
  std::thread sender([&] {
    for (int i = 0; i < kFrames; ++i) {
      v1::Frame f = FrameOf(seq, i % static_cast<int>(seq.frames.size()));
      f.set_frame_id(i);
      EXPECT_TRUE((*stream)->Send(std::move(f)).ok());
    }
  });
  auto answered = [&] {
    absl::MutexLock lock(&mu);
    return got.size();
  };
  ASSERT_TRUE(WaitFor([&] { return answered() >= 50; }, kTimeout));
  // Restart on the same port: drain the first server (its streams end with UNAVAILABLE), start
  // a second one.
  (*first)->Shutdown();
  first->reset();
  auto second = StartTestServer(options);
  ASSERT_TRUE(second.ok()) << second.status();
  sender.join();
  ASSERT_TRUE((*stream)->Close().ok());
  EXPECT_GE((*stream)->reconnects(), 1);
  absl::MutexLock lock(&mu);
  ASSERT_EQ(got.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(got[i].frame_id(), i);
    EXPECT_FALSE(got[i].has_error()) << i << ": " << got[i].error().message();
  }
}

TEST(OperationsTest, AStreamOutlivesTheClientThatOpenedItAndStillReconnects) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  auto first = StartTestServer(options);
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE((*first)->repository().Publish("m", QuickModel()).ok());
  options.grpc_address = absl::StrCat("127.0.0.1:", (*first)->grpc_port());
  client::ClientOptions client_options;
  client_options.reconnect.initial_backoff = absl::Milliseconds(20);
  const LabelledSequence& seq = QuickSequences()[0];
  auto stream = (*client::Client::Create(options.grpc_address, client_options))->OpenTrackStream(ConfigFor(seq, "m"));
  // The Client is gone; the stream picks its channel again on reconnecting (under ASan, a stream
  // that read the destroyed Client's channels failed here).
  ASSERT_TRUE(stream.ok()) << stream.status();
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 0)).ok());
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok()) << r.status();
  (*first)->Shutdown();
  first->reset();
  auto second = StartTestServer(options);
  ASSERT_TRUE(second.ok()) << second.status();
  v1::Frame f = FrameOf(seq, 1);
  f.set_frame_id(1);
  ASSERT_TRUE((*stream)->Send(std::move(f)).ok());
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->frame_id(), 1);
  EXPECT_FALSE(r->has_error()) << r->error().message();
  EXPECT_GE((*stream)->reconnects(), 1);
  EXPECT_TRUE((*stream)->Close().ok());
}

// A server that accepts every connection and ends every call with UNAVAILABLE, as a proxy
// without a healthy backend does.
class AlwaysUnavailable final : public grpc::CallbackGenericService {
 public:
  grpc::ServerGenericBidiReactor* CreateReactor(grpc::GenericCallbackServerContext*) override {
    calls_.fetch_add(1);
    class Refused : public grpc::ServerGenericBidiReactor {
     public:
      Refused() { Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "no healthy backend")); }
      void OnDone() override { delete this; }
    };
    return new Refused;
  }
  int calls() const { return calls_.load(); }

 private:
  std::atomic<int> calls_{0};
};

TEST(OperationsTest, AStreamGivesUpOnAServerThatConnectsButFailsEveryCall) {
  AlwaysUnavailable service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterCallbackGenericService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  client::ClientOptions options;
  options.reconnect.initial_backoff = absl::Milliseconds(5);
  options.reconnect.max_backoff = absl::Milliseconds(20);
  options.reconnect.max_attempts = 4;
  auto c = client::Client::Create(absl::StrCat("127.0.0.1:", port), options);
  ASSERT_TRUE(c.ok());
  auto stream = (*c)->OpenTrackStream(ConfigFor(QuickSequences()[0], "m"));
  ASSERT_TRUE(stream.ok()) << stream.status();
  ASSERT_TRUE((*stream)->Send(FrameOf(QuickSequences()[0], 0)).ok());
  // The frame is answered locally once its re-send fails too.
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->has_error());
  // Then the stream gives up after the first call and 4 attempts. Counting only attempts that
  // could not connect, it reconnected every 5 ms for ever; Close() then ends the wait.
  std::atomic<bool> ended{false};
  absl::Status final_status;
  std::thread waiter([&] {
    final_status = (*stream)->Receive().status();
    ended = true;
  });
  const bool gave_up = WaitFor([&] { return ended.load(); }, kTimeout);
  if (!gave_up) (void)(*stream)->Close();
  waiter.join();
  EXPECT_TRUE(gave_up) << "the stream was still reconnecting after " << service.calls() << " calls";
  EXPECT_EQ(final_status.code(), absl::StatusCode::kUnavailable) << final_status;
  EXPECT_NE(final_status.message().find("gave up reconnecting after 4 attempts"), std::string::npos) << final_status;
  EXPECT_EQ(service.calls(), 5);
  server->Shutdown();
}

// headtrackd as users run it: a bare start (embedded model), the ready line, health, reflection,
// the CLI, then SIGTERM.
TEST(OperationsTest, BareHeadtrackdServesTheEmbeddedModelAnswersReflectionAndDrainsOnSigterm) {
  const std::string bin = HEADTRACK_BIN_DIR;
  auto proc = Subprocess::Start({bin + "/headtrackd", "--grpc-address", "127.0.0.1:0", "--metrics-address",
                                 "127.0.0.1:0", "--drain-timeout-s", "5"});
  ASSERT_TRUE(proc.ok());
  auto line = (*proc)->ReadLine(std::chrono::seconds(180));
  ASSERT_TRUE(line.ok()) << line.status();
  // headtrackd ready grpc=127.0.0.1:PORT metrics=127.0.0.1:PORT models=default:1
  const std::vector<std::string> parts = absl::StrSplit(*line, ' ');
  ASSERT_EQ(parts.size(), 5u) << *line;
  EXPECT_EQ(parts[0], "headtrackd");
  EXPECT_EQ(parts[1], "ready");
  ASSERT_TRUE(absl::StartsWith(parts[2], "grpc=127.0.0.1:")) << *line;
  ASSERT_TRUE(absl::StartsWith(parts[3], "metrics=127.0.0.1:")) << *line;
  EXPECT_EQ(parts[4], "models=default:1");
  const std::string address = parts[2].substr(5);

  EXPECT_EQ(Health(address, ""), HealthCheckResponse::SERVING);

  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  auto rw = reflection->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  ASSERT_TRUE(rw->Write(request));
  rw->WritesDone();
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  ASSERT_TRUE(rw->Read(&response));
  std::set<std::string> services;
  for (const auto& s : response.list_services_response().service()) services.insert(s.name());
  EXPECT_TRUE(rw->Finish().ok());
  EXPECT_EQ(services.count("headtrack.v1.HeadTracker"), 1u);
  EXPECT_EQ(services.count("headtrack.v1.Bench"), 1u);
  EXPECT_EQ(services.count("grpc.health.v1.Health"), 1u);
  EXPECT_EQ(services.count("grpc.reflection.v1alpha.ServerReflection"), 1u);

  // The CLI against it: models list, and track --server writing the results CSV.
  auto models = RunCommand({bin + "/headtrack", "models", "--server", address, "list"}, "");
  ASSERT_TRUE(models.ok());
  EXPECT_EQ(models->exit_code, 0) << models->output;
  EXPECT_TRUE(absl::StrContains(models->output, "version 1  AVAILABLE")) << models->output;
  ScratchDir dir;
  ASSERT_TRUE(SaveSequence(QuickSequences()[0], dir.Sub("seq")).ok());
  auto tracked =
      RunCommand({bin + "/headtrack", "track", "--server", address, "--out", dir.Sub("out.csv"), dir.Sub("seq")}, "");
  ASSERT_TRUE(tracked.ok());
  EXPECT_EQ(tracked->exit_code, 0) << tracked->output;
  auto csv = ReadFileToString(dir.Sub("out.csv"));
  ASSERT_TRUE(csv.ok());
  auto results = ParseResultsCsv(*csv, "out.csv");
  ASSERT_TRUE(results.ok()) << results.status();
  EXPECT_EQ(results->size(), QuickSequences()[0].frames.size());

  // A stream left open is ended with UNAVAILABLE by the drain; the process exits 0 in time.
  client::ClientOptions no_retry;
  no_retry.reconnect.enabled = false;
  auto c = client::Client::Create(address, no_retry);
  ASSERT_TRUE(c.ok());
  auto stream = (*c)->OpenTrackStream(ConfigFor(QuickSequences()[0], "default"));
  ASSERT_TRUE(stream.ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(QuickSequences()[0], 0)).ok());
  auto first = (*stream)->Receive();
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->has_error());
  (*proc)->Signal(SIGTERM);
  auto code = (*proc)->Wait(std::chrono::seconds(10));
  ASSERT_TRUE(code.ok()) << code.status();
  EXPECT_EQ(*code, 0);
  EXPECT_EQ((*stream)->Receive().status().code(), absl::StatusCode::kUnavailable);
}

// Whether `pid` runs headtrackd (past exec) with SIGTERM blocked in its main thread: then the
// signal is taken by headtrackd's own handling, not by the default action.
bool HeadtrackdBlocksSigterm(pid_t pid) {
  auto text = ReadFileToString(absl::StrCat("/proc/", pid, "/status"));
  if (!text.ok()) return false;
  bool named = false;
  uint64_t blocked = 0;
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    if (absl::ConsumePrefix(&line, "Name:")) named = absl::StripAsciiWhitespace(line) == "headtrackd";
    if (absl::ConsumePrefix(&line, "SigBlk:") && !absl::SimpleHexAtoi(absl::StripAsciiWhitespace(line), &blocked)) {
      return false;
    }
  }
  return named && (blocked & (uint64_t{1} << (SIGTERM - 1))) != 0;
}

// The embedded "paper" model takes seconds to train (minutes on a loaded machine): a SIGTERM sent
// meanwhile must stop headtrackd then, with no ready line and exit code 1, not once it is trained.
TEST(OperationsTest, HeadtrackdStopsWithoutAReadyLineWhenSigtermArrivesWhileTheEmbeddedModelTrains) {
  const std::string bin = HEADTRACK_BIN_DIR;
  auto proc = Subprocess::Start({bin + "/headtrackd", "--grpc-address", "127.0.0.1:0", "--metrics-address", "off",
                                 "--embedded-preset", "paper"});
  ASSERT_TRUE(proc.ok());
  ASSERT_TRUE(WaitFor([&] { return HeadtrackdBlocksSigterm((*proc)->pid()); }, kTimeout));
  (*proc)->Signal(SIGTERM);
  // Generous, yet shorter than the training on a busy machine; on a fast one the exit code and the
  // missing ready line tell a wait for the training apart.
  auto code = (*proc)->Wait(std::chrono::seconds(60));
  ASSERT_TRUE(code.ok()) << code.status();
  EXPECT_EQ(*code, 1);
  auto line = (*proc)->ReadLine(kTimeout);
  EXPECT_EQ(line.status().code(), absl::StatusCode::kUnavailable) << (line.ok() ? *line : line.status().ToString());
}

// The reflection services a server answers, or the call's status.
absl::StatusOr<std::set<std::string>> ReflectedServices(const std::string& address) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto rw = reflection->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  rw->Write(request);
  rw->WritesDone();
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  std::set<std::string> services;
  while (rw->Read(&response)) {
    for (const auto& s : response.list_services_response().service()) services.insert(s.name());
  }
  const grpc::Status status = rw->Finish();
  if (!status.ok()) return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
  return services;
}

TEST(OperationsTest, TheBenchCommandPacesStaggeredOrAlignedStreamsAndRefusesAnyOtherPhase) {
  auto d = StartHeadtrackd({});
  ASSERT_TRUE(d.ok()) << d.status();
  const std::string bin = HEADTRACK_BIN_DIR;
  ScratchDir dir;
  for (const std::string phase : {"staggered", "aligned"}) {
    const std::string json = dir.Sub(phase + ".json");
    auto run = RunCommand({bin + "/headtrack", "bench", "--server", d->grpc_address, "--streams", "3", "--fps", "20",
                           "--seconds", "0.5", "--phase", phase, "--json", json},
                          "");
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->exit_code, 0) << run->output;
    EXPECT_TRUE(absl::StrContains(run->output, "20 fps each, " + phase)) << run->output;
    auto report = ReadFileToString(json);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_TRUE(absl::StrContains(*report, "\"phase\": \"" + phase + "\"")) << *report;
    EXPECT_TRUE(absl::StrContains(*report, "\"track_errors\": 0,")) << *report;
    EXPECT_FALSE(absl::StrContains(*report, "\"track_fps\": 0.0,")) << *report;
  }
  auto bad = RunCommand({bin + "/headtrack", "bench", "--server", d->grpc_address, "--fps", "20", "--phase", "random"}, "");
  ASSERT_TRUE(bad.ok());
  EXPECT_EQ(bad->exit_code, 2) << bad->output;
  EXPECT_TRUE(absl::StrContains(bad->output, "--phase must be \"staggered\" or \"aligned\", not \"random\""))
      << bad->output;
}

TEST(OperationsTest, TheBenchCommandReportsFramesSentDuringTheWarmUpApartFromTheMeasuredWindow) {
  auto d = StartHeadtrackd({});
  ASSERT_TRUE(d.ok()) << d.status();
  const std::string bin = HEADTRACK_BIN_DIR;
  ScratchDir dir;
  for (const std::string warmup : {"0", "0.5"}) {
    const std::string json = dir.Sub("warmup" + warmup + ".json");
    auto run = RunCommand({bin + "/headtrack", "bench", "--server", d->grpc_address, "--streams", "2", "--fps", "20",
                           "--seconds", "0.3", "--warmup", warmup, "--no-echo", "--json", json},
                          "");
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->exit_code, 0) << run->output;
    auto report = ReadFileToString(json);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_TRUE(absl::StrContains(*report, "\"seconds\": 0.30,")) << *report;
    if (warmup == "0") {
      EXPECT_TRUE(absl::StrContains(*report, "\"warmup_s\": 0.00,")) << *report;
      EXPECT_TRUE(absl::StrContains(*report, "\"warmup_frames\": 0,")) << *report;
      EXPECT_FALSE(absl::StrContains(run->output, "warm-up before the window")) << run->output;
    } else {
      // Each stream's first frame is due within a frame period (50 ms) of the start, well inside
      // the half second of warm-up.
      EXPECT_TRUE(absl::StrContains(*report, "\"warmup_s\": 0.50,")) << *report;
      EXPECT_FALSE(absl::StrContains(*report, "\"warmup_frames\": 0,")) << *report;
      EXPECT_TRUE(absl::StrContains(run->output, "warm-up before the window")) << run->output;
    }
    EXPECT_FALSE(absl::StrContains(*report, "\"track_fps\": 0.0,")) << *report;
  }
  auto bad = RunCommand({bin + "/headtrack", "bench", "--server", d->grpc_address, "--warmup", "-1"}, "");
  ASSERT_TRUE(bad.ok());
  EXPECT_EQ(bad->exit_code, 2) << bad->output;
  EXPECT_TRUE(absl::StrContains(bad->output, "0 <= --warmup <= 600")) << bad->output;
}

TEST(OperationsTest, HeadtrackdAnswersReflectionOnItsMainPortButNotOnThePlaintextHealthPort) {
  auto d = StartHeadtrackd({"--embedded-preset", "quick", "--health-address", "127.0.0.1:0"});
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_FALSE(d->health_address.empty());
  auto main_port = ReflectedServices(d->grpc_address);
  ASSERT_TRUE(main_port.ok()) << main_port.status();
  EXPECT_EQ(main_port->count("headtrack.v1.HeadTracker"), 1u);
  auto health_port = ReflectedServices(d->health_address);
  EXPECT_EQ(health_port.status().code(), absl::StatusCode::kUnimplemented) << health_port.status();
  EXPECT_EQ(Health(d->health_address, ""), HealthCheckResponse::SERVING);
}

TEST(OperationsTest, AnEchoStreamOpenAtShutdownEndsUnavailableInsteadOfWaitingOutTheDrainTimeout) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.drain_timeout_s = 20;  // a stream still open then would be cancelled
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  auto stub = v1::Bench::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kTimeout);
  auto stream = stub->Echo(&context);
  v1::EchoMessage m, back;
  m.set_payload("ping");
  ASSERT_TRUE(stream->Write(m));
  ASSERT_TRUE(stream->Read(&back));
  EXPECT_EQ(back.payload(), "ping");
  std::thread shutdown([&] { (*server)->Shutdown(); });
  // The stream ends while the client still has it open (it never half-closes).
  while (stream->Read(&back)) {
  }
  const grpc::Status status = stream->Finish();
  shutdown.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  EXPECT_EQ(status.error_message(), "the server is shutting down");
}

TEST(OperationsTest, AnEchoStreamStillSendingAtShutdownGetsItsEchoesInOrderThenUnavailable) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.drain_timeout_s = 20;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  auto stub = v1::Bench::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kTimeout);
  auto stream = stub->Echo(&context);
  // The client sends until the stream ends; the server is shut down once echoes come back.
  std::thread sender([&] {
    v1::EchoMessage m;
    for (int i = 0;; ++i) {
      m.set_payload(std::to_string(i));
      if (!stream->Write(m)) break;
    }
  });
  v1::EchoMessage back;
  int echoed = 0;
  std::thread shutdown;
  while (stream->Read(&back)) {
    EXPECT_EQ(back.payload(), std::to_string(echoed)) << "echoes out of order";
    if (++echoed == 100) shutdown = std::thread([&] { (*server)->Shutdown(); });
  }
  const grpc::Status status = stream->Finish();
  sender.join();
  ASSERT_TRUE(shutdown.joinable()) << "the stream ended after " << echoed << " echoes: " << status.error_message();
  shutdown.join();
  // The client may see the connection close before it reads the trailers ("Broken pipe": it was
  // still sending), so the code is the client's part; the server's count says how it ended it.
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  const std::string text = (*server)->metrics().Serialize();
  EXPECT_EQ(SampleValue(text, "headtrack_rpcs_total{code=\"UNAVAILABLE\",method=\"Echo\"}"), 1) << text;
}

TEST(OperationsTest, ADrainingServerRefusesNewStreamsWithUnavailable) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  const std::string address = (*server)->grpc_address();
  (*server)->Shutdown();
  client::ClientOptions quick;
  quick.connect_timeout = absl::Milliseconds(200);
  quick.reconnect.enabled = false;
  auto c = client::Client::Create(address, quick);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ((*c)->OpenTrackStream(ConfigFor(QuickSequences()[0], "m")).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ((*c)->ListModels().status().code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace headtrack::testing
