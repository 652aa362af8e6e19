#include "server/stall_watchdog.h"

#include <algorithm>

namespace headtrack::server {

StallWatchdog::StallWatchdog(DrainRegistry* calls, absl::Duration limit) : calls_(calls), limit_(limit) {
  if (limit_ > absl::ZeroDuration()) thread_ = std::thread([this] { Loop(); });
}

StallWatchdog::~StallWatchdog() {
  stop_.Notify();
  if (thread_.joinable()) thread_.join();
}

void StallWatchdog::Loop() {
  const absl::Duration period = std::clamp(limit_ / 4, absl::Milliseconds(50), absl::Seconds(1));
  while (!stop_.WaitForNotificationWithTimeout(period)) calls_->EndStalled(absl::Now(), limit_);
}

}  // namespace headtrack::server
