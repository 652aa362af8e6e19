// The thread that does the model repository's slow work: the periodic poll and the LoadModel /
// UnloadModel requests, in order, so that loading never runs on a thread that serves tracking.
// Thread safety: Post() and Stop() are thread-safe; tasks run one at a time on the loader thread.
// Errors: tasks report their own; a failed poll is retried at the next interval.
#ifndef HEADTRACK_SERVER_BACKGROUND_LOADER_H_
#define HEADTRACK_SERVER_BACKGROUND_LOADER_H_

#include <deque>
#include <functional>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/model_repository.h"

namespace headtrack::server {

class BackgroundLoader {
 public:
  // Polls `repository` every `poll_interval` (none when <= 0), starting right away.
  BackgroundLoader(ModelRepository* repository, absl::Duration poll_interval);
  ~BackgroundLoader();  // Stop()

  // A task is called once: with `run` true on the loader thread, or with `run` false (from Stop()
  // or from Post() after Stop()) when it will not run, so it can still answer its caller.
  using Task = std::function<void(bool run)>;
  void Post(Task task);
  // Finishes the running task, calls the queued ones with run=false, joins the thread.
  void Stop();

 private:
  void Loop();

  ModelRepository* const repository_;
  const absl::Duration poll_interval_;
  absl::Mutex mu_;
  std::deque<Task> tasks_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_BACKGROUND_LOADER_H_
