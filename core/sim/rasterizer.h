// A z-buffer triangle rasterizer for depth images, with a part id and a reflectance per sample and
// optional supersampling (factor x factor samples per output pixel).
// Thread safety: a Rasterizer is not thread-safe; use one per thread. Errors: none; triangles too
// near the camera (any corner with z < kNearPlaneM) are skipped.
#ifndef HEADTRACK_CORE_SIM_RASTERIZER_H_
#define HEADTRACK_CORE_SIM_RASTERIZER_H_

#include <cstdint>
#include <vector>

#include "core/sim/camera.h"
#include "core/sim/mesh.h"

namespace headtrack::sim {

// What a sample shows. Values are stable: they are stored in part images.
enum class Part : uint8_t {
  kNone = 0,     // nothing (no return)
  kHead = 1,     // head and hair, not the neck
  kNeck = 2,
  kTorso = 3,
  kArm = 4,      // upper arm and forearm
  kHand = 5,
  kLeg = 6,
  kClutter = 7,  // furniture, walls and other background objects
};
const char* PartName(Part part);

inline constexpr float kNearPlaneM = 0.05f;

// The rendered samples of one frame: sample (i, j) lies at output pixel coordinates
// ((i + 0.5) / factor, (j + 0.5) / factor).
struct SampleBuffer {
  int width = 0, height = 0;  // in samples: output size times factor
  int factor = 1;
  std::vector<float> z_m;        // depth along the optical axis; +inf where empty
  std::vector<float> albedo;     // reflectivity times |cos(incidence)|; 0 where empty
  std::vector<uint8_t> part;     // Part
  std::vector<uint8_t> head_cover;  // 1 where head geometry covers the sample at any depth
  // Index of the sample used to represent output pixel (c, r): the one nearest its centre (the
  // exact centre for odd factors).
  int RepresentativeIndex(int c, int r) const {
    return (r * factor + factor / 2) * width + c * factor + factor / 2;
  }
};

class Rasterizer {
 public:
  // `supersample` is clamped to 1..8.
  Rasterizer(const CameraModel& camera, int supersample);

  // Empties every sample.
  void Clear();
  // Draws `mesh` (camera coordinates, metres) as `part`. Triangles use the mesh's per-triangle
  // reflectivity when present, else `reflectivity`. Both windings are drawn.
  void Draw(const Mesh& mesh, Part part, float reflectivity);

  const SampleBuffer& samples() const { return buf_; }
  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  SampleBuffer buf_;
};

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_RASTERIZER_H_
