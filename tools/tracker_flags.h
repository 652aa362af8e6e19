// Tracker options from command-line flags (--smoothing, --mode, --candidates, --drop-ratio,
// --no-static-scene, --no-proposal, --no-border-edges), shared by track and render.
// Errors: InvalidArgument for an unknown --mode, a --candidates that is not a whole number in
// 1..256, or a --drop-ratio that is not a number, 0 or >= 1.
#ifndef HEADTRACK_TOOLS_TRACKER_FLAGS_H_
#define HEADTRACK_TOOLS_TRACKER_FLAGS_H_

#include "absl/status/statusor.h"
#include "core/tracker.h"
#include "tools/flags.h"

namespace headtrack::tools {

absl::StatusOr<TrackerOptions> TrackerOptionsFromFlags(const FlagParser& flags);

}  // namespace headtrack::tools

#endif  // HEADTRACK_TOOLS_TRACKER_FLAGS_H_
