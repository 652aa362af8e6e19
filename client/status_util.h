// The client's one place where gRPC statuses become absl::Status (the same canonical codes).
// Thread safety: pure functions.
// Errors: none.
#ifndef HEADTRACK_CLIENT_STATUS_UTIL_H_
#define HEADTRACK_CLIENT_STATUS_UTIL_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace headtrack::client {

absl::StatusCode FromGrpcCode(grpc::StatusCode code);
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace headtrack::client

#endif  // HEADTRACK_CLIENT_STATUS_UTIL_H_
