// Stage 0: foreground segmentation by depth (algorithm.md section 0): a depth gate, an optional
// learned background, connected components with depth continuity, and the choice of which
// components are the person.
// Thread safety: Segmenter holds scratch buffers, so use one per thread (a Tracker owns one);
// BackgroundModel and PersonClassifier are immutable once built.
// Errors: InvalidArgument from Validate()/Train()/Learn() for inconsistent options or inputs.
#ifndef HEADTRACK_CORE_SEGMENTATION_H_
#define HEADTRACK_CORE_SEGMENTATION_H_

#include <array>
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
  // The same for vertical neighbours. Smaller, because a desk top or a floor seen from above
  // recedes row by row in small steps and would otherwise fuse with the person sitting behind it,
  // while a sitting person's front is nearly vertical.
  double connect_step_vertical_m = 0.08;
  // Components smaller than this fraction of the image are dropped as noise.
  double min_component_fraction = 0.004;
  // Without a person classifier: besides the largest component, keep the others whose mean depth
  // lies within this distance of the largest one's.
  double keep_depth_band_m = 0.45;
  // With a person classifier: keep the components it rates at least person_probability; when
  // none reaches it, keep the most probable one if it reaches fallback_probability.
  double person_probability = 0.5;
  double fallback_probability = 0.05;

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

// Shape and depth facts about one connected component. Sizes are metric (metres at the
// component's mean depth), so they do not change as the person leans in or out.
struct ComponentFeatures {
  static constexpr int kCount = 16;
  std::array<float, kCount> v{};
  int area = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounding box, exclusive end
};

// Decides which components belong to the person: logistic regression on the component features
// and their squares, learned from labelled frames (a component is the person's when it covers part
// of the labelled head window). Cluttered rooms defeat "keep the largest component": a desk edge in
// front or a bookshelf beside the person is often larger than the person.
class PersonClassifier {
 public:
  static constexpr int kDims = 1 + 2 * ComponentFeatures::kCount;

  // Fits on `features` with 0/1 `labels` (ridge-regularized Newton iterations). Fails when either
  // class is missing.
  static absl::StatusOr<PersonClassifier> Train(const std::vector<ComponentFeatures>& features,
                                                const std::vector<uint8_t>& labels);
  // From stored parameters (mean, scale, weights of kDims); fails on wrong sizes or non-finite values.
  static absl::StatusOr<PersonClassifier> FromParameters(std::vector<float> mean, std::vector<float> scale,
                                                         std::vector<float> weights);

  // Probability that the component belongs to the person.
  float Probability(const ComponentFeatures& f) const;

  const std::vector<float>& mean() const { return mean_; }
  const std::vector<float>& scale() const { return scale_; }
  const std::vector<float>& weights() const { return weights_; }

 private:
  void Expand(const ComponentFeatures& f, float* x) const;
  std::vector<float> mean_, scale_, weights_;
};

struct SegmentationResult {
  int foreground_pixels = 0;
  int components_kept = 0;
};

class Segmenter {
  struct ComponentSums {
    double x = 0, y = 0, d = 0, d2 = 0;
  };
  // A maximal run [c0, c1) of one row's foreground pixels that connect horizontally; `parent` links
  // it into the union-find of its component.
  struct Run {
    int32_t row, c0, c1, parent;
  };
  // One component's top and shoulder bands (rows [y0, top_rows) and [sh_begin, sh_end)) and the
  // columns its pixels there span.
  struct Bands {
    int top_rows, sh_begin, sh_end, top_lo, top_hi, sh_lo, sh_hi;
  };

 public:
  // `fx_px`, `fy_px`: the working camera's focal lengths, for metric component sizes.
  Segmenter(SegmentationOptions options, double fx_px, double fy_px)
      : options_(options), fx_px_(fx_px), fy_px_(fy_px) {}

  // Applies the gate (and background) to `image` in place and labels its components; their
  // features are then in components(). `background` may be null.
  void FindComponents(DepthImage* image, const BackgroundModel* background = nullptr);
  const std::vector<ComponentFeatures>& components() const { return features_; }
  // Label of every pixel after FindComponents(): component index, or -1.
  const std::vector<int32_t>& labels() const { return label_; }

  // Zeroes every pixel whose component is not kept, in the image FindComponents() last labelled.
  // keep.size() == components().size().
  SegmentationResult Keep(DepthImage* image, const std::vector<uint8_t>& keep) const;

  // FindComponents() then Keep(): with a classifier, the components it gives probability >= 0.5;
  // without one, the largest component and those within keep_depth_band_m of its depth.
  //
  // `previous_head` (may be null): where the head was a frame ago, in working pixels. Then a
  // component that covers part of that window is kept whatever the classifier says, and a
  // component whose box lies wholly outside the region a person with that head can occupy (one
  // window width to either side, from half a window above it to the bottom of the image) is
  // dropped: furniture beside a tracked person stays out. When no component qualifies so, the one
  // in that region with the most pixels (at least 3) inside the old window is kept alone, so that a
  // head leaving the picture fast is not traded for whatever the classifier likes best.
  SegmentationResult Segment(DepthImage* image, const BackgroundModel* background = nullptr,
                             const PersonClassifier* classifier = nullptr, const Window* previous_head = nullptr);

  // Frees the per-image buffers (labels, runs, components); components() and labels()
  // are empty until the next FindComponents().
  void ReleaseBuffers() {
    std::vector<int32_t>().swap(label_);
    std::vector<Run>().swap(runs_);
    std::vector<int>().swap(row_begin_);
    std::vector<int>().swap(run_component_);
    std::vector<int>().swap(kept_index_);
    std::vector<Bands>().swap(bands_);
    std::vector<ComponentSums>().swap(sums_);
    std::vector<ComponentFeatures>().swap(features_);
    std::vector<uint8_t>().swap(keep_);
    std::vector<int>().swap(inside_);
  }

 private:
  SegmentationOptions options_;
  double fx_px_, fy_px_;
  std::vector<int32_t> label_;
  // FindComponents' scratch: the runs in scan order, where each row's begin there, each run's
  // component (then its index among the kept ones), each component's index among the kept ones
  // (-1 when dropped), and the kept components' bands and sums.
  std::vector<Run> runs_;
  std::vector<int> row_begin_, run_component_, kept_index_;
  std::vector<Bands> bands_;
  std::vector<ComponentSums> sums_;
  std::vector<ComponentFeatures> features_;
  std::vector<uint8_t> keep_;
  std::vector<int> inside_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SEGMENTATION_H_
