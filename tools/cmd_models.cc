// headtrack models: inspect and manage the models of a headtrackd server.
#include <string>
#include <vector>

#include "tools/cli_util.h"
#include "tools/cmd_remote.h"
#include "tools/command.h"
#include "tools/flags.h"

namespace headtrack::tools {

int RunRemoteModels(const FlagParser& flags);

namespace {

constexpr char kUsage[] = R"(usage: headtrack models --server HOST:PORT [list | get NAME | load NAME | unload NAME]

Lists a server's models with their versions and states (LOADING, AVAILABLE, FAILED, UNLOADING),
shows one model's metadata, or loads / unloads a model from the server's repository.

flags:
  --server HOST:PORT    the headtrackd server (required)
  --version N           get: that version instead of the latest; unload: only that version)" HT_REMOTE_SECURITY_USAGE;

int RunModels(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("server").Value("version");
  DeclareRemoteSecurityFlags(flags);
  if (auto s = flags.Parse(args); !s.ok()) return Usage("models", std::string(s.message()), kUsage);
  if (!flags.Has("server")) return Usage("models", "--server HOST:PORT is required", kUsage);
  const std::vector<std::string>& p = flags.positionals();
  if (p.size() > 2 || (!p.empty() && p[0] != "list" && p[0] != "get" && p[0] != "load" && p[0] != "unload") ||
      (!p.empty() && p[0] == "list" && p.size() != 1) || (!p.empty() && p[0] != "list" && p.size() != 2)) {
    return Usage("models", "expected list, get NAME, load NAME or unload NAME", kUsage);
  }
  return RunRemoteModels(flags);
}

}  // namespace

HT_REGISTER_COMMAND(kModelsCommand, "models", "list, inspect, load and unload a server's models", kUsage, RunModels);

}  // namespace headtrack::tools
