#include "tools/tracker_flags.h"

#include "absl/strings/str_cat.h"

namespace headtrack::tools {

absl::StatusOr<TrackerOptions> TrackerOptionsFromFlags(const FlagParser& flags) {
  TrackerOptions o;
  o.smoothing = flags.GetBool("smoothing");
  o.static_scene.enabled = !flags.GetBool("no-static-scene");
  if (flags.GetBool("no-proposal")) o.acquire_proposal_head_width_m = 0;
  if (flags.GetBool("no-border-edges")) {
    o.keep_border_edges = false;
    o.refinement.reach_picture_border = false;
  }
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
  if (flags.Has("candidates")) {
    const absl::StatusOr<int> n = flags.GetInt("candidates", o.max_candidates);
    if (!n.ok()) return n.status();
    o.max_candidates = *n;
    if (absl::Status s = o.Validate(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--candidates must be in 1..256, got ", *n));
    }
  }
  if (flags.Has("drop-ratio")) {
    const absl::StatusOr<double> ratio = flags.GetDouble("drop-ratio", o.drop_correlation_ratio);
    if (!ratio.ok()) return ratio.status();
    o.drop_correlation_ratio = *ratio;
    if (absl::Status s = o.Validate(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--drop-ratio must be 0 (off) or at least 1, got ", *ratio));
    }
  }
  return o;
}

}  // namespace headtrack::tools
