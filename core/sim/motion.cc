#include "core/sim/motion.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "core/sim/random.h"

namespace headtrack::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapDeg(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

}  // namespace

void Track::Sort() {
  std::stable_sort(keys_.begin(), keys_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
}

double Track::At(double frame) const {
  if (keys_.empty()) return 0.0;
  if (frame <= keys_.front().first) return keys_.front().second;
  if (frame >= keys_.back().first) return keys_.back().second;
  auto it = std::upper_bound(keys_.begin(), keys_.end(), frame,
                             [](double f, const auto& k) { return f < k.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double span = b.first - a.first;
  if (span <= 0) return b.second;
  const double t = (frame - a.first) / span;
  return a.second + (b.second - a.second) * t * t * (3 - 2 * t);
}

double MotionScript::Wander::At(double t) const {
  return amp * (0.65 * std::sin(w1 * t + p1) + 0.35 * std::sin(w2 * t + p2));
}

MotionScript MotionScript::Generate(const MotionSetup& setup, uint64_t seed, int num_frames) {
  MotionScript m;
  Rng rng(MixSeed(seed, 0x6D6F74696F6Eull));
  const double n = std::max(1, num_frames);
  const Intrinsics& in = setup.camera.intrinsics;
  const double w_px = setup.camera.width, h_px = setup.camera.height;
  const double above = setup.head_above_hip_m;

  // Base placement: sitting 0.95..1.3 m away, head centre in the upper third of the picture.
  const double z0 = std::max(setup.min_hip_z_m + 0.1, rng.Uniform(0.95, 1.3));
  const double x0 = rng.Uniform(-0.06, 0.06);
  const double head_row = rng.Uniform(0.28, 0.36) * h_px;
  const double y0 = (head_row - in.cy_px) * z0 / in.fy_px + above;
  for (Track* t : {&m.hip_x_, &m.hip_y_, &m.hip_z_, &m.torso_yaw_, &m.neck_yaw_, &m.pitch_, &m.roll_,
                   &m.lean_, &m.hand_[0], &m.hand_[1]}) {
    t->Key(0, 0);
  }
  m.hip_x_ = Track();
  m.hip_x_.Key(0, x0);
  m.hip_y_ = Track();
  m.hip_y_.Key(0, y0);
  m.base_hip_y_m_ = y0;
  m.hip_z_ = Track();
  m.hip_z_.Key(0, z0);

  auto wander = [&](double amp) {
    Wander w;
    w.amp = amp;
    w.w1 = 2 * kPi * rng.Uniform(0.08, 0.25) / setup.fps;
    w.w2 = 2 * kPi * rng.Uniform(0.3, 0.7) / setup.fps;
    w.p1 = rng.Uniform(0, 2 * kPi);
    w.p2 = rng.Uniform(0, 2 * kPi);
    return w;
  };
  m.wander_yaw_ = wander(6.0);
  m.wander_pitch_ = wander(4.0);
  m.wander_roll_ = wander(2.5);
  m.wander_x_ = wander(0.015);
  m.wander_z_ = wander(0.02);

  // Main actions, one after the other in a shuffled order with idle gaps between them. Durations
  // are fractions of the movie, chosen so the paper preset lands near its difficulty targets.
  enum Action { kSweep, kTurn, kHand, kDrift, kLeave };
  std::vector<std::pair<Action, double>> actions = {
      {kSweep, 0.26}, {kTurn, 0.17}, {kHand, 0.24}, {kDrift, 0.16}, {kLeave, 0.085}};
  for (size_t i = actions.size(); i > 1; --i) std::swap(actions[i - 1], actions[rng.Index(static_cast<int>(i))]);
  double total = 0;
  for (auto& a : actions) {
    a.second *= rng.Uniform(0.9, 1.1);
    total += a.second;
  }
  const double budget = 0.98;
  const double scale = total > budget ? budget / total : 1.0;
  const double idle = budget - total * scale;
  std::vector<double> gaps(actions.size() + 1);
  double gap_sum = 0;
  for (auto& g : gaps) gap_sum += (g = rng.Uniform(0.5, 1.5));
  double t = 0.01 * n;
  const double head_half_w_px = 0.09 * in.fx_px / z0;
  const double head_half_h_px = 0.12 * in.fy_px / z0;
  for (size_t i = 0; i < actions.size(); ++i) {
    t += gaps[i] / gap_sum * idle * n;
    const double d = actions[i].second * scale * n;
    const double t0 = t, t1 = t + d;
    auto at = [&](double f) { return t0 + f * d; };
    switch (actions[i].first) {
      case kSweep: {
        const double s = rng.Sign(), a = s * rng.Uniform(75, 105), k = rng.Uniform(0.2, 0.35);
        const double keys[6][2] = {{0, 0}, {0.25, a}, {0.33, a}, {0.67, -a}, {0.75, -a}, {1, 0}};
        for (const auto& kv : keys) {
          m.torso_yaw_.Key(at(kv[0]), k * kv[1]);
          m.neck_yaw_.Key(at(kv[0]), (1 - k) * kv[1]);
        }
        m.plan_.push_back(absl::StrFormat("yaw sweep +-%.0f deg: frames %.0f-%.0f", std::abs(a), t0, t1));
        break;
      }
      case kTurn: {
        const double s = rng.Sign(), torso = s * rng.Uniform(150, 170);
        const double neck = s * 180.0 - torso + rng.Uniform(-8, 8);
        const double keys[4][2] = {{0, 0}, {0.4, 1}, {0.6, 1}, {1, 0}};
        for (const auto& kv : keys) {
          m.torso_yaw_.Key(at(kv[0]), kv[1] * torso);
          m.neck_yaw_.Key(at(kv[0]), kv[1] * neck);
        }
        m.plan_.push_back(absl::StrFormat("turn around: frames %.0f-%.0f", t0, t1));
        break;
      }
      case kHand: {
        const double u = rng.Uniform();
        const bool both = u < 0.2;
        const int which = u < 0.6 ? 0 : 1;
        m.hand_gap_m_ = rng.Uniform(0.04, 0.12);
        const double keys[4][2] = {{0, 0}, {0.22, 1}, {0.78, 1}, {1, 0}};
        for (int h = 0; h < 2; ++h) {
          if (!both && h != which) continue;
          for (const auto& kv : keys) m.hand_[h].Key(at(kv[0]), kv[1]);
        }
        m.plan_.push_back(absl::StrFormat("hand over face: frames %.0f-%.0f", t0, t1));
        break;
      }
      case kDrift: {
        const double out = rng.Uniform(-0.1, 0.6);  // how far the head centre passes the border
        const double keys[4] = {0, 0.3, 0.7, 1};
        if (rng.Chance(0.25)) {
          const double v = -out * head_half_h_px;
          const double y = (v - in.cy_px) * z0 / in.fy_px + above;
          for (int k = 0; k < 4; ++k) m.hip_y_.Key(at(keys[k]), (k == 1 || k == 2) ? y : y0);
          m.plan_.push_back(absl::StrFormat("drift out of the top: frames %.0f-%.0f", t0, t1));
        } else {
          const double s = rng.Sign();
          const double u = s > 0 ? w_px + out * head_half_w_px : -out * head_half_w_px;
          const double x = (u - in.cx_px) * z0 / in.fx_px;
          for (int k = 0; k < 4; ++k) m.hip_x_.Key(at(keys[k]), (k == 1 || k == 2) ? x : x0);
          m.plan_.push_back(absl::StrFormat("drift out of the %s: frames %.0f-%.0f", s > 0 ? "right" : "left", t0, t1));
        }
        break;
      }
      case kLeave: {
        const double s = rng.Sign();
        const double edge_x = ((s > 0 ? w_px : 0.0) - in.cx_px) * z0 / in.fx_px;
        const double x = edge_x + s * rng.Uniform(0.45, 0.6);
        const double keys[4] = {0, 0.3, 0.7, 1};
        for (int k = 0; k < 4; ++k) m.hip_x_.Key(at(keys[k]), (k == 1 || k == 2) ? x : x0);
        m.plan_.push_back(absl::StrFormat("leave and come back: frames %.0f-%.0f", t0, t1));
        break;
      }
    }
    t = t1;
  }

  // Overlays at random times: a nod, a tilt, and leaning in or back.
  auto overlay = [&](double frac) {
    const double d = frac * n;
    const double t0 = rng.Uniform(0, std::max(0.0, n - d));
    return std::make_pair(t0, d);
  };
  {
    auto [t0, d] = overlay(0.12);
    const double p = (rng.Chance(0.6) ? 1 : -1) * rng.Uniform(15, 30);
    const double keys[4][2] = {{0, 0}, {0.35, 1}, {0.65, 1}, {1, 0}};
    for (const auto& kv : keys) m.pitch_.Key(t0 + kv[0] * d, kv[1] * p);
    m.plan_.push_back(absl::StrFormat("nod %.0f deg: frames %.0f-%.0f", p, t0, t0 + d));
  }
  {
    auto [t0, d] = overlay(0.12);
    const double r = rng.Sign() * rng.Uniform(12, 25);
    const double keys[4][2] = {{0, 0}, {0.35, 1}, {0.65, 1}, {1, 0}};
    for (const auto& kv : keys) m.roll_.Key(t0 + kv[0] * d, kv[1] * r);
    m.plan_.push_back(absl::StrFormat("tilt %.0f deg: frames %.0f-%.0f", r, t0, t0 + d));
  }
  {
    auto [t0, d] = overlay(0.22);
    double hip_z, lean;
    if (rng.Chance(0.5)) {
      const double head_z = rng.Uniform(0.6, 0.68);
      hip_z = std::max(setup.min_hip_z_m, z0 - 0.2);
      lean = std::asin(std::clamp((hip_z - head_z) / above, 0.0, 0.6)) * 180.0 / kPi;
      m.plan_.push_back(absl::StrFormat("lean in: frames %.0f-%.0f", t0, t0 + d));
    } else {
      hip_z = rng.Uniform(1.65, 1.8);
      lean = -rng.Uniform(0, 8);
      m.plan_.push_back(absl::StrFormat("move back: frames %.0f-%.0f", t0, t0 + d));
    }
    const double keys[4][2] = {{0, 0}, {0.3, 1}, {0.7, 1}, {1, 0}};
    for (const auto& kv : keys) {
      m.hip_z_.Key(t0 + kv[0] * d, z0 + kv[1] * (hip_z - z0));
      m.lean_.Key(t0 + kv[0] * d, kv[1] * lean);
    }
  }
  for (Track* tr : {&m.hip_x_, &m.hip_y_, &m.hip_z_, &m.torso_yaw_, &m.neck_yaw_, &m.pitch_, &m.roll_,
                    &m.lean_, &m.hand_[0], &m.hand_[1]}) {
    tr->Sort();
  }
  return m;
}

BodyPose MotionScript::At(double frame) const {
  BodyPose p;
  p.hip_m = Eigen::Vector3d(hip_x_.At(frame) + wander_x_.At(frame), hip_y_.At(frame),
                            hip_z_.At(frame) + wander_z_.At(frame));
  const double wy = wander_yaw_.At(frame);
  p.torso_yaw_deg = WrapDeg(torso_yaw_.At(frame) + 0.3 * wy);
  p.head_yaw_deg = WrapDeg(torso_yaw_.At(frame) + neck_yaw_.At(frame) + wy);
  p.head_pitch_deg = pitch_.At(frame) + wander_pitch_.At(frame);
  p.head_roll_deg = roll_.At(frame) + wander_roll_.At(frame);
  p.torso_lean_deg = lean_.At(frame);
  p.hand_raise = {hand_[0].At(frame), hand_[1].At(frame)};
  p.hand_face_gap_m = hand_gap_m_;
  p.stand = std::clamp((base_hip_y_m_ - p.hip_m.y()) / 0.3, 0.0, 1.0);
  return p;
}

}  // namespace headtrack::sim
