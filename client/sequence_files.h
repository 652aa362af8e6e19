// Reads a headtrack-sequence directory as the files a Train request streams: sequence.json,
// labels.csv (when present) and depth/NNNNNN.png, as raw bytes. The server parses them.
// Thread safety: pure function (reads the file system).
// Errors: NotFound for a missing directory, sequence.json or depth/; Internal for a read failure.
#ifndef HEADTRACK_CLIENT_SEQUENCE_FILES_H_
#define HEADTRACK_CLIENT_SEQUENCE_FILES_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace headtrack::client {

// (path inside the directory, e.g. "depth/000000.png"; absolute path on this machine), sorted.
absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ListSequenceFiles(const std::string& dir);
absl::StatusOr<std::string> ReadWholeFile(const std::string& path);

}  // namespace headtrack::client

#endif  // HEADTRACK_CLIENT_SEQUENCE_FILES_H_
