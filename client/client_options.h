// Options of the headtrack client library: deadlines, message size, load balancing, the track
// stream's reconnection policy, TLS and the bearer token. Every default is documented where it is
// declared.
// Thread safety: a plain value.
// Errors: Validate() returns InvalidArgument naming the bad field.
#ifndef HEADTRACK_CLIENT_CLIENT_OPTIONS_H_
#define HEADTRACK_CLIENT_CLIENT_OPTIONS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace headtrack::client {

struct ReconnectOptions {
  // Re-open a Track stream that ends with UNAVAILABLE (server restart, drain, connection age),
  // re-send the configuration and every unanswered frame (each at most once more).
  bool enabled = true;
  // Wait before the first attempt; doubles per failed attempt up to max_backoff.
  absl::Duration initial_backoff = absl::Milliseconds(50);
  absl::Duration max_backoff = absl::Seconds(2);
  // Consecutive failed attempts before the stream gives up with UNAVAILABLE; 0 never gives up. An
  // attempt that connects counts as failed until the new call delivers an answer, so a server
  // that accepts connections and fails every call is given up on too.
  int max_attempts = 20;
};

struct TlsOptions {
  // Connect with TLS. Also implied by setting any field below.
  bool enabled = false;
  // PEM CAs that sign the server's certificate; empty: gRPC's default roots (the system's).
  std::string root_ca_file;
  // Mutual TLS: this client's PEM certificate chain and unencrypted key, both or neither.
  std::string cert_file;
  std::string key_file;
  // Verify the server's certificate against this name instead of the target's host, e.g. a
  // Service name when dialing a pod's IP.
  std::string server_name_override;

  bool active() const {
    return enabled || !root_ca_file.empty() || !cert_file.empty() || !key_file.empty() ||
           !server_name_override.empty();
  }
};

struct ClientOptions {
  // Deadline of every unary call (TrackFrame, model calls).
  absl::Duration rpc_timeout = absl::Seconds(10);
  // How long opening (or re-opening) a stream waits for a connection.
  absl::Duration connect_timeout = absl::Seconds(10);
  // Largest message sent or received; match the server's --max-message-bytes.
  int max_message_bytes = 8 << 20;
  // gRPC load-balancing policy within each target (e.g. over the addresses a dns:/// name resolves
  // to): "round_robin" spreads streams over replicas, "pick_first" sticks to one.
  std::string load_balancing_policy = "round_robin";
  // Frames a Track stream may have unanswered; Send() blocks beyond this (backpressure).
  int max_frames_in_flight = 16;
  ReconnectOptions reconnect;
  TlsOptions tls;
  // Sent as "authorization: Bearer <token>" metadata on every call the client makes, including
  // re-opened Track streams and calls on NextChannel(). Either the token itself or a file holding it
  // (whitespace trimmed, read by Client::Create); at most one of the two. Without TLS the token
  // crosses the network in plaintext.
  std::string bearer_token;
  std::string bearer_token_file;

  absl::Status Validate() const;
};

}  // namespace headtrack::client

#endif  // HEADTRACK_CLIENT_CLIENT_OPTIONS_H_
