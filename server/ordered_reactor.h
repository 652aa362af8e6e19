// OrderedBidiReactor: a grpc::ServerBidiReactor that tells ThreadSanitizer the order gRPC's callback
// API guarantees between a reactor's operations and their reactions:
//   - a StartRead happens before the OnReadDone that completes it;
//   - a StartWrite happens before the OnWriteDone that completes it;
//   - Finish, and every reaction, happen before OnDone.
// gRPC keeps these promises through its core's completion queues, which Debian's uninstrumented
// libgrpc hides from TSan; without the annotations, a field that one OnReadDone writes and the next
// one reads (on another gRPC thread) is reported as a race. Only these promised edges are
// annotated, one synchronization address per kind of operation, so reads and writes in flight at
// the same time are still checked against each other.
//
// Use: derive from it instead of ServerBidiReactor; StartRead, StartWrite and Finish (called
// unqualified) then go through it. Call ReadCompleted() first in OnReadDone, WriteCompleted() first
// in OnWriteDone and AllCompleted() first in OnDone. Outside TSan builds these compile to nothing.
#ifndef HEADTRACK_SERVER_ORDERED_REACTOR_H_
#define HEADTRACK_SERVER_ORDERED_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <utility>

#if defined(__SANITIZE_THREAD__)
#define HEADTRACK_TSAN_ANNOTATIONS 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define HEADTRACK_TSAN_ANNOTATIONS 1
#endif
#endif

#ifdef HEADTRACK_TSAN_ANNOTATIONS
#include <sanitizer/tsan_interface.h>
#endif

namespace headtrack::server {

template <class Request, class Response>
class OrderedBidiReactor : public grpc::ServerBidiReactor<Request, Response> {
  using Base = grpc::ServerBidiReactor<Request, Response>;

 protected:
  void StartRead(Request* request) {
    Release(&read_);
    Base::StartRead(request);
  }
  void StartWrite(const Response* response) {
    Release(&write_);
    Base::StartWrite(response);
  }
  void Finish(grpc::Status status) {
    Release(&done_);
    Base::Finish(std::move(status));
  }

  void ReadCompleted() { Acquire(&read_); }
  void WriteCompleted() { Acquire(&write_); }
  void AllCompleted() {
    Acquire(&read_);
    Acquire(&write_);
    Acquire(&done_);
  }

 private:
#ifdef HEADTRACK_TSAN_ANNOTATIONS
  static void Release(char* address) { __tsan_release(address); }
  static void Acquire(char* address) { __tsan_acquire(address); }
#else
  static void Release(char*) {}
  static void Acquire(char*) {}
#endif

  // Addresses only: TSan keys its synchronization objects by them.
  char read_ = 0, write_ = 0, done_ = 0;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_ORDERED_REACTOR_H_
