#include "core/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <Eigen/Dense>

#include "absl/strings/str_cat.h"
#include "core/correlation.h"

namespace headtrack {

absl::Status SegmentationOptions::Validate() const {
  if (!(near_m >= 0 && far_m > near_m)) {
    return absl::InvalidArgumentError(absl::StrCat("depth gate needs 0 <= near_m < far_m, got ", near_m, "..", far_m));
  }
  if (!(connect_step_m > 0 && connect_step_vertical_m > 0)) {
    return absl::InvalidArgumentError("connect_step_m and connect_step_vertical_m must be positive");
  }
  if (!(min_component_fraction >= 0 && min_component_fraction < 1)) {
    return absl::InvalidArgumentError("min_component_fraction must be in [0, 1)");
  }
  if (!(keep_depth_band_m >= 0)) return absl::InvalidArgumentError("keep_depth_band_m must be >= 0");
  if (!(person_probability > 0 && person_probability <= 1 && fallback_probability > 0 &&
        fallback_probability <= person_probability)) {
    return absl::InvalidArgumentError("need 0 < fallback_probability <= person_probability <= 1");
  }
  if (!(background_margin_m >= 0)) return absl::InvalidArgumentError("background_margin_m must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<BackgroundModel> BackgroundModel::Learn(const std::vector<DepthImage>& empty_frames) {
  if (empty_frames.empty()) return absl::InvalidArgumentError("background needs at least one empty-scene frame");
  const auto rows = empty_frames[0].rows(), cols = empty_frames[0].cols();
  for (const auto& f : empty_frames) {
    if (f.rows() != rows || f.cols() != cols) return absl::InvalidArgumentError("background frames differ in size");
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

// ---------------------------------------------------------------------------------------------
// PersonClassifier

void PersonClassifier::Expand(const ComponentFeatures& f, float* x) const {
  constexpr int n = ComponentFeatures::kCount;
  x[0] = 1.f;
  for (int i = 0; i < n; ++i) {
    const float z = (f.v[i] - mean_[i]) * scale_[i];
    x[1 + i] = z;
    x[1 + n + i] = z * z;
  }
}

float PersonClassifier::Probability(const ComponentFeatures& f) const {
  float x[kDims];
  Expand(f, x);
  float s = 0.f;
  for (int i = 0; i < kDims; ++i) s += weights_[i] * x[i];
  s = std::clamp(s, -30.f, 30.f);
  return 1.f / (1.f + std::exp(-s));
}

absl::StatusOr<PersonClassifier> PersonClassifier::FromParameters(std::vector<float> mean, std::vector<float> scale,
                                                                  std::vector<float> weights) {
  if (mean.size() != ComponentFeatures::kCount || scale.size() != ComponentFeatures::kCount ||
      weights.size() != kDims) {
    return absl::InvalidArgumentError("person classifier parameters have the wrong sizes");
  }
  for (const auto* v : {&mean, &scale, &weights}) {
    for (float x : *v) {
      if (!std::isfinite(x)) return absl::InvalidArgumentError("person classifier parameters are not finite");
    }
  }
  PersonClassifier c;
  c.mean_ = std::move(mean);
  c.scale_ = std::move(scale);
  c.weights_ = std::move(weights);
  return c;
}

absl::StatusOr<PersonClassifier> PersonClassifier::Train(const std::vector<ComponentFeatures>& features,
                                                         const std::vector<uint8_t>& labels) {
  constexpr int n = ComponentFeatures::kCount;
  if (features.size() != labels.size() || features.empty()) {
    return absl::InvalidArgumentError("person classifier needs one label per component");
  }
  size_t pos = 0;
  for (uint8_t l : labels) pos += l != 0;
  if (pos == 0 || pos == labels.size()) {
    return absl::InvalidArgumentError("person classifier needs both person and non-person components");
  }
  PersonClassifier c;
  c.mean_.assign(n, 0.f);
  c.scale_.assign(n, 1.f);
  const double m = static_cast<double>(features.size());
  for (int i = 0; i < n; ++i) {
    double s = 0, s2 = 0;
    for (const auto& f : features) {
      s += f.v[i];
      s2 += static_cast<double>(f.v[i]) * f.v[i];
    }
    const double mean = s / m, var = std::max(0.0, s2 / m - mean * mean);
    c.mean_[i] = static_cast<float>(mean);
    c.scale_[i] = static_cast<float>(var > 1e-12 ? 1.0 / std::sqrt(var) : 1.0);
  }
  c.weights_.assign(kDims, 0.f);
  Eigen::MatrixXd x(features.size(), kDims);
  Eigen::VectorXd y(features.size());
  for (size_t r = 0; r < features.size(); ++r) {
    float row[kDims];
    c.Expand(features[r], row);
    for (int k = 0; k < kDims; ++k) x(r, k) = row[k];
    y[r] = labels[r] ? 1.0 : 0.0;
  }
  // Newton (IRLS) with a small ridge penalty, which also keeps separable data finite.
  constexpr double kRidge = 1e-2;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(kDims);
  for (int it = 0; it < 25; ++it) {
    const Eigen::VectorXd s = (x * w).cwiseMax(-30.0).cwiseMin(30.0);
    const Eigen::VectorXd p = (1.0 + (-s).array().exp()).inverse().matrix();
    const Eigen::VectorXd r = p.array() * (1.0 - p.array());
    Eigen::VectorXd grad = x.transpose() * (p - y) + kRidge * m * w;
    Eigen::MatrixXd hess = x.transpose() * r.asDiagonal() * x;
    hess.diagonal().array() += kRidge * m;
    const Eigen::VectorXd step = hess.ldlt().solve(grad);
    w -= step;
    if (step.norm() < 1e-6) break;
  }
  for (int k = 0; k < kDims; ++k) c.weights_[k] = static_cast<float>(w[k]);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Segmenter

void Segmenter::FindComponents(DepthImage* image, const BackgroundModel* background) {
  const int rows = static_cast<int>(image->rows()), cols = static_cast<int>(image->cols());
  const int n = rows * cols;
  float* d = image->data();
  const float near = static_cast<float>(options_.near_m), far = static_cast<float>(options_.far_m);
  const float* bg = (background && background->depth_m().rows() == rows && background->depth_m().cols() == cols)
                        ? background->depth_m().data()
                        : nullptr;
  const float margin = static_cast<float>(options_.background_margin_m);
  // Branch-free, so that the compiler vectorizes both loops; a comparison with NaN is false, so
  // NaN pixels become background.
  if (bg) {
    for (int i = 0; i < n; ++i) {
      const float v = d[i];
      const bool keep = v >= near && v <= far && (!(bg[i] > 0.f) || v < bg[i] - margin);
      d[i] = keep ? v : 0.f;
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const float v = d[i];
      d[i] = (v >= near && v <= far) ? v : 0.f;
    }
  }

  // Connected components with depth continuity (4-neighbourhood), on runs: each row splits into
  // maximal runs of foreground pixels whose horizontal neighbours connect; runs of adjacent rows
  // join when any column they share connects vertically. A union-find over the runs (its root is
  // always the run that comes first in scan order) gives the components, numbered in the order of
  // their first pixel in scan order, as a flood fill from each unlabelled pixel in scan order would.
  // Sums run over each component's pixels in scan order, so they are the same every time.
  const float step = static_cast<float>(options_.connect_step_m);
  const float vstep = static_cast<float>(options_.connect_step_vertical_m);
  const int min_size = std::max(1, static_cast<int>(options_.min_component_fraction * n));
  runs_.clear();
  row_begin_.assign(rows + 1, 0);
  for (int r = 0; r < rows; ++r) {
    row_begin_[r] = static_cast<int>(runs_.size());
    const float* row = d + static_cast<ptrdiff_t>(r) * cols;
    for (int c = 0; c < cols;) {
      if (row[c] == 0.f) {
        ++c;
        continue;
      }
      const int c0 = c++;
      while (c < cols && row[c] != 0.f && std::abs(row[c] - row[c - 1]) < step) ++c;
      runs_.push_back({r, c0, c, static_cast<int32_t>(runs_.size())});
    }
  }
  row_begin_[rows] = static_cast<int>(runs_.size());
  Run* const runs = runs_.data();
  auto find = [runs](int32_t i) {
    while (runs[i].parent != i) {
      runs[i].parent = runs[runs[i].parent].parent;  // path halving
      i = runs[i].parent;
    }
    return i;
  };
  for (int r = 1; r < rows; ++r) {
    const float* above = d + static_cast<ptrdiff_t>(r - 1) * cols;
    const float* here = above + cols;
    for (int i = row_begin_[r - 1], j = row_begin_[r]; i < row_begin_[r] && j < row_begin_[r + 1];) {
      const int lo = std::max(runs[i].c0, runs[j].c0), hi = std::min(runs[i].c1, runs[j].c1);
      for (int c = lo; c < hi; ++c) {
        if (std::abs(here[c] - above[c]) < vstep) {
          const int32_t a = find(i), b = find(j);
          if (a != b) runs[std::max(a, b)].parent = std::min(a, b);
          break;
        }
      }
      if (runs[i].c1 <= runs[j].c1) {
        ++i;
      } else {
        ++j;
      }
    }
  }
  const int num_runs = static_cast<int>(runs_.size());
  run_component_.resize(num_runs);
  features_.clear();
  sums_.clear();
  int num = 0;
  for (int i = 0; i < num_runs; ++i) {
    const Run& run = runs[i];
    const int32_t root = find(i);
    int k;
    if (root == i) {
      k = num++;
      ComponentFeatures f;
      f.x0 = cols;
      f.y0 = rows;
      features_.push_back(f);
      sums_.emplace_back();
    } else {
      k = run_component_[root];
    }
    run_component_[i] = k;
    ComponentFeatures& f = features_[k];
    ComponentSums& s = sums_[k];
    const int len = run.c1 - run.c0;
    f.area += len;
    s.x += 0.5 * (run.c0 + run.c1 - 1) * len;
    s.y += static_cast<double>(run.row) * len;
    const float* px = d + static_cast<ptrdiff_t>(run.row) * cols;
    for (int c = run.c0; c < run.c1; ++c) {
      s.d += px[c];
      s.d2 += static_cast<double>(px[c]) * px[c];
    }
    f.x0 = std::min(f.x0, run.c0);
    f.x1 = std::max(f.x1, run.c1);
    f.y0 = std::min(f.y0, run.row);
    f.y1 = std::max(f.y1, run.row + 1);
  }
  // Drop tiny components now, so components() lists only candidates, and number the rest in order.
  kept_index_.assign(num, -1);
  int kept = 0;
  for (int k = 0; k < num; ++k) {
    if (features_[k].area >= min_size) kept_index_[k] = kept++;
  }
  label_.assign(n, -1);
  for (int i = 0; i < num_runs; ++i) {
    const Run& run = runs[i];
    const int j = kept_index_[run_component_[i]];
    run_component_[i] = j;
    int32_t* const lab = label_.data() + static_cast<ptrdiff_t>(run.row) * cols;
    if (j >= 0) {
      std::fill(lab + run.c0, lab + run.c1, j);
    } else {
      std::fill(d + static_cast<ptrdiff_t>(run.row) * cols + run.c0, d + static_cast<ptrdiff_t>(run.row) * cols + run.c1, 0.f);
    }
  }
  for (int k = 0; k < num; ++k) {
    const int j = kept_index_[k];
    if (j >= 0 && j != k) {
      features_[j] = features_[k];
      sums_[j] = sums_[k];
    }
  }
  features_.resize(kept);
  sums_.resize(kept);
  // The width of each component's top 0.12 m (a head on shoulders is narrow there) and of the band
  // 0.25 to 0.35 m below its top (shoulders), from its runs.
  bands_.resize(kept);
  for (int j = 0; j < kept; ++j) {
    const ComponentFeatures& f = features_[j];
    const float z = static_cast<float>(sums_[j].d / f.area);
    const double px_per_m = fy_px_ / std::max(0.1f, z);
    Bands& b = bands_[j];
    b.top_rows = f.y0 + std::max(1, static_cast<int>(std::lround(0.12 * px_per_m)));
    b.sh_begin = f.y0 + static_cast<int>(std::lround(0.25 * px_per_m));
    b.sh_end = f.y0 + std::max(1, static_cast<int>(std::lround(0.35 * px_per_m)));
    b.top_lo = b.sh_lo = cols;
    b.top_hi = b.sh_hi = -1;
  }
  for (int i = 0; i < num_runs; ++i) {
    const int j = run_component_[i];
    if (j < 0) continue;
    const Run& run = runs[i];
    Bands& b = bands_[j];
    if (run.row < b.top_rows) {
      b.top_lo = std::min(b.top_lo, run.c0);
      b.top_hi = std::max(b.top_hi, run.c1 - 1);
    }
    if (run.row >= b.sh_begin && run.row < b.sh_end) {
      b.sh_lo = std::min(b.sh_lo, run.c0);
      b.sh_hi = std::max(b.sh_hi, run.c1 - 1);
    }
  }
  const float inv_w = 1.f / cols, inv_h = 1.f / rows;
  for (int j = 0; j < kept; ++j) {
    ComponentFeatures f = features_[j];
    const ComponentSums s = sums_[j];
    const float z = static_cast<float>(s.d / f.area);
    const int top_lo = bands_[j].top_lo, top_hi = bands_[j].top_hi;
    const int sh_lo = bands_[j].sh_lo, sh_hi = bands_[j].sh_hi;
    const float m_per_px_x = static_cast<float>(z / fx_px_), m_per_px_y = static_cast<float>(z / fy_px_);
    const float bw = static_cast<float>(f.x1 - f.x0), bh = static_cast<float>(f.y1 - f.y0);
    f.v[0] = f.area * m_per_px_x * m_per_px_y;
    f.v[1] = bw * m_per_px_x;
    f.v[2] = bh * m_per_px_y;
    f.v[3] = top_hi >= top_lo ? (top_hi - top_lo + 1) * m_per_px_x : 0.f;
    f.v[4] = sh_hi >= sh_lo ? (sh_hi - sh_lo + 1) * m_per_px_x : 0.f;
    f.v[5] = z;
    f.v[6] = static_cast<float>(std::sqrt(std::max(0.0, s.d2 / f.area - static_cast<double>(z) * z)));
    f.v[7] = f.area / (bw * bh);
    f.v[8] = f.y0 * inv_h;
    f.v[9] = f.y1 * inv_h;
    f.v[10] = static_cast<float>(s.x / f.area) * inv_w;
    f.v[11] = static_cast<float>(s.y / f.area) * inv_h;
    f.v[12] = f.y1 == rows;
    f.v[13] = f.y0 == 0;
    f.v[14] = f.x0 == 0;
    f.v[15] = f.x1 == cols;
    features_[j] = f;
  }
}

SegmentationResult Segmenter::Keep(DepthImage* image, const std::vector<uint8_t>& keep) const {
  SegmentationResult result;
  float* d = image->data();
  const int cols = static_cast<int>(image->cols());
  for (size_t k = 0; k < keep.size(); ++k) result.components_kept += keep[k] != 0;
  // The labelled pixels are exactly those of the kept components' runs.
  for (size_t i = 0; i < runs_.size(); ++i) {
    const int k = run_component_[i];
    if (k < 0) continue;
    const Run& run = runs_[i];
    if (keep[k]) {
      result.foreground_pixels += run.c1 - run.c0;
    } else {
      float* row = d + static_cast<ptrdiff_t>(run.row) * cols;
      std::fill(row + run.c0, row + run.c1, 0.f);
    }
  }
  return result;
}

SegmentationResult Segmenter::Segment(DepthImage* image, const BackgroundModel* background,
                                      const PersonClassifier* classifier, const Window* previous_head) {
  FindComponents(image, background);
  const int num = static_cast<int>(features_.size());
  keep_.assign(num, 0);
  if (num > 0 && classifier && previous_head && !previous_head->empty()) {
    const int cols = static_cast<int>(image->cols()), rows = static_cast<int>(image->rows());
    const Window& w = *previous_head;
    inside_.assign(num, 0);
    int x0, y0, x1, y1;
    WindowPixelBounds(w, cols, rows, &x0, &y0, &x1, &y1);
    for (int r = y0; r < y1; ++r) {
      for (int c = x0; c < x1; ++c) {
        const int k = label_[r * cols + c];
        if (k >= 0) ++inside_[k];
      }
    }
    constexpr int kMinInside = 3;
    const double need = std::max<double>(kMinInside, 0.2 * (x1 - x0) * (y1 - y0));
    const double rx0 = w.x0 - w.width(), rx1 = w.x1 + w.width(), ry0 = w.y0 - 0.5 * w.height();
    bool any = false;
    for (int k = 0; k < num; ++k) {
      const ComponentFeatures& f = features_[k];
      const bool in_region = f.x1 > rx0 && f.x0 < rx1 && f.y1 > ry0;
      const bool person = inside_[k] >= need || classifier->Probability(f) >= options_.person_probability;
      keep_[k] = in_region && person;
      any |= keep_[k] != 0;
    }
    if (!any) {
      // No component qualifies, as when the head is leaving the picture fast and what is left of
      // it covers little of the old window: keep the one in the region that covers most of it.
      int best = -1;
      for (int k = 0; k < num; ++k) {
        const ComponentFeatures& f = features_[k];
        const bool in_region = f.x1 > rx0 && f.x0 < rx1 && f.y1 > ry0;
        if (in_region && inside_[k] >= kMinInside && (best < 0 || inside_[k] > inside_[best])) best = k;
      }
      if (best >= 0) {
        keep_[best] = 1;
        any = true;
      }
    }
    if (any) return Keep(image, keep_);
    keep_.assign(num, 0);  // nothing near the old head: segment as if there were no history
  }
  if (num > 0) {
    if (classifier) {
      int best = -1;
      float best_p = 0.f;
      bool any = false;
      for (int k = 0; k < num; ++k) {
        const float p = classifier->Probability(features_[k]);
        keep_[k] = p >= options_.person_probability;
        any |= keep_[k] != 0;
        if (p > best_p) {
          best_p = p;
          best = k;
        }
      }
      if (!any && best >= 0 && best_p >= options_.fallback_probability) keep_[best] = 1;
    } else {
      int largest = 0;
      for (int k = 1; k < num; ++k) {
        if (features_[k].area > features_[largest].area) largest = k;
      }
      for (int k = 0; k < num; ++k) {
        keep_[k] = k == largest || std::abs(features_[k].v[5] - features_[largest].v[5]) <= options_.keep_depth_band_m;
      }
    }
  }
  return Keep(image, keep_);
}

}  // namespace headtrack
