#include "core/sim/body.h"

#include <algorithm>
#include <cmath>

namespace headtrack::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

double Ease(double w) {
  const double t = std::clamp(w, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

Vector3f F(const Vector3d& v) { return v.cast<float>(); }

}  // namespace

Matrix3d OrientationToCamera(double yaw_deg, double pitch_deg, double roll_deg) {
  const Matrix3d base = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return (Eigen::AngleAxisd(-yaw_deg * kDegToRad, Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch_deg * kDegToRad, Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll_deg * kDegToRad, Vector3d::UnitZ()))
             .toRotationMatrix() *
         base;
}

BodyTemplate BuildBodyTemplate(const BodyShape& s) {
  BodyTemplate t;
  t.shape = s;
  const float h = static_cast<float>(s.torso_height_m);
  const float hw = static_cast<float>(s.waist_half_width_m);
  const float cw = static_cast<float>(s.chest_half_width_m);
  const float sw = static_cast<float>(s.shoulder_half_width_m);
  const float d = static_cast<float>(s.torso_depth_m / 2);
  t.torso = MakeLoft({{-0.03f, hw * 0.9f, d * 0.85f, 0},
                      {0.0f, hw * 1.05f, d, 0},
                      {0.35f * h, hw, d * 0.92f, 0},
                      {0.65f * h, cw, d * 1.05f, 0.01f},
                      {0.85f * h, sw * 0.97f, d * 0.9f, 0},
                      {0.95f * h, sw * 0.9f, d * 0.72f, -0.005f},
                      {1.0f * h, sw * 0.55f, d * 0.55f, -0.01f},
                      {1.02f * h, 0.07f, 0.06f, -0.01f}},
                     20);
  const float hl = static_cast<float>(s.hand_length_m), hwid = static_cast<float>(s.hand_width_m);
  Mesh slab = MakeRoundedSlab(hwid / 2, hl / 2, 0.014f, 3.5f, 20);
  Eigen::Affine3f shift = Eigen::Affine3f::Identity();
  shift.translate(Vector3f(0, hl / 2, 0));
  t.hand = TransformedMesh(slab, shift);
  return t;
}

double HeadAboveHipM(const BodyTemplate& body, const HeadModel& head) {
  return body.shape.torso_height_m + body.shape.neck_length_m - head.neck_pivot_m.y();
}

PosedPerson PosePerson(const BodyTemplate& body, const HeadModel& head, const BodyPose& pose) {
  const BodyShape& s = body.shape;
  PosedPerson out;
  const Matrix3d r_torso = OrientationToCamera(pose.torso_yaw_deg, pose.torso_lean_deg, 0);
  const Matrix3d r_hip = OrientationToCamera(pose.torso_yaw_deg, 0, 0);
  const Matrix3d r_head = OrientationToCamera(pose.head_yaw_deg, pose.head_pitch_deg, pose.head_roll_deg);
  auto torso_pt = [&](double x, double y, double z) { return Vector3d(pose.hip_m + r_torso * Vector3d(x, y, z)); };
  auto hip_pt = [&](double x, double y, double z) { return Vector3d(pose.hip_m + r_hip * Vector3d(x, y, z)); };

  // Torso.
  Eigen::Affine3f torso_pose = Eigen::Affine3f::Identity();
  torso_pose.linear() = r_torso.cast<float>();
  torso_pose.translation() = F(pose.hip_m);
  TransformMeshInto(body.torso, torso_pose, &out.torso);

  // Neck and head: the neck leaves the torso along the mean of the torso's and the head's up axes.
  const Vector3d neck_base = torso_pt(0, s.torso_height_m - 0.01, -0.01);
  const Vector3d up = (r_torso.col(1) + r_head.col(1)).normalized();
  const Vector3d neck_top = neck_base + s.neck_length_m * up;
  out.head_center_m = neck_top - r_head * head.neck_pivot_m.cast<double>();
  out.head_to_camera = Eigen::Affine3d::Identity();
  out.head_to_camera.linear() = r_head;
  out.head_to_camera.translation() = out.head_center_m;
  TransformMeshInto(head.mesh, out.head_to_camera.cast<float>(), &out.head);
  out.neck = MakeCapsule(F(neck_base - 0.03 * r_torso.col(1)), F(neck_top + 0.02 * r_head.col(1)),
                         static_cast<float>(s.neck_radius_m * 1.1), static_cast<float>(s.neck_radius_m), 14);

  // Arms: two-bone kinematics toward a wrist target between rest and the face.
  const double l1 = s.upper_arm_m, l2 = s.forearm_m;
  for (int k = 0; k < 2; ++k) {
    const double side = k == 0 ? 1.0 : -1.0;  // +x of the body frame is the person's left
    const double e = Ease(pose.hand_raise[k]);
    const Vector3d shoulder = torso_pt(side * (s.shoulder_half_width_m - 0.8 * s.arm_radius_m),
                                       0.9 * s.torso_height_m, -0.01);
    const Vector3d rest = hip_pt(side * 0.15, 0.12, 0.33);
    const Vector3d face = out.head_center_m + r_head * Vector3d(side * 0.025, -0.13, 0.10 + pose.hand_face_gap_m);
    const Vector3d arc = std::sin(3.14159265358979 * e) * 0.12 * (r_hip.col(2) + 0.5 * side * r_hip.col(0));
    const Vector3d target = rest + e * (face - rest) + arc;
    Vector3d to = target - shoulder;
    double dist = to.norm();
    const Vector3d dir = dist > 1e-9 ? Vector3d(to / dist) : Vector3d(r_hip.col(2));
    dist = std::clamp(dist, std::abs(l1 - l2) + 0.02, 0.995 * (l1 + l2));
    const Vector3d wrist = shoulder + dir * dist;
    const double along = (l1 * l1 - l2 * l2 + dist * dist) / (2 * dist);
    const double lift = std::sqrt(std::max(0.0, l1 * l1 - along * along));
    Vector3d pole = r_hip * Vector3d(side * 0.6, -1.0, -0.4);
    Vector3d perp = pole - dir * dir.dot(pole);
    if (perp.norm() < 1e-6) perp = r_hip.col(2) - dir * dir.dot(r_hip.col(2));
    perp.normalize();
    const Vector3d elbow = shoulder + dir * along + perp * lift;
    AppendMesh(MakeCapsule(F(shoulder), F(elbow), static_cast<float>(s.arm_radius_m),
                           static_cast<float>(0.85 * s.arm_radius_m), 12),
               &out.arms);
    AppendMesh(MakeCapsule(F(elbow), F(wrist), static_cast<float>(0.8 * s.arm_radius_m),
                           static_cast<float>(0.6 * s.arm_radius_m), 12),
               &out.arms);

    // Hand: along the forearm at rest, palm down; pointing up over the face when raised.
    const Vector3d forearm = (wrist - elbow).normalized();
    const Vector3d face_up = r_head * Vector3d(-side * 0.25, 1.0, 0.0).normalized();
    Vector3d axis = ((1 - e) * forearm + e * face_up).normalized();
    Vector3d normal = (1 - e) * r_hip.col(1) + e * r_head.col(2);
    normal -= axis * axis.dot(normal);
    if (normal.norm() < 1e-6) normal = r_hip.col(2) - axis * axis.dot(r_hip.col(2));
    normal.normalize();
    Eigen::Affine3f hand_pose = Eigen::Affine3f::Identity();
    Matrix3d rot;
    rot.col(0) = axis.cross(normal);
    rot.col(1) = axis;
    rot.col(2) = normal;
    hand_pose.linear() = rot.cast<float>();
    hand_pose.translation() = F(wrist);
    AppendMesh(TransformedMesh(body.hand, hand_pose), &out.hands);

    // Legs: thigh forward from the hip, shin down from the knee.
    const Vector3d hip_joint = hip_pt(side * 0.09, 0.0, 0.02);
    const double st = std::clamp(pose.stand, 0.0, 1.0);
    const Vector3d knee_sit(side * 0.11, 0.03, s.thigh_m), knee_stand(side * 0.1, -s.thigh_m, 0.05);
    const Vector3d knee = hip_pt(0, 0, 0) + r_hip * ((1 - st) * knee_sit + st * knee_stand);
    const Vector3d ankle = knee + r_hip * Vector3d(side * 0.01, -0.45, 0.03 * (1 - st));
    AppendMesh(MakeCapsule(F(hip_joint), F(knee), 0.08f, 0.06f, 12), &out.legs);
    AppendMesh(MakeCapsule(F(knee), F(ankle), 0.055f, 0.045f, 10), &out.legs);
  }
  return out;
}

}  // namespace headtrack::sim
