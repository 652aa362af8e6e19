// headtrack-probe: a small client of headtrackd for containers and deployment tests.
//
//   headtrack-probe health ADDR [--service NAME] [--timeout-ms N]
//       exit 0 when grpc.health.v1 reports SERVING (the container HEALTHCHECK), 1 otherwise.
//   headtrack-probe models ADDR
//       one line per model: "NAME latest=V versions=V:STATE,...".
//   headtrack-probe train ADDR --model-name NAME --sequence DIR [--sequence DIR...]
//       trains on sequences under the server's --data-root and prints "trained model=NAME version=V ...".
//   headtrack-probe stream TARGETS [--streams N] [--frames N] [--interval-ms N] [--in-flight N]
//                          [--mark-after N] [--max-reconnects N] [--model-name NAME]
//       runs N concurrent Track streams of synthetic 64x64 depth frames over one round_robin channel
//       to TARGETS ("host:port,host:port,..."), re-opens a stream that ends with UNAVAILABLE and
//       re-sends its unanswered frames, and counts how often each frame was answered. Prints
//       "midway answered=N" once N frames are answered (--mark-after), then one summary line.
//       Exit 0 only when every frame was answered exactly once without an in-band error.
//
// Thread safety: single process, one writer and one reader thread per stream.
// Errors: exit 2 for bad usage, 1 for a failed check or RPC.
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "health.grpc.pb.h"
#include "deploy/probe/synthetic_scene.h"
#include "proto/headtrack.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;

constexpr char kUsage[] = R"(usage:
  headtrack-probe health ADDR [--service NAME] [--timeout-ms N]
  headtrack-probe models ADDR [--timeout-ms N]
  headtrack-probe train ADDR --model-name NAME --sequence DIR [--sequence DIR...] [--timeout-ms N]
  headtrack-probe stream TARGETS [--streams N] [--frames N] [--interval-ms N] [--in-flight N]
                         [--mark-after N] [--max-reconnects N] [--model-name NAME])";

int Usage(const std::string& why) {
  std::fprintf(stderr, "headtrack-probe: %s\n%s\n", why.c_str(), kUsage);
  return 2;
}

// Flags of the form --name VALUE; repeated flags keep every value.
struct Args {
  std::string command;
  std::string address;
  std::multimap<std::string, std::string> flags;

  std::string Get(const std::string& name, const std::string& fallback) const {
    auto it = flags.find(name);
    return it == flags.end() ? fallback : it->second;
  }
  bool GetInt(const std::string& name, int64_t fallback, int64_t* out) const {
    auto it = flags.find(name);
    if (it == flags.end()) {
      *out = fallback;
      return true;
    }
    char* end = nullptr;
    *out = std::strtoll(it->second.c_str(), &end, 10);
    return end != nullptr && *end == '\0' && !it->second.empty();
  }
};

bool ParseArgs(int argc, char** argv, Args* args, std::string* error) {
  if (argc < 3) {
    *error = "give a command and an address";
    return false;
  }
  args->command = argv[1];
  args->address = argv[2];
  for (int i = 3; i < argc; ++i) {
    std::string flag = argv[i];
    if (flag.rfind("--", 0) != 0 || i + 1 >= argc) {
      *error = "expected --flag VALUE at \"" + flag + "\"";
      return false;
    }
    args->flags.emplace(flag.substr(2), argv[++i]);
  }
  return true;
}

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& targets) {
  grpc::ChannelArguments channel_args;
  channel_args.SetLoadBalancingPolicyName("round_robin");
  channel_args.SetMaxReceiveMessageSize(8 << 20);
  channel_args.SetMaxSendMessageSize(8 << 20);
  // Several comma-separated addresses become one channel whose round_robin policy spreads calls
  // over them; a single name (or dns:///name:port) is passed through.
  std::string uri = targets;
  if (targets.find(',') != std::string::npos && targets.find("://") == std::string::npos) {
    uri = "ipv4:" + targets;
  }
  return grpc::CreateCustomChannel(uri, grpc::InsecureChannelCredentials(), channel_args);
}

void SetDeadline(grpc::ClientContext* context, int64_t timeout_ms) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
}

int RunHealth(const Args& args) {
  int64_t timeout_ms;
  if (!args.GetInt("timeout-ms", 2000, &timeout_ms)) return Usage("--timeout-ms needs an integer");
  auto stub = grpc::health::v1::Health::NewStub(MakeChannel(args.address));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(args.Get("service", ""));
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  SetDeadline(&context, timeout_ms);
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) {
    std::printf("health %s: rpc failed: code=%d %s\n", args.address.c_str(), status.error_code(),
                status.error_message().c_str());
    return 1;
  }
  std::printf("health %s: %s\n", args.address.c_str(),
              grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()).c_str());
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
}

int RunModels(const Args& args) {
  int64_t timeout_ms;
  if (!args.GetInt("timeout-ms", 5000, &timeout_ms)) return Usage("--timeout-ms needs an integer");
  auto stub = headtrack::v1::HeadTracker::NewStub(MakeChannel(args.address));
  grpc::ClientContext context;
  SetDeadline(&context, timeout_ms);
  headtrack::v1::ListModelsResponse response;
  const grpc::Status status = stub->ListModels(&context, headtrack::v1::ListModelsRequest(), &response);
  if (!status.ok()) {
    std::fprintf(stderr, "models %s: code=%d %s\n", args.address.c_str(), status.error_code(),
                 status.error_message().c_str());
    return 1;
  }
  for (const headtrack::v1::ModelStatus& model : response.models()) {
    std::string versions;
    for (const headtrack::v1::ModelVersionStatus& v : model.versions()) {
      if (!versions.empty()) versions += ",";
      versions += std::to_string(v.version()) + ":" + headtrack::v1::ModelState_Name(v.state());
    }
    std::printf("%s latest=%lld versions=%s\n", model.name().c_str(),
                static_cast<long long>(model.latest_available_version()), versions.c_str());
  }
  return 0;
}

int RunTrain(const Args& args) {
  int64_t timeout_ms;
  if (!args.GetInt("timeout-ms", 600000, &timeout_ms)) return Usage("--timeout-ms needs an integer");
  const std::string name = args.Get("model-name", "");
  if (name.empty()) return Usage("train needs --model-name");
  headtrack::v1::TrainRequest request;
  request.mutable_config()->set_model_name(name);
  auto range = args.flags.equal_range("sequence");
  for (auto it = range.first; it != range.second; ++it) request.mutable_config()->add_data_root_sequences(it->second);
  if (request.config().data_root_sequences_size() == 0) return Usage("train needs --sequence");

  auto stub = headtrack::v1::HeadTracker::NewStub(MakeChannel(args.address));
  grpc::ClientContext context;
  SetDeadline(&context, timeout_ms);
  auto call = stub->Train(&context);
  call->Write(request);
  call->WritesDone();
  headtrack::v1::TrainResponse response;
  headtrack::v1::TrainSummary summary;
  bool have_summary = false;
  while (call->Read(&response)) {
    if (response.has_summary()) {
      summary = response.summary();
      have_summary = true;
    }
  }
  const grpc::Status status = call->Finish();
  if (!status.ok() || !have_summary) {
    std::fprintf(stderr, "train %s: code=%d %s\n", args.address.c_str(), status.error_code(),
                 status.error_message().c_str());
    return 1;
  }
  std::printf("trained model=%s version=%lld frames=%lld representatives=%lld\n", summary.model_name().c_str(),
              static_cast<long long>(summary.model_version()), static_cast<long long>(summary.frames()),
              static_cast<long long>(summary.representatives()));
  return 0;
}

// ---------------------------------------------------------------------------------------------
// stream

constexpr int kWidthPx = headtrack::probe::kSceneWidthPx;
constexpr int kHeightPx = headtrack::probe::kSceneHeightPx;
using headtrack::probe::SyntheticDepth;

struct StreamOptions {
  int64_t frames = 100;
  int64_t interval_ms = 0;
  int64_t in_flight = 8;
  int64_t max_reconnects = 20;
  std::string model_name = "default";
};

struct StreamResult {
  int64_t sent = 0;           // distinct frames
  int64_t answered_once = 0;  // frames with exactly one answer
  int64_t duplicates = 0;     // answers beyond the first, or for frames not outstanding
  int64_t missing = 0;        // frames never answered
  int64_t frame_errors = 0;   // answers carrying an in-band error
  int64_t reconnects = 0;
  bool failed = false;
  std::string final_status;
};

std::atomic<int64_t> g_answered{0};

class StreamRunner {
 public:
  StreamRunner(std::shared_ptr<grpc::Channel> channel, StreamOptions options)
      : stub_(headtrack::v1::HeadTracker::NewStub(channel)), options_(std::move(options)),
        answers_(options_.frames, 0) {}

  StreamResult Run() {
    StreamResult result;
    int64_t next_id = 0;
    std::chrono::milliseconds backoff(20);
    for (int attempt = 0;; ++attempt) {
      grpc::ClientContext context;
      context.set_wait_for_ready(true);
      SetDeadline(&context, 120000);
      auto call = stub_->Track(&context);
      {
        std::lock_guard<std::mutex> lock(mu_);
        call_done_ = false;
      }
      std::thread reader([&] { ReadLoop(call.get()); });

      bool write_failed = !call->Write(ConfigRequest());
      // Unanswered frames of the previous attempt go first, in their original order.
      std::deque<int64_t> resend;
      {
        std::lock_guard<std::mutex> lock(mu_);
        resend = unanswered_;
      }
      for (int64_t id : resend) {
        if (write_failed) break;
        write_failed = !call->Write(FrameRequest(id));
      }
      while (!write_failed && next_id < options_.frames) {
        {
          std::unique_lock<std::mutex> lock(mu_);
          cv_.wait(lock, [&] { return call_done_ || static_cast<int64_t>(unanswered_.size()) < options_.in_flight; });
          if (call_done_) break;
          unanswered_.push_back(next_id);
        }
        if (!call->Write(FrameRequest(next_id))) {
          write_failed = true;  // still unanswered: re-sent on the next attempt
        }
        ++next_id;
        if (options_.interval_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(options_.interval_ms));
      }
      if (!write_failed) call->WritesDone();
      reader.join();
      const grpc::Status status = call->Finish();
      bool complete;
      {
        std::lock_guard<std::mutex> lock(mu_);
        complete = unanswered_.empty() && next_id >= options_.frames;
      }
      if (status.ok() && complete) {
        result.final_status = "OK";
        break;
      }
      const bool retryable = status.error_code() == grpc::StatusCode::UNAVAILABLE || (status.ok() && !complete);
      if (!retryable || result.reconnects >= options_.max_reconnects) {
        result.failed = true;
        result.final_status = "code=" + std::to_string(status.error_code()) + " " + status.error_message();
        break;
      }
      ++result.reconnects;
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(1000));
    }
    std::lock_guard<std::mutex> lock(mu_);
    result.sent = next_id;
    for (int64_t id = 0; id < next_id; ++id) {
      if (answers_[id] == 1) ++result.answered_once;
      if (answers_[id] == 0) ++result.missing;
    }
    result.duplicates = duplicates_;
    result.frame_errors = frame_errors_;
    return result;
  }

 private:
  using Call = grpc::ClientReaderWriter<headtrack::v1::TrackRequest, headtrack::v1::TrackResponse>;

  void ReadLoop(Call* call) {
    headtrack::v1::TrackResponse response;
    while (call->Read(&response)) {
      std::lock_guard<std::mutex> lock(mu_);
      const int64_t id = response.frame_id();
      if (!unanswered_.empty() && unanswered_.front() == id) {
        unanswered_.pop_front();
        if (id >= 0 && id < options_.frames) ++answers_[id];
        if (response.has_error()) ++frame_errors_;
        g_answered.fetch_add(1);
      } else {
        // Answers come in order, so anything else answers a frame twice or one never sent.
        ++duplicates_;
        if (id >= 0 && id < options_.frames) ++answers_[id];
      }
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mu_);
    call_done_ = true;
    cv_.notify_all();
  }

  headtrack::v1::TrackRequest ConfigRequest() const {
    headtrack::v1::TrackRequest request;
    headtrack::v1::StreamConfig* config = request.mutable_config();
    config->set_model_name(options_.model_name);
    config->set_encoding(headtrack::v1::DEPTH_ENCODING_RAW_UINT16);
    config->set_depth_unit_m(0.001);
    config->set_width_px(kWidthPx);
    config->set_height_px(kHeightPx);
    // 60 degrees horizontal field of view.
    config->mutable_intrinsics()->set_fx_px(55.4);
    config->mutable_intrinsics()->set_fy_px(55.4);
    config->mutable_intrinsics()->set_cx_px(kWidthPx / 2.0);
    config->mutable_intrinsics()->set_cy_px(kHeightPx / 2.0);
    return request;
  }

  static headtrack::v1::TrackRequest FrameRequest(int64_t id) {
    headtrack::v1::TrackRequest request;
    request.mutable_frame()->set_frame_id(id);
    request.mutable_frame()->set_capture_time_us(id * 33333);
    request.mutable_frame()->set_depth(SyntheticDepth(id));
    return request;
  }

  std::unique_ptr<headtrack::v1::HeadTracker::Stub> stub_;
  const StreamOptions options_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<int64_t> unanswered_;  // sent, not yet answered, in send order
  std::vector<int> answers_;        // answers per frame id
  int64_t duplicates_ = 0;
  int64_t frame_errors_ = 0;
  bool call_done_ = false;
};

int RunStream(const Args& args) {
  StreamOptions options;
  int64_t streams, mark_after;
  if (!args.GetInt("streams", 1, &streams) || !args.GetInt("frames", 100, &options.frames) ||
      !args.GetInt("interval-ms", 0, &options.interval_ms) || !args.GetInt("in-flight", 8, &options.in_flight) ||
      !args.GetInt("mark-after", -1, &mark_after) || !args.GetInt("max-reconnects", 20, &options.max_reconnects)) {
    return Usage("stream flags need integers");
  }
  if (streams < 1 || options.frames < 1 || options.in_flight < 1) return Usage("--streams, --frames, --in-flight >= 1");
  options.model_name = args.Get("model-name", "default");

  auto channel = MakeChannel(args.address);
  // Connect every address before the first call so round_robin has them all to pick from.
  channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10));

  const auto start = Clock::now();
  std::vector<StreamResult> results(streams);
  std::vector<std::thread> threads;
  for (int64_t i = 0; i < streams; ++i) {
    threads.emplace_back([&, i] { results[i] = StreamRunner(channel, options).Run(); });
  }
  std::atomic<bool> all_done{false};
  std::thread marker([&] {
    if (mark_after < 0) return;
    while (!all_done.load()) {
      if (g_answered.load() >= mark_after) {
        std::printf("midway answered=%lld\n", static_cast<long long>(g_answered.load()));
        std::fflush(stdout);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  for (std::thread& t : threads) t.join();
  all_done = true;
  marker.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  StreamResult total;
  int64_t failed_streams = 0, streams_reconnected = 0;
  for (const StreamResult& r : results) {
    total.sent += r.sent;
    total.answered_once += r.answered_once;
    total.duplicates += r.duplicates;
    total.missing += r.missing;
    total.frame_errors += r.frame_errors;
    total.reconnects += r.reconnects;
    if (r.reconnects > 0) ++streams_reconnected;
    if (r.failed) {
      ++failed_streams;
      std::fprintf(stderr, "stream failed: %s\n", r.final_status.c_str());
    }
  }
  const int64_t expected = streams * options.frames;
  std::printf(
      "streams=%lld frames_per_stream=%lld expected=%lld sent=%lld answered_once=%lld duplicates=%lld missing=%lld "
      "frame_errors=%lld reconnects=%lld streams_reconnected=%lld failed_streams=%lld seconds=%.2f\n",
      static_cast<long long>(streams), static_cast<long long>(options.frames), static_cast<long long>(expected),
      static_cast<long long>(total.sent), static_cast<long long>(total.answered_once),
      static_cast<long long>(total.duplicates), static_cast<long long>(total.missing),
      static_cast<long long>(total.frame_errors), static_cast<long long>(total.reconnects),
      static_cast<long long>(streams_reconnected), static_cast<long long>(failed_streams), seconds);
  const bool exact = total.sent == expected && total.answered_once == expected && total.duplicates == 0 &&
                     total.missing == 0 && total.frame_errors == 0 && failed_streams == 0;
  return exact ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  std::string error;
  if (!ParseArgs(argc, argv, &args, &error)) return Usage(error);
  if (args.command == "health") return RunHealth(args);
  if (args.command == "models") return RunModels(args);
  if (args.command == "train") return RunTrain(args);
  if (args.command == "stream") return RunStream(args);
  return Usage("unknown command \"" + args.command + "\"");
}
