// Stage 0: foreground segmentation by depth (algorithm.md section 0).
// Thread safety: Segmenter holds scratch buffers, so use one per thread (a Tracker owns one);
// BackgroundModel is immutable once built.
// Errors: InvalidArgument from Validate() for inconsistent options or a background of the wrong size.
#ifndef HEADTRACK_CORE_SEGMENTATION_H_
#define HEADTRACK_CORE_SEGMENTATION_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

struct SegmentationOptions {
  // Depth gate in metres: pixels nearer than near_m or farther than far_m are background. The
  // person sits between 0.6 m and 1.8 m; 2.2 m drops the wall behind while keeping a leaning-back
  // person.
  double near_m = 0.30;
  double far_m = 2.20;
  // With a learned background, a pixel is foreground only if nearer than background - margin.
  double background_margin_m = 0.06;
  // Neighbouring pixels belong to one component when their depths differ by less than this.
  double connect_step_m = 0.08;
  // Components smaller than this fraction of the image are dropped as noise.
  double min_component_fraction = 0.004;
  // Besides the largest component, keep the others whose median depth lies within this distance
  // of the largest one's (a hand in front of the face, an arm cut off by the desk).
  double keep_depth_band_m = 0.45;

  absl::Status Validate() const;
};

// A per-pixel background depth learned from empty-scene frames (the median of their valid depths).
class BackgroundModel {
 public:
  static absl::StatusOr<BackgroundModel> Learn(const std::vector<DepthImage>& empty_frames);
  const DepthImage& depth_m() const { return depth_m_; }

 private:
  DepthImage depth_m_;
};

struct SegmentationResult {
  int foreground_pixels = 0;
  int components_kept = 0;
};

class Segmenter {
 public:
  explicit Segmenter(SegmentationOptions options) : options_(options) {}

  // Zeroes every background pixel of `image` (metres, working resolution) in place. `background`
  // may be null; when given it must match the image size.
  SegmentationResult Segment(DepthImage* image, const BackgroundModel* background = nullptr);

 private:
  SegmentationOptions options_;
  std::vector<int32_t> label_, stack_, sizes_;
  std::vector<float> depth_sum_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SEGMENTATION_H_
