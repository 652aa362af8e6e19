#include "tools/cli_util.h"

#include <cstdio>

#include "tools/progress.h"

namespace headtrack::tools {

int Fail(const std::string& command, const absl::Status& status) {
  std::fprintf(stderr, "headtrack %s: %s\n", command.c_str(), std::string(status.message()).c_str());
  return 1;
}

int Usage(const std::string& command, const std::string& message, const std::string& usage) {
  std::fprintf(stderr, "headtrack %s: %s\n\n%s\n", command.c_str(), message.c_str(), usage.c_str());
  return 2;
}

absl::StatusOr<std::vector<LabelledSequence>> LoadSequences(const std::vector<std::string>& dirs,
                                                            const std::string& label) {
  std::vector<LabelledSequence> out;
  Progress progress(label);
  for (size_t i = 0; i < dirs.size(); ++i) {
    auto s = LoadSequence(dirs[i]);
    if (!s.ok()) return s.status();
    out.push_back(std::move(*s));
    progress.Update(static_cast<int64_t>(i + 1), static_cast<int64_t>(dirs.size()), out.back().name);
  }
  progress.Finish();
  return out;
}

}  // namespace headtrack::tools
