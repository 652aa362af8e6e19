// The Track reactor on a server of the test's own (port 0), with the frame hook to act while a
// frame is being tracked: what a drain that arrives mid-frame does to that frame.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/drain_registry.h"
#include "server/model_repository.h"
#include "server/track_reactor.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

// HeadTracker with nothing but Track, whose reactors call `before_frame`.
class HookedTrackService final : public v1::HeadTracker::CallbackService {
 public:
  HookedTrackService(const server::ModelRepository* repository, server::DrainRegistry* drain,
                     server::TrackReactor::FrameHook before_frame)
      : repository_(repository), drain_(drain), before_frame_(std::move(before_frame)) {}

  grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* Track(grpc::CallbackServerContext* context) override {
    return new server::TrackReactor(repository_, nullptr, drain_, nullptr, context, TrackerOptions{}.max_candidates,
                                    before_frame_);
  }

 private:
  const server::ModelRepository* const repository_;
  server::DrainRegistry* const drain_;
  const server::TrackReactor::FrameHook before_frame_;
};

TEST(TrackReactorTest, ADrainWhileAFrameIsBeingTrackedStillAnswersThatFrameThenEndsUnavailable) {
  auto repository = server::ModelRepository::Create(server::RepositoryOptions{}, nullptr);
  ASSERT_TRUE(repository.ok());
  ASSERT_TRUE((*repository)->Publish("m", QuickModel()).ok());
  server::DrainRegistry drain;
  absl::Notification in_frame, release;
  HookedTrackService service(repository->get(), &drain, [&] {
    in_frame.Notify();
    release.WaitForNotification();
  });
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartBareServer(&service, &port);
  ASSERT_NE(server, nullptr);
  ASSERT_NE(port, 0);

  auto stub = v1::HeadTracker::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto stream = stub->Track(&context);
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  ASSERT_TRUE(stream->Write(request));
  *request.mutable_frame() = FrameOf(seq, 0);
  ASSERT_TRUE(stream->Write(request));  // the only frame: the hook runs once

  // The frame is inside OnReadDone when the drain begins.
  const bool reached = in_frame.WaitForNotificationWithTimeout(absl::Seconds(30));
  drain.DrainAll();
  release.Notify();
  ASSERT_TRUE(reached) << "the frame never reached the reactor";

  v1::TrackResponse response;
  const bool answered = stream->Read(&response);
  EXPECT_TRUE(answered) << "the stream ended without answering the frame it was tracking";
  if (answered) {
    EXPECT_EQ(response.frame_id(), 0);
    EXPECT_FALSE(response.has_error()) << response.error().message();
    EXPECT_EQ(response.model_name(), "m");
    EXPECT_FALSE(stream->Read(&response));
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  server->Shutdown();
}

}  // namespace
}  // namespace headtrack::testing
