// Faults: the server killed with SIGKILL during training and at publish, the leftovers a crashed
// publisher can leave, corrupt model files, clients that vanish or stop reading, the stream limit
// and client deadlines. The kill tests run headtrackd as a child process on a repository on disk.
#include <grpcpp/grpcpp.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/metrics.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

constexpr auto kTimeout = std::chrono::seconds(60);

std::string CodeName(int code) { return absl::StatusCodeToString(static_cast<absl::StatusCode>(code)); }

// A TCP socket on 127.0.0.1, port 0, that listens and is never served: the kernel completes
// connections to it, and no byte ever comes back.
class SilentListener {
 public:
  SilentListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return;
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof(addr);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len) != 0 || ::listen(fd_, 16) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    port_ = ntohs(addr.sin_port);
  }
  ~SilentListener() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  std::string address() const { return absl::StrCat("127.0.0.1:", port_); }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// A repository holding model "m" version 1, and a data root with the quick sequences.
struct Disk {
  ScratchDir dir;
  std::string repo = dir.Sub("repo");
  std::string data = dir.Sub("data");

  Disk() {
    auto repository = server::ModelRepository::Create({repo, 0}, nullptr);
    EXPECT_TRUE(repository.ok());
    EXPECT_EQ(*(*repository)->Publish("m", QuickModel()), 1);
    // Three copies of each quick movie, so that training takes long enough to be killed midway.
    for (int copy = 0; copy < 3; ++copy) {
      for (const LabelledSequence& s : QuickSequences()) {
        EXPECT_TRUE(SaveSequence(s, JoinPath(data, absl::StrCat(s.name, "-", copy))).ok());
      }
    }
  }
  std::vector<std::string> Flags() const {
    return {"--model-repository", repo, "--data-root", data, "--poll-interval-ms", "50"};
  }
  // The entries of the model's directory.
  std::vector<std::string> Entries() const {
    auto entries = ListDirectory(JoinPath(repo, "m"));
    EXPECT_TRUE(entries.ok()) << entries.status();
    return entries.value_or(std::vector<std::string>{});
  }
};

v1::TrainConfig TrainAll(const std::string& model) {
  v1::TrainConfig config;
  config.set_model_name(model);
  for (int copy = 0; copy < 3; ++copy) {
    for (const LabelledSequence& s : QuickSequences()) config.add_data_root_sequences(absl::StrCat(s.name, "-", copy));
  }
  return config;
}

// Opens a Track stream on model "m", sends one frame of `seq` and closes it: true when the frame
// was tracked (the server had a slot for the stream).
bool AFreshStreamIsServed(client::Client& c, const LabelledSequence& seq) {
  auto s = c.OpenTrackStream(ConfigFor(seq, "m"));
  if (!s.ok() || !(*s)->Send(FrameOf(seq, 1)).ok()) return false;
  auto r = (*s)->Receive();
  const bool served = r.ok() && !r->has_error();
  (*s)->Close().IgnoreError();
  return served;
}

// The trainer's own stages (after the server's "receive" and "load", before "publish").
bool IsTrainerStage(const std::string& stage) {
  return stage != "receive" && stage != "load" && stage != "publish";
}

// After a crash: a fresh headtrackd on the same repository serves version 1 and nothing half-made.
void ExpectRestartServesOnlyWholeVersions(const Disk& disk, int64_t want_latest) {
  auto d = StartHeadtrackd(disk.Flags());
  ASSERT_TRUE(d.ok()) << d.status();
  auto c = client::Client::Create(d->grpc_address);
  ASSERT_TRUE(c.ok());
  auto status = (*c)->GetModel("m");
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(status->version(), want_latest);
  auto list = (*c)->ListModels();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->models_size(), 1);
  for (const v1::ModelVersionStatus& v : list->models(0).versions()) {
    EXPECT_EQ(v.state(), v1::MODEL_STATE_AVAILABLE) << "version " << v.version() << ": " << v.error();
  }
  // And it tracks.
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 10);
  auto r = (*c)->TrackFrame(request);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->model_version(), want_latest);
}

TEST(FaultsTest, KillNineDuringTrainingLeavesTheOldVersionServingAndNoVersionHalfMade) {
  Disk disk;
  {
    auto d = StartHeadtrackd(disk.Flags());
    ASSERT_TRUE(d.ok()) << d.status();
    auto c = client::Client::Create(d->grpc_address);
    ASSERT_TRUE(c.ok());
    bool killed = false;
    auto result = (*c)->Train(TrainAll("m"), {}, [&](const v1::TrainProgress& p) {
      if (!killed && IsTrainerStage(p.stage())) {
        d->process->Signal(SIGKILL);
        killed = true;
      }
      return true;
    });
    ASSERT_TRUE(killed);
    EXPECT_FALSE(result.ok());
    auto code = d->process->Wait(std::chrono::seconds(10));
    ASSERT_TRUE(code.ok());
    EXPECT_EQ(*code, 128 + SIGKILL);
  }
  EXPECT_EQ(disk.Entries(), std::vector<std::string>{"1"});
  ExpectRestartServesOnlyWholeVersions(disk, 1);
}

// The kill lands around the publish (when its progress message arrives, or right after the call
// returned if that message was coalesced away): before, during or after the rename.
TEST(FaultsTest, KillNineAroundPublishLeavesEitherTheWholeNewVersionOrNone) {
  Disk disk;
  int64_t latest = 1;
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE(absl::StrCat("round ", round));
    auto d = StartHeadtrackd(disk.Flags());
    ASSERT_TRUE(d.ok()) << d.status();
    auto c = client::Client::Create(d->grpc_address);
    ASSERT_TRUE(c.ok());
    bool killed = false;
    (*c)->Train(TrainAll("m"), {}, [&](const v1::TrainProgress& p) {
      if (!killed && p.stage() == "publish") {
        d->process->Signal(SIGKILL);
        killed = true;
      }
      return true;
    }).IgnoreError();
    if (!killed) d->process->Signal(SIGKILL);
    ASSERT_TRUE(d->process->Wait(std::chrono::seconds(10)).ok());
    // Whatever the kill interrupted, every numbered directory is a whole, loadable version.
    int64_t highest = 0;
    for (const std::string& e : disk.Entries()) {
      if (absl::StartsWith(e, ".tmp-")) continue;  // a publisher's scratch: never a version
      int64_t v = 0;
      ASSERT_TRUE(absl::SimpleAtoi(e, &v)) << e;
      highest = std::max(highest, v);
      EXPECT_TRUE(Model::Load(JoinPath(JoinPath(JoinPath(disk.repo, "m"), e), "model.htm")).ok()) << e;
    }
    EXPECT_GE(highest, latest);
    latest = highest;
    ExpectRestartServesOnlyWholeVersions(disk, latest);
    std::printf("round %d: latest version after the kill %lld, entries", round, static_cast<long long>(latest));
    for (const std::string& e : disk.Entries()) std::printf(" %s", e.c_str());
    std::printf("\n");
  }
}

TEST(FaultsTest, LeftoversOfACrashedPublisherAreNeverServedAndStaleOnesAreSwept) {
  ScratchDir dir;
  const std::string model_dir = dir.Sub("repo/m");
  {
    auto repository = server::ModelRepository::Create({dir.Sub("repo"), 0}, nullptr);
    ASSERT_TRUE(repository.ok());
    ASSERT_EQ(*(*repository)->Publish("m", QuickModel()), 1);
  }
  // What a publisher killed at each step leaves: an empty scratch directory, a half-written
  // model, a whole model not yet renamed; and a foreign non-version directory.
  auto bytes = ReadFileToString(JoinPath(model_dir, "1/model.htm"));
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(MakeDirs(JoinPath(model_dir, ".tmp-2-4242")).ok());
  ASSERT_TRUE(MakeDirs(JoinPath(model_dir, ".tmp-3-4242")).ok());
  ASSERT_TRUE(WriteFileAtomically(JoinPath(model_dir, ".tmp-3-4242/model.htm"), bytes->substr(0, bytes->size() / 3)).ok());
  ASSERT_TRUE(MakeDirs(JoinPath(model_dir, ".tmp-4-4242")).ok());
  ASSERT_TRUE(WriteFileAtomically(JoinPath(model_dir, ".tmp-4-4242/model.htm"), *bytes).ok());
  ASSERT_TRUE(MakeDirs(JoinPath(model_dir, "5.partial")).ok());
  // The first two are a day old: their publisher is long dead.
  const auto old = std::filesystem::file_time_type::clock::now() - std::chrono::hours(24);
  std::filesystem::last_write_time(JoinPath(model_dir, ".tmp-2-4242"), old);
  std::filesystem::last_write_time(JoinPath(model_dir, ".tmp-3-4242"), old);

  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok()) << server.status();
  auto status = (*server)->repository().GetStatus("m");
  ASSERT_TRUE(status.ok());
  ASSERT_EQ(status->versions.size(), 1u);
  EXPECT_EQ(status->versions[0].version, 1);
  EXPECT_EQ(status->latest_available, 1);
  EXPECT_FALSE(PathExists(JoinPath(model_dir, ".tmp-2-4242")));
  EXPECT_FALSE(PathExists(JoinPath(model_dir, ".tmp-3-4242")));
  EXPECT_TRUE(PathExists(JoinPath(model_dir, ".tmp-4-4242")));  // young: maybe another replica's
  // The next publish takes the next free number and serves.
  auto v = (*server)->repository().Publish("m", QuickModel());
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(*v, 2);
  EXPECT_EQ((*server)->repository().Resolve("m")->version, 2);
}

TEST(FaultsTest, UploadScratchLeftByAKilledServerIsSweptAtTheNextStart) {
  namespace fs = std::filesystem;
  const fs::path base = fs::temp_directory_path();
  std::string stale = (base / "headtrackd-train-XXXXXX").string(), fresh = stale;
  ASSERT_NE(::mkdtemp(stale.data()), nullptr);
  ASSERT_NE(::mkdtemp(fresh.data()), nullptr);
  ASSERT_TRUE(WriteFileAtomically(JoinPath(stale, "labels.csv"), "frame,visible\n").ok());
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::hours(48));
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  EXPECT_FALSE(PathExists(stale));
  EXPECT_TRUE(PathExists(fresh));  // maybe a training in progress elsewhere
  std::error_code ignored;
  fs::remove_all(fresh, ignored);
}

TEST(FaultsTest, ATruncatedOrBitFlippedModelIsRejectedByItsChecksumAndTheOldVersionKeepsServing) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  ASSERT_EQ(*(*server)->repository().Publish("m", QuickModel()), 1);
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "m"));
  ASSERT_TRUE(stream.ok());

  auto bytes = ReadFileToString(dir.Sub("repo/m/1/model.htm"));
  ASSERT_TRUE(bytes.ok());
  std::string flipped = *bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  // Damaged files, each put in place whole (written aside, then renamed in), as a copy from a
  // bad disk or an interrupted download would arrive.
  auto put = [&](const std::string& version, const std::string& contents) {
    const std::string aside = dir.Sub("aside-" + version);
    ASSERT_TRUE(MakeDirs(aside).ok());
    ASSERT_TRUE(WriteFileAtomically(JoinPath(aside, "model.htm"), contents).ok());
    ASSERT_EQ(std::rename(aside.c_str(), dir.Sub("repo/m/" + version).c_str()), 0);
  };
  put("2", bytes->substr(0, bytes->size() - 100));
  put("3", flipped);

  server::ModelRepository& repo = (*server)->repository();
  ASSERT_TRUE(WaitFor(
      [&] {
        auto s = repo.GetStatus("m");
        if (!s.ok() || s->versions.size() != 3) return false;
        return s->versions[1].state == server::ModelState::kFailed && s->versions[2].state == server::ModelState::kFailed;
      },
      kTimeout));
  const server::ModelStatus s = *repo.GetStatus("m");
  std::printf("truncated: %s\nbit-flipped: %s\n", s.versions[1].error.c_str(), s.versions[2].error.c_str());
  EXPECT_FALSE(s.versions[1].error.empty());
  EXPECT_TRUE(absl::StrContains(s.versions[2].error, "checksum")) << s.versions[2].error;
  EXPECT_EQ(s.latest_available, 1);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE((*stream)->Send(FrameOf(seq, i)).ok());
    auto r = (*stream)->Receive();
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->has_error()) << r->error().message();
    EXPECT_EQ(r->model_version(), 1);
  }
  EXPECT_TRUE((*stream)->Close().ok());
}

TEST(FaultsTest, AClientKilledMidStreamIsFreedByTheServer) {
  Disk disk;
  std::vector<std::string> flags = disk.Flags();
  auto d = StartHeadtrackd(flags);
  ASSERT_TRUE(d.ok()) << d.status();
  const std::string bin = HEADTRACK_BIN_DIR;
  auto bench = Subprocess::Start({bin + "/headtrack", "bench", "--server", d->grpc_address, "--streams", "4",
                                  "--seconds", "60", "--no-echo", "--model-name", "m"});
  ASSERT_TRUE(bench.ok());
  auto active = [&] { return ScrapeMetricSum(d->metrics_address, "headtrack_active_streams"); };
  ASSERT_TRUE(WaitFor([&] { return active().value_or(0) >= 4; }, kTimeout));
  const double frames_before = ScrapeMetricSum(d->metrics_address, "headtrack_frames_total").value_or(-1);
  (*bench)->Signal(SIGKILL);
  ASSERT_TRUE((*bench)->Wait(std::chrono::seconds(10)).ok());
  EXPECT_TRUE(WaitFor([&] { return active().value_or(-1) == 0; }, kTimeout)) << active().status();
  std::printf("streams open after the client was killed: %.0f (frames served before: %.0f)\n",
              active().value_or(-1), frames_before);
  // The server goes on serving others.
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 10);
  auto c = client::Client::Create(d->grpc_address);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE((*c)->TrackFrame(request).ok());
}

TEST(FaultsTest, ClientsThatSendButNeverReadKeepServerMemoryBounded) {
  Disk disk;
  auto d = StartHeadtrackd(disk.Flags());
  ASSERT_TRUE(d.ok()) << d.status();
  const pid_t pid = d->process->pid();
  const LabelledSequence& seq = QuickSequences()[0];
  // Warm up: one stream answered completely, so allocator pools and the model are in.
  {
    auto c = client::Client::Create(d->grpc_address);
    ASSERT_TRUE(c.ok());
    auto s = (*c)->OpenTrackStream(ConfigFor(seq, "m"));
    ASSERT_TRUE(s.ok());
    for (int i = 0; i < 20; ++i) {
      ASSERT_TRUE((*s)->Send(FrameOf(seq, i % 60)).ok());
      ASSERT_TRUE((*s)->Receive().ok());
    }
    EXPECT_TRUE((*s)->Close().ok());
  }
  const int64_t rss_before_kb = ProcStatusKb(pid, "VmRSS");
  ASSERT_GT(rss_before_kb, 0);

  // Each stream offers 4,000 frames of 16 KB (64 MB) and reads nothing; flow control must stop it.
  constexpr int kStreams = 8, kFrames = 4000;
  // A plain client that stops reading: its receive window stays at HTTP/2's 64 KB (no window
  // growth), so the server's writes stall once some hundred answers wait unread.
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 65535);
  auto stub = v1::HeadTracker::NewStub(
      grpc::CreateCustomChannel(d->grpc_address, grpc::InsecureChannelCredentials(), args));
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts(kStreams);
  std::array<std::atomic<int>, kStreams> written{};
  std::vector<std::thread> writers;
  for (int s = 0; s < kStreams; ++s) {
    contexts[s] = std::make_unique<grpc::ClientContext>();
    writers.emplace_back([&, s] {
      auto rw = stub->Track(contexts[s].get());
      v1::TrackRequest config;
      *config.mutable_config() = ConfigFor(seq, "m");
      if (!rw->Write(config)) return;
      v1::TrackRequest frame;
      for (int i = 0; i < kFrames; ++i) {
        *frame.mutable_frame() = FrameOf(seq, i % 60);
        if (!rw->Write(frame)) break;  // blocks while the window is full; fails once cancelled
        written[s]++;
      }
      rw->Finish().IgnoreError();
    });
  }
  // Wait until every writer is stuck: the count has not moved for 150 polls in a row (at least
  // 300 ms, in which a moving stream would send hundreds of frames).
  auto total_written = [&] {
    int n = 0;
    for (auto& w : written) n += w.load();
    return n;
  };
  int last = -1, unchanged = 0;
  ASSERT_TRUE(WaitFor(
      [&] {
        const int now = total_written();
        unchanged = now == last ? unchanged + 1 : 0;
        last = now;
        return unchanged >= 150 && now > 0;
      },
      kTimeout));
  const int stuck_at = total_written();
  const int64_t rss_stuck_kb = ProcStatusKb(pid, "VmRSS");
  const double served = ScrapeMetricSum(d->metrics_address, "headtrack_frames_total").value_or(-1);
  std::printf("server answered %.0f frames, RSS peak %lld kB\n", served, static_cast<long long>(ProcStatusKb(pid, "VmHWM")));
  for (auto& context : contexts) context->TryCancel();
  for (auto& w : writers) w.join();
  const double per_stream_kb = static_cast<double>(rss_stuck_kb - rss_before_kb) / kStreams;
  std::printf("non-reading clients: %d streams offered %d frames each (%d MB in all); %d frames got out "
              "before flow control stopped them; server RSS %lld kB -> %lld kB (%.0f kB per stream)\n",
              kStreams, kFrames, kStreams * kFrames * 16 / 1024, stuck_at, static_cast<long long>(rss_before_kb),
              static_cast<long long>(rss_stuck_kb), per_stream_kb);
  // Every stream got going (at least its window's worth), and backpressure stopped them early.
  for (int s = 0; s < kStreams; ++s) EXPECT_GE(written[s].load(), 16) << "stream " << s;
  EXPECT_LT(stuck_at, kStreams * kFrames / 4);
  EXPECT_LT(per_stream_kb, 4096);               // far below the 16 MB each one offered
}

TEST(FaultsTest, StreamsBeyondTheConfiguredLimitAreResourceExhausted) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.max_streams = 3;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  client::ClientOptions no_retry;
  no_retry.reconnect.enabled = false;
  auto c = client::Client::Create((*server)->grpc_address(), no_retry);
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  std::vector<std::unique_ptr<client::TrackStream>> open;
  for (int i = 0; i < 3; ++i) {
    auto s = (*c)->OpenTrackStream(ConfigFor(seq, "m"));
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE((*s)->Send(FrameOf(seq, i)).ok());
    ASSERT_TRUE((*s)->Receive().ok());  // answered: the stream holds its slot
    open.push_back(*std::move(s));
  }
  auto fourth = (*c)->OpenTrackStream(ConfigFor(seq, "m"));
  ASSERT_TRUE(fourth.ok());
  // The server refuses the stream as soon as it opens, so the refusal reaches the client either
  // before the frame is sent (Send() then returns the stream's status) or after (the client library
  // answers the frame it could not deliver with that status, as an in-band error). Which one comes
  // first is a matter of timing; both must carry RESOURCE_EXHAUSTED.
  const absl::Status sent = (*fourth)->Send(FrameOf(seq, 0));
  int refused_code;
  std::string refused_message;
  if (sent.ok()) {
    auto refused = (*fourth)->Receive();
    ASSERT_TRUE(refused.ok()) << refused.status();
    ASSERT_TRUE(refused->has_error()) << "the 4th stream's frame was tracked";
    refused_code = refused->error().code();
    refused_message = refused->error().message();
  } else {
    refused_code = static_cast<int>(sent.code());
    refused_message = std::string(sent.message());
  }
  EXPECT_EQ(refused_code, static_cast<int>(absl::StatusCode::kResourceExhausted)) << refused_message;
  std::printf("the 4th stream over a limit of 3 (%s): %s: %s\n", sent.ok() ? "in-band" : "from Send()",
              CodeName(refused_code).c_str(), refused_message.c_str());
  // Closing one frees its slot.
  EXPECT_TRUE(open[0]->Close().ok());
  open.erase(open.begin());
  ASSERT_TRUE(WaitFor([&] { return AFreshStreamIsServed(**c, seq); }, kTimeout));
  for (auto& s : open) EXPECT_TRUE(s->Close().ok());
}

TEST(FaultsTest, AStreamWhoseClientStopsReadingIsCancelledAfterTheStallTimeoutAndFreesItsSlot) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.max_streams = 1;
  options.write_stall_timeout_s = 0.5;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  const LabelledSequence& seq = QuickSequences()[0];
  // A small fixed receive window, so that flow control stops the server's writes after a few
  // hundred responses (with growing windows the client buffers tens of thousands first).
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 65535);
  auto stub = v1::HeadTracker::NewStub(
      grpc::CreateCustomChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials(), args));
  // A client that sends frames and never reads: once flow control stops the server's writes, the
  // server's response waits, and after the stall timeout the server cancels the stream.
  grpc::ClientContext context;
  auto stream = stub->Track(&context);
  v1::TrackRequest config;
  *config.mutable_config() = ConfigFor(seq, "m");
  ASSERT_TRUE(stream->Write(config));
  int sent = 0;
  std::thread writer([&] {
    v1::TrackRequest r;
    while (true) {
      *r.mutable_frame() = FrameOf(seq, sent % static_cast<int>(seq.frames.size()));
      if (!stream->Write(r)) break;  // the server ended the stream
      ++sent;
    }
  });
  auto stalled = [&] {
    return absl::StrContains((*server)->metrics().Serialize(), "\nheadtrack_stalled_streams_total 1\n");
  };
  const bool was_stalled = WaitFor(stalled, kTimeout);
  if (!was_stalled) context.TryCancel();  // so that the writer ends either way
  writer.join();
  ASSERT_TRUE(was_stalled) << (*server)->metrics().Serialize();
  // The responses that did arrive before the cancellation (Finish() needs them read).
  int answered = 0;
  v1::TrackResponse response;
  while (stream->Read(&response)) ++answered;
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << status.error_message();
  EXPECT_LT(answered, sent);
  std::printf("a client that never read was cancelled after sending %d frames (%d answered): %s\n", sent,
              answered, status.error_message().c_str());
  // Its slot (the only one) serves a reading client now, and nothing more was counted as stalled.
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(WaitFor([&] { return AFreshStreamIsServed(**c, seq); }, kTimeout));
  EXPECT_TRUE(stalled());
}

TEST(FaultsTest, TrainStreamsBeyondTheConfiguredLimitAreResourceExhausted) {
  Disk disk;
  server::ServerOptions options = TestServerOptions(disk.repo);
  options.data_root = disk.data;
  options.max_train_streams = 2;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  auto stub =
      v1::HeadTracker::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  // Three uploads that never finish: two get a slot and wait for more files, one is turned away at
  // once. Which one is a matter of arrival order, so each is read on its own thread.
  struct Upload {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReaderWriter<v1::TrainRequest, v1::TrainResponse>> stream;
    grpc::Status status;
    std::atomic<bool> ended{false};
  };
  std::array<Upload, 3> uploads;
  std::vector<std::thread> readers;
  for (Upload& u : uploads) {
    u.stream = stub->Train(&u.context);
    v1::TrainRequest r;
    *r.mutable_config() = TrainAll("m");
    u.stream->Write(r);
    readers.emplace_back([&u] {
      v1::TrainResponse response;
      while (u.stream->Read(&response)) {
      }
      u.status = u.stream->Finish();
      u.ended = true;
    });
  }
  auto ended = [&] {
    int n = 0;
    for (const Upload& u : uploads) n += u.ended;
    return n;
  };
  ASSERT_TRUE(WaitFor([&] { return ended() >= 1; }, kTimeout));
  int refused = -1;
  for (int i = 0; i < 3; ++i) {
    if (uploads[i].ended) refused = i;
  }
  EXPECT_EQ(ended(), 1);
  EXPECT_EQ(uploads[refused].status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << uploads[refused].status.error_message();
  std::printf("the 3rd Train stream over a limit of 2: %s\n", uploads[refused].status.error_message().c_str());
  // The other two hold their slots, so a fourth is refused too, however it is sent.
  auto c = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(c.ok());
  EXPECT_EQ((*c)->Train(TrainAll("m"), {}).status().code(), absl::StatusCode::kResourceExhausted);
  // Cancelling one upload frees its slot: a training then runs to the end.
  const int holder = refused == 0 ? 1 : 0;
  uploads[holder].context.TryCancel();
  int64_t version = 0;
  ASSERT_TRUE(WaitFor(
      [&] {
        auto summary = (*c)->Train(TrainAll("m"), {});
        if (summary.ok()) version = summary->model_version();
        return summary.ok();
      },
      kTimeout));
  EXPECT_EQ(version, 2);
  for (Upload& u : uploads) u.context.TryCancel();
  for (auto& t : readers) t.join();
  EXPECT_EQ(uploads[holder].status.error_code(), grpc::StatusCode::CANCELLED);
}

TEST(FaultsTest, ClientDeadlinesAreHonouredAndAnExpiredTrainingPublishesNothing) {
  Disk disk;
  server::ServerOptions options = TestServerOptions(disk.repo);
  options.data_root = disk.data;
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok());
  // A unary call to a server that never answers: a listening socket that nobody serves, so the
  // connection never gets past its handshake. (A deadline of a microsecond against the real server
  // does not do: gRPC rounds deadlines up to whole milliseconds, and a frame is answered in less.)
  SilentListener silent;
  ASSERT_TRUE(silent.ok()) << "cannot listen on 127.0.0.1";
  client::ClientOptions hurried;
  hurried.rpc_timeout = absl::Milliseconds(100);
  auto c = client::Client::Create(silent.address(), hurried);
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 10);
  EXPECT_EQ((*c)->TrackFrame(request).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ((*c)->ListModels().status().code(), absl::StatusCode::kDeadlineExceeded);

  // A training whose deadline passes while the server loads the sequences.
  auto stub =
      v1::HeadTracker::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(20));
  auto stream = stub->Train(&context);
  v1::TrainRequest r;
  *r.mutable_config() = TrainAll("m");
  stream->Write(r);
  stream->WritesDone();
  v1::TrainResponse response;
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  // The server cancels the run; a later training still gets version 2, so none was published.
  auto ok = client::Client::Create((*server)->grpc_address());
  ASSERT_TRUE(ok.ok());
  auto summary = (*ok)->Train(TrainAll("m"), {});
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->model_version(), 2);
}

}  // namespace
}  // namespace headtrack::testing
