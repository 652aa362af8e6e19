// headtrack bench: a load generator through the client library. N concurrent Track streams at a
// given frame rate each (or unpaced), against the same server's Echo RPC with the same payload
// and the same client pattern, so the report can give the service/echo throughput ratio.
#ifdef HEADTRACK_HAVE_CLIENT
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"
#include "client/client.h"
#include "core/file_util.h"
#include "core/sim/simulator.h"
#include "core/sim/presets.h"
#include "proto/headtrack.grpc.pb.h"
#include "tools/cli_util.h"
#include "tools/cmd_remote.h"
#include "tools/command.h"
#include "tools/flags.h"

namespace headtrack::tools {
namespace {

namespace v1 = ::headtrack::v1;
using Clock = std::chrono::steady_clock;

constexpr char kUsage[] = R"(usage: headtrack bench --server HOST:PORT [flags]

Streams simulated depth frames to headtrackd through the client library and reports frames/s and
client-side latency (send to receive) p50/p99/p99.9; then runs the same pattern against the
server's Echo RPC with the same payload size, and prints the service/echo throughput ratio.

flags:
  --server HOST:PORT   target (several comma-separated targets are round-robined)
  --streams N          concurrent streams (default 1)
  --fps F              frames per second per stream; 0 = unpaced, as fast as the window allows (default 0)
  --phase P            how paced streams' frames line up in time: "staggered" (default) spreads the
                       streams' first frames evenly over one frame period, as independent cameras
                       would; "aligned" sends every stream's i-th frame at the same instant, a burst
                       of N frames per period (the worst case for latency)
  --seconds S          length of each phase's measured window (default 5)
  --warmup S           seconds each phase sends before its window opens (default 1). Every stream
                       opens first; then all of them send. Frames sent during the warm-up (new
                       streams' first frames, which start tracks) are reported on a line of their
                       own, not in the window's figures
  --size WxH           frame size (default 64x64; frames are simulated at this size)
  --in-flight N        frames a stream may have unanswered (default 16)
  --server-pid PID     read the server's CPU time and RSS from /proc (same machine only)
  --no-echo            skip the echo baseline
  --model-name NAME    model to track with (default "default")
  --json FILE          also write the results as JSON)" HT_REMOTE_SECURITY_USAGE;

struct ProcStats {
  double cpu_s = 0;
  double rss_kb = 0;
};

ProcStats ReadProc(int pid) {
  ProcStats s;
  if (pid <= 0) return s;
  std::ifstream stat(absl::StrCat("/proc/", pid, "/stat"));
  std::string line;
  if (std::getline(stat, line)) {
    // Fields after the ")" that ends the command name: utime is the 12th, stime the 13th.
    std::istringstream in(line.substr(line.rfind(')') + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 1; i <= 13 && in >> field; ++i) {
      if (i == 12) utime = std::stod(field);
      if (i == 13) stime = std::stod(field);
    }
    s.cpu_s = (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  std::ifstream status(absl::StrCat("/proc/", pid, "/status"));
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kb = std::stod(line.substr(6));
  }
  return s;
}

struct PhaseResult {
  int64_t frames = 0, errors = 0;  // frames: answers to frames sent in the measured window
  double seconds = 0;              // the measured window's length
  double open_ms = 0;              // from the first stream's opening to the last one's
  std::vector<double> latency_us;  // frames sent in the measured window
  std::vector<double> warmup_us;   // frames sent during the warm-up
  std::string first_error;         // the first error's code and message, when there was one
  // The server before the streams open (for RSS), then at the measured window's start (CPU),
  // middle (RSS) and end (CPU).
  ProcStats unopened, before, during, after;
  double Fps() const { return seconds > 0 ? frames / seconds : 0; }
  double Quantile(double q) const { return QuantileOf(latency_us, q); }
  double WarmupQuantile(double q) const { return QuantileOf(warmup_us, q); }
  static double QuantileOf(const std::vector<double>& samples, double q) {
    if (samples.empty()) return 0;
    std::vector<double> v = samples;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  }
};

// When each stream's frames are due (see --phase).
struct Pacing {
  double fps = 0;         // 0: no pacing
  bool staggered = true;  // stream s of N starts s / N of a period late
  int streams = 1;
};

// Paces stream `s`: its i-th frame is due at start + (i + offset) / fps, where the offset is s / N
// when staggered and 0 when aligned.
void WaitUntilDue(Clock::time_point start, int s, int64_t i, const Pacing& pacing) {
  if (pacing.fps <= 0) return;
  const double offset = pacing.staggered ? static_cast<double>(s) / pacing.streams : 0.0;
  const auto due =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>((i + offset) / pacing.fps));
  std::this_thread::sleep_until(due);
}

Clock::duration Seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

// One phase's timeline. Every stream opens first; once the last one has (or has failed to), all
// of them start sending at `start`. Frames sent before `measure_from` warm the server up (new
// streams' first frames, caches, gRPC's flow-control windows) and are reported apart; frames sent
// in [measure_from, stop) make the phase's figures. Streams stop sending at `stop`.
class PhaseClock {
 public:
  PhaseClock(int streams, double warmup_s, double seconds)
      : streams_(streams), warmup_s_(warmup_s), seconds_(seconds), first_open_(Clock::now()) {}

  // Called by each stream once it is open or has failed to open; blocks until every stream has,
  // then returns with start(), measure_from() and stop() set.
  void ArriveAndWait() {
    absl::MutexLock lock(&mu_);
    if (++arrived_ == streams_) {
      start_ = Clock::now();
      measure_from_ = start_ + Seconds(warmup_s_);
      stop_ = measure_from_ + Seconds(seconds_);
    }
    auto all = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return arrived_ == streams_; };
    mu_.Await(absl::Condition(&all));
  }
  // Blocks until every stream has arrived.
  void WaitForStart() {
    absl::MutexLock lock(&mu_);
    auto all = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return arrived_ == streams_; };
    mu_.Await(absl::Condition(&all));
  }
  // Valid once ArriveAndWait() or WaitForStart() has returned. They lock, since response
  // callbacks read them on gRPC's threads.
  Clock::time_point start() const {
    absl::ReaderMutexLock lock(&mu_);
    return start_;
  }
  Clock::time_point measure_from() const {
    absl::ReaderMutexLock lock(&mu_);
    return measure_from_;
  }
  Clock::time_point stop() const {
    absl::ReaderMutexLock lock(&mu_);
    return stop_;
  }
  double open_ms() const { return std::chrono::duration<double, std::milli>(start() - first_open_).count(); }
  bool Measured(Clock::time_point sent) const { return sent >= measure_from() && sent < stop(); }

  // Samples the server's /proc at the window's start, middle and end (the calling thread sleeps
  // until each).
  void SampleServer(int pid, PhaseResult* out) const {
    const Clock::time_point from = measure_from(), to = stop();
    std::this_thread::sleep_until(from);
    out->before = ReadProc(pid);
    std::this_thread::sleep_until(from + (to - from) / 2);
    out->during = ReadProc(pid);
    std::this_thread::sleep_until(to);
    out->after = ReadProc(pid);
  }

 private:
  const int streams_;
  const double warmup_s_, seconds_;
  const Clock::time_point first_open_;
  mutable absl::Mutex mu_;
  int arrived_ ABSL_GUARDED_BY(mu_) = 0;
  Clock::time_point start_ ABSL_GUARDED_BY(mu_), measure_from_ ABSL_GUARDED_BY(mu_), stop_ ABSL_GUARDED_BY(mu_);
};

// Adds one answer's latency to the measured or the warm-up samples of its stream.
struct StreamSamples {
  std::vector<double> measured, warmup;
  void Add(const PhaseClock& clock, Clock::time_point sent, Clock::time_point received, std::atomic<int64_t>* frames) {
    const double us = std::chrono::duration<double, std::micro>(received - sent).count();
    if (clock.Measured(sent)) {
      measured.push_back(us);
      ++*frames;
    } else if (sent < clock.measure_from()) {
      warmup.push_back(us);
    }
  }
};

// Counts errors and keeps the first one's description, from any thread.
class ErrorLog {
 public:
  void Add(const std::string& what) {
    absl::MutexLock lock(&mu_);
    if (count_++ == 0) first_ = what;
  }
  int64_t count() const {
    absl::MutexLock lock(&mu_);
    return count_;
  }
  std::string first() const {
    absl::MutexLock lock(&mu_);
    return first_;
  }

 private:
  mutable absl::Mutex mu_;
  int64_t count_ ABSL_GUARDED_BY(mu_) = 0;
  std::string first_ ABSL_GUARDED_BY(mu_);
};

void Collect(const PhaseClock& clock, std::vector<StreamSamples>& samples, int64_t frames, const ErrorLog& errors,
             PhaseResult* out) {
  out->seconds = std::chrono::duration<double>(clock.stop() - clock.measure_from()).count();
  out->open_ms = clock.open_ms();
  out->frames = frames;
  out->errors = errors.count();
  out->first_error = errors.first();
  for (StreamSamples& s : samples) {
    out->latency_us.insert(out->latency_us.end(), s.measured.begin(), s.measured.end());
    out->warmup_us.insert(out->warmup_us.end(), s.warmup.begin(), s.warmup.end());
  }
}

PhaseResult RunTrack(client::Client& c, const v1::StreamConfig& config, const std::vector<std::string>& payloads,
                     int streams, const Pacing& pacing, double warmup_s, double seconds, int pid) {
  PhaseResult out;
  std::atomic<int64_t> frames{0};
  ErrorLog errors;
  std::vector<StreamSamples> samples(streams);
  out.unopened = ReadProc(pid);
  PhaseClock clock(streams, warmup_s, seconds);
  std::vector<std::thread> threads;
  for (int s = 0; s < streams; ++s) {
    threads.emplace_back([&, s]() {
      std::vector<Clock::time_point> sent;
      absl::Mutex smu;
      auto stream = c.OpenTrackStream(config, [&](const v1::TrackResponse& r) {
        const auto now = Clock::now();
        absl::MutexLock lock(&smu);
        const auto id = static_cast<size_t>(r.frame_id());
        if (id < sent.size()) samples[s].Add(clock, sent[id], now, &frames);
        if (r.has_error()) {
          errors.Add(absl::StrCat("frame ", r.frame_id(), ": ", absl::StatusCodeToString(static_cast<absl::StatusCode>(r.error().code())), ": ", r.error().message()));
        }
      });
      clock.ArriveAndWait();
      if (!stream.ok()) {
        std::fprintf(stderr, "bench: stream %d: %s\n", s, std::string(stream.status().message()).c_str());
        errors.Add(absl::StrCat("stream ", s, ": ", stream.status().ToString()));
        return;
      }
      const Clock::time_point start = clock.start(), stop = clock.stop();
      for (int64_t i = 0; Clock::now() < stop; ++i) {
        WaitUntilDue(start, s, i, pacing);
        v1::Frame f;
        f.set_frame_id(i);
        f.set_capture_time_us(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count());
        f.set_depth(payloads[i % payloads.size()]);
        {
          absl::MutexLock lock(&smu);
          sent.push_back(Clock::now());
        }
        if (!(*stream)->Send(std::move(f)).ok()) break;
      }
      (void)(*stream)->Close();
    });
  }
  clock.WaitForStart();
  clock.SampleServer(pid, &out);
  for (auto& t : threads) t.join();
  Collect(clock, samples, frames, errors, &out);
  return out;
}

PhaseResult RunEcho(client::Client& c, const std::vector<std::string>& payloads, int streams, int in_flight,
                    const Pacing& pacing, double warmup_s, double seconds, int pid) {
  PhaseResult out;
  std::atomic<int64_t> frames{0};
  ErrorLog errors;
  std::vector<StreamSamples> samples(streams);
  out.unopened = ReadProc(pid);
  PhaseClock clock(streams, warmup_s, seconds);
  std::vector<std::thread> threads;
  for (int s = 0; s < streams; ++s) {
    threads.emplace_back([&, s]() {
      auto stub = v1::Bench::NewStub(c.NextChannel());
      grpc::ClientContext ctx;
      auto rw = stub->Echo(&ctx);
      clock.ArriveAndWait();
      absl::Mutex mu;
      std::deque<Clock::time_point> sent;
      int64_t outstanding = 0;
      bool writes_done = false;
      std::thread reader([&]() {
        v1::EchoMessage m;
        while (rw->Read(&m)) {
          const auto now = Clock::now();
          absl::MutexLock lock(&mu);
          samples[s].Add(clock, sent.front(), now, &frames);
          sent.pop_front();
          --outstanding;
        }
        absl::MutexLock lock(&mu);
        writes_done = true;
      });
      const Clock::time_point start = clock.start(), stop = clock.stop();
      for (int64_t i = 0; Clock::now() < stop; ++i) {
        WaitUntilDue(start, s, i, pacing);
        {
          // The same window as the track stream: at most `in_flight` unanswered.
          absl::MutexLock lock(&mu);
          auto room = [&]() { return outstanding < in_flight || writes_done; };
          mu.Await(absl::Condition(&room));
          if (writes_done) break;
          sent.push_back(Clock::now());
          ++outstanding;
        }
        v1::EchoMessage m;
        m.set_payload(payloads[i % payloads.size()]);
        if (!rw->Write(m)) break;
      }
      rw->WritesDone();
      reader.join();
      if (const grpc::Status st = rw->Finish(); !st.ok()) {
        errors.Add(absl::StrCat("echo stream ", s, ": ", st.error_message()));
      }
    });
  }
  clock.WaitForStart();
  clock.SampleServer(pid, &out);
  for (auto& t : threads) t.join();
  Collect(clock, samples, frames, errors, &out);
  return out;
}

// The server's RSS growth per stream, from before the streams opened to the window's middle.
double RssKbPerStream(const PhaseResult& r, int streams) {
  return (r.during.rss_kb - r.unopened.rss_kb) / std::max(1, streams);
}

double ServerCores(const PhaseResult& r) { return r.seconds > 0 ? (r.after.cpu_s - r.before.cpu_s) / r.seconds : 0; }

std::string Describe(const char* name, const PhaseResult& r, int streams, int pid) {
  std::string s = absl::StrFormat(
      "%-6s %9.0f frames/s  latency p50 %7.0f us  p99 %7.0f us  p99.9 %7.0f us  (%lld frames in %.1f s, %lld errors)",
      name, r.Fps(), r.Quantile(0.5), r.Quantile(0.99), r.Quantile(0.999), static_cast<long long>(r.frames),
      r.seconds, static_cast<long long>(r.errors));
  absl::StrAppendFormat(&s, "\n       %d stream(s) opened in %.0f ms", streams, r.open_ms);
  if (!r.warmup_us.empty()) {
    absl::StrAppendFormat(&s, "; warm-up before the window: %zu frames, p50 %.0f us, p99 %.0f us, max %.0f us",
                          r.warmup_us.size(), r.WarmupQuantile(0.5), r.WarmupQuantile(0.99), r.WarmupQuantile(1.0));
  }
  if (pid > 0) {
    absl::StrAppendFormat(&s, "\n       server CPU %.2f cores; RSS %.0f KB before the streams opened, %.0f KB mid-run: %.1f KB per stream",
                          ServerCores(r), r.unopened.rss_kb, r.during.rss_kb, RssKbPerStream(r, streams));
  }
  if (!r.first_error.empty()) absl::StrAppend(&s, "\n       first error: ", r.first_error);
  return s;
}

int RunBench(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("server").Value("streams").Value("fps").Value("seconds").Value("size").Value("in-flight");
  flags.Value("server-pid").Value("model-name").Value("json").Value("phase").Value("warmup").Bool("no-echo");
  DeclareRemoteSecurityFlags(flags);
  if (auto s = flags.Parse(args); !s.ok()) return Usage("bench", std::string(s.message()), kUsage);
  if (!flags.Has("server")) return Usage("bench", "--server HOST:PORT is required", kUsage);
  auto streams = flags.GetInt("streams", 1);
  auto fps = flags.GetDouble("fps", 0);
  auto seconds = flags.GetDouble("seconds", 5);
  auto warmup = flags.GetDouble("warmup", 1);
  auto size = flags.GetSize("size", {64, 64});
  auto in_flight = flags.GetInt("in-flight", 16);
  auto pid = flags.GetInt("server-pid", 0);
  for (const absl::Status& s : {streams.status(), fps.status(), seconds.status(), warmup.status(), size.status(), in_flight.status(), pid.status()}) {
    if (!s.ok()) return Usage("bench", std::string(s.message()), kUsage);
  }
  if (*streams < 1 || *streams > 10000 || *fps < 0 || !(*seconds > 0) || *seconds > 3600 || *in_flight < 1 ||
      !(*warmup >= 0 && *warmup <= 600)) {
    return Usage("bench",
                 "need 1 <= --streams <= 10000, --fps >= 0, 0 < --seconds <= 3600, 0 <= --warmup <= 600, --in-flight >= 1",
                 kUsage);
  }
  const std::string phase = flags.Get("phase", "staggered");
  if (phase != "staggered" && phase != "aligned") {
    return Usage("bench", absl::StrCat("--phase must be \"staggered\" or \"aligned\", not \"", phase, "\""), kUsage);
  }
  const Pacing pacing{*fps, phase == "staggered", *streams};

  // Frames: a simulated movie at the requested size, as raw little-endian uint16 millimetres.
  auto specs = sim::PresetSpecs("quick", 1);
  if (!specs.ok()) return Fail("bench", specs.status());
  sim::SequenceSpec spec = (*specs)[0];
  spec.width = size->first;
  spec.height = size->second;
  spec.num_frames = 30;
  auto movie = sim::Simulate(spec, 2);
  if (!movie.ok()) return Fail("bench", movie.status());
  std::vector<std::string> payloads;
  for (const DepthImage& d : movie->seq.frames) {
    std::string bytes(static_cast<size_t>(d.size()) * 2, '\0');
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      const uint16_t v = static_cast<uint16_t>(std::clamp(d.data()[i] * 1000.0f + 0.5f, 0.0f, 65535.0f));
      bytes[2 * i] = static_cast<char>(v & 0xff);
      bytes[2 * i + 1] = static_cast<char>(v >> 8);
    }
    payloads.push_back(std::move(bytes));
  }
  client::ClientOptions copt;
  copt.max_frames_in_flight = *in_flight;
  copt.reconnect.enabled = false;
  auto secured = ClientOptionsFromFlags(flags, copt);
  if (!secured.ok()) return Usage("bench", std::string(secured.status().message()), kUsage);
  auto client = client::Client::Create(flags.Get("server"), *secured);
  if (!client.ok()) return Fail("bench", client.status());
  v1::StreamConfig config;
  config.set_model_name(flags.Get("model-name", "default"));
  config.set_encoding(v1::DEPTH_ENCODING_RAW_UINT16);
  config.set_depth_unit_m(0.001);
  config.set_width_px(spec.width);
  config.set_height_px(spec.height);
  const Intrinsics& k = movie->seq.info.intrinsics;
  config.mutable_intrinsics()->set_fx_px(k.fx_px);
  config.mutable_intrinsics()->set_fy_px(k.fy_px);
  config.mutable_intrinsics()->set_cx_px(k.cx_px);
  config.mutable_intrinsics()->set_cy_px(k.cy_px);

  std::printf("bench: %d stream(s), %s, %dx%d frames (%zu bytes), %d in flight, %.1f s per phase after %.1f s of warm-up\n",
              *streams, *fps > 0 ? absl::StrFormat("%.0f fps each, %s", *fps, phase).c_str() : "unpaced", spec.width,
              spec.height, payloads[0].size(), *in_flight, *seconds, *warmup);
  const PhaseResult track = RunTrack(**client, config, payloads, *streams, pacing, *warmup, *seconds, *pid);
  std::printf("%s\n", Describe("track", track, *streams, *pid).c_str());
  std::optional<PhaseResult> echo;
  if (!flags.GetBool("no-echo")) {
    echo = RunEcho(**client, payloads, *streams, *in_flight, pacing, *warmup, *seconds, *pid);
    std::printf("%s\n", Describe("echo", *echo, *streams, *pid).c_str());
    std::printf("service/echo throughput ratio %.2f\n", echo->Fps() > 0 ? track.Fps() / echo->Fps() : 0.0);
  }
  if (flags.Has("json")) {
    std::string j = absl::StrFormat(
        "{\"streams\": %d, \"fps_per_stream\": %.1f, \"phase\": \"%s\", \"width\": %d, \"height\": %d, \"track_fps\": %.1f, "
        "\"track_p50_us\": %.1f, \"track_p99_us\": %.1f, \"track_p999_us\": %.1f, \"track_errors\": %lld, "
        "\"seconds\": %.2f, \"warmup_s\": %.2f, \"open_ms\": %.1f, \"warmup_frames\": %zu, \"warmup_p99_us\": %.1f, "
        "\"warmup_max_us\": %.1f",
        *streams, *fps, *fps > 0 ? phase : "unpaced", spec.width, spec.height, track.Fps(), track.Quantile(0.5),
        track.Quantile(0.99), track.Quantile(0.999), static_cast<long long>(track.errors), track.seconds, *warmup,
        track.open_ms, track.warmup_us.size(), track.WarmupQuantile(0.99), track.WarmupQuantile(1.0));
    if (echo) {
      absl::StrAppendFormat(&j, ", \"echo_fps\": %.1f, \"echo_p50_us\": %.1f, \"echo_p99_us\": %.1f, \"ratio\": %.3f",
                            echo->Fps(), echo->Quantile(0.5), echo->Quantile(0.99),
                            echo->Fps() > 0 ? track.Fps() / echo->Fps() : 0.0);
      if (*pid > 0) {
        absl::StrAppendFormat(&j, ", \"echo_server_cpu_cores\": %.2f", ServerCores(*echo));
      }
    }
    if (*pid > 0) {
      absl::StrAppendFormat(&j, ", \"server_cpu_cores\": %.2f, \"server_rss_kb_per_stream\": %.1f",
                            ServerCores(track), RssKbPerStream(track, *streams));
    }
    j += "}\n";
    if (const absl::Status w = WriteFileAtomically(flags.Get("json"), j); !w.ok()) return Fail("bench", w);
  }
  return track.errors == 0 ? 0 : 1;
}

}  // namespace

HT_REGISTER_COMMAND(kBenchCommand, "bench", "load-test a server through the client library, against echo",
                    kUsage, RunBench);

}  // namespace headtrack::tools
#endif  // HEADTRACK_HAVE_CLIENT
