// Shared fixtures of the service tests: simulated labelled data, a trained model, in-process
// servers on port 0, frame encoding, a scratch directory, HTTP scraping and subprocesses.
// Thread safety: the cached data and model are built once, then read-only.
// Errors: helpers return absl statuses; tests ASSERT on them.
#ifndef HEADTRACK_TESTS_SERVICE_SERVICE_TEST_UTIL_H_
#define HEADTRACK_TESTS_SERVICE_SERVICE_TEST_UTIL_H_

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/dataset.h"
#include "core/model.h"
#include "proto/headtrack.pb.h"
#include "server/server.h"

namespace headtrack::testing {

// The simulator's "quick" preset (3 movies of 60 frames at 64x64), rendered once.
const std::vector<LabelledSequence>& QuickSequences();
// A model trained locally from QuickSequences() with default options, once.
std::shared_ptr<const Model> QuickModel();

// A directory removed (recursively) when this goes out of scope.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  const std::string& path() const { return path_; }
  std::string Sub(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Options for an in-process server on 127.0.0.1 port 0 serving `repository`, without the
// embedded model or a metrics endpoint, polling every 20 ms.
server::ServerOptions TestServerOptions(const std::string& repository);
// Starts the server and waits until it is ready.
absl::StatusOr<std::unique_ptr<server::HeadtrackServer>> StartTestServer(const server::ServerOptions& options);
// A bare gRPC server of the test's own on 127.0.0.1 port 0 serving `service` alone, for reactors
// tested without a HeadtrackServer; *port gets the bound port. Null when it cannot start.
std::unique_ptr<grpc::Server> StartBareServer(grpc::Service* service, int* port);

// A stream configuration for `seq` with float32-metre frames.
v1::StreamConfig ConfigFor(const LabelledSequence& seq, const std::string& model_name);
// Frame `i` of `seq` as float32 metres.
v1::Frame FrameOf(const LabelledSequence& seq, int i);

// Polls `condition` until it holds or `timeout` passes; returns whether it held. For waiting on
// asynchronous state (a poll, a restart), never to pass time.
bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

// GET http://host:port/path; returns the body of a 200 response.
absl::StatusOr<std::string> HttpGet(const std::string& host_port, const std::string& path);

// Runs `argv` with stdin fed from `input`; returns exit code and stdout+stderr.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
absl::StatusOr<CommandResult> RunCommand(const std::vector<std::string>& argv, const std::string& input);
// Whether an executable named `name` is on PATH.
bool OnPath(const std::string& name);

// A child process whose stdout can be read line by line.
class Subprocess {
 public:
  static absl::StatusOr<std::unique_ptr<Subprocess>> Start(const std::vector<std::string>& argv);
  ~Subprocess();  // SIGKILL if still running
  // The next stdout line, waiting at most `timeout`.
  absl::StatusOr<std::string> ReadLine(std::chrono::milliseconds timeout);
  void Signal(int signo);
  // Waits for exit; the exit code, or DeadlineExceeded.
  absl::StatusOr<int> Wait(std::chrono::milliseconds timeout);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string buffer_;
  bool exited_ = false;
};

// A headtrackd child process on 127.0.0.1 port 0 (gRPC and metrics), started with `flags` and
// past its ready line.
struct Headtrackd {
  std::unique_ptr<Subprocess> process;
  std::string grpc_address;
  std::string metrics_address;
  std::string health_address;  // with --health-address only
};
absl::StatusOr<Headtrackd> StartHeadtrackd(const std::vector<std::string>& flags);

// The sum of every sample of `metric` (any labels) in a Prometheus text scrape of `host_port`.
absl::StatusOr<double> ScrapeMetricSum(const std::string& host_port, const std::string& metric);

// A /proc/<pid>/status field in kB ("VmRSS", "VmHWM"), or -1.
int64_t ProcStatusKb(pid_t pid, const std::string& field);

}  // namespace headtrack::testing

#endif  // HEADTRACK_TESTS_SERVICE_SERVICE_TEST_UTIL_H_
