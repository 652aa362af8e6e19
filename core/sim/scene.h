// The room around the simulated person: a back wall, sometimes a side wall, shelves with boxes, a
// lamp or plant, a desk edge in front and a chair that moves with the person; varied by seed.
// Thread safety: SceneLayout is immutable after BuildScene(); PoseChair() is a pure function.
// Errors: none.
#ifndef HEADTRACK_CORE_SIM_SCENE_H_
#define HEADTRACK_CORE_SIM_SCENE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/sim/mesh.h"

namespace headtrack::sim {

// Where the person sits at the start, camera coordinates.
struct ScenePlacement {
  Eigen::Vector3d hip_m = Eigen::Vector3d(0, 0.5, 1.1);
  double torso_depth_m = 0.22;
};

struct SceneLayout {
  Mesh fixed;              // camera coordinates, per-triangle reflectivity filled in
  bool has_chair = false;
  Mesh chair;              // chair frame: origin under the hip centre, +y up, +z forward
  float chair_reflectivity = 0.3f;
  bool has_desk = false;
  double desk_far_z_m = 0;  // the desk's edge nearest the person
  std::vector<std::string> objects;  // names of what was placed, for inspection
};

// Builds the room for one movie. With `clutter` false the scene is empty (no wall either).
// Objects are placed at several depths; the chair and desk overlap the person's depth range. A
// sequence occasionally has no back wall but a bright far object beyond the phase-wrap range.
SceneLayout BuildScene(uint64_t seed, const ScenePlacement& placement, bool clutter);

// The chair in camera coordinates for the person's current hip position and torso yaw.
Mesh PoseChair(const SceneLayout& scene, const Eigen::Vector3d& hip_m, double torso_yaw_deg);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_SCENE_H_
