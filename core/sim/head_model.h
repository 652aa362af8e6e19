// Head geometry for the simulator: a procedural head (cranium, jaw, chin, nose, brow, cheeks, ears,
// eye sockets and a hair volume) or a scanned head mesh clipped below the chin.
// Thread safety: pure functions returning values; safe from any thread.
// Errors: HeadModelFromScan returns InvalidArgument when nothing of the scan is left above the cut.
#ifndef HEADTRACK_CORE_SIM_HEAD_MODEL_H_
#define HEADTRACK_CORE_SIM_HEAD_MODEL_H_

#include <cstdint>

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "core/sim/mesh.h"

namespace headtrack::sim {

// A head in its own frame ("head frame"): metres, +x toward the person's left (the camera's right
// when facing it), +y up, the face looking toward +z, and the origin at the head centre, a point
// inside the skull. The head centre is what labels report.
struct HeadModel {
  Mesh mesh;                        // per-triangle reflectivity is always filled in
  Eigen::Vector3f neck_pivot_m;     // the point the head turns about (top of the neck), head frame
};

// Shape parameters of a procedural head. Multipliers are relative to an average adult head
// (breadth ~0.15 m, length ~0.19 m, chin to crown ~0.22 m).
struct HeadShape {
  double scale = 1.0;             // uniform size factor
  double width = 1.0;             // cranium breadth multiplier (x)
  double length = 1.0;            // cranium front-to-back multiplier (z)
  double face_length = 1.0;       // vertical extent of jaw and chin
  double jaw_width = 1.0;         // breadth of the lower face
  double nose_size = 1.0;         // 0 removes the nose
  double ear_size = 1.0;          // 0 removes the ears
  double hair_thickness_m = 0.015;  // hair volume over the cranium; 0 is bald
  double hair_length = 0.3;       // 0 short at the nape ... 1 hangs to below the jaw at the back
  double hairline = 0.45;         // height of the front hairline as a direction cosine (0..1)
  double skin_reflectivity = 0.55;
  double hair_reflectivity = 0.30;
  double bump_m = 0.003;          // amplitude of smooth random shape bumps
  uint64_t bump_seed = 1;         // seeds the bumps
  int rings = 40;                 // tessellation: latitude bands
  int segments = 64;              // tessellation: longitude steps
};

// Builds a closed, star-shaped head mesh: a radial function on a sphere, the smooth maximum of the
// ray distances to a set of ellipsoids, plus a hair shell where the hair mask allows it.
HeadModel BuildProceduralHead(const HeadShape& shape);

// How a scanned bust is cut to a head. The scan's frame must have +y up and the face toward +z (the
// shared Lee Perry-Smith scan does). Triangles whose centroid lies below the plane through the chin
// line (y = chin_y_m at z = chin_z_m) and the nape line (y = nape_y_m at z = nape_z_m), both
// parallel to x, are dropped. Defaults fit the shared scan.
struct ScanCutOptions {
  double chin_y_m = -0.025;
  double chin_z_m = 0.09;
  double nape_y_m = 0.03;
  double nape_z_m = -0.07;
};

// Cuts `scan` and moves it into the head frame. The head centre is the centre of the axis-aligned
// bounding box of the vertices that are kept; the neck pivot lies 0.075 m below it and 0.02 m
// behind it. `scale` scales about the head centre.
absl::StatusOr<HeadModel> HeadModelFromScan(const Mesh& scan, const ScanCutOptions& cut, double scale,
                                            double skin_reflectivity);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_HEAD_MODEL_H_
