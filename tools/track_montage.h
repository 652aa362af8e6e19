// A montage of tracked frames: the segmented working image, the labelled window (green), the
// candidates that carry weight (thin cyan) and the interpolated window (thick red), like the
// paper's Figures 4 to 9. Shared by `headtrack render` and `headtrack experiment`.
// Errors: the tracker's, or InvalidArgument for an empty frame selection.
#ifndef HEADTRACK_TOOLS_TRACK_MONTAGE_H_
#define HEADTRACK_TOOLS_TRACK_MONTAGE_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/dataset.h"
#include "core/picture.h"
#include "core/tracker.h"

namespace headtrack::tools {

struct MontageOptions {
  int frames = 24;        // evenly spaced over [first, last]
  int first = 0;
  int last = -1;          // last frame to consider; -1 is the sequence's last
  int scale = 4;          // pixels per working pixel
  int columns = 6;
  double min_candidate_weight = 0.02;  // thinner candidates are not drawn
};

// Tracks `seq` from its first frame (so the shown frames have their real temporal context).
// `shown` (may be null) receives the indices of the frames drawn, which are fewer than
// options.frames when the range holds fewer frames.
absl::StatusOr<RgbImage> TrackMontage(const std::shared_ptr<const Model>& model, const LabelledSequence& seq,
                                      const TrackerOptions& tracker_options, const MontageOptions& options,
                                      std::vector<int>* shown = nullptr);

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_TRACK_MONTAGE_H_
