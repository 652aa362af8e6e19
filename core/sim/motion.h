// Scripted, smooth motion of the simulated person over a movie: a seeded sequence of actions (yaw
// sweeps past 90 degrees, a full turn showing the back of the head, a hand raised over the face,
// drifting partly out of the picture, leaving and coming back) overlaid with nods, tilts, leaning
// between ~0.6 m and ~1.8 m, and small idle wander.
// Thread safety: a MotionScript is immutable after Generate(); At() is safe from many threads.
// Errors: none; a script for any frame count >= 1 can be generated.
#ifndef HEADTRACK_CORE_SIM_MOTION_H_
#define HEADTRACK_CORE_SIM_MOTION_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/body.h"
#include "core/sim/camera.h"

namespace headtrack::sim {

// What the script needs to know about the set-up.
struct MotionSetup {
  CameraModel camera;
  double fps = 30.0;
  double head_above_hip_m = 0.68;  // from HeadAboveHipM()
  double min_hip_z_m = 0.8;        // the person never moves nearer (e.g. a desk is in front)
};

// A piecewise smooth scalar track: keys (frame, value) joined by smoothstep easing, constant
// outside the keys.
class Track {
 public:
  void Key(double frame, double value) { keys_.emplace_back(frame, value); }
  void Sort();
  double At(double frame) const;
  bool empty() const { return keys_.empty(); }

 private:
  std::vector<std::pair<double, double>> keys_;
};

class MotionScript {
 public:
  static MotionScript Generate(const MotionSetup& setup, uint64_t seed, int num_frames);

  // The pose at `frame` (any real number; frames outside the movie hold the end poses).
  BodyPose At(double frame) const;
  // Names of the scheduled actions with their first and last frame, for inspection.
  const std::vector<std::string>& plan() const { return plan_; }

 private:
  Track hip_x_, hip_y_, hip_z_, torso_yaw_, neck_yaw_, pitch_, roll_, lean_, hand_[2];
  double hand_gap_m_ = 0.08;
  double base_hip_y_m_ = 0;  // sitting height; rising above it stands the legs up
  // Idle wander: sums of sines, amplitude and (frequency in rad/frame, phase) pairs.
  struct Wander {
    double amp = 0, w1 = 0, p1 = 0, w2 = 0, p2 = 0;
    double At(double t) const;
  };
  Wander wander_yaw_, wander_pitch_, wander_roll_, wander_x_, wander_z_;
  std::vector<std::string> plan_;
};

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_MOTION_H_
