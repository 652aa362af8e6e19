// headtrack.v1.Bench: the Echo stream that measures the bare transport, with the same stream
// discipline as Track (one read and one write outstanding, at most one message held back), and
// the same drain: Echo streams are in the drain registry, so a graceful shutdown stops their reads,
// lets them write the echoes of what they have read, then ends them with UNAVAILABLE.
// Thread safety: the service is stateless; each call's reactor guards its own state.
// Errors: UNAVAILABLE on drain (and for a stream opened once draining has begun); transport errors
// end the call.
#ifndef HEADTRACK_SERVER_BENCH_SERVICE_H_
#define HEADTRACK_SERVER_BENCH_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include "proto/headtrack.grpc.pb.h"
#include "server/drain_registry.h"
#include "server/metrics.h"

namespace headtrack::server {

class BenchService final : public v1::Bench::CallbackService {
 public:
  // `metrics` may be null; `drain` (may be null: never drained) must outlive every Echo stream.
  BenchService(Metrics* metrics, DrainRegistry* drain) : metrics_(metrics), drain_(drain) {}

  grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* Echo(grpc::CallbackServerContext* context) override;

 private:
  Metrics* const metrics_;
  DrainRegistry* const drain_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_BENCH_SERVICE_H_
