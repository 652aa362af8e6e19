// The registry of `headtrack` subcommands. Each cmd_*.cc registers one command at static-init time.
// Thread safety: registration happens before main(); lookups are read-only afterwards.
#ifndef HEADTRACK_TOOLS_COMMAND_H_
#define HEADTRACK_TOOLS_COMMAND_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace headtrack::tools {

// A command gets its arguments without the program and command names, and returns an exit code.
using CommandFn = std::function<int(const std::vector<std::string>& args)>;

struct Command {
  std::string name;
  std::string summary;  // one line, shown by `headtrack help`
  std::string usage;    // full usage text, shown by `headtrack help NAME` and on bad flags
  CommandFn run;
};

std::map<std::string, Command>& CommandRegistry();

struct CommandRegistrar {
  explicit CommandRegistrar(Command c) { CommandRegistry()[c.name] = std::move(c); }
};

}  // namespace headtrack::tools

#define HT_REGISTER_COMMAND(var, ...) \
  static ::headtrack::tools::CommandRegistrar var{::headtrack::tools::Command{__VA_ARGS__}}

#endif  // HEADTRACK_TOOLS_COMMAND_H_
