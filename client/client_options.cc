#include "client/client_options.h"

namespace headtrack::client {

absl::Status ClientOptions::Validate() const {
  if (rpc_timeout <= absl::ZeroDuration()) return absl::InvalidArgumentError("rpc_timeout must be positive");
  if (connect_timeout <= absl::ZeroDuration()) return absl::InvalidArgumentError("connect_timeout must be positive");
  if (max_message_bytes < 1024) return absl::InvalidArgumentError("max_message_bytes must be at least 1024");
  if (load_balancing_policy != "round_robin" && load_balancing_policy != "pick_first") {
    return absl::InvalidArgumentError("load_balancing_policy must be round_robin or pick_first");
  }
  if (max_frames_in_flight < 1) return absl::InvalidArgumentError("max_frames_in_flight must be >= 1");
  if (reconnect.initial_backoff < absl::ZeroDuration() || reconnect.max_backoff < reconnect.initial_backoff) {
    return absl::InvalidArgumentError("reconnect backoff must satisfy 0 <= initial_backoff <= max_backoff");
  }
  if (reconnect.max_attempts < 0) return absl::InvalidArgumentError("reconnect.max_attempts must be >= 0");
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    return absl::InvalidArgumentError("tls.cert_file and tls.key_file must be given together");
  }
  if (!bearer_token.empty() && !bearer_token_file.empty()) {
    return absl::InvalidArgumentError("give bearer_token or bearer_token_file, not both");
  }
  for (char c : bearer_token) {
    if (static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7e) {
      return absl::InvalidArgumentError("bearer_token must be printable ASCII without spaces");
    }
  }
  return absl::OkStatus();
}

}  // namespace headtrack::client
