#include "core/sim/difficulty.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace headtrack::sim {

DifficultyReport MeasureDifficulty(const std::vector<FrameStats>& stats) {
  DifficultyReport r;
  r.frames = static_cast<int>(stats.size());
  if (stats.empty()) return r;
  for (const auto& s : stats) {
    const double yaw = std::abs(s.yaw_deg);
    r.yaw_over_45 += yaw > 45;
    r.yaw_over_120 += yaw > 120;
    r.hand_cover_20 += s.hand_cover_frac >= 0.2;
    r.border += s.touches_border;
    r.not_visible += !s.visible;
  }
  const double n = r.frames;
  r.yaw_over_45 /= n;
  r.yaw_over_120 /= n;
  r.hand_cover_20 /= n;
  r.border /= n;
  r.not_visible /= n;
  return r;
}

DifficultyReport MeasureDifficulty(const std::vector<SimulatedSequence>& sequences) {
  std::vector<FrameStats> all;
  for (const auto& s : sequences) all.insert(all.end(), s.stats.begin(), s.stats.end());
  return MeasureDifficulty(all);
}

std::string FormatDifficulty(const DifficultyReport& r, const DifficultyFloors& f) {
  std::string out = absl::StrFormat("difficulty over %d frames (share, floor for the paper preset):\n", r.frames);
  auto line = [&](const char* what, double share, double floor) {
    absl::StrAppendFormat(&out, "  %-40s %5.1f %%  (>= %.0f %%)\n", what, 100 * share, 100 * floor);
  };
  line("|yaw| > 45 deg", r.yaw_over_45, f.yaw_over_45);
  line("|yaw| > 120 deg (back of the head)", r.yaw_over_120, f.yaw_over_120);
  line("hand covering >= 20 % of the head window", r.hand_cover_20, f.hand_cover_20);
  line("head window touching the image border", r.border, f.border);
  line("no head visible", r.not_visible, f.not_visible);
  return out;
}

absl::Status CheckDifficultyFloors(const DifficultyReport& r, const DifficultyFloors& f) {
  std::vector<std::string> low;
  auto check = [&](const char* what, double share, double floor) {
    if (share < floor) low.push_back(absl::StrFormat("%s %.1f %% < %.0f %%", what, 100 * share, 100 * floor));
  };
  check("|yaw|>45", r.yaw_over_45, f.yaw_over_45);
  check("|yaw|>120", r.yaw_over_120, f.yaw_over_120);
  check("hand>=20%", r.hand_cover_20, f.hand_cover_20);
  check("border", r.border, f.border);
  check("not visible", r.not_visible, f.not_visible);
  if (low.empty()) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat("difficulty below floor: ", absl::StrJoin(low, "; ")));
}

}  // namespace headtrack::sim
