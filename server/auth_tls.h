// headtrackd's transport credentials: plaintext, TLS from a PEM certificate chain and key, or
// mutual TLS that also requires and verifies a client certificate signed by a PEM CA bundle.
// The files are read and checked once, at startup (OpenSSL parses them), so a bad file stops the
// server with a message naming it instead of failing every handshake later.
// Thread safety: a pure function.
// Errors: InvalidArgument naming the flag and the file: unreadable, no PEM certificate or key in
// it, an encrypted key, a key that does not belong to the certificate, an expired certificate.
#ifndef HEADTRACK_SERVER_AUTH_TLS_H_
#define HEADTRACK_SERVER_AUTH_TLS_H_

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace headtrack::server {

struct TlsFiles {
  std::string cert_file;       // --tls-cert: the server's certificate chain, leaf first
  std::string key_file;        // --tls-key: its unencrypted private key
  std::string client_ca_file;  // --tls-client-ca: CAs that sign client certificates; empty: no mTLS
};

// Insecure credentials when every file is empty; TLS (or mTLS) credentials otherwise. A key
// without a certificate, or a client CA without both, is InvalidArgument.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files);

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_AUTH_TLS_H_
