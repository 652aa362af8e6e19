// Remote (--server) entry points when the binary is built without the client library.
#ifndef HEADTRACK_HAVE_CLIENT
#include <cstdio>

#include "tools/flags.h"

namespace headtrack::tools {

static int NoClient() {
  std::fprintf(stderr, "headtrack: this build has no client library (configured with HEADTRACK_BUILD_SERVICE=OFF)\n");
  return 1;
}
int RunRemoteTrack(const FlagParser&) { return NoClient(); }
int RunRemoteTrain(const FlagParser&) { return NoClient(); }
int RunRemoteModels(const FlagParser&) { return NoClient(); }

}  // namespace headtrack::tools
#endif
