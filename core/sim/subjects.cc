#include "core/sim/subjects.h"

#include "absl/strings/str_format.h"
#include "core/sim/random.h"

namespace headtrack::sim {
namespace {

struct Row {
  // head
  double scale, width, length, face_length, jaw_width, nose, ears, hair_m, hair_len, hairline;
  double skin_refl, hair_refl;
  // body
  double shoulder, torso_h, depth, arm, hand, cloth_refl;
};

// scale width length face jaw nose ears hair  hlen  hline skin  hairR | shoulder torso depth arm hand cloth
constexpr Row kRows[8] = {
    {1.00, 1.00, 1.00, 1.00, 1.00, 1.00, 1.0, 0.015, 0.2, 0.45, 0.55, 0.25, 0.20, 0.52, 0.22, 1.00, 1.00, 0.45},
    {0.94, 0.96, 0.97, 0.95, 0.92, 0.85, 0.9, 0.035, 1.0, 0.55, 0.60, 0.18, 0.18, 0.48, 0.20, 0.93, 0.93, 0.70},
    {1.07, 1.05, 1.04, 1.08, 1.10, 1.15, 1.1, 0.004, 0.0, 0.60, 0.50, 0.35, 0.23, 0.56, 0.25, 1.06, 1.07, 0.30},
    {0.98, 1.07, 0.95, 0.92, 1.05, 0.95, 1.2, 0.022, 0.4, 0.40, 0.45, 0.15, 0.21, 0.53, 0.24, 1.00, 1.02, 0.60},
    {1.03, 0.95, 1.06, 1.10, 0.95, 1.25, 0.9, 0.010, 0.1, 0.65, 0.58, 0.40, 0.22, 0.55, 0.22, 1.04, 1.04, 0.25},
    {0.96, 1.00, 1.00, 0.98, 0.98, 0.90, 1.0, 0.045, 0.8, 0.45, 0.52, 0.30, 0.19, 0.50, 0.21, 0.97, 0.96, 0.80},
    {1.05, 1.02, 1.08, 1.02, 1.12, 1.05, 1.0, 0.000, 0.0, 0.90, 0.62, 0.60, 0.24, 0.58, 0.27, 1.08, 1.08, 0.40},
    {0.92, 0.98, 0.94, 0.96, 0.90, 0.80, 0.8, 0.028, 0.6, 0.50, 0.48, 0.20, 0.17, 0.47, 0.19, 0.92, 0.90, 0.55},
};

}  // namespace

std::string SubjectName(int index) { return absl::StrFormat("s%02d", index); }

SubjectProfile SubjectProfileFor(int index) {
  Row row;
  if (index >= 1 && index <= 8) {
    row = kRows[index - 1];
  } else {
    Rng rng(MixSeed(0x7375626A656374ull, static_cast<uint64_t>(index)));
    row = {rng.Uniform(0.92, 1.08), rng.Uniform(0.94, 1.07), rng.Uniform(0.93, 1.08), rng.Uniform(0.9, 1.1),
           rng.Uniform(0.9, 1.12),  rng.Uniform(0.8, 1.25),  rng.Uniform(0.8, 1.2),   rng.Uniform(0.0, 0.045),
           rng.Uniform(0.0, 1.0),   rng.Uniform(0.4, 0.8),   rng.Uniform(0.45, 0.62), rng.Uniform(0.15, 0.5),
           rng.Uniform(0.17, 0.24), rng.Uniform(0.47, 0.58), rng.Uniform(0.19, 0.27), rng.Uniform(0.92, 1.08),
           rng.Uniform(0.9, 1.08),  rng.Uniform(0.25, 0.8)};
  }
  SubjectProfile p;
  p.name = SubjectName(index);
  HeadShape& h = p.head;
  h.scale = row.scale;
  h.width = row.width;
  h.length = row.length;
  h.face_length = row.face_length;
  h.jaw_width = row.jaw_width;
  h.nose_size = row.nose;
  h.ear_size = row.ears;
  h.hair_thickness_m = row.hair_m;
  h.hair_length = row.hair_len;
  h.hairline = row.hairline;
  h.skin_reflectivity = row.skin_refl;
  h.hair_reflectivity = row.hair_refl;
  h.bump_seed = static_cast<uint64_t>(index) * 7919u + 17u;
  BodyShape& b = p.body;
  b.shoulder_half_width_m = row.shoulder;
  b.chest_half_width_m = row.shoulder * 0.83;
  b.waist_half_width_m = row.shoulder * 0.74;
  b.torso_height_m = row.torso_h;
  b.torso_depth_m = row.depth;
  b.upper_arm_m = 0.29 * row.arm;
  b.forearm_m = 0.26 * row.arm;
  b.arm_radius_m = 0.045 * (row.shoulder / 0.20);
  b.hand_length_m = 0.19 * row.hand;
  b.hand_width_m = 0.09 * row.hand;
  b.neck_radius_m = 0.052 * row.scale;
  b.clothing_reflectivity = row.cloth_refl;
  b.skin_reflectivity = row.skin_refl;
  return p;
}

}  // namespace headtrack::sim
