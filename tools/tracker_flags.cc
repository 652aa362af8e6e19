#include "tools/tracker_flags.h"

#include "absl/strings/str_cat.h"

namespace headtrack::tools {

absl::StatusOr<TrackerOptions> TrackerOptionsFromFlags(const FlagParser& flags) {
  TrackerOptions o;
  o.smoothing = flags.GetBool("smoothing");
  const std::string mode = flags.Get("mode", "full");
  if (mode == "full") {
    o.mode = InterpolationMode::kFull;
  } else if (mode == "nearest") {
    o.mode = InterpolationMode::kNearestOnly;
  } else if (mode == "no-correlation") {
    o.mode = InterpolationMode::kWithoutCorrelation;
  } else {
    return absl::InvalidArgumentError(absl::StrCat("--mode must be full, nearest or no-correlation, got '", mode, "'"));
  }
  return o;
}

}  // namespace headtrack::tools
