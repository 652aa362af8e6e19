// Named sets of movies: "paper" (10 movies of 8 subjects, ~2,300 frames at 64x64, like the paper's
// data), "paper-test" (one held-out movie with a different script for each of s01..s06) and
// "quick" (3 short movies for tests).
// Thread safety: pure function. Errors: InvalidArgument for an unknown preset name.
#ifndef HEADTRACK_CORE_SIM_PRESETS_H_
#define HEADTRACK_CORE_SIM_PRESETS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sim/spec.h"

namespace headtrack::sim {

// The names PresetSpecs() accepts.
std::vector<std::string> PresetNames();

// The specs of a preset; every spec's seed derives from `seed` and its position, so one seed fixes
// the whole data set. Movie names are "seqNN_sXX" ("testNN_sXX" for paper-test).
absl::StatusOr<std::vector<SequenceSpec>> PresetSpecs(const std::string& preset, uint64_t seed);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_PRESETS_H_
