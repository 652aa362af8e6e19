// A thread that ends streams whose client stopped reading: every quarter of the limit (at least
// 50 ms, at most 1 s) it asks each open call of a DrainRegistry to cancel itself when one of its
// responses has waited longer than the limit to be taken. Without it, a client that keeps its
// connection alive but never reads would hold its stream, and its --max-streams slot, forever.
// Thread safety: construct and destroy from one thread; the sweep runs on the watchdog's thread.
// Errors: none.
#ifndef HEADTRACK_SERVER_STALL_WATCHDOG_H_
#define HEADTRACK_SERVER_STALL_WATCHDOG_H_

#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "server/drain_registry.h"

namespace headtrack::server {

class StallWatchdog {
 public:
  // `calls` must outlive the watchdog. A zero or negative `limit` starts no thread.
  StallWatchdog(DrainRegistry* calls, absl::Duration limit);
  ~StallWatchdog();  // stops and joins the thread

  StallWatchdog(const StallWatchdog&) = delete;
  StallWatchdog& operator=(const StallWatchdog&) = delete;

 private:
  void Loop();

  DrainRegistry* const calls_;
  const absl::Duration limit_;
  absl::Notification stop_;
  std::thread thread_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_STALL_WATCHDOG_H_
