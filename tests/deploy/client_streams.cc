// client_streams: runs many Track streams through the headtrack client library (headtrack::client)
// against several comma-separated targets, and counts how often each frame was answered.
//
//   client_streams TARGETS [--streams N] [--frames N] [--interval-ms N] [--mark-after N]
//                          [--pause-after K]
//
// Prints "midway answered=N" once N frames are answered (--mark-after). With --pause-after, every
// stream stops before sending its frame K (its stream stays open) and "midway answered=N
// paused=S" is printed once all of them have; they go on when the process gets SIGUSR1, so that
// a test can act while every stream is certainly open and unfinished. Then one summary line:
//   streams=.. expected=.. answered_once=.. duplicates=.. missing=.. frame_errors=.. reconnects=..
// Exit 0 only when every frame was answered exactly once without an error (a frame the library
// could not deliver comes back as a local UNAVAILABLE error and counts under frame_errors).
#include <pthread.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client/client.h"
#include "deploy/probe/synthetic_scene.h"

namespace {

constexpr int kWidthPx = headtrack::probe::kSceneWidthPx;
constexpr int kHeightPx = headtrack::probe::kSceneHeightPx;
using headtrack::probe::SyntheticDepth;

headtrack::v1::StreamConfig Config() {
  headtrack::v1::StreamConfig config;
  config.set_model_name("default");
  config.set_encoding(headtrack::v1::DEPTH_ENCODING_RAW_UINT16);
  config.set_depth_unit_m(0.001);
  config.set_width_px(kWidthPx);
  config.set_height_px(kHeightPx);
  config.mutable_intrinsics()->set_fx_px(55.4);
  config.mutable_intrinsics()->set_fy_px(55.4);
  config.mutable_intrinsics()->set_cx_px(kWidthPx / 2.0);
  config.mutable_intrinsics()->set_cy_px(kHeightPx / 2.0);
  return config;
}

struct Result {
  int64_t answered_once = 0, duplicates = 0, missing = 0, frame_errors = 0, reconnects = 0;
  bool failed = false;
  std::string why;
};

// What the streams tell the marker thread, and the pause's release; every change is notified.
struct Progress {
  std::mutex mu;
  std::condition_variable changed;
  int64_t answered = 0;
  int64_t paused = 0;    // streams waiting at --pause-after, or that ended before it
  bool resumed = false;  // SIGUSR1 has come
  bool done = false;     // every stream has ended
};
Progress g_progress;

void Update(const std::function<void(Progress&)>& change) {
  {
    std::lock_guard<std::mutex> lock(g_progress.mu);
    change(g_progress);
  }
  g_progress.changed.notify_all();
}

Result RunStream(headtrack::client::Client* client, int64_t frames, int64_t interval_ms, int64_t pause_after) {
  Result result;
  auto stream = client->OpenTrackStream(Config());
  if (!stream.ok()) {
    result.failed = true;
    result.why = stream.status().ToString();
    result.missing = frames;
    Update([](Progress& p) { ++p.paused; });
    return result;
  }
  std::vector<int> answers(frames, 0);
  std::thread sender([&] {
    bool counted = false;
    for (int64_t id = 0; id < frames; ++id) {
      if (id == pause_after) {
        Update([](Progress& p) { ++p.paused; });
        counted = true;
        std::unique_lock<std::mutex> lock(g_progress.mu);
        g_progress.changed.wait(lock, [] { return g_progress.resumed; });
      }
      headtrack::v1::Frame frame;
      frame.set_frame_id(id);
      frame.set_capture_time_us(id * 33333);
      frame.set_depth(SyntheticDepth(id));
      if (absl::Status s = (*stream)->Send(std::move(frame)); !s.ok()) {
        result.why = "send: " + s.ToString();
        break;
      }
      if (interval_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
    }
    if (pause_after >= 0 && !counted) Update([](Progress& p) { ++p.paused; });  // ended (or failed) before the pause
    if (absl::Status s = (*stream)->Close(); !s.ok() && result.why.empty()) result.why = "close: " + s.ToString();
  });
  while (true) {
    absl::StatusOr<headtrack::v1::TrackResponse> response = (*stream)->Receive();
    if (!response.ok()) break;  // OutOfRange after the last response
    const int64_t id = response->frame_id();
    if (id < 0 || id >= frames) {
      ++result.duplicates;
      continue;
    }
    if (++answers[id] > 1) ++result.duplicates;
    if (response->has_error()) ++result.frame_errors;
    Update([](Progress& p) { ++p.answered; });
  }
  sender.join();
  result.reconnects = (*stream)->reconnects();
  for (int n : answers) {
    if (n == 1) ++result.answered_once;
    if (n == 0) ++result.missing;
  }
  result.failed = !result.why.empty();
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: client_streams TARGETS [--streams N] [--frames N] [--interval-ms N] [--mark-after N] "
                 "[--pause-after K]\n");
    return 2;
  }
  std::map<std::string, int64_t> flags = {
      {"streams", 30}, {"frames", 40}, {"interval-ms", 0}, {"mark-after", -1}, {"pause-after", -1}};
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string name = std::string(argv[i]).substr(2);
    if (flags.count(name) == 0) {
      std::fprintf(stderr, "client_streams: unknown flag %s\n", argv[i]);
      return 2;
    }
    flags[name] = std::strtoll(argv[i + 1], nullptr, 10);
  }
  const int64_t streams = flags["streams"], frames = flags["frames"], pause_after = flags["pause-after"];
  // SIGUSR1 is blocked in every thread (the client library's included, so this comes before it
  // starts any) and taken by one that waits for it and then releases the paused streams.
  sigset_t resume_signal;
  sigemptyset(&resume_signal);
  sigaddset(&resume_signal, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &resume_signal, nullptr);
  std::thread([resume_signal] {
    int signal = 0;
    if (sigwait(&resume_signal, &signal) == 0) Update([](Progress& p) { p.resumed = true; });
  }).detach();

  headtrack::client::ClientOptions options;
  options.max_frames_in_flight = 4;
  // With several targets the library picks the next one in turn when it re-opens a stream and
  // waits up to connect_timeout for it; after a drain that target may be the stopped replica.
  options.connect_timeout = absl::Seconds(2);
  auto client = headtrack::client::Client::Create(argv[1], options);
  if (!client.ok()) {
    std::fprintf(stderr, "client_streams: %s\n", client.status().ToString().c_str());
    return 1;
  }

  std::vector<Result> results(streams);
  std::vector<std::thread> threads;
  for (int64_t i = 0; i < streams; ++i) {
    threads.emplace_back([&, i] { results[i] = RunStream(client->get(), frames, flags["interval-ms"], pause_after); });
  }
  const int64_t mark_after = flags["mark-after"];
  std::thread marker([&] {
    if (mark_after < 0 && pause_after < 0) return;
    std::unique_lock<std::mutex> lock(g_progress.mu);
    const auto midway = [&] {
      return pause_after >= 0 ? g_progress.paused == streams : g_progress.answered >= mark_after;
    };
    g_progress.changed.wait(lock, [&] { return g_progress.done || midway(); });
    if (!midway()) return;
    if (pause_after >= 0) {
      std::printf("midway answered=%lld paused=%lld\n", static_cast<long long>(g_progress.answered),
                  static_cast<long long>(streams));
    } else {
      std::printf("midway answered=%lld\n", static_cast<long long>(g_progress.answered));
    }
    std::fflush(stdout);
  });
  for (std::thread& t : threads) t.join();
  Update([](Progress& p) { p.done = true; });
  marker.join();

  Result total;
  int64_t failed = 0, reconnected = 0;
  for (const Result& r : results) {
    total.answered_once += r.answered_once;
    total.duplicates += r.duplicates;
    total.missing += r.missing;
    total.frame_errors += r.frame_errors;
    total.reconnects += r.reconnects;
    if (r.reconnects > 0) ++reconnected;
    if (r.failed) {
      ++failed;
      std::fprintf(stderr, "stream failed: %s\n", r.why.c_str());
    }
  }
  const int64_t expected = streams * frames;
  std::printf(
      "streams=%lld frames_per_stream=%lld expected=%lld answered_once=%lld duplicates=%lld missing=%lld "
      "frame_errors=%lld reconnects=%lld streams_reconnected=%lld failed_streams=%lld\n",
      static_cast<long long>(streams), static_cast<long long>(frames), static_cast<long long>(expected),
      static_cast<long long>(total.answered_once), static_cast<long long>(total.duplicates),
      static_cast<long long>(total.missing), static_cast<long long>(total.frame_errors),
      static_cast<long long>(total.reconnects), static_cast<long long>(reconnected), static_cast<long long>(failed));
  const bool exact = total.answered_once == expected && total.duplicates == 0 && total.missing == 0 &&
                     total.frame_errors == 0 && failed == 0;
  return exact ? 0 : 1;
}
