// Train calls refused for what their TrainConfig alone decides (threads, model name, trainer
// options, a full training queue): the refusal comes when the TrainConfig is read, not after the
// upload. Each upload here is left unfinished (no half-close), so a server that waited for the rest
// of it would let the call run into its deadline instead. Train calls on a draining server end
// with UNAVAILABLE (which clients retry), mid-upload at once.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/drain_registry.h"
#include "server/model_repository.h"
#include "server/train_reactor.h"
#include "server/training_runner.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

// Far longer than a refusal takes; only a server that waits for the rest of the upload reaches it.
constexpr auto kDeadline = std::chrono::seconds(30);

// Sends `config` and the first file of an upload on a Train stream to `address`, never half-closes,
// and returns the call's status.
grpc::Status StatusOfAnUnfinishedUpload(const std::string& address, const v1::TrainConfig& config) {
  auto stub = v1::HeadTracker::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kDeadline);
  auto stream = stub->Train(&context);
  v1::TrainRequest request;
  *request.mutable_config() = config;
  if (stream->Write(request)) {
    request.Clear();
    request.mutable_file()->set_sequence_name("seq");
    request.mutable_file()->set_path("labels.csv");
    request.mutable_file()->set_contents("frame,visible\n0,0\n");
    stream->Write(request);  // false once the server has ended the call
  }
  v1::TrainResponse response;
  while (stream->Read(&response)) {
  }
  return stream->Finish();
}

v1::TrainConfig ConfigNamed(const std::string& model) {
  v1::TrainConfig config;
  config.set_model_name(model);
  return config;
}

class TrainServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto server = StartTestServer(TestServerOptions(dir_.Sub("repo")));  // --training-threads 2
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
  }

  ScratchDir dir_;
  std::unique_ptr<server::HeadtrackServer> server_;
};

TEST_F(TrainServiceTest, ATrainRequestAskingForMoreThreadsThanTheServerAllowsIsRefusedBeforeItsUpload) {
  v1::TrainConfig config = ConfigNamed("t");
  config.set_threads(3);
  const grpc::Status status = StatusOfAnUnfinishedUpload(server_->grpc_address(), config);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_EQ(status.error_message(), "threads must be in 0..2 (this server's --training-threads; 0: all of them), got 3");
}

TEST_F(TrainServiceTest, ATrainRequestWithAnInvalidModelNameIsRefusedBeforeItsUpload) {
  const grpc::Status status = StatusOfAnUnfinishedUpload(server_->grpc_address(), ConfigNamed("../t"));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_EQ(status.error_message(), "bad model_name \"../t\"");
}

TEST_F(TrainServiceTest, ATrainRequestWithTrainerOptionsTheTrainerRejectsIsRefusedBeforeItsUpload) {
  v1::TrainConfig margin = ConfigNamed("t");
  margin.set_patch_margin_fraction(1.5);
  const grpc::Status status = StatusOfAnUnfinishedUpload(server_->grpc_address(), margin);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_NE(status.error_message().find("patch_margin_fraction"), std::string::npos) << status.error_message();

  v1::TrainConfig tiny = ConfigNamed("t");
  tiny.set_working_width_px(4);
  const grpc::Status tiny_status = StatusOfAnUnfinishedUpload(server_->grpc_address(), tiny);
  EXPECT_EQ(tiny_status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << tiny_status.error_message();
  EXPECT_NE(tiny_status.error_message().find("working size 4x64"), std::string::npos) << tiny_status.error_message();
}

// HeadTracker with nothing but Train, on a runner of the test's own.
class BareTrainService final : public v1::HeadTracker::CallbackService {
 public:
  BareTrainService(server::TrainingRunner* runner, server::DrainRegistry* drain) : runner_(runner), drain_(drain) {}

  grpc::ServerBidiReactor<v1::TrainRequest, v1::TrainResponse>* Train(grpc::CallbackServerContext*) override {
    return new server::TrainReactor(runner_, nullptr, drain_, int64_t{1} << 20);
  }

 private:
  server::TrainingRunner* const runner_;
  server::DrainRegistry* const drain_;
};

// Releases a held job when a test ends early, so that the runner's destructor can join its thread.
struct ReleaseAtExit {
  absl::Notification* n;
  ~ReleaseAtExit() {
    if (!n->HasBeenNotified()) n->Notify();
  }
};

TEST(TrainReactorTest, ATrainRequestArrivingAtAFullTrainingQueueIsRefusedBeforeItsUpload) {
  auto repository = server::ModelRepository::Create(server::RepositoryOptions{}, nullptr);
  ASSERT_TRUE(repository.ok());
  server::DrainRegistry drain;
  absl::Notification running, release;  // outlive the runner's thread
  server::TrainingRunnerOptions options;
  options.max_queued = 1;
  server::TrainingRunner runner(options, repository->get(), nullptr);
  // A running job that holds the runner in its first progress report until released, and one
  // waiting behind it: the queue is full.
  ReleaseAtExit release_at_exit{&release};  // before the runner's destructor joins its thread
  auto held = std::make_shared<server::TrainJob>();
  held->config.set_model_name("held");
  held->files["seq"]["sequence.json"] = "{}";
  held->on_progress = [&](const v1::TrainProgress&) {
    if (!running.HasBeenNotified()) running.Notify();
    release.WaitForNotification();
  };
  ASSERT_TRUE(runner.Submit(held).ok());
  ASSERT_TRUE(running.WaitForNotificationWithTimeout(absl::Seconds(30)));
  auto waiting = std::make_shared<server::TrainJob>();
  waiting->config.set_model_name("waiting");
  waiting->cancel = true;
  ASSERT_TRUE(runner.Submit(waiting).ok());

  BareTrainService service(&runner, &drain);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartBareServer(&service, &port);
  ASSERT_NE(server, nullptr);
  ASSERT_NE(port, 0);

  const grpc::Status status = StatusOfAnUnfinishedUpload("127.0.0.1:" + std::to_string(port), ConfigNamed("t"));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_EQ(status.error_message(), "1 training runs are already waiting");
  release.Notify();
  server->Shutdown();
}

// A job that holds `runner`'s thread in its first progress report until `release` is notified.
std::shared_ptr<server::TrainJob> HeldJob(absl::Notification* running, absl::Notification* release) {
  auto held = std::make_shared<server::TrainJob>();
  held->config.set_model_name("held");
  held->files["seq"]["sequence.json"] = "{}";
  held->on_progress = [running, release](const v1::TrainProgress&) {
    if (!running->HasBeenNotified()) running->Notify();
    release->WaitForNotification();
  };
  return held;
}

TEST(TrainReactorTest, ATrainCallStillUploadingWhenTheServerDrainsEndsAtOnceWithUnavailable) {
  auto repository = server::ModelRepository::Create(server::RepositoryOptions{}, nullptr);
  ASSERT_TRUE(repository.ok());
  server::DrainRegistry drain;
  server::TrainingRunner runner(server::TrainingRunnerOptions{}, repository->get(), nullptr);
  BareTrainService service(&runner, &drain);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartBareServer(&service, &port);
  ASSERT_NE(server, nullptr);
  ASSERT_NE(port, 0);

  // The client never half-closes: only a drain that ends the upload lets the call end before its
  // deadline.
  grpc::Status status;
  std::thread client(
      [&] { status = StatusOfAnUnfinishedUpload("127.0.0.1:" + std::to_string(port), ConfigNamed("t")); });
  EXPECT_TRUE(WaitFor([&] { return drain.size() == 1; }, std::chrono::seconds(30)));
  drain.DrainAll();
  client.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  EXPECT_EQ(status.error_message(), "the server is shutting down");
  server->Shutdown();
}

TEST(TrainReactorTest, ATrainJobThatTheDrainCancelsEndsItsCallWithUnavailableNotCancelled) {
  auto repository = server::ModelRepository::Create(server::RepositoryOptions{}, nullptr);
  ASSERT_TRUE(repository.ok());
  server::DrainRegistry drain;
  absl::Notification running, release;  // outlive the runner's thread
  server::TrainingRunnerOptions options;
  options.max_queued = 1;
  server::TrainingRunner runner(options, repository->get(), nullptr);
  ReleaseAtExit release_at_exit{&release};  // before the runner's destructor joins its thread
  ASSERT_TRUE(runner.Submit(HeldJob(&running, &release)).ok());
  ASSERT_TRUE(running.WaitForNotificationWithTimeout(absl::Seconds(30)));

  BareTrainService service(&runner, &drain);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartBareServer(&service, &port);
  ASSERT_NE(server, nullptr);
  ASSERT_NE(port, 0);

  // A complete upload: its job is submitted and waits behind the held one.
  auto stub = v1::HeadTracker::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kDeadline);
  auto stream = stub->Train(&context);
  v1::TrainRequest request;
  *request.mutable_config() = ConfigNamed("t");
  EXPECT_TRUE(stream->Write(request));
  request.Clear();
  request.mutable_file()->set_sequence_name("seq");
  request.mutable_file()->set_path("labels.csv");
  request.mutable_file()->set_contents("frame,visible\n0,0\n");
  EXPECT_TRUE(stream->Write(request));
  EXPECT_TRUE(stream->WritesDone());
  // The queue (one place) is full once the call's job is in it.
  EXPECT_TRUE(WaitFor([&] { return !runner.CheckQueue().ok(); }, std::chrono::seconds(30)));

  drain.DrainAll();
  release.Notify();
  v1::TrainResponse response;
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  EXPECT_EQ(status.error_message(), "the server is shutting down");
  server->Shutdown();
}

}  // namespace
}  // namespace headtrack::testing
