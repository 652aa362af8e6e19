// `headtrack`: simulate, convert, train, track, evaluate, render and benchmark head tracking.
#include <cstdio>
#include <string>
#include <vector>

#include "tools/command.h"

namespace headtrack::tools {

std::map<std::string, Command>& CommandRegistry() {
  static auto* registry = new std::map<std::string, Command>();
  return *registry;
}

namespace {

void PrintHelp() {
  std::printf("usage: headtrack COMMAND [flags]\n\ncommands:\n");
  for (const auto& [name, cmd] : CommandRegistry()) {
    std::printf("  %-12s %s\n", name.c_str(), cmd.summary.c_str());
  }
  std::printf("\n`headtrack help COMMAND` shows a command's flags.\n");
}

}  // namespace
}  // namespace headtrack::tools

int main(int argc, char** argv) {
  using headtrack::tools::CommandRegistry;
  if (argc < 2 || std::string(argv[1]) == "help" || std::string(argv[1]) == "--help" ||
      std::string(argv[1]) == "-h") {
    if (argc >= 3) {
      auto it = CommandRegistry().find(argv[2]);
      if (it != CommandRegistry().end()) {
        std::printf("%s\n", it->second.usage.c_str());
        return 0;
      }
      std::fprintf(stderr, "headtrack: unknown command '%s'\n\n", argv[2]);
      headtrack::tools::PrintHelp();
      return 2;
    }
    headtrack::tools::PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  auto it = CommandRegistry().find(argv[1]);
  if (it == CommandRegistry().end()) {
    std::fprintf(stderr, "headtrack: unknown command '%s'\n\n", argv[1]);
    headtrack::tools::PrintHelp();
    return 2;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", it->second.usage.c_str());
      return 0;
    }
  }
  return it->second.run(args);
}
