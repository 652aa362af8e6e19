// Contact sheets of simulated frames for checking labels by eye: depth colour-mapped (near bright
// and warm, far dark, no measurement black), upscaled, with the label window in green and the
// head centre as a red cross.
// Thread safety: pure functions. Errors: WriteMontage returns InvalidArgument when there is no
// frame or max_frames < 1, and the PNG writer's errors otherwise.
#ifndef HEADTRACK_CORE_SIM_MONTAGE_H_
#define HEADTRACK_CORE_SIM_MONTAGE_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/png_io.h"
#include "core/sim/spec.h"

namespace headtrack::sim {

struct MontageOptions {
  int scale = 3;         // each depth pixel becomes scale x scale picture pixels
  int columns = 0;       // tiles per row; 0 picks about a square grid
  // Each tile maps its own 2nd..98th depth percentile from bright (near) to dark (far), shaded by
  // the depth gradient; tiles with fewer than 10 measured pixels use this range instead.
  double near_m = 0.4;
  double far_m = 4.5;
};

// Picks up to `max_frames` frames spread evenly over all sequences, in order. A small square in a
// tile's top-left corner flags it: yellow = hand covers >= 20 % of the window, cyan = back of the
// head (|yaw| > 120), magenta = no head visible.
absl::StatusOr<RgbImage> RenderMontage(const std::vector<SimulatedSequence>& sequences, int max_frames,
                                       const MontageOptions& options = {});

absl::Status WriteMontage(const std::vector<SimulatedSequence>& sequences, const std::string& png_path,
                          int max_frames, const MontageOptions& options = {});

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_MONTAGE_H_
