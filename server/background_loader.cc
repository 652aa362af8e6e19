#include "server/background_loader.h"

#include <utility>

namespace headtrack::server {

BackgroundLoader::BackgroundLoader(ModelRepository* repository, absl::Duration poll_interval)
    : repository_(repository), poll_interval_(poll_interval) {
  thread_ = std::thread([this] { Loop(); });
}

BackgroundLoader::~BackgroundLoader() { Stop(); }

void BackgroundLoader::Post(Task task) {
  {
    absl::MutexLock lock(&mu_);
    if (!stopping_) {
      tasks_.push_back(std::move(task));
      return;
    }
  }
  task(false);
}

void BackgroundLoader::Stop() {
  std::deque<Task> dropped;
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    dropped.swap(tasks_);
  }
  for (Task& task : dropped) task(false);
  if (thread_.joinable()) thread_.join();
}

void BackgroundLoader::Loop() {
  const bool polling = poll_interval_ > absl::ZeroDuration();
  absl::Time next_poll = absl::Now();
  for (;;) {
    Task task;
    bool poll = false;
    {
      absl::MutexLock lock(&mu_);
      auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return stopping_ || !tasks_.empty(); };
      if (polling) {
        mu_.AwaitWithDeadline(absl::Condition(&ready), next_poll);
      } else {
        mu_.Await(absl::Condition(&ready));
      }
      if (stopping_) return;
      if (!tasks_.empty()) {
        task = std::move(tasks_.front());
        tasks_.pop_front();
      } else {
        poll = polling && absl::Now() >= next_poll;
      }
    }
    if (task) task(true);
    if (poll) {
      repository_->Poll().IgnoreError();  // e.g. the root vanished for a moment: try again later
      next_poll = absl::Now() + poll_interval_;
    }
  }
}

}  // namespace headtrack::server
