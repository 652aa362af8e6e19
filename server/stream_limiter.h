// A counting limit on open Track streams: each stream takes a slot when it opens and gives it back
// when it ends, so a configured maximum turns the next stream away with RESOURCE_EXHAUSTED instead
// of letting the server run out of memory or CPU.
// Thread safety: thread-safe (one atomic counter).
// Errors: none; TryAcquire() reports a full limit by returning false.
#ifndef HEADTRACK_SERVER_STREAM_LIMITER_H_
#define HEADTRACK_SERVER_STREAM_LIMITER_H_

#include <atomic>

namespace headtrack::server {

class StreamLimiter {
 public:
  // `max_streams` <= 0 means no limit.
  explicit StreamLimiter(int max_streams) : max_(max_streams) {}

  // Takes a slot; false (and nothing taken) when `max_streams` are open.
  bool TryAcquire() {
    int open = open_.load(std::memory_order_relaxed);
    do {
      if (max_ > 0 && open >= max_) return false;
    } while (!open_.compare_exchange_weak(open, open + 1, std::memory_order_relaxed));
    return true;
  }
  // Gives back a slot taken by a successful TryAcquire().
  void Release() { open_.fetch_sub(1, std::memory_order_relaxed); }

  int open() const { return open_.load(std::memory_order_relaxed); }
  int max() const { return max_; }

 private:
  const int max_;
  std::atomic<int> open_{0};
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_STREAM_LIMITER_H_
