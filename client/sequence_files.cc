#include "client/sequence_files.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace headtrack::client {

namespace fs = std::filesystem;

absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ListSequenceFiles(const std::string& dir) {
  std::error_code ec;
  const fs::path root(dir);
  if (!fs::is_directory(root, ec)) return absl::NotFoundError(absl::StrCat(dir, ": no such directory"));
  if (!fs::is_regular_file(root / "sequence.json", ec)) {
    return absl::NotFoundError(absl::StrCat(dir, ": no sequence.json"));
  }
  if (!fs::is_directory(root / "depth", ec)) return absl::NotFoundError(absl::StrCat(dir, ": no depth/ directory"));
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back("sequence.json", (root / "sequence.json").string());
  if (fs::is_regular_file(root / "labels.csv", ec)) files.emplace_back("labels.csv", (root / "labels.csv").string());
  std::vector<std::pair<std::string, std::string>> frames;
  for (const fs::directory_entry& e : fs::directory_iterator(root / "depth", ec)) {
    const std::string name = e.path().filename().string();
    if (absl::EndsWith(name, ".png") && e.is_regular_file(ec)) frames.emplace_back("depth/" + name, e.path().string());
  }
  if (ec) return absl::InternalError(absl::StrCat(dir, "/depth: ", ec.message()));
  std::sort(frames.begin(), frames.end());
  files.insert(files.end(), frames.begin(), frames.end());
  return files;
}

absl::StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) return absl::InternalError(absl::StrCat(path, ": read failed"));
  return out.str();
}

}  // namespace headtrack::client
