// The simulated person's body below the head (neck, torso, arms with two-bone kinematics, hands,
// thighs) and how a pose places it, with the head, in camera coordinates.
// Thread safety: pure functions and values; safe from any thread. Errors: none (poses are clamped
// to what the arms can reach).
#ifndef HEADTRACK_CORE_SIM_BODY_H_
#define HEADTRACK_CORE_SIM_BODY_H_

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/sim/head_model.h"
#include "core/sim/mesh.h"

namespace headtrack::sim {

// Body dimensions in metres; defaults are an average adult.
struct BodyShape {
  double shoulder_half_width_m = 0.20;  // centre to the outside of the shoulder
  double chest_half_width_m = 0.165;
  double waist_half_width_m = 0.145;
  double torso_depth_m = 0.22;          // chest front to back
  double torso_height_m = 0.52;         // hips to the base of the neck
  double neck_length_m = 0.085;
  double neck_radius_m = 0.055;
  double upper_arm_m = 0.29;
  double forearm_m = 0.26;
  double arm_radius_m = 0.045;
  double hand_length_m = 0.19;          // wrist to fingertips
  double hand_width_m = 0.09;
  double thigh_m = 0.45;
  double clothing_reflectivity = 0.5;
  double skin_reflectivity = 0.55;
};

// Rotation of a body-part frame (+y up, +z forward out of the face or chest, +x the person's left)
// into camera coordinates for the given orientation (formats.md signs: positive yaw turns the face
// toward camera +x, positive pitch tilts it down, positive roll tilts the head toward camera +x).
// R = Ry(-yaw) * Rx(pitch) * Rz(roll) * diag(1, -1, -1): roll is applied first, about the face axis.
Eigen::Matrix3d OrientationToCamera(double yaw_deg, double pitch_deg, double roll_deg);

// Where the person is and how they hold themselves, in camera coordinates.
struct BodyPose {
  Eigen::Vector3d hip_m = Eigen::Vector3d(0, 0.5, 1.1);  // centre of the hips
  double torso_yaw_deg = 0;
  double torso_lean_deg = 0;        // positive leans the upper body toward where the chest faces
  double head_yaw_deg = 0;          // absolute head orientation (the label)
  double head_pitch_deg = 0;
  double head_roll_deg = 0;
  // 0 = hand at rest in front of the hips, 1 = hand held in front of the face. [0] is the person's
  // left hand, [1] the right.
  std::array<double, 2> hand_raise = {0, 0};
  double hand_face_gap_m = 0.08;    // distance from the face surface to a raised hand
  double stand = 0;                 // 0 sitting (thighs forward) ... 1 standing (legs straight down)
};

// Meshes of a posed person, camera coordinates.
struct PosedPerson {
  Eigen::Affine3d head_to_camera;   // maps the head frame into the camera
  Eigen::Vector3d head_center_m;    // the label's head centre
  Mesh head, neck, torso, arms, hands, legs;
};

// Body meshes that do not change with the pose, built once per subject.
struct BodyTemplate {
  BodyShape shape;
  Mesh torso;  // torso frame: origin at the hip centre, +y up the spine
  Mesh hand;   // hand frame: origin at the wrist, +y toward the fingertips, +z out of the palm
};
BodyTemplate BuildBodyTemplate(const BodyShape& shape);

// Height of the head centre above the hip centre when sitting upright.
double HeadAboveHipM(const BodyTemplate& body, const HeadModel& head);

PosedPerson PosePerson(const BodyTemplate& body, const HeadModel& head, const BodyPose& pose);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_BODY_H_
