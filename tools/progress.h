// Progress reporting for long jobs: a redrawn bar on a terminal, plain lines otherwise.
// Thread safety: Update() may be called from any thread; output is serialized.
#ifndef HEADTRACK_TOOLS_PROGRESS_H_
#define HEADTRACK_TOOLS_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace headtrack::tools {

class Progress {
 public:
  // Writes to stderr. `label` prefixes every line, e.g. "simulate".
  explicit Progress(std::string label);
  ~Progress();
  // Reports `done` of `total` units. Plain mode prints at most every 10 % (and at the end).
  void Update(int64_t done, int64_t total, const std::string& detail = "");
  // Ends the bar (prints a newline on a terminal).
  void Finish();

 private:
  std::string label_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_PROGRESS_H_
