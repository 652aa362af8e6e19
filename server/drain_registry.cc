#include "server/drain_registry.h"

namespace headtrack::server {

bool DrainRegistry::Add(Drainable* call) {
  absl::MutexLock lock(&mu_);
  if (draining_) return false;
  calls_.insert(call);
  return true;
}

void DrainRegistry::Remove(Drainable* call) {
  absl::MutexLock lock(&mu_);
  calls_.erase(call);
}

void DrainRegistry::DrainAll() {
  absl::MutexLock lock(&mu_);
  draining_ = true;
  for (Drainable* call : calls_) call->BeginDrain();
}

void DrainRegistry::EndStalled(absl::Time now, absl::Duration limit) {
  absl::MutexLock lock(&mu_);
  for (Drainable* call : calls_) call->EndIfStalled(now, limit);
}

bool DrainRegistry::draining() const {
  absl::MutexLock lock(&mu_);
  return draining_;
}

int DrainRegistry::size() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(calls_.size());
}

}  // namespace headtrack::server
