// Triangle meshes and the primitive shapes the simulated scene is built from.
// Thread safety: Mesh is a plain value; the builders are pure functions, safe from any thread.
// Errors: none; builders clamp out-of-range tessellation counts to sensible minimums.
#ifndef HEADTRACK_CORE_SIM_MESH_H_
#define HEADTRACK_CORE_SIM_MESH_H_

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace headtrack::sim {

// An indexed triangle mesh. Coordinates are metres in whatever frame the owner documents.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<int, 3>> triangles;
  // Optional per-triangle reflectivity (fraction of light returned, ~0..1). Empty means "use the
  // reflectivity the mesh is drawn with"; otherwise one value per triangle.
  std::vector<float> reflectivity;

  bool empty() const { return triangles.empty(); }
};

// Appends `src` to `dst`. Per-triangle reflectivity is kept when either mesh has it; triangles
// without one get `default_reflectivity`.
void AppendMesh(const Mesh& src, Mesh* dst, float default_reflectivity = 0.5f);

// Returns `mesh` with every vertex mapped by `pose`.
Mesh TransformedMesh(const Mesh& mesh, const Eigen::Affine3f& pose);
// Same, writing into `out` (reusing its storage).
void TransformMeshInto(const Mesh& mesh, const Eigen::Affine3f& pose, Mesh* out);

// Axis-aligned bounds of the vertices; min > max when the mesh has no vertices.
struct Bounds3 {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(1e30f);
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-1e30f);
  Eigen::Vector3f center() const { return 0.5f * (min + max); }
};
Bounds3 ComputeBounds(const Mesh& mesh);

// A latitude-longitude sphere mesh of radius 1 around the origin, poles on +-y, with `rings` >= 2
// latitude bands and `segments` >= 3 longitude steps.
Mesh MakeUnitSphere(int rings, int segments);

// An ellipsoid with the given centre and semi-axes (metres), axis-aligned in its frame.
Mesh MakeEllipsoid(const Eigen::Vector3f& center, const Eigen::Vector3f& radii, int rings = 10,
                   int segments = 16);

// An axis-aligned box between `min` and `max`.
Mesh MakeBox(const Eigen::Vector3f& min, const Eigen::Vector3f& max);

// A tapered capsule from `a` (radius ra) to `b` (radius rb) with hemispherical-ish caps.
Mesh MakeCapsule(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float ra, float rb,
                 int segments = 12);

// A closed loft: elliptical cross-sections stacked along a local +y axis. Ring i sits at height
// y[i] with semi-axes rx[i] (local x) and rz[i] (local z), centred at (0, y[i], cz[i]). Both ends are
// closed with a fan. The result is in the local frame.
struct LoftRing {
  float y = 0, rx = 0, rz = 0, cz = 0;
};
Mesh MakeLoft(const std::vector<LoftRing>& rings, int segments = 16);

// A flat rounded slab (a hand, a board): a superellipse outline of half-sizes hx (local x) and
// hy (local y), thickness 2*hz along local z; `exponent` 2 gives an ellipse, larger is boxier.
Mesh MakeRoundedSlab(float hx, float hy, float hz, float exponent = 4.0f, int segments = 20);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_MESH_H_
