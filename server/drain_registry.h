// The set of open long-lived calls (Track and Train streams) that a graceful shutdown must end:
// on drain each is asked to answer what it has and finish with UNAVAILABLE, and new ones are refused.
// Thread safety: thread-safe. DrainAll() calls BeginDrain() with the registry locked, so a call
// cannot unregister (and be deleted) while it is being drained; BeginDrain() must not call back
// into the registry.
// Errors: none.
#ifndef HEADTRACK_SERVER_DRAIN_REGISTRY_H_
#define HEADTRACK_SERVER_DRAIN_REGISTRY_H_

#include <set>

#include "absl/synchronization/mutex.h"

namespace headtrack::server {

class Drainable {
 public:
  virtual ~Drainable() = default;
  // Stop reading, answer what has been read, then finish with UNAVAILABLE. Must not block.
  virtual void BeginDrain() = 0;
};

class DrainRegistry {
 public:
  // False (and the call is not added) once draining has begun.
  bool Add(Drainable* call);
  void Remove(Drainable* call);
  void DrainAll();
  bool draining() const;
  int size() const;

 private:
  mutable absl::Mutex mu_;
  std::set<Drainable*> calls_ ABSL_GUARDED_BY(mu_);
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_DRAIN_REGISTRY_H_
