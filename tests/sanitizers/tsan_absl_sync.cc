// ThreadSanitizer annotations for an uninstrumented Abseil (Debian's libabsl is not built with
// -fsanitize=thread). absl::Mutex, absl::CondVar, absl::Notification and absl::BlockingCounter
// synchronize through atomics and futexes inside libabsl_synchronization.so, which ThreadSanitizer
// cannot see, so every access to data they guard would be reported as a race. This library is linked
// into every executable of the TSan build ahead of libabsl (see scripts/sanitize.sh), so it
// interposes their exported entry points: it calls the real ones (looked up with dlsym(RTLD_NEXT))
// and tells ThreadSanitizer the acquire and release they imply (__tsan_acquire / __tsan_release on
// the object), as Abseil does itself when it is built with ThreadSanitizer. gRPC's own locks are
// absl::Mutex too, so they are covered as well.
//
// Build it with -fsanitize=thread, so that TSan's ignore_noninstrumented_modules does not skip it.
// Thread safety: the forwarding pointers are resolved once, under function-local statics.
// Errors: a missing real function aborts with a message naming it.
#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "absl/base/options.h"
#include "absl/synchronization/blocking_counter.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

extern "C" {
void __tsan_acquire(void* addr) __attribute__((weak));
void __tsan_release(void* addr) __attribute__((weak));
}

namespace {

#define HT_STR2(x) #x
#define HT_STR(x) HT_STR2(x)

void Acquire(const void* p) {
  if (__tsan_acquire != nullptr) __tsan_acquire(const_cast<void*>(p));
}
void Release(const void* p) {
  if (__tsan_release != nullptr) __tsan_release(const_cast<void*>(p));
}

// The mangled name "_ZN4absl<len><inline namespace><rest>" of an Abseil function.
std::string AbslSymbol(const char* prefix, const char* rest) {
  const char* ns = HT_STR(ABSL_OPTION_INLINE_NAMESPACE_NAME);
  return std::string(prefix) + "4absl" + std::to_string(std::strlen(ns)) + ns + rest;
}

void* Real(const char* prefix, const char* rest) {
  const std::string name = AbslSymbol(prefix, rest);
  void* f = dlsym(RTLD_NEXT, name.c_str());
  if (f == nullptr) {
    std::fprintf(stderr, "tsan_absl_sync: no real %s\n", name.c_str());
    std::abort();
  }
  return f;
}

// REAL("_ZN" or "_ZNK", "mangled rest", function pointer type): the real function, resolved on first
// use. The type comes last because it may contain commas.
#define REAL(prefix, rest, ...)                                   \
  ([]() {                                                         \
    using Fn = __VA_ARGS__;                                       \
    static const Fn f = reinterpret_cast<Fn>(Real(prefix, rest)); \
    return f;                                                     \
  }())

// Abseil evaluates a waiter's Condition with the mutex held, but on any thread: the waiter's before
// it blocks, or the one unlocking. Each evaluation is therefore annotated as its own critical
// section (acquire, evaluate, release), so that the guarded data it reads is ordered with the
// writes of the other holders.
//
// The waiter publishes the AnnotatedCondition itself (Publish(), a release on its address, before
// the real wait enqueues it) and each evaluation first acquires it: a waiter that enters through
// LockWhen* holds no lock yet, and otherwise an unlocking thread's read of the waiter's stack, where
// this object lives, is reported against whatever the waiter last wrote at that address.
struct AnnotatedCondition {
  const absl::Condition* cond;
  const absl::Mutex* mu;

  void Publish() const { Release(this); }

  static bool Eval(void* arg) {
    Acquire(arg);
    const auto* self = static_cast<const AnnotatedCondition*>(arg);
    Acquire(self->mu);
    const bool r = self->cond->Eval();
    Release(self->mu);
    return r;
  }
};

}  // namespace

namespace absl {
ABSL_NAMESPACE_BEGIN

void Mutex::Lock() {
  REAL("_ZN", "5Mutex4LockEv", void (*)(Mutex*))(this);
  Acquire(this);
}
void Mutex::Unlock() {
  Release(this);
  REAL("_ZN", "5Mutex6UnlockEv", void (*)(Mutex*))(this);
}
bool Mutex::TryLock() {
  const bool locked = REAL("_ZN", "5Mutex7TryLockEv", bool (*)(Mutex*))(this);
  if (locked) Acquire(this);
  return locked;
}
void Mutex::ReaderLock() {
  REAL("_ZN", "5Mutex10ReaderLockEv", void (*)(Mutex*))(this);
  Acquire(this);
}
void Mutex::ReaderUnlock() {
  Release(this);
  REAL("_ZN", "5Mutex12ReaderUnlockEv", void (*)(Mutex*))(this);
}
bool Mutex::ReaderTryLock() {
  const bool locked = REAL("_ZN", "5Mutex13ReaderTryLockEv", bool (*)(Mutex*))(this);
  if (locked) Acquire(this);
  return locked;
}
void Mutex::LockWhen(const Condition& cond) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  REAL("_ZN", "5Mutex8LockWhenERKNS0_9ConditionE", void (*)(Mutex*, const Condition&))(this, wrapped);
  Acquire(this);
}
void Mutex::ReaderLockWhen(const Condition& cond) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  REAL("_ZN", "5Mutex14ReaderLockWhenERKNS0_9ConditionE", void (*)(Mutex*, const Condition&))(this, wrapped);
  Acquire(this);
}
bool Mutex::LockWhenWithTimeout(const Condition& cond, Duration timeout) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  const bool r = REAL("_ZN", "5Mutex19LockWhenWithTimeoutERKNS0_9ConditionENS0_8DurationE",
                      bool (*)(Mutex*, const Condition&, Duration))(this, wrapped, timeout);
  Acquire(this);  // held on return either way
  return r;
}
bool Mutex::LockWhenWithDeadline(const Condition& cond, Time deadline) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  const bool r = REAL("_ZN", "5Mutex20LockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE",
                      bool (*)(Mutex*, const Condition&, Time))(this, wrapped, deadline);
  Acquire(this);
  return r;
}
bool Mutex::ReaderLockWhenWithTimeout(const Condition& cond, Duration timeout) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  const bool r = REAL("_ZN", "5Mutex25ReaderLockWhenWithTimeoutERKNS0_9ConditionENS0_8DurationE",
                      bool (*)(Mutex*, const Condition&, Duration))(this, wrapped, timeout);
  Acquire(this);
  return r;
}
bool Mutex::ReaderLockWhenWithDeadline(const Condition& cond, Time deadline) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  const bool r = REAL("_ZN", "5Mutex26ReaderLockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE",
                      bool (*)(Mutex*, const Condition&, Time))(this, wrapped, deadline);
  Acquire(this);
  return r;
}
// Await releases the mutex while it waits and holds it again on return.
void Mutex::Await(const Condition& cond) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  Release(this);
  REAL("_ZN", "5Mutex5AwaitERKNS0_9ConditionE", void (*)(Mutex*, const Condition&))(this, wrapped);
  Acquire(this);
}
bool Mutex::AwaitWithTimeout(const Condition& cond, Duration timeout) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  Release(this);
  const bool r = REAL("_ZN", "5Mutex16AwaitWithTimeoutERKNS0_9ConditionENS0_8DurationE",
                      bool (*)(Mutex*, const Condition&, Duration))(this, wrapped, timeout);
  Acquire(this);
  return r;
}
bool Mutex::AwaitWithDeadline(const Condition& cond, Time deadline) {
  AnnotatedCondition annotated{&cond, this};
  const Condition wrapped(&AnnotatedCondition::Eval, &annotated);
  annotated.Publish();
  Release(this);
  const bool r = REAL("_ZN", "5Mutex17AwaitWithDeadlineERKNS0_9ConditionENS0_4TimeE",
                      bool (*)(Mutex*, const Condition&, Time))(this, wrapped, deadline);
  Acquire(this);
  return r;
}

void CondVar::Wait(Mutex* mu) {
  Release(mu);
  REAL("_ZN", "7CondVar4WaitEPNS0_5MutexE", void (*)(CondVar*, Mutex*))(this, mu);
  Acquire(mu);
}
bool CondVar::WaitWithTimeout(Mutex* mu, Duration timeout) {
  Release(mu);
  const bool r = REAL("_ZN", "7CondVar15WaitWithTimeoutEPNS0_5MutexENS0_8DurationE",
                      bool (*)(CondVar*, Mutex*, Duration))(this, mu, timeout);
  Acquire(mu);
  return r;
}
bool CondVar::WaitWithDeadline(Mutex* mu, Time deadline) {
  Release(mu);
  const bool r = REAL("_ZN", "7CondVar16WaitWithDeadlineEPNS0_5MutexENS0_4TimeE", bool (*)(CondVar*, Mutex*, Time))(
      this, mu, deadline);
  Acquire(mu);
  return r;
}

// HasBeenNotified() is inline (an acquire load of the flag, instrumented in the caller), so Notify
// releases both the object and that flag, which follows the Mutex member.
void Notification::Notify() {
  Release(this);
  Release(reinterpret_cast<const char*>(this) + sizeof(Mutex));
  REAL("_ZN", "12Notification6NotifyEv", void (*)(Notification*))(this);
}
void Notification::WaitForNotification() const {
  REAL("_ZNK", "12Notification19WaitForNotificationEv", void (*)(const Notification*))(this);
  Acquire(this);
}
bool Notification::WaitForNotificationWithTimeout(Duration timeout) const {
  const bool r = REAL("_ZNK", "12Notification30WaitForNotificationWithTimeoutENS0_8DurationE",
                      bool (*)(const Notification*, Duration))(this, timeout);
  if (r) Acquire(this);
  return r;
}
bool Notification::WaitForNotificationWithDeadline(Time deadline) const {
  const bool r = REAL("_ZNK", "12Notification31WaitForNotificationWithDeadlineENS0_4TimeE",
                      bool (*)(const Notification*, Time))(this, deadline);
  if (r) Acquire(this);
  return r;
}

bool BlockingCounter::DecrementCount() {
  Release(this);
  return REAL("_ZN", "15BlockingCounter14DecrementCountEv", bool (*)(BlockingCounter*))(this);
}
void BlockingCounter::Wait() {
  REAL("_ZN", "15BlockingCounter4WaitEv", void (*)(BlockingCounter*))(this);
  Acquire(this);
}

ABSL_NAMESPACE_END
}  // namespace absl
