#include "core/segmentation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace headtrack {

absl::Status SegmentationOptions::Validate() const {
  if (!(near_m >= 0 && far_m > near_m)) {
    return absl::InvalidArgumentError(absl::StrCat("depth gate needs 0 <= near_m < far_m, got ", near_m, "..", far_m));
  }
  if (!(connect_step_m > 0)) return absl::InvalidArgumentError("connect_step_m must be positive");
  if (!(min_component_fraction >= 0 && min_component_fraction < 1)) {
    return absl::InvalidArgumentError("min_component_fraction must be in [0, 1)");
  }
  if (!(keep_depth_band_m >= 0)) return absl::InvalidArgumentError("keep_depth_band_m must be >= 0");
  if (!(background_margin_m >= 0)) return absl::InvalidArgumentError("background_margin_m must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<BackgroundModel> BackgroundModel::Learn(const std::vector<DepthImage>& empty_frames) {
  if (empty_frames.empty()) return absl::InvalidArgumentError("background needs at least one empty-scene frame");
  const auto rows = empty_frames[0].rows(), cols = empty_frames[0].cols();
  for (const auto& f : empty_frames) {
    if (f.rows() != rows || f.cols() != cols) {
      return absl::InvalidArgumentError("background frames differ in size");
    }
  }
  BackgroundModel m;
  m.depth_m_.setZero(rows, cols);
  std::vector<float> v;
  for (Eigen::Index i = 0; i < rows * cols; ++i) {
    v.clear();
    for (const auto& f : empty_frames) {
      const float d = f.data()[i];
      if (d > 0.f && std::isfinite(d)) v.push_back(d);
    }
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m.depth_m_.data()[i] = v[v.size() / 2];
  }
  return m;
}

SegmentationResult Segmenter::Segment(DepthImage* image, const BackgroundModel* background) {
  const int rows = static_cast<int>(image->rows()), cols = static_cast<int>(image->cols());
  const int n = rows * cols;
  float* d = image->data();
  const float near = static_cast<float>(options_.near_m), far = static_cast<float>(options_.far_m);
  const float* bg = (background && background->depth_m().rows() == rows && background->depth_m().cols() == cols)
                        ? background->depth_m().data()
                        : nullptr;
  const float margin = static_cast<float>(options_.background_margin_m);
  for (int i = 0; i < n; ++i) {
    const float v = d[i];
    bool keep = v >= near && v <= far;  // false for NaN
    if (keep && bg && bg[i] > 0.f) keep = v < bg[i] - margin;
    if (!keep) d[i] = 0.f;
  }

  // Connected components with depth continuity (4-neighbourhood).
  label_.assign(n, -1);
  stack_.resize(n);
  sizes_.clear();
  depth_sum_.clear();
  const float step = static_cast<float>(options_.connect_step_m);
  int num = 0;
  for (int start = 0; start < n; ++start) {
    if (d[start] == 0.f || label_[start] >= 0) continue;
    int top = 0, size = 0;
    float sum = 0.f;
    stack_[top++] = start;
    label_[start] = num;
    while (top > 0) {
      const int p = stack_[--top];
      ++size;
      sum += d[p];
      const int r = p / cols, c = p - r * cols;
      const float dp = d[p];
      auto visit = [&](int q) {
        if (label_[q] < 0 && d[q] != 0.f && std::abs(d[q] - dp) < step) {
          label_[q] = num;
          stack_[top++] = q;
        }
      };
      if (c > 0) visit(p - 1);
      if (c + 1 < cols) visit(p + 1);
      if (r > 0) visit(p - cols);
      if (r + 1 < rows) visit(p + cols);
    }
    sizes_.push_back(size);
    depth_sum_.push_back(sum);
    ++num;
  }

  SegmentationResult result;
  if (num == 0) return result;
  const int largest = static_cast<int>(std::max_element(sizes_.begin(), sizes_.end()) - sizes_.begin());
  const float min_size = static_cast<float>(options_.min_component_fraction * n);
  const float largest_mean = depth_sum_[largest] / sizes_[largest];
  // Reuse stack_ as the keep table.
  std::vector<int32_t>& keep = stack_;
  for (int k = 0; k < num; ++k) {
    const bool big = sizes_[k] >= min_size;
    const float mean = depth_sum_[k] / sizes_[k];
    keep[k] = big && (k == largest || std::abs(mean - largest_mean) <= options_.keep_depth_band_m);
    result.components_kept += keep[k];
  }
  for (int i = 0; i < n; ++i) {
    if (d[i] == 0.f) continue;
    if (keep[label_[i]]) {
      ++result.foreground_pixels;
    } else {
      d[i] = 0.f;
    }
  }
  return result;
}

}  // namespace headtrack
