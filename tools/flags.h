// A small command-line parser: `--name value`, `--name=value`, boolean `--name`, and positionals.
// Thread safety: not thread-safe; one parser per command invocation.
// Errors: Parse() returns InvalidArgument for an unknown flag or a missing value, naming the flag.
#ifndef HEADTRACK_TOOLS_FLAGS_H_
#define HEADTRACK_TOOLS_FLAGS_H_

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace headtrack::tools {

class FlagParser {
 public:
  // Declares a flag that takes a value. `repeatable` flags may be given several times.
  FlagParser& Value(const std::string& name, bool repeatable = false);
  // Declares a boolean flag (present or absent; `--name=false` is also accepted).
  FlagParser& Bool(const std::string& name);

  absl::Status Parse(const std::vector<std::string>& args);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::string Get(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> GetAll(const std::string& name) const;
  bool GetBool(const std::string& name) const;
  absl::StatusOr<int> GetInt(const std::string& name, int fallback) const;
  absl::StatusOr<double> GetDouble(const std::string& name, double fallback) const;
  // Parses "WxH".
  absl::StatusOr<std::pair<int, int>> GetSize(const std::string& name, std::pair<int, int> fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::set<std::string> value_flags_, repeatable_, bool_flags_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
};

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_FLAGS_H_
