// The value types of the simulator's public API: what to render (SequenceSpec) and what comes out
// (SimulatedSequence with labels, per-frame difficulty facts, amplitude and part images).
// Thread safety: plain values. Errors: SequenceSpec::Validate() returns InvalidArgument naming
// the bad field.
#ifndef HEADTRACK_CORE_SIM_SPEC_H_
#define HEADTRACK_CORE_SIM_SPEC_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "core/dataset.h"
#include "core/sim/sensor.h"
#include "core/types.h"

namespace headtrack::sim {

// One movie to render.
struct SequenceSpec {
  std::string name = "seq00_s01";  // directory name when saved
  std::string subject = "s01";     // written to sequence.json
  int subject_index = 1;           // selects the person's shape (SubjectProfileFor); >= 1
  uint64_t seed = 1;               // drives motion, room and noise
  int num_frames = 60;             // >= 1
  int width = 64;                  // image size in pixels, 4..8192
  int height = 64;
  double fps = 30.0;               // > 0
  double hfov_deg = 60.0;          // horizontal field of view, 10..170; fx = (width/2)/tan(hfov/2)
  int supersample = 3;             // samples per pixel along each axis, 1..8 (3 puts one at the centre)
  std::string head_mesh_path;      // OBJ to use as the head instead of the procedural one; empty = procedural
  bool clutter = true;             // room objects; false renders the person alone in empty space
  SensorOptions sensor;

  absl::Status Validate() const;
};

// Facts about one frame, for difficulty statistics and tests.
struct FrameStats {
  bool visible = false;           // >= 1 rendered head pixel and a non-empty clipped window
  int head_pixels = 0;            // pixels whose centre sample shows the head (before sensor effects)
  double hand_cover_frac = 0;     // hand pixels in front of head geometry / clipped window area; 0 if not visible
  bool touches_border = false;    // visible, and the unclipped window extends past the image edge
  double yaw_deg = 0;             // the label's yaw
  Window unclipped_window;        // bounding box of the projected head vertices (may be empty)
};

// Per-pixel part ids (values of Part in rasterizer.h) of each frame's centre samples.
using PartImage = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SimulatedSequence {
  // Frames are in metres, already rounded to seq.info.depth_unit_m so that saving and loading
  // them gives the same values; labels has one entry per frame.
  LabelledSequence seq;
  std::vector<FrameStats> stats;       // one per frame
  std::vector<DepthImage> amplitude;   // one per frame, SensorOptions units
  std::vector<PartImage> parts;        // one per frame
  std::vector<std::string> plan;       // the scripted actions and room objects, for inspection
};

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_SPEC_H_
