#include "core/sim/scene.h"

#include <cmath>

#include "core/sim/body.h"
#include "core/sim/random.h"

namespace headtrack::sim {
namespace {

using Eigen::Vector3f;

void Add(const Mesh& m, float reflectivity, Mesh* dst) {
  Mesh c = m;
  c.reflectivity.assign(c.triangles.size(), reflectivity);
  AppendMesh(c, dst);
}

// A box given by its centre and half sizes in camera coordinates (y down).
Mesh BoxAt(float x, float y, float z, float hx, float hy, float hz) {
  return MakeBox(Vector3f(x - hx, y - hy, z - hz), Vector3f(x + hx, y + hy, z + hz));
}

}  // namespace

SceneLayout BuildScene(uint64_t seed, const ScenePlacement& place, bool clutter) {
  SceneLayout s;
  if (!clutter) return s;
  Rng rng(MixSeed(seed, 0x7363656E65ull));
  const float px = static_cast<float>(place.hip_m.x());
  const float hip_y = static_cast<float>(place.hip_m.y());
  const float pz = static_cast<float>(place.hip_m.z());
  const float floor_y = hip_y + 0.48f;

  // Back wall, or (rarely) an open room with a bright far object that wraps in phase.
  const bool open_room = rng.Chance(0.12);
  float wall_z = static_cast<float>(rng.Uniform(2.4, 4.5));
  if (!open_room) {
    Add(BoxAt(0, 0, wall_z + 0.05f, 8, 5, 0.05f), static_cast<float>(rng.Uniform(0.35, 0.8)), &s.fixed);
    s.objects.push_back("back wall");
  } else {
    wall_z = 9.0f;
    const float fz = static_cast<float>(rng.Uniform(7.9, 8.8));
    Add(BoxAt(static_cast<float>(rng.Uniform(-1.5, 1.5)), static_cast<float>(rng.Uniform(-1.2, 0.2)), fz, 1.2f, 0.9f, 0.05f),
        0.95f, &s.fixed);
    s.objects.push_back("far bright board (wraps)");
  }
  // Floor.
  Add(BoxAt(0, floor_y + 0.02f, 0.5f * (wall_z + 0.3f), 8, 0.02f, 0.5f * wall_z), 0.3f, &s.fixed);
  if (rng.Chance(0.4)) {
    const float side = static_cast<float>(rng.Sign());
    const float x = side * static_cast<float>(rng.Uniform(1.2, 2.0));
    Add(BoxAt(x, 0, 0.5f * (wall_z + 0.4f), 0.05f, 5, 0.5f * (wall_z - 0.4f)), static_cast<float>(rng.Uniform(0.4, 0.8)),
        &s.fixed);
    s.objects.push_back("side wall");
  }
  // Shelves with boxes and books.
  if (rng.Chance(0.65)) {
    const float side = static_cast<float>(rng.Sign());
    const float x = px + side * static_cast<float>(rng.Uniform(0.55, 0.95));
    const float z = std::min(wall_z - 0.25f, static_cast<float>(rng.Uniform(1.4, 2.3)));
    const float refl = static_cast<float>(rng.Uniform(0.3, 0.7));
    const float top = floor_y - 1.9f;
    Add(BoxAt(x - 0.4f, 0.5f * (top + floor_y), z, 0.015f, 0.5f * (floor_y - top), 0.16f), refl, &s.fixed);
    Add(BoxAt(x + 0.4f, 0.5f * (top + floor_y), z, 0.015f, 0.5f * (floor_y - top), 0.16f), refl, &s.fixed);
    for (float y = floor_y - 0.05f; y > top - 0.01f; y -= 0.38f) {
      Add(BoxAt(x, y, z, 0.4f, 0.015f, 0.16f), refl, &s.fixed);
      float bx = x - 0.37f;
      while (bx < x + 0.3f) {
        const float w = static_cast<float>(rng.Uniform(0.03, 0.15));
        const float hgt = static_cast<float>(rng.Uniform(0.12, 0.3));
        if (rng.Chance(0.75)) {
          Add(BoxAt(bx + w / 2, y - 0.015f - hgt / 2, z + static_cast<float>(rng.Uniform(-0.04, 0.02)), w / 2, hgt / 2,
                    static_cast<float>(rng.Uniform(0.08, 0.13))),
              static_cast<float>(rng.Uniform(0.15, 0.9)), &s.fixed);
        }
        bx += w + 0.01f;
      }
    }
    s.objects.push_back("shelves");
  }
  // A lamp or a plant beside the person, at a depth inside or near the person's range.
  if (rng.Chance(0.55)) {
    const float side = static_cast<float>(rng.Sign());
    const float x = px + side * static_cast<float>(rng.Uniform(0.45, 0.8));
    const float z = static_cast<float>(rng.Uniform(0.9, 2.2));
    if (rng.Chance(0.5)) {
      Add(MakeCapsule(Vector3f(x, floor_y, z), Vector3f(x, floor_y - 1.5f, z), 0.015f, 0.015f, 8), 0.5f, &s.fixed);
      Add(MakeCapsule(Vector3f(x, floor_y - 1.5f, z), Vector3f(x, floor_y - 1.72f, z), 0.14f, 0.08f, 14), 0.8f, &s.fixed);
      s.objects.push_back("floor lamp");
    } else {
      Add(MakeCapsule(Vector3f(x, floor_y, z), Vector3f(x, floor_y - 0.45f, z), 0.15f, 0.18f, 12), 0.35f, &s.fixed);
      for (int i = 0; i < 4; ++i) {
        const float ox = static_cast<float>(rng.Uniform(-0.18, 0.18)), oz = static_cast<float>(rng.Uniform(-0.18, 0.18));
        Add(MakeEllipsoid(Vector3f(x + ox, floor_y - 0.75f - static_cast<float>(rng.Uniform(0, 0.35)), z + oz),
                          Vector3f(0.17f, 0.2f, 0.17f), 8, 12),
            0.25f, &s.fixed);
      }
      s.objects.push_back("plant");
    }
  }
  // A desk between the camera and the person: its top below the chest, its far edge just in front.
  if (rng.Chance(0.75)) {
    s.has_desk = true;
    const float near_z = pz - static_cast<float>(rng.Uniform(0.75, 0.9));
    const float far_z = pz - static_cast<float>(rng.Uniform(0.3, 0.4));
    s.desk_far_z_m = far_z;
    const float top_y = hip_y - static_cast<float>(rng.Uniform(0.18, 0.28));
    const float refl = static_cast<float>(rng.Uniform(0.3, 0.75));
    Add(BoxAt(px, top_y + 0.02f, 0.5f * (near_z + far_z), 0.75f, 0.02f, 0.5f * (far_z - near_z)), refl, &s.fixed);
    Add(BoxAt(px - 0.7f, 0.5f * (top_y + floor_y), far_z - 0.05f, 0.02f, 0.5f * (floor_y - top_y), 0.03f), refl, &s.fixed);
    Add(BoxAt(px + 0.7f, 0.5f * (top_y + floor_y), far_z - 0.05f, 0.02f, 0.5f * (floor_y - top_y), 0.03f), refl, &s.fixed);
    if (rng.Chance(0.6)) {  // a monitor or a box on the desk, off to the side
      const float side = static_cast<float>(rng.Sign());
      Add(BoxAt(px + side * static_cast<float>(rng.Uniform(0.4, 0.6)), top_y - 0.15f, far_z - 0.15f, 0.12f, 0.15f, 0.1f),
          static_cast<float>(rng.Uniform(0.2, 0.6)), &s.fixed);
    }
    s.objects.push_back("desk");
  }
  // An office chair: seat, back behind the person's torso, and a post.
  if (rng.Chance(0.8)) {
    s.has_chair = true;
    s.chair_reflectivity = static_cast<float>(rng.Uniform(0.15, 0.6));
    const float back_z = -static_cast<float>(place.torso_depth_m / 2) - 0.06f;
    const float back_top = static_cast<float>(rng.Uniform(0.45, 0.7));
    // Chair frame: +y up, +z forward (where the person faces).
    AppendMesh(MakeBox(Vector3f(-0.23f, -0.1f, -0.2f), Vector3f(0.23f, -0.03f, 0.25f)), &s.chair);
    AppendMesh(MakeBox(Vector3f(-0.22f, 0.08f, back_z - 0.05f), Vector3f(0.22f, back_top, back_z)), &s.chair);
    AppendMesh(MakeCapsule(Vector3f(0, -0.1f, 0), Vector3f(0, -0.45f, 0), 0.03f, 0.03f, 8), &s.chair);
    s.objects.push_back("chair");
  }
  return s;
}

Mesh PoseChair(const SceneLayout& scene, const Eigen::Vector3d& hip_m, double torso_yaw_deg) {
  if (!scene.has_chair) return Mesh();
  Eigen::Affine3f pose = Eigen::Affine3f::Identity();
  pose.linear() = OrientationToCamera(torso_yaw_deg, 0, 0).cast<float>();
  pose.translation() = hip_m.cast<float>();
  return TransformedMesh(scene.chair, pose);
}

}  // namespace headtrack::sim
