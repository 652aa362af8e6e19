// Whole-file reading and atomic writing.
// Thread safety: free functions; safe from any thread (on distinct paths).
// Errors: NotFound for a missing file, Internal for an I/O failure; messages name the path.
#ifndef HEADTRACK_CORE_FILE_UTIL_H_
#define HEADTRACK_CORE_FILE_UTIL_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace headtrack {

absl::StatusOr<std::string> ReadFileToString(const std::string& path);
// Writes to `path.tmp.<pid>`, fsyncs, then renames over `path`, so readers never see a partial file.
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);
// Creates a directory and its parents; OK if it already exists.
absl::Status MakeDirs(const std::string& path);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_FILE_UTIL_H_
