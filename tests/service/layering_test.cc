// The layering rule, checked on the sources: core/ includes no gRPC, Protobuf, Prometheus, proto,
// server or client header; client/ includes nothing from core/ or server/ (nor Prometheus).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace headtrack::testing {
namespace {

namespace fs = std::filesystem;

// "file:line: #include ..." for every include of a source below `folder` containing a forbidden part.
std::vector<std::string> Crossings(const std::string& folder, const std::vector<std::string>& forbidden) {
  std::vector<std::string> out;
  const fs::path root = fs::path(HEADTRACK_SOURCE_DIR) / folder;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
    std::ifstream in(e.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      const size_t start = line.find_first_not_of(" \t");
      if (start == std::string::npos || !absl::StartsWith(line.substr(start), "#include")) continue;
      for (const std::string& f : forbidden) {
        if (absl::StrContains(line, f)) out.push_back(absl::StrCat(e.path().string(), ":", n, ": ", line));
      }
    }
  }
  return out;
}

TEST(LayeringTest, CoreIncludesNoServiceLayer) {
  const std::vector<std::string> crossings =
      Crossings("core", {"grpc", "google/protobuf", "prometheus", "\"proto/", "\"server/", "\"client/", ".pb.h"});
  EXPECT_TRUE(crossings.empty()) << absl::StrCat(crossings.size(),
                                                 " crossings, first: ", crossings.empty() ? "" : crossings[0]);
}

TEST(LayeringTest, ClientIncludesNeitherCoreNorServer) {
  const std::vector<std::string> crossings = Crossings("client", {"\"core/", "\"server/", "prometheus"});
  EXPECT_TRUE(crossings.empty()) << absl::StrCat(crossings.size(),
                                                 " crossings, first: ", crossings.empty() ? "" : crossings[0]);
}

TEST(LayeringTest, TheCheckSeesIncludesAtAll) {
  // Guards against a wrong source path making the two tests above pass vacuously.
  EXPECT_FALSE(Crossings("client", {"\"client/"}).empty());
  EXPECT_FALSE(Crossings("core", {"\"core/"}).empty());
}

}  // namespace
}  // namespace headtrack::testing
