// The simulated people: per-subject head and body shape, fixed by the subject number alone so a
// subject looks the same in every sequence and preset.
// Thread safety: pure functions; safe from any thread. Errors: none; any index >= 1 is valid.
#ifndef HEADTRACK_CORE_SIM_SUBJECTS_H_
#define HEADTRACK_CORE_SIM_SUBJECTS_H_

#include <string>

#include "core/sim/body.h"
#include "core/sim/head_model.h"

namespace headtrack::sim {

struct SubjectProfile {
  std::string name;   // "s01", "s02", ...
  HeadShape head;
  BodyShape body;
};

// Subjects 1..8 are hand-designed to differ clearly (head size, face shape, hair volume and
// darkness, build, arm length, clothing); higher numbers are drawn from seeded ranges.
SubjectProfile SubjectProfileFor(int index);

// "s01" for 1, "s12" for 12.
std::string SubjectName(int index);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_SUBJECTS_H_
