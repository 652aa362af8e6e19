// The set of open long-lived calls (Track, Train and Echo streams) that a graceful shutdown must end:
// on drain each is asked to answer what it has and finish with UNAVAILABLE, and new ones are refused.
// The same set is swept for calls whose client stopped reading (EndStalled()).
// Thread safety: thread-safe. DrainAll() and EndStalled() call into the calls with the registry
// locked, so a call cannot unregister (and be deleted) meanwhile; what they call must not call back
// into the registry.
// Errors: none.
#ifndef HEADTRACK_SERVER_DRAIN_REGISTRY_H_
#define HEADTRACK_SERVER_DRAIN_REGISTRY_H_

#include <set>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace headtrack::server {

class Drainable {
 public:
  virtual ~Drainable() = default;
  // Stop reading, answer what has been read, then finish with UNAVAILABLE. Must not block.
  virtual void BeginDrain() = 0;
  // Cancel the call if a response has waited more than `limit` for the client to take it (the
  // client stopped reading, so flow control holds the write). Must not block. Default: never.
  virtual void EndIfStalled(absl::Time /*now*/, absl::Duration /*limit*/) {}
};

class DrainRegistry {
 public:
  // False (and the call is not added) once draining has begun.
  bool Add(Drainable* call);
  void Remove(Drainable* call);
  void DrainAll();
  // EndIfStalled(now, limit) on every call.
  void EndStalled(absl::Time now, absl::Duration limit);
  bool draining() const;
  int size() const;

 private:
  mutable absl::Mutex mu_;
  std::set<Drainable*> calls_ ABSL_GUARDED_BY(mu_);
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_DRAIN_REGISTRY_H_
