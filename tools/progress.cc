#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>

namespace headtrack::tools {

Progress::Progress(std::string label)
    : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { Finish(); }

void Progress::Update(int64_t done, int64_t total, const std::string& detail) {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_ || total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double frac = static_cast<double>(done) / static_cast<double>(total);
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (done < total && now - last_draw_ < std::chrono::milliseconds(80)) return;
    last_draw_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%% %lld/%lld %.1fs %s\033[K", label_.c_str(), bar.c_str(),
                 static_cast<int>(frac * 100), static_cast<long long>(done), static_cast<long long>(total),
                 elapsed_s, detail.c_str());
  } else {
    const int decile = static_cast<int>(frac * 10);
    if (decile == last_decile_ && done < total) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %lld/%lld (%d%%) %.1fs %s\n", label_.c_str(), static_cast<long long>(done),
                 static_cast<long long>(total), static_cast<int>(frac * 100), elapsed_s, detail.c_str());
  }
  std::fflush(stderr);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (tty_ && last_draw_.time_since_epoch().count() != 0) std::fprintf(stderr, "\n");
}

}  // namespace headtrack::tools
