// Reading Wavefront OBJ triangle meshes (`v` and `f` lines; other records are ignored).
// Thread safety: free functions without shared state; safe from any thread.
// Errors: NotFound when the file is missing; InvalidArgument for malformed content, with a message
// naming the file and the 1-based line ("head.obj:12: face index 40 out of range").
#ifndef HEADTRACK_CORE_SIM_OBJ_LOADER_H_
#define HEADTRACK_CORE_SIM_OBJ_LOADER_H_

#include <string>

#include "absl/status/statusor.h"
#include "core/sim/mesh.h"

namespace headtrack::sim {

// Parses OBJ text. `name` labels errors. Faces with more than three corners are split into a fan;
// `a/b/c` corner tokens use the vertex index `a`; negative indices count back from the last vertex.
// Fails on a vertex with fewer than three numbers, a face with fewer than three corners, an index
// of 0 or out of range, or when the text holds no triangle.
absl::StatusOr<Mesh> ParseObj(const std::string& text, const std::string& name);

// Reads and parses the file at `path`.
absl::StatusOr<Mesh> LoadObj(const std::string& path);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_OBJ_LOADER_H_
