#include "core/sim/obj_loader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace headtrack::sim {
namespace {

absl::Status LineError(const std::string& name, int line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(name, ":", line, ": ", what));
}

}  // namespace

absl::StatusOr<Mesh> ParseObj(const std::string& text, const std::string& name) {
  Mesh mesh;
  int line_no = 0;
  std::vector<int> corners;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::vector<absl::string_view> tok = absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok[0] == "v") {
      if (tok.size() < 4) return LineError(name, line_no, "vertex needs three coordinates");
      float xyz[3];
      for (int i = 0; i < 3; ++i) {
        if (!absl::SimpleAtof(tok[1 + i], &xyz[i])) {
          return LineError(name, line_no, absl::StrCat("bad vertex coordinate '", tok[1 + i], "'"));
        }
        // Metres: a head or any prop lies well within 1 km of its origin; NaN fails this too.
        if (!(std::abs(xyz[i]) <= 1000.f)) {
          return LineError(name, line_no,
                           absl::StrCat("vertex coordinate '", tok[1 + i], "' is not a finite number of metres within 1000"));
        }
      }
      mesh.vertices.push_back({xyz[0], xyz[1], xyz[2]});
    } else if (tok[0] == "f") {
      if (tok.size() < 4) return LineError(name, line_no, "face needs at least three corners");
      corners.clear();
      const int nv = static_cast<int>(mesh.vertices.size());
      for (size_t i = 1; i < tok.size(); ++i) {
        absl::string_view first = tok[i].substr(0, tok[i].find('/'));
        int idx = 0;
        if (!absl::SimpleAtoi(first, &idx)) {
          return LineError(name, line_no, absl::StrCat("bad face index '", tok[i], "'"));
        }
        const int resolved = idx > 0 ? idx - 1 : nv + idx;
        if (idx == 0 || resolved < 0 || resolved >= nv) {
          return LineError(name, line_no,
                           absl::StrCat("face index ", idx, " out of range (", nv, " vertices so far)"));
        }
        corners.push_back(resolved);
      }
      for (size_t i = 1; i + 1 < corners.size(); ++i) {
        mesh.triangles.push_back({corners[0], corners[i], corners[i + 1]});
      }
    }
  }
  if (mesh.triangles.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": no faces"));
  }
  return mesh;
}

absl::StatusOr<Mesh> LoadObj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open OBJ file"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseObj(ss.str(), path);
}

}  // namespace headtrack::sim
