// What the --server forms of the CLI share (track, train, models, bench): the TLS and bearer-token
// flags, and the entry points of cmd_remote.cc.
//   --tls                 TLS with the system's root CAs
//   --tls-ca FILE         TLS, trusting the PEM CAs in FILE
//   --tls-cert FILE --tls-key FILE   mutual TLS: this client's certificate chain and key
//   --tls-server-name N   verify the server's certificate against N instead of the host
//   --token-file FILE     send the token in FILE as "authorization: Bearer <token>"
// Thread safety: call from the main thread.
// Errors: ClientOptionsFromFlags() returns InvalidArgument for a --tls-cert without --tls-key (or
// the reverse); unreadable files are reported by client::Client::Create, naming the file.
#ifndef HEADTRACK_TOOLS_CMD_REMOTE_H_
#define HEADTRACK_TOOLS_CMD_REMOTE_H_

#include "tools/flags.h"

#ifdef HEADTRACK_HAVE_CLIENT
#include "absl/status/statusor.h"
#include "client/client_options.h"
#endif

// The usage lines of the flags below, to append to a command's usage text.
#define HT_REMOTE_SECURITY_USAGE                                                         \
  "\n  --tls                 connect with TLS (system root CAs)"                         \
  "\n  --tls-ca FILE         connect with TLS, trusting the PEM CAs in FILE"             \
  "\n  --tls-cert FILE       mutual TLS: this client's PEM certificate (with --tls-key)" \
  "\n  --tls-key FILE        its unencrypted PEM key"                                    \
  "\n  --tls-server-name N   expect N in the server's certificate instead of the host"   \
  "\n  --token-file FILE     bearer token (trimmed) sent with every call"

namespace headtrack::tools {

inline void DeclareRemoteSecurityFlags(FlagParser& flags) {
  flags.Bool("tls").Value("tls-ca").Value("tls-cert").Value("tls-key").Value("tls-server-name").Value("token-file");
}

// The first of the flags above that is set, or "" when none is: without --server they would be
// ignored, so commands that also run locally refuse them there.
inline std::string FirstRemoteSecurityFlag(const FlagParser& flags) {
  for (const char* name : {"tls", "tls-ca", "tls-cert", "tls-key", "tls-server-name", "token-file"}) {
    if (flags.Has(name)) return std::string("--") + name;
  }
  return "";
}

#ifdef HEADTRACK_HAVE_CLIENT
// `options` with the flags above applied.
absl::StatusOr<client::ClientOptions> ClientOptionsFromFlags(const FlagParser& flags,
                                                             client::ClientOptions options = {});
#endif

int RunRemoteTrack(const FlagParser& flags);
int RunRemoteTrain(const FlagParser& flags);
int RunRemoteModels(const FlagParser& flags);

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_CMD_REMOTE_H_
