#include "tests/service/service_test_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/file_util.h"
#include "core/sim/simulator.h"
#include "core/trainer.h"

namespace headtrack::testing {

const std::vector<LabelledSequence>& QuickSequences() {
  static const std::vector<LabelledSequence>* const kSequences = [] {
    auto* out = new std::vector<LabelledSequence>();
    auto specs = sim::PresetSpecs("quick", 1);
    if (!specs.ok()) std::abort();
    for (const sim::SequenceSpec& spec : *specs) {
      auto simulated = sim::Simulate(spec, 2);
      if (!simulated.ok()) std::abort();
      out->push_back(std::move(simulated->seq));
    }
    return out;
  }();
  return *kSequences;
}

std::shared_ptr<const Model> QuickModel() {
  static const std::shared_ptr<const Model>* const kModel = [] {
    std::vector<const LabelledSequence*> use;
    for (const LabelledSequence& s : QuickSequences()) use.push_back(&s);
    TrainerOptions options;
    options.threads = 2;
    auto model = TrainModel(use, options);
    if (!model.ok()) std::abort();
    return new std::shared_ptr<const Model>(*model);
  }();
  return *kModel;
}

ScratchDir::ScratchDir() {
  std::string templ = (std::filesystem::temp_directory_path() / "headtrack-service-test-XXXXXX").string();
  if (::mkdtemp(templ.data()) == nullptr) std::abort();
  path_ = templ;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

server::ServerOptions TestServerOptions(const std::string& repository) {
  server::ServerOptions options;
  options.grpc_address = "127.0.0.1:0";
  // No endpoint by default: stopping civetweb takes up to 2 s. The metrics test turns it on.
  options.metrics_address = "";
  options.model_repository = repository;
  options.embedded_default = false;
  options.poll_interval_ms = 20;
  options.drain_timeout_s = 5;
  options.training_threads = 2;
  return options;
}

std::unique_ptr<grpc::Server> StartBareServer(grpc::Service* service, int* port) {
  grpc::ServerBuilder builder;
  *port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), port);
  builder.RegisterService(service);
  return builder.BuildAndStart();
}

absl::StatusOr<std::unique_ptr<server::HeadtrackServer>> StartTestServer(const server::ServerOptions& options) {
  auto server = server::HeadtrackServer::Start(options);
  if (!server.ok()) return server.status();
  if (absl::Status s = (*server)->WaitUntilReady(); !s.ok()) return s;
  return server;
}

v1::StreamConfig ConfigFor(const LabelledSequence& seq, const std::string& model_name) {
  v1::StreamConfig c;
  c.set_model_name(model_name);
  c.set_encoding(v1::DEPTH_ENCODING_FLOAT32_M);
  c.set_width_px(seq.info.width);
  c.set_height_px(seq.info.height);
  c.mutable_intrinsics()->set_fx_px(seq.info.intrinsics.fx_px);
  c.mutable_intrinsics()->set_fy_px(seq.info.intrinsics.fy_px);
  c.mutable_intrinsics()->set_cx_px(seq.info.intrinsics.cx_px);
  c.mutable_intrinsics()->set_cy_px(seq.info.intrinsics.cy_px);
  return c;
}

v1::Frame FrameOf(const LabelledSequence& seq, int i) {
  const DepthImage& d = seq.frames[i];
  v1::Frame f;
  f.set_frame_id(i);
  f.set_capture_time_us(static_cast<int64_t>(i) * 33333);
  std::string bytes(static_cast<size_t>(d.size()) * 4, '\0');
  std::memcpy(bytes.data(), d.data(), bytes.size());  // x86 and ARM Linux are little-endian
  f.set_depth(std::move(bytes));
  return f;
}

bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // polling interval of a condition wait
  }
  return true;
}

absl::StatusOr<std::string> HttpGet(const std::string& host_port, const std::string& path) {
  const size_t colon = host_port.rfind(':');
  int port = 0;
  if (colon == std::string::npos || !absl::SimpleAtoi(host_port.substr(colon + 1), &port)) {
    return absl::InvalidArgumentError(absl::StrCat("bad address ", host_port));
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, host_port.substr(0, colon).c_str(), &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return absl::UnavailableError(absl::StrCat("cannot connect to ", host_port));
  }
  const std::string request = absl::StrCat("GET ", path, " HTTP/1.0\r\nHost: ", host_port, "\r\n\r\n");
  if (::write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
    ::close(fd);
    return absl::InternalError("short write");
  }
  std::string response;
  char buf[8192];
  for (ssize_t n; (n = ::read(fd, buf, sizeof(buf))) > 0;) response.append(buf, static_cast<size_t>(n));
  ::close(fd);
  const size_t body = response.find("\r\n\r\n");
  if (!absl::StartsWith(response, "HTTP/1.1 200") && !absl::StartsWith(response, "HTTP/1.0 200")) {
    return absl::InternalError(absl::StrCat("unexpected response: ", response.substr(0, 100)));
  }
  return body == std::string::npos ? "" : response.substr(body + 4);
}

bool OnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  for (absl::string_view dir : absl::StrSplit(path, ':', absl::SkipEmpty())) {
    if (::access(absl::StrCat(dir, "/", name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

absl::StatusOr<CommandResult> RunCommand(const std::vector<std::string>& argv, const std::string& input) {
  // Everything the child needs is built before fork(): a multi-threaded parent's child may only
  // make async-signal-safe calls. Close-on-exec pipes are not inherited by other children.
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int in_pipe[2], out_pipe[2];
  if (::pipe2(in_pipe, O_CLOEXEC) != 0 || ::pipe2(out_pipe, O_CLOEXEC) != 0) return absl::InternalError("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) return absl::InternalError("fork failed");
  if (pid == 0) {
    ::dup2(in_pipe[0], 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(out_pipe[1], 2);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  // Feed stdin from a thread so a child that writes a lot before reading cannot deadlock us.
  std::thread feeder([fd = in_pipe[1], &input] {
    size_t off = 0;
    while (off < input.size()) {
      const ssize_t n = ::write(fd, input.data() + off, input.size() - off);
      if (n <= 0) break;
      off += static_cast<size_t>(n);
    }
    ::close(fd);
  });
  CommandResult result;
  char buf[4096];
  for (ssize_t n; (n = ::read(out_pipe[0], buf, sizeof(buf))) > 0;) result.output.append(buf, static_cast<size_t>(n));
  ::close(out_pipe[0]);
  feeder.join();
  int status = 0;
  ::waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

absl::StatusOr<std::unique_ptr<Subprocess>> Subprocess::Start(const std::vector<std::string>& argv) {
  std::vector<char*> args;  // built before fork(), as in RunCommand
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int out_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return absl::InternalError("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) return absl::InternalError("fork failed");
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    // Undo a blocked signal mask inherited from the test runner.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  auto p = std::unique_ptr<Subprocess>(new Subprocess());
  p->pid_ = pid;
  p->stdout_fd_ = out_pipe[0];
  return p;
}

Subprocess::~Subprocess() {
  if (!exited_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
}

absl::StatusOr<std::string> Subprocess::ReadLine(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return absl::DeadlineExceededError("no line from the subprocess in time");
    pollfd pfd{stdout_fd_, POLLIN, 0};
    if (::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
    char buf[1024];
    const ssize_t n = ::read(stdout_fd_, buf, sizeof(buf));
    if (n <= 0) return absl::UnavailableError(absl::StrCat("the subprocess closed stdout; buffered: ", buffer_));
    buffer_.append(buf, static_cast<size_t>(n));
  }
}

void Subprocess::Signal(int signo) {
  if (!exited_) ::kill(pid_, signo);
}

absl::StatusOr<int> Subprocess::Wait(std::chrono::milliseconds timeout) {
  int status = 0;
  bool done = false;
  const bool ok = WaitFor(
      [&] {
        done = ::waitpid(pid_, &status, WNOHANG) == pid_;
        return done;
      },
      timeout);
  if (!ok) return absl::DeadlineExceededError("the subprocess did not exit in time");
  exited_ = true;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

absl::StatusOr<Headtrackd> StartHeadtrackd(const std::vector<std::string>& flags) {
  std::vector<std::string> argv = {std::string(HEADTRACK_BIN_DIR) + "/headtrackd", "--grpc-address", "127.0.0.1:0",
                                   "--metrics-address", "127.0.0.1:0"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  Headtrackd d;
  auto process = Subprocess::Start(argv);
  if (!process.ok()) return process.status();
  d.process = *std::move(process);
  auto line = d.process->ReadLine(std::chrono::seconds(120));
  if (!line.ok()) return line.status();
  // headtrackd ready grpc=HOST:PORT metrics=HOST:PORT models=...
  for (absl::string_view part : absl::StrSplit(*line, ' ')) {
    if (absl::ConsumePrefix(&part, "grpc=")) d.grpc_address = std::string(part);
    if (absl::ConsumePrefix(&part, "metrics=")) d.metrics_address = std::string(part);
    if (absl::ConsumePrefix(&part, "health=")) d.health_address = std::string(part);
  }
  if (d.grpc_address.empty()) return absl::InternalError(absl::StrCat("unexpected ready line: ", *line));
  return d;
}

absl::StatusOr<double> ScrapeMetricSum(const std::string& host_port, const std::string& metric) {
  auto body = HttpGet(host_port, "/metrics");
  if (!body.ok()) return body.status();
  double sum = 0;
  bool found = false;
  for (absl::string_view line : absl::StrSplit(*body, '\n')) {
    if (!absl::ConsumePrefix(&line, metric)) continue;
    if (line.empty() || (line[0] != ' ' && line[0] != '{')) continue;  // a longer name
    const size_t space = line.rfind(' ');
    double value = 0;
    if (space == absl::string_view::npos || !absl::SimpleAtod(line.substr(space + 1), &value)) continue;
    sum += value;
    found = true;
  }
  if (!found) return absl::NotFoundError(absl::StrCat("no sample of ", metric));
  return sum;
}

int64_t ProcStatusKb(pid_t pid, const std::string& field) {
  auto text = ReadFileToString(absl::StrCat("/proc/", pid, "/status"));
  if (!text.ok()) return -1;
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    if (!absl::ConsumePrefix(&line, field + ":")) continue;
    int64_t kb = 0;
    if (absl::SimpleAtoi(absl::StripSuffix(absl::StripAsciiWhitespace(line), " kB"), &kb)) return kb;
  }
  return -1;
}

}  // namespace headtrack::testing
