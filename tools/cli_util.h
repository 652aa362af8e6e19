// Helpers shared by the `headtrack` commands: error printing and loading sequences with progress.
// Thread safety: call from the main thread.
#ifndef HEADTRACK_TOOLS_CLI_UTIL_H_
#define HEADTRACK_TOOLS_CLI_UTIL_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dataset.h"

namespace headtrack::tools {

// Prints "headtrack CMD: <message>" to stderr and returns exit code 1 (2 for bad usage).
int Fail(const std::string& command, const absl::Status& status);
int Usage(const std::string& command, const std::string& message, const std::string& usage);

// Loads each directory with a progress line per sequence.
absl::StatusOr<std::vector<LabelledSequence>> LoadSequences(const std::vector<std::string>& dirs,
                                                            const std::string& label);

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_CLI_UTIL_H_
