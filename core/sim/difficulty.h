// How hard a simulated data set is: the shares of frames with large yaw, the back of the head, a
// hand over the face, the head at the image border, and no head at all; and the floors the paper
// preset must reach.
// Thread safety: pure functions. Errors: CheckDifficultyFloors() returns FailedPrecondition
// listing every share below its floor.
#ifndef HEADTRACK_CORE_SIM_DIFFICULTY_H_
#define HEADTRACK_CORE_SIM_DIFFICULTY_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/sim/spec.h"

namespace headtrack::sim {

struct DifficultyReport {
  int frames = 0;
  double yaw_over_45 = 0;     // share of frames with |yaw| > 45 degrees
  double yaw_over_120 = 0;    // |yaw| > 120 degrees: the back of the head
  double hand_cover_20 = 0;   // FrameStats::hand_cover_frac >= 0.2
  double border = 0;          // FrameStats::touches_border
  double not_visible = 0;     // !FrameStats::visible
};

// Minimum shares required of the paper preset.
struct DifficultyFloors {
  double yaw_over_45 = 0.20;
  double yaw_over_120 = 0.05;
  double hand_cover_20 = 0.10;
  double border = 0.08;
  double not_visible = 0.03;
};

// Shares over all frames of all sequences (0 everywhere for no frames).
DifficultyReport MeasureDifficulty(const std::vector<SimulatedSequence>& sequences);
DifficultyReport MeasureDifficulty(const std::vector<FrameStats>& stats);

// A small table, one condition a line, with the floor beside each share.
std::string FormatDifficulty(const DifficultyReport& report, const DifficultyFloors& floors = {});

absl::Status CheckDifficultyFloors(const DifficultyReport& report, const DifficultyFloors& floors = {});

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_DIFFICULTY_H_
