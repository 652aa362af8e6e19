// Tracking through the service: equality with local tracking, concurrency, hot swaps, in-band
// errors and limits.
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "core/track_sequence.h"
#include "core/trainer.h"
#include "gtest/gtest.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

constexpr auto kTimeout = std::chrono::seconds(30);

// What a server started with default options tracks with.
TrackerOptions ServerDefaults() {
  TrackerOptions o;
  o.max_candidates = server::ServerOptions{}.max_candidates;
  return o;
}

// Sends every frame of `seq` on one stream and returns the responses in arrival order.
std::vector<v1::TrackResponse> TrackAll(client::Client& c, const LabelledSequence& seq, const std::string& model,
                                        int frames = -1) {
  std::vector<v1::TrackResponse> out;
  auto stream = c.OpenTrackStream(ConfigFor(seq, model));
  EXPECT_TRUE(stream.ok()) << stream.status();
  if (!stream.ok()) return out;
  const int n = frames < 0 ? static_cast<int>(seq.frames.size()) : frames;
  std::thread sender([&] {
    for (int i = 0; i < n; ++i) EXPECT_TRUE((*stream)->Send(FrameOf(seq, i)).ok());
  });
  for (int i = 0; i < n; ++i) {
    auto r = (*stream)->Receive();
    EXPECT_TRUE(r.ok()) << r.status();
    if (!r.ok()) break;
    out.push_back(*r);
  }
  sender.join();
  EXPECT_TRUE((*stream)->Close().ok());
  return out;
}

void ExpectSameAsLocal(const std::vector<v1::TrackResponse>& remote, const std::vector<TrackResult>& local) {
  ASSERT_EQ(remote.size(), local.size());
  constexpr double kEps = 1e-6;
  for (size_t i = 0; i < local.size(); ++i) {
    const v1::TrackResponse& r = remote[i];
    const TrackResult& l = local[i];
    ASSERT_FALSE(r.has_error()) << r.error().message();
    EXPECT_EQ(r.frame_id(), static_cast<int64_t>(i));
    const v1::TrackStatus want = l.status == TrackStatus::kTracking ? v1::TRACK_STATUS_TRACKING
                                 : l.status == TrackStatus::kLost   ? v1::TRACK_STATUS_LOST
                                                                    : v1::TRACK_STATUS_NO_PERSON;
    EXPECT_EQ(r.status(), want) << "frame " << i;
    EXPECT_NEAR(r.confidence(), l.confidence, kEps) << "frame " << i;
    if (l.status != TrackStatus::kTracking) continue;
    EXPECT_NEAR(r.window().x0_px(), l.window.x0, kEps) << "frame " << i;
    EXPECT_NEAR(r.window().y0_px(), l.window.y0, kEps) << "frame " << i;
    EXPECT_NEAR(r.window().x1_px(), l.window.x1, kEps) << "frame " << i;
    EXPECT_NEAR(r.window().y1_px(), l.window.y1, kEps) << "frame " << i;
    ASSERT_EQ(r.has_head(), l.head.has_value());
    if (l.head) {
      EXPECT_NEAR(r.head().x_m(), l.head->x_m, kEps);
      EXPECT_NEAR(r.head().y_m(), l.head->y_m, kEps);
      EXPECT_NEAR(r.head().z_m(), l.head->z_m, kEps);
    }
    ASSERT_EQ(r.has_orientation(), l.orientation.has_value());
    if (l.orientation) {
      EXPECT_NEAR(r.orientation().yaw_deg(), l.orientation->yaw_deg, kEps);
    }
  }
}

TEST(TrackServiceTest, ModelTrainedThroughTheRpcTracksAStreamExactlyLikeLocalTracking) {
  ScratchDir dir;
  // The client streams sequence directories from disk, as `headtrack train --server` does.
  std::vector<std::string> seq_dirs;
  for (const LabelledSequence& s : QuickSequences()) {
    seq_dirs.push_back(dir.Sub(s.name));
    ASSERT_TRUE(SaveSequence(s, seq_dirs.back()).ok());
  }
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok()) << server.status();
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());

  v1::TrainConfig config;
  config.set_model_name("trained");
  std::vector<std::string> stages;
  auto summary = (*c)->Train(config, seq_dirs, [&](const v1::TrainProgress& p) {
    if (stages.empty() || stages.back() != p.stage()) stages.push_back(p.stage());
    return true;
  });
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->model_version(), 1);
  EXPECT_EQ(summary->frames(), 180);
  EXPECT_EQ(summary->sequences(), 3);
  EXPECT_GT(summary->representatives(), 0);
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), "upload");
  EXPECT_EQ(stages.back(), "publish");

  // The published file is what the server tracks with; track the same frames locally with it.
  auto published = Model::Load(dir.Sub("repo/trained/1/model.htm"));
  ASSERT_TRUE(published.ok()) << published.status();
  const LabelledSequence& seq = QuickSequences()[0];
  auto local = TrackSequence(*published, seq, ServerDefaults());
  ASSERT_TRUE(local.ok());
  const std::vector<v1::TrackResponse> remote = TrackAll(**c, seq, "trained");
  ExpectSameAsLocal(remote, *local);
  for (const v1::TrackResponse& r : remote) {
    EXPECT_EQ(r.model_name(), "trained");
    EXPECT_EQ(r.model_version(), 1);
  }
}

TEST(TrackServiceTest, AServerWithFewerCandidatesTracksExactlyLikeLocalTrackingWithAsFew) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.max_candidates = 2;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  TrackerOptions two;
  two.max_candidates = 2;
  auto local = TrackSequence(QuickModel(), seq, two);
  ASSERT_TRUE(local.ok());
  ExpectSameAsLocal(TrackAll(**c, seq, "m"), *local);
  // And the server's default number tracks otherwise, so the comparison above tells the two apart.
  auto local_default = TrackSequence(QuickModel(), seq, ServerDefaults());
  ASSERT_TRUE(local_default.ok());
  bool differs = false;
  for (size_t i = 0; i < local->size(); ++i) {
    differs = differs || (*local)[i].status != (*local_default)[i].status ||
              std::abs((*local)[i].window.x0 - (*local_default)[i].window.x0) > 1e-6 ||
              std::abs((*local)[i].window.y1 - (*local_default)[i].window.y1) > 1e-6;
  }
  EXPECT_TRUE(differs);

  options.max_candidates = 0;
  auto refused = StartTestServer(options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--candidates must be in 1..256, got 0"), std::string::npos)
      << refused.status();
}

TEST(TrackServiceTest, TrainingFromTheDataRootPublishesTheNextVersion) {
  ScratchDir dir;
  const LabelledSequence& seq = QuickSequences()[1];
  ASSERT_TRUE(SaveSequence(seq, dir.Sub("data/" + seq.name)).ok());
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.data_root = dir.Sub("data");
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  v1::TrainConfig config;
  config.set_model_name("m");
  config.add_data_root_sequences(seq.name);
  auto summary = (*c)->Train(config, {});
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->model_version(), 2);
  EXPECT_EQ(summary->sequences(), 1);

  v1::TrainConfig escape;
  escape.set_model_name("m");
  escape.add_data_root_sequences("../" + seq.name);
  EXPECT_EQ((*c)->Train(escape, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TrackServiceTest, TheTrainConfigsAugmentationSwitchesReachTheTrainer) {
  // The same data-root sequence trained through the RPC and locally, with and without the mirrored
  // and the scaled copies: the representative counts agree case by case, and each switch changes
  // them.
  ScratchDir dir;
  const LabelledSequence& seq = QuickSequences()[1];
  ASSERT_TRUE(SaveSequence(seq, dir.Sub("data/" + seq.name)).ok());
  auto on_disk = LoadSequence(dir.Sub("data/" + seq.name));
  ASSERT_TRUE(on_disk.ok()) << on_disk.status();
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.data_root = dir.Sub("data");
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  std::vector<int64_t> counts;
  for (const auto& [no_mirror, no_scale] : {std::pair{false, false}, std::pair{false, true}, std::pair{true, false}}) {
    v1::TrainConfig config;
    config.set_model_name("m");
    config.add_data_root_sequences(seq.name);
    config.set_no_mirror(no_mirror);
    config.set_no_scale_augment(no_scale);
    auto summary = (*c)->Train(config, {});
    ASSERT_TRUE(summary.ok()) << summary.status();
    TrainerOptions local_options;
    local_options.mirror = !no_mirror;
    if (no_scale) local_options.scale_augment.clear();
    auto local = TrainModel({&*on_disk}, local_options);
    ASSERT_TRUE(local.ok()) << local.status();
    EXPECT_EQ(summary->representatives(), (*local)->summary().representatives)
        << "no_mirror " << no_mirror << ", no_scale_augment " << no_scale;
    counts.push_back(summary->representatives());
  }
  EXPECT_NE(counts[0], counts[1]);  // the scaled copies add representatives
  EXPECT_NE(counts[0], counts[2]);  // and so do the mirrored ones
}

TEST(TrackServiceTest, TheTrainConfigsPatchMarginReachesTheTrainerAndAnOutOfRangeOneIsRejected) {
  // The model's stored training options say which margin it was trained with: the default when
  // the field is unset, 0 when set to 0 (a set zero is not "unset").
  ScratchDir dir;
  const LabelledSequence& seq = QuickSequences()[1];
  ASSERT_TRUE(SaveSequence(seq, dir.Sub("data/" + seq.name)).ok());
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.data_root = dir.Sub("data");
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  v1::TrainConfig config;
  config.set_model_name("m");
  config.add_data_root_sequences(seq.name);
  ASSERT_TRUE((*c)->Train(config, {}).ok());
  config.set_patch_margin_fraction(0);
  ASSERT_TRUE((*c)->Train(config, {}).ok());
  auto first = (*c)->GetModel("m", 1), second = (*c)->GetModel("m", 2);
  ASSERT_TRUE(first.ok() && second.ok()) << first.status() << second.status();
  EXPECT_NE(first->training_options_text().find("\npatch_margin_fraction=0.15\n"), std::string::npos)
      << first->training_options_text();
  EXPECT_NE(second->training_options_text().find("\npatch_margin_fraction=0\n"), std::string::npos)
      << second->training_options_text();

  config.set_patch_margin_fraction(1.5);
  EXPECT_EQ((*c)->Train(config, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TrackServiceTest, CancellingTrainingPublishesNothing) {
  ScratchDir dir;
  const LabelledSequence& seq = QuickSequences()[0];
  ASSERT_TRUE(SaveSequence(seq, dir.Sub("seq")).ok());
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  v1::TrainConfig config;
  config.set_model_name("cancelled");
  auto summary = (*c)->Train(config, {dir.Sub("seq")}, [](const v1::TrainProgress&) { return false; });
  EXPECT_EQ(summary.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ((*server)->repository().Resolve("cancelled").status().code(), absl::StatusCode::kNotFound);
}

TEST(TrackServiceTest, SixteenConcurrentStreamsAreEachAnsweredCompletelyAndInOrder) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[2];
  auto local = TrackSequence(QuickModel(), seq, ServerDefaults());
  ASSERT_TRUE(local.ok());
  constexpr int kStreams = 16;
  std::vector<std::vector<v1::TrackResponse>> results(kStreams);
  std::vector<std::thread> threads;
  for (int s = 0; s < kStreams; ++s) {
    threads.emplace_back([&, s] { results[s] = TrackAll(**c, seq, "m"); });
  }
  for (std::thread& t : threads) t.join();
  for (int s = 0; s < kStreams; ++s) {
    SCOPED_TRACE(s);
    ExpectSameAsLocal(results[s], *local);
  }
}

TEST(TrackServiceTest, ANewVersionPublishedWhileStreamsRunFailsNoFrame) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  // Version 1 comes from disk, as an external publisher would put it there.
  ASSERT_TRUE(MakeDirs(dir.Sub("repo/m/.staging")).ok());
  ASSERT_TRUE(QuickModel()->Save(dir.Sub("repo/m/.staging/model.htm")).ok());
  ASSERT_EQ(std::rename(dir.Sub("repo/m/.staging").c_str(), dir.Sub("repo/m/1").c_str()), 0);
  ASSERT_TRUE(WaitFor([&] { return (*server)->repository().Resolve("m").ok(); }, kTimeout));

  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  constexpr int kStreams = 4;
  std::atomic<bool> stop{false};
  std::atomic<int> errors{0}, answered{0}, on_v2{0};
  std::vector<std::thread> threads;
  for (int s = 0; s < kStreams; ++s) {
    threads.emplace_back([&, s] {
      const LabelledSequence& seq = QuickSequences()[s % 3];
      auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "m"), [&](const v1::TrackResponse& r) {
        if (r.has_error()) ++errors;
        if (r.model_version() == 2) ++on_v2;
        ++answered;
      });
      ASSERT_TRUE(stream.ok());
      for (int i = 0; !stop; ++i) {
        v1::Frame f = FrameOf(seq, i % static_cast<int>(seq.frames.size()));
        f.set_frame_id(i);
        ASSERT_TRUE((*stream)->Send(std::move(f)).ok());
      }
      EXPECT_TRUE((*stream)->Close().ok());
    });
  }
  ASSERT_TRUE(WaitFor([&] { return answered > 200; }, kTimeout));
  // Publish version 2 through the repository (temp dir, fsync, rename); the poll and the streams
  // pick it up without a single failed frame.
  auto v2 = (*server)->repository().Publish("m", QuickModel());
  ASSERT_TRUE(v2.ok());
  EXPECT_EQ(*v2, 2);
  ASSERT_TRUE(WaitFor([&] { return on_v2 > 100; }, kTimeout));
  // A broken version 3 fails to load and leaves version 2 serving.
  ASSERT_TRUE(MakeDirs(dir.Sub("repo/m/.broken")).ok());
  ASSERT_TRUE(WriteFileAtomically(dir.Sub("repo/m/.broken/model.htm"), "not a model").ok());
  ASSERT_EQ(std::rename(dir.Sub("repo/m/.broken").c_str(), dir.Sub("repo/m/3").c_str()), 0);
  ASSERT_TRUE(WaitFor(
      [&] {
        auto st = (*server)->repository().GetStatus("m");
        return st.ok() && !st->versions.empty() && st->versions.back().version == 3 &&
               st->versions.back().state == server::ModelState::kFailed;
      },
      kTimeout));
  const int before = on_v2;
  ASSERT_TRUE(WaitFor([&] { return on_v2 > before + 50; }, kTimeout));
  stop = true;
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(errors, 0);
  auto served = (*server)->repository().Resolve("m");
  ASSERT_TRUE(served.ok());
  EXPECT_EQ(served->version, 2);
  const std::string metrics = (*server)->metrics().Serialize();
  EXPECT_NE(metrics.find("headtrack_model_loads_total{outcome=\"failed\"} 1"), std::string::npos) << metrics;
}

TEST(TrackServiceTest, BadConfigurationsAndBadFramesGetInBandErrorsAndTheStreamGoesOn) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];

  v1::StreamConfig bad = ConfigFor(seq, "m");
  bad.set_width_px(0);
  auto stream = (*c)->OpenTrackStream(bad);
  ASSERT_TRUE(stream.ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 0)).ok());
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument)) << r->error().message();

  // A valid configuration mid-stream repairs it.
  ASSERT_TRUE((*stream)->Reconfigure(ConfigFor(seq, "m")).ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 1)).ok());
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->has_error()) << r->error().message();
  EXPECT_EQ(r->frame_id(), 1);

  // A truncated frame fails alone.
  v1::Frame truncated = FrameOf(seq, 2);
  truncated.mutable_depth()->resize(100);
  ASSERT_TRUE((*stream)->Send(truncated).ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 3)).ok());
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frame_id(), 2);
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frame_id(), 3);
  EXPECT_FALSE(r->has_error());

  // PNG bytes that are not a PNG fail alone too.
  v1::StreamConfig png = ConfigFor(seq, "m");
  png.set_encoding(v1::DEPTH_ENCODING_PNG16);
  ASSERT_TRUE((*stream)->Reconfigure(png).ok());
  v1::Frame garbage;
  garbage.set_frame_id(4);
  garbage.set_depth("\x89PNG garbage");
  ASSERT_TRUE((*stream)->Send(garbage).ok());
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_TRUE((*stream)->Close().ok());
}

TEST(TrackServiceTest, AnUnknownModelIsNotFoundInBandAndForUnaryCalls) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "nope"));
  ASSERT_TRUE(stream.ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 0)).ok());
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kNotFound));
  EXPECT_TRUE((*stream)->Close().ok());

  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "nope");
  *request.mutable_frame() = FrameOf(seq, 0);
  EXPECT_EQ((*c)->TrackFrame(request).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ((*c)->GetModel("nope").status().code(), absl::StatusCode::kNotFound);
  request.mutable_config()->set_model_name("m");
  request.mutable_config()->set_model_version(7);
  EXPECT_EQ((*c)->TrackFrame(request).status().code(), absl::StatusCode::kNotFound);
  request.mutable_config()->set_model_version(1);
  auto ok = (*c)->TrackFrame(request);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->model_version(), 1);
}

TEST(TrackServiceTest, UnloadingTheVersionAStreamIsPinnedToFreesItAtTheStreamsNextFrame) {
  ScratchDir dir;
  // From disk, so that the repository and the stream hold the only references to version 1.
  ASSERT_TRUE(MakeDirs(dir.Sub("repo/m/1")).ok());
  ASSERT_TRUE(QuickModel()->Save(dir.Sub("repo/m/1/model.htm")).ok());
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok()) << server.status();
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  auto version_1_state = [&]() -> std::string {
    auto list = (*c)->ListModels();
    if (!list.ok()) return list.status().ToString();
    for (const v1::ModelStatus& m : list->models()) {
      for (const auto& v : m.versions()) {
        if (m.name() == "m" && v.version() == 1) return v1::ModelState_Name(v.state());
      }
    }
    return "none";
  };
  const LabelledSequence& seq = QuickSequences()[0];
  v1::StreamConfig config = ConfigFor(seq, "m");
  config.set_model_version(1);
  auto stream = (*c)->OpenTrackStream(config);
  ASSERT_TRUE(stream.ok());
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 0)).ok());
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_FALSE(r->has_error()) << r->error().message();
  EXPECT_EQ(r->model_version(), 1);

  ASSERT_TRUE((*c)->UnloadModel("m", 1).ok());
  // The stream's tracker still holds the model between frames.
  EXPECT_EQ(version_1_state(), "MODEL_STATE_UNLOADING");
  ASSERT_TRUE((*stream)->Send(FrameOf(seq, 1)).ok());
  r = (*stream)->Receive();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kNotFound));
  // The frame that found its version gone let go of it: nothing holds version 1 any more.
  EXPECT_EQ(version_1_state(), "none");
  EXPECT_TRUE((*stream)->Close().ok());
}

TEST(TrackServiceTest, AStatelessFrameWithThePreviousWindowMatchesTheStreamsAnswer) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  const std::vector<v1::TrackResponse> streamed = TrackAll(**c, seq, "m", 2);
  ASSERT_EQ(streamed.size(), 2u);
  ASSERT_EQ(streamed[0].status(), v1::TRACK_STATUS_TRACKING);
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 1);
  *request.mutable_previous_window() = streamed[0].window();
  auto r = (*c)->TrackFrame(request);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status(), streamed[1].status());
  EXPECT_NEAR(r->window().x0_px(), streamed[1].window().x0_px(), 1e-9);
  EXPECT_NEAR(r->window().y1_px(), streamed[1].window().y1_px(), 1e-9);
}

TEST(TrackServiceTest, AMessageAboveTheSizeLimitIsResourceExhausted) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.max_message_bytes = 64 * 1024;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 0);
  request.mutable_frame()->set_amplitude(std::string(100 * 1024, 'x'));
  EXPECT_EQ((*c)->TrackFrame(request).status().code(), absl::StatusCode::kResourceExhausted);
  // On a stream it ends the stream with the same code, since the message never arrives.
  client::ClientOptions no_retry;
  no_retry.reconnect.enabled = false;
  auto strict = client::Client::Create((*server)->grpc_address(), no_retry);
  ASSERT_TRUE(strict.ok());
  auto stream = (*strict)->OpenTrackStream(ConfigFor(seq, "m"));
  ASSERT_TRUE(stream.ok());
  ASSERT_TRUE((*stream)->Send(request.frame()).ok());
  auto r = (*stream)->Receive();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->error().code(), static_cast<int>(absl::StatusCode::kResourceExhausted));
  EXPECT_EQ((*stream)->Close().code(), absl::StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace headtrack::testing
