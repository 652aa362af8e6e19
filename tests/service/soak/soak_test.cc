// The soak: headtrackd (a child process, on a repository on disk) serves many paced Track
// streams for HEADTRACK_SOAK_SECONDS (default 120 under CI=true, else 30) while they disconnect at
// random (closing cleanly, cancelling after their answers, cancelling with a frame in flight, or
// dropping their whole connection), new model versions are published and hot-reloaded, LoadModel
// is called, and a training run publishes a version. Afterwards: no error beyond the injected
// ones, the server's frame count balances the clients', no stream is left open, and the server's
// resident memory is stable (start and end figures are printed).
//
// The memory baseline is taken once the server holds everything it keeps for good: the training
// run is done and the repository has published enough versions to fill the server's limit of
// three. Taken earlier, the baseline would miss two resident models and the trainer's buffers,
// and the check would measure the schedule rather than a leak.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

int SoakSeconds() {
  if (const char* s = std::getenv("HEADTRACK_SOAK_SECONDS")) return std::max(5, std::atoi(s));
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true" ? 120 : 30;
}

struct Counts {
  std::atomic<int64_t> sessions{0}, sent{0}, answered{0}, in_doubt{0}, errors{0};
  std::atomic<int64_t> clean{0}, cancelled_idle{0}, cancelled_in_flight{0}, dropped_connection{0};
  absl::Mutex mu;
  std::vector<std::string> error_messages ABSL_GUARDED_BY(mu);
  void Error(const std::string& m) {
    errors++;
    absl::MutexLock lock(&mu);
    if (error_messages.size() < 10) error_messages.push_back(m);
  }
};

// One client thread: sessions of 10..150 frames at 30 fps, each ended by a random disconnect.
void RunClient(int id, const std::string& address, const absl::Notification& stop, Counts* counts) {
  std::mt19937 rng(1000 + id);
  const LabelledSequence& seq = QuickSequences()[id % QuickSequences().size()];
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  int64_t frame_id = 0;
  while (!stop.HasBeenNotified()) {
    auto stub = v1::HeadTracker::NewStub(channel);
    grpc::ClientContext context;
    auto rw = stub->Track(&context);
    v1::TrackRequest config;
    *config.mutable_config() = ConfigFor(seq, "m");
    if (!rw->Write(config)) {
      counts->Error(absl::StrCat("client ", id, ": cannot open a stream: ", rw->Finish().error_message()));
      return;
    }
    counts->sessions++;
    const int frames = std::uniform_int_distribution<int>(10, 150)(rng);
    const int ending = std::uniform_int_distribution<int>(0, 3)(rng);
    absl::Time next = absl::Now();
    bool ok = true;
    for (int i = 0; i < frames && ok && !stop.HasBeenNotified(); ++i) {
      v1::TrackRequest request;
      *request.mutable_frame() = FrameOf(seq, static_cast<int>(frame_id % seq.frames.size()));
      request.mutable_frame()->set_frame_id(++frame_id);
      if (!rw->Write(request)) {
        counts->Error(absl::StrCat("client ", id, ": write failed"));
        ok = false;
        break;
      }
      counts->sent++;
      v1::TrackResponse response;
      if (!rw->Read(&response)) {
        counts->in_doubt++;
        counts->Error(absl::StrCat("client ", id, ": stream ended early: ", rw->Finish().error_message()));
        ok = false;
        break;
      }
      counts->answered++;
      if (response.frame_id() != frame_id) counts->Error(absl::StrCat("client ", id, ": answer out of order"));
      if (response.has_error()) counts->Error(absl::StrCat("client ", id, ": frame error ", response.error().message()));
      // Paced at 30 fps; the wait ends early when the soak stops.
      next += absl::Milliseconds(33);
      stop.WaitForNotificationWithDeadline(next);
    }
    if (!ok) continue;
    switch (ending) {
      case 0: {  // clean close
        rw->WritesDone();
        v1::TrackResponse extra;
        if (rw->Read(&extra)) counts->Error("an answer after the last frame");
        const grpc::Status s = rw->Finish();
        if (!s.ok()) counts->Error(absl::StrCat("client ", id, ": clean close ended with ", s.error_message()));
        counts->clean++;
        break;
      }
      case 1:  // vanish after every answer came
        context.TryCancel();
        rw->Finish().IgnoreError();
        counts->cancelled_idle++;
        break;
      case 2: {  // vanish with a frame in flight
        v1::TrackRequest request;
        *request.mutable_frame() = FrameOf(seq, 0);
        request.mutable_frame()->set_frame_id(++frame_id);
        if (rw->Write(request)) {
          counts->sent++;
          counts->in_doubt++;
        }
        context.TryCancel();
        rw->Finish().IgnoreError();
        counts->cancelled_in_flight++;
        break;
      }
      default:  // drop the whole connection
        context.TryCancel();
        rw->Finish().IgnoreError();
        channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
        counts->dropped_connection++;
        break;
    }
  }
}

TEST(SoakTest, ManyStreamsWithDisconnectsReloadsAndTrainingStayErrorFreeBalancedAndFlatInMemory) {
  const int seconds = SoakSeconds();
  constexpr int kClients = 16;
  ScratchDir dir;
  const std::string repo = dir.Sub("repo"), data = dir.Sub("data");
  {
    auto repository = server::ModelRepository::Create({repo, 0}, nullptr);
    ASSERT_TRUE(repository.ok());
    ASSERT_TRUE((*repository)->Publish("m", QuickModel()).ok());
  }
  for (const LabelledSequence& s : QuickSequences()) ASSERT_TRUE(SaveSequence(s, JoinPath(data, s.name)).ok());
  auto d = StartHeadtrackd({"--model-repository", repo, "--data-root", data, "--poll-interval-ms", "200",
                            "--max-versions", "3"});
  ASSERT_TRUE(d.ok()) << d.status();
  const pid_t pid = d->process->pid();
  auto admin = client::Client::Create(d->grpc_address);
  ASSERT_TRUE(admin.ok());

  Counts counts;
  absl::Notification stop;
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i) clients.emplace_back(RunClient, i, d->grpc_address, std::cref(stop), &counts);

  // The operator's side: publish a version into the repository 12 times over the run (every 10 s
  // of the full two minutes; the server hot-reloads each and unloads the oldest beyond 3), call
  // LoadModel after each, and train a tenth of the way in.
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::seconds(seconds);
  const auto publish_every = std::chrono::milliseconds(seconds * 1000 / 12);
  int64_t rss_start_kb = -1, rss_peak_kb = 0, published = 0, loads = 0;
  bool trained = false;
  auto model_bytes = ReadFileToString(JoinPath(repo, "m/1/model.htm"));
  ASSERT_TRUE(model_bytes.ok());
  int64_t next_version = 2;
  auto next_publish = start + publish_every;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto now = std::chrono::steady_clock::now();
    // Steady state: the trained version and two published ones fill the limit of three.
    if (rss_start_kb < 0 && trained && published >= 2 && now - start >= std::chrono::seconds(seconds) / 5) {
      rss_start_kb = ProcStatusKb(pid, "VmRSS");
    }
    rss_peak_kb = std::max(rss_peak_kb, ProcStatusKb(pid, "VmRSS"));
    if (!trained && now - start >= std::chrono::seconds(seconds) / 10) {
      v1::TrainConfig config;
      config.set_model_name("m");
      for (const LabelledSequence& s : QuickSequences()) config.add_data_root_sequences(s.name);
      auto summary = (*admin)->Train(config, {});
      if (summary.ok()) {
        next_version = summary->model_version() + 1;
      } else {
        counts.Error(absl::StrCat("training failed: ", summary.status().ToString()));
      }
      trained = true;
    }
    if (now >= next_publish) {
      // An external publisher: write aside, then rename into place.
      const std::string tmp = JoinPath(repo, absl::StrCat("m/.tmp-soak-", next_version));
      ASSERT_TRUE(MakeDirs(tmp).ok());
      ASSERT_TRUE(WriteFileAtomically(JoinPath(tmp, "model.htm"), *model_bytes).ok());
      ASSERT_EQ(std::rename(tmp.c_str(), JoinPath(repo, absl::StrCat("m/", next_version)).c_str()), 0);
      ++next_version;
      ++published;
      auto loaded = (*admin)->LoadModel("m");
      if (loaded.ok()) {
        ++loads;
      } else {
        counts.Error(absl::StrCat("LoadModel failed: ", loaded.status().ToString()));
      }
      next_publish += publish_every;
    }
    // The operator's schedule ticks twice a second (the soak's own clock, not a synchronization).
    stop.WaitForNotificationWithTimeout(absl::Milliseconds(500));
  }
  stop.Notify();
  for (std::thread& t : clients) t.join();

  // Every stream is freed, and the counts settle.
  double open_streams = -1;
  ASSERT_TRUE(WaitFor(
      [&] {
        open_streams = ScrapeMetricSum(d->metrics_address, "headtrack_active_streams").value_or(-1);
        return open_streams == 0;
      },
      std::chrono::seconds(30)))
      << "headtrack_active_streams still " << open_streams << " (-1: no scrape) 30 s after every client ended; "
      << counts.sessions.load() << " sessions";
  auto scraped = ScrapeMetricSum(d->metrics_address, "headtrack_frames_total");
  ASSERT_TRUE(scraped.ok()) << scraped.status();
  const double served = *scraped;
  const int64_t rss_end_kb = ProcStatusKb(pid, "VmRSS");
  auto status = (*admin)->GetModel("m");
  ASSERT_TRUE(status.ok());

  std::printf(
      "soak %d s, %d clients: %lld sessions (%lld clean, %lld cancelled idle, %lld cancelled with a frame in "
      "flight, %lld dropped connections); frames sent %lld, answered %lld, in doubt %lld, counted by the server "
      "%.0f; %lld versions published, %lld LoadModel calls, training %s, serving version %lld; errors %lld; server "
      "RSS after warm-up %lld kB, peak %lld kB, end %lld kB\n",
      seconds, kClients, static_cast<long long>(counts.sessions.load()), static_cast<long long>(counts.clean.load()),
      static_cast<long long>(counts.cancelled_idle.load()), static_cast<long long>(counts.cancelled_in_flight.load()),
      static_cast<long long>(counts.dropped_connection.load()), static_cast<long long>(counts.sent.load()),
      static_cast<long long>(counts.answered.load()), static_cast<long long>(counts.in_doubt.load()), served,
      static_cast<long long>(published), static_cast<long long>(loads), trained ? "done" : "not run",
      static_cast<long long>(status->version()), static_cast<long long>(counts.errors.load()),
      static_cast<long long>(rss_start_kb), static_cast<long long>(rss_peak_kb), static_cast<long long>(rss_end_kb));
  {
    absl::MutexLock lock(&counts.mu);
    for (const std::string& m : counts.error_messages) ADD_FAILURE() << m;
  }
  EXPECT_EQ(counts.errors.load(), 0);
  EXPECT_TRUE(trained);
  EXPECT_GE(published, 8);  // 11 are due; the half-second tick can let a short run fall behind
  EXPECT_GT(counts.cancelled_in_flight.load() + counts.dropped_connection.load() + counts.cancelled_idle.load(), 0);
  // Balance: the server answered every frame a client saw answered, and at most the in-doubt ones more.
  EXPECT_GE(served, static_cast<double>(counts.answered.load()));
  EXPECT_LE(served, static_cast<double>(counts.answered.load() + counts.in_doubt.load()));
  // Memory: flat after warm-up (well under one leaked stream buffer per session).
  ASSERT_GT(rss_start_kb, 0) << "the server never reached its steady state (training done, two versions published)";
  EXPECT_LT(rss_end_kb, rss_start_kb + 32 * 1024) << "server RSS grew from " << rss_start_kb << " to " << rss_end_kb
                                                   << " kB";
}

}  // namespace
}  // namespace headtrack::testing
