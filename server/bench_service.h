// headtrack.v1.Bench: the Echo stream that measures the bare transport, with the same stream
// discipline as Track (one read and one write outstanding, at most one message held back).
// Thread safety: the service is stateless; each call's reactor guards its own state.
// Errors: none of its own; transport errors end the call.
#ifndef HEADTRACK_SERVER_BENCH_SERVICE_H_
#define HEADTRACK_SERVER_BENCH_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include "proto/headtrack.grpc.pb.h"
#include "server/metrics.h"

namespace headtrack::server {

class BenchService final : public v1::Bench::CallbackService {
 public:
  explicit BenchService(Metrics* metrics) : metrics_(metrics) {}

  grpc::ServerBidiReactor<v1::EchoMessage, v1::EchoMessage>* Echo(grpc::CallbackServerContext* context) override;

 private:
  Metrics* const metrics_;
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_BENCH_SERVICE_H_
