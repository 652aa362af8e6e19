// Segmenter::FindComponents against the implementation it replaced (copied below as the
// reference): the same labels, gated image and component features, bit for bit, on random and
// simulated frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/segmentation.h"
#include "core/sim/presets.h"
#include "core/sim/simulator.h"

namespace headtrack {
namespace {

// The previous FindComponents: gate, depth-first fill with a division per pixel, then passes over
// the whole image to drop small components and to measure the top and shoulder widths.
void ReferenceFindComponents(const SegmentationOptions& options, double fx_px, double fy_px, DepthImage* image,
                             const BackgroundModel* background, std::vector<int32_t>* labels,
                             std::vector<ComponentFeatures>* features) {
  const int rows = static_cast<int>(image->rows()), cols = static_cast<int>(image->cols());
  const int n = rows * cols;
  float* d = image->data();
  const float near = static_cast<float>(options.near_m), far = static_cast<float>(options.far_m);
  const float* bg = (background && background->depth_m().rows() == rows && background->depth_m().cols() == cols)
                        ? background->depth_m().data()
                        : nullptr;
  const float margin = static_cast<float>(options.background_margin_m);
  for (int i = 0; i < n; ++i) {
    const float v = d[i];
    bool keep = v >= near && v <= far;
    if (keep && bg && bg[i] > 0.f) keep = v < bg[i] - margin;
    if (!keep) d[i] = 0.f;
  }
  std::vector<int32_t>& label = *labels;
  label.assign(n, -1);
  std::vector<int32_t> stack(n);
  features->clear();
  const float step = static_cast<float>(options.connect_step_m);
  const float vstep = static_cast<float>(options.connect_step_vertical_m);
  const int min_size = std::max(1, static_cast<int>(options.min_component_fraction * n));
  struct Sums {
    double x = 0, y = 0, d = 0, d2 = 0;
  };
  std::vector<Sums> sums;
  int num = 0;
  for (int start = 0; start < n; ++start) {
    if (d[start] == 0.f || label[start] >= 0) continue;
    int top = 0;
    stack[top++] = start;
    label[start] = num;
    ComponentFeatures f;
    f.x0 = cols;
    f.y0 = rows;
    Sums s;
    while (top > 0) {
      const int p = stack[--top];
      const int r = p / cols, c = p - r * cols;
      const float dp = d[p];
      ++f.area;
      s.x += c;
      s.y += r;
      s.d += dp;
      s.d2 += static_cast<double>(dp) * dp;
      f.x0 = std::min(f.x0, c);
      f.x1 = std::max(f.x1, c + 1);
      f.y0 = std::min(f.y0, r);
      f.y1 = std::max(f.y1, r + 1);
      auto visit = [&](int q, float limit) {
        if (label[q] < 0 && d[q] != 0.f && std::abs(d[q] - dp) < limit) {
          label[q] = num;
          stack[top++] = q;
        }
      };
      if (c > 0) visit(p - 1, step);
      if (c + 1 < cols) visit(p + 1, step);
      if (r > 0) visit(p - cols, vstep);
      if (r + 1 < rows) visit(p + cols, vstep);
    }
    features->push_back(f);
    sums.push_back(s);
    ++num;
  }
  std::vector<int32_t> remap(num, -1);
  int kept = 0;
  for (int k = 0; k < num; ++k) {
    if ((*features)[k].area >= min_size) {
      remap[k] = kept;
      (*features)[kept] = (*features)[k];
      sums[kept] = sums[k];
      ++kept;
    }
  }
  features->resize(kept);
  sums.resize(kept);
  for (int i = 0; i < n; ++i) {
    if (label[i] < 0) continue;
    label[i] = remap[label[i]];
    if (label[i] < 0) d[i] = 0.f;
  }
  std::vector<int> top_lo(kept, cols), top_hi(kept, -1), sh_lo(kept, cols), sh_hi(kept, -1);
  std::vector<int> top_rows(kept), sh_begin(kept), sh_end(kept);
  std::vector<float> depth(kept);
  for (int k = 0; k < kept; ++k) {
    depth[k] = static_cast<float>(sums[k].d / (*features)[k].area);
    const double px_per_m = fy_px / std::max(0.1f, depth[k]);
    top_rows[k] = (*features)[k].y0 + std::max(1, static_cast<int>(std::lround(0.12 * px_per_m)));
    sh_begin[k] = (*features)[k].y0 + static_cast<int>(std::lround(0.25 * px_per_m));
    sh_end[k] = (*features)[k].y0 + std::max(1, static_cast<int>(std::lround(0.35 * px_per_m)));
  }
  for (int i = 0; i < n; ++i) {
    const int k = label[i];
    if (k < 0) continue;
    const int r = i / cols, c = i - r * cols;
    if (r < top_rows[k]) {
      top_lo[k] = std::min(top_lo[k], c);
      top_hi[k] = std::max(top_hi[k], c);
    }
    if (r >= sh_begin[k] && r < sh_end[k]) {
      sh_lo[k] = std::min(sh_lo[k], c);
      sh_hi[k] = std::max(sh_hi[k], c);
    }
  }
  const float inv_w = 1.f / cols, inv_h = 1.f / rows;
  for (int k = 0; k < kept; ++k) {
    ComponentFeatures& f = (*features)[k];
    const Sums& s = sums[k];
    const float z = depth[k];
    const float m_per_px_x = static_cast<float>(z / fx_px), m_per_px_y = static_cast<float>(z / fy_px);
    const float bw = static_cast<float>(f.x1 - f.x0), bh = static_cast<float>(f.y1 - f.y0);
    f.v[0] = f.area * m_per_px_x * m_per_px_y;
    f.v[1] = bw * m_per_px_x;
    f.v[2] = bh * m_per_px_y;
    f.v[3] = top_hi[k] >= top_lo[k] ? (top_hi[k] - top_lo[k] + 1) * m_per_px_x : 0.f;
    f.v[4] = sh_hi[k] >= sh_lo[k] ? (sh_hi[k] - sh_lo[k] + 1) * m_per_px_x : 0.f;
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
  }
}

// Runs both on copies of `frame` and compares everything FindComponents produces. One Segmenter
// is reused across calls, as the tracker does, so stale scratch would show.
void ExpectSameComponents(Segmenter* segmenter, const SegmentationOptions& options, double fx, double fy,
                          const DepthImage& frame, const BackgroundModel* background, const std::string& what) {
  DepthImage got = frame, want = frame;
  segmenter->FindComponents(&got, background);
  std::vector<int32_t> labels;
  std::vector<ComponentFeatures> features;
  ReferenceFindComponents(options, fx, fy, &want, background, &labels, &features);
  ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof(float) * want.size()), 0) << what << ": gated image";
  ASSERT_EQ(segmenter->labels(), labels) << what;
  ASSERT_EQ(segmenter->components().size(), features.size()) << what;
  for (size_t k = 0; k < features.size(); ++k) {
    const ComponentFeatures& a = segmenter->components()[k];
    const ComponentFeatures& b = features[k];
    EXPECT_EQ(a.area, b.area) << what << " component " << k;
    EXPECT_EQ(std::make_tuple(a.x0, a.y0, a.x1, a.y1), std::make_tuple(b.x0, b.y0, b.x1, b.y1)) << what;
    EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), sizeof(float) * a.v.size()), 0) << what << " component " << k;
  }
}

// Blocks of nearly constant depth with ramps, noise, holes, NaN and infinities, so that components
// of every size touch each other and the borders.
DepthImage RandomScene(std::mt19937* rng, int rows, int cols) {
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  DepthImage img(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) img(r, c) = 3.0f + unit(*rng);
  }
  const int blocks = std::uniform_int_distribution<int>(1, 12)(*rng);
  for (int b = 0; b < blocks; ++b) {
    const int r0 = std::uniform_int_distribution<int>(0, rows - 1)(*rng);
    const int c0 = std::uniform_int_distribution<int>(0, cols - 1)(*rng);
    const int r1 = std::min(rows, r0 + std::uniform_int_distribution<int>(1, rows)(*rng));
    const int c1 = std::min(cols, c0 + std::uniform_int_distribution<int>(1, cols)(*rng));
    const float base = 0.2f + 2.2f * unit(*rng), slope_r = 0.06f * (unit(*rng) - 0.5f), slope_c = 0.06f * unit(*rng);
    for (int r = r0; r < r1; ++r) {
      for (int c = c0; c < c1; ++c) img(r, c) = base + slope_r * (r - r0) + slope_c * (c - c0) + 0.03f * unit(*rng);
    }
  }
  for (Eigen::Index i = 0; i < img.size(); ++i) {
    const float u = unit(*rng);
    if (u < 0.03f) img.data()[i] = 0.f;
    else if (u < 0.035f) img.data()[i] = std::numeric_limits<float>::quiet_NaN();
    else if (u < 0.04f) img.data()[i] = std::numeric_limits<float>::infinity();
    else if (u < 0.045f) img.data()[i] = -1.f;
  }
  return img;
}

TEST(SegmentationEquality, ComponentsMatchThePreviousImplementationOnRandomFrames) {
  std::mt19937 rng(3);
  SegmentationOptions options;
  const double fx = 55.4, fy = 55.4;
  Segmenter segmenter(options, fx, fy);
  int components = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int rows = trial % 5 == 0 ? std::uniform_int_distribution<int>(1, 20)(rng) : 64;
    const int cols = trial % 5 == 0 ? std::uniform_int_distribution<int>(1, 20)(rng) : 64;
    const DepthImage frame = RandomScene(&rng, rows, cols);
    ExpectSameComponents(&segmenter, options, fx, fy, frame, nullptr, "trial " + std::to_string(trial));
    components += static_cast<int>(segmenter.components().size());
    if (HasFailure()) return;
  }
  EXPECT_GT(components, 800);
}

TEST(SegmentationEquality, ComponentsMatchThePreviousImplementationWithABackgroundAndOtherOptions) {
  std::mt19937 rng(4);
  SegmentationOptions options;
  options.min_component_fraction = 0;  // every single pixel is a component
  options.connect_step_vertical_m = 0.03;
  std::vector<DepthImage> empty;
  for (int i = 0; i < 3; ++i) empty.push_back(RandomScene(&rng, 48, 40));
  auto background = BackgroundModel::Learn(empty);
  ASSERT_TRUE(background.ok());
  Segmenter segmenter(options, 40.0, 44.0);
  for (int trial = 0; trial < 100; ++trial) {
    DepthImage frame = trial % 2 ? empty[trial % 3] : RandomScene(&rng, 48, 40);
    ExpectSameComponents(&segmenter, options, 40.0, 44.0, frame, &*background, "trial " + std::to_string(trial));
    if (HasFailure()) return;
  }
}

TEST(SegmentationEquality, ComponentsMatchThePreviousImplementationOnSimulatedFrames) {
  auto specs = sim::PresetSpecs("quick", 1);
  ASSERT_TRUE(specs.ok());
  SegmentationOptions options;
  int frames = 0;
  for (const sim::SequenceSpec& spec : *specs) {
    auto s = sim::Simulate(spec, 2);
    ASSERT_TRUE(s.ok()) << s.status();
    const Intrinsics& k = s->seq.info.intrinsics;
    Segmenter segmenter(options, k.fx_px, k.fy_px);
    for (size_t f = 0; f < s->seq.frames.size(); ++f) {
      ExpectSameComponents(&segmenter, options, k.fx_px, k.fy_px, s->seq.frames[f], nullptr,
                           s->seq.name + " frame " + std::to_string(f));
      if (HasFailure()) return;
      ++frames;
    }
  }
  EXPECT_GT(frames, 100);
}

}  // namespace
}  // namespace headtrack
