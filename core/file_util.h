// Whole-file reading and atomic writing.
// Thread safety: free functions; safe from any thread (on distinct paths).
// Errors: NotFound for a missing file or directory, PermissionDenied when access is refused, Internal
// for any other I/O failure; messages name the path.
#ifndef HEADTRACK_CORE_FILE_UTIL_H_
#define HEADTRACK_CORE_FILE_UTIL_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace headtrack {

// Reads the whole file. InvalidArgument when `path` is a directory.
absl::StatusOr<std::string> ReadFileToString(const std::string& path);
// Writes to `path.tmp.<pid>`, fsyncs, then renames over `path`, so readers never see a partial file.
// Errors name `path`, not the temporary file.
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);
// Creates a directory and its parents; OK if it already exists.
absl::Status MakeDirs(const std::string& path);

// Returns the names (not paths) of the entries of `dir`, sorted, without "." and "..".
absl::StatusOr<std::vector<std::string>> ListDirectory(const std::string& dir);
// True when `path` exists (file, directory or anything else).
bool PathExists(const std::string& path);
// True when `path` exists and is a directory.
bool IsDirectory(const std::string& path);
// Joins two path parts with exactly one '/' between them; returns `b` alone when `a` is empty.
std::string JoinPath(const std::string& a, const std::string& b);
// The last component of `path`, ignoring trailing slashes: "a/b/" -> "b", "/" -> "".
std::string PathBasename(const std::string& path);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_FILE_UTIL_H_
