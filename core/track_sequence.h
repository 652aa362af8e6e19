// Tracks every frame of an in-memory sequence with one Tracker, in order.
// Thread safety: reentrant; each call builds its own Tracker.
// Errors: the first frame's error, if any, with its frame number.
#ifndef HEADTRACK_CORE_TRACK_SEQUENCE_H_
#define HEADTRACK_CORE_TRACK_SEQUENCE_H_

#include <functional>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/dataset.h"
#include "core/tracker.h"

namespace headtrack {

// `on_frame(index, result, detail)` is called after each frame when given.
using FrameCallback = std::function<void(int, const TrackResult&, const TrackDetail&)>;

absl::StatusOr<std::vector<TrackResult>> TrackSequence(const std::shared_ptr<const Model>& model,
                                                       const LabelledSequence& sequence,
                                                       const TrackerOptions& options,
                                                       const FrameCallback& on_frame = nullptr);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_TRACK_SEQUENCE_H_
