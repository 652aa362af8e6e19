#include "core/sim/presets.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/sim/random.h"
#include "core/sim/subjects.h"

namespace headtrack::sim {
namespace {

std::vector<SequenceSpec> Build(const std::string& prefix, uint64_t seed, uint64_t salt,
                                const std::vector<int>& subjects, const std::vector<int>& frames) {
  std::vector<SequenceSpec> specs;
  for (size_t i = 0; i < subjects.size(); ++i) {
    SequenceSpec s;
    s.subject_index = subjects[i];
    s.subject = SubjectName(subjects[i]);
    s.name = absl::StrFormat("%s%02d_%s", prefix, static_cast<int>(i), s.subject);
    s.seed = MixSeed(MixSeed(seed, salt), i);
    s.num_frames = frames[i];
    specs.push_back(s);
  }
  return specs;
}

}  // namespace

std::vector<std::string> PresetNames() { return {"paper", "paper-test", "quick"}; }

absl::StatusOr<std::vector<SequenceSpec>> PresetSpecs(const std::string& preset, uint64_t seed) {
  if (preset == "paper") {
    // 2,287 frames, as in the paper; s02 and s05 appear twice.
    return Build("seq", seed, 0x7061706572ull, {1, 2, 3, 4, 5, 6, 7, 8, 2, 5},
                 {236, 221, 248, 215, 232, 240, 226, 219, 244, 206});
  }
  if (preset == "paper-test") {
    return Build("test", seed, 0x7465737473ull, {1, 2, 3, 4, 5, 6}, {212, 168, 230, 155, 196, 183});
  }
  if (preset == "quick") {
    return Build("seq", seed, 0x717569636Bull, {1, 2, 3}, {60, 60, 60});
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown preset '", preset, "' (expected one of ", absl::StrJoin(PresetNames(), ", "), ")"));
}

}  // namespace headtrack::sim
