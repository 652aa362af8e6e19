// The one place where absl::Status codes become gRPC codes (and names for metric labels).
// Thread safety: pure functions.
// Errors: none; every canonical code maps to the gRPC code with the same meaning and number.
#ifndef HEADTRACK_SERVER_STATUS_UTIL_H_
#define HEADTRACK_SERVER_STATUS_UTIL_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace headtrack::server {

grpc::StatusCode ToGrpcCode(absl::StatusCode code);
grpc::Status ToGrpcStatus(const absl::Status& status);
// "OK", "CANCELLED", ..., "UNAUTHENTICATED": a fixed set, safe as a metric label.
const char* GrpcCodeName(grpc::StatusCode code);

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_STATUS_UTIL_H_
