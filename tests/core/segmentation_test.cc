#include "core/segmentation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

constexpr double kFocal = 10.0;

// The options the expectations below use, spelled out.
SegmentationOptions Options() {
  SegmentationOptions o;
  o.near_m = 0.30;
  o.far_m = 2.20;
  o.background_margin_m = 0.06;
  o.connect_step_m = 0.08;
  o.connect_step_vertical_m = 0.08;
  o.min_component_fraction = 0.004;
  o.keep_depth_band_m = 0.45;
  o.person_probability = 0.5;
  o.fallback_probability = 0.05;
  return o;
}

void Fill(DepthImage* img, int r0, int c0, int r1, int c1, float d) {
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) (*img)(r, c) = d;
  }
}

int CountNonZero(const DepthImage& img) {
  int n = 0;
  for (Eigen::Index i = 0; i < img.size(); ++i) n += img.data()[i] != 0.f;
  return n;
}

// Weights for a classifier whose logit is bias + slope * (mean component depth in m).
PersonClassifier DepthClassifier(float bias, float slope) {
  std::vector<float> w(PersonClassifier::kDims, 0.f);
  w[0] = bias;
  w[1 + 5] = slope;  // feature 5 is the component's mean depth
  auto c = PersonClassifier::FromParameters(std::vector<float>(ComponentFeatures::kCount, 0.f),
                                            std::vector<float>(ComponentFeatures::kCount, 1.f), w);
  EXPECT_TRUE(c.ok()) << c.status();
  return *c;
}

TEST(Segmentation, DepthGateKeepsOnlyPixelsBetweenNearAndFar) {
  DepthImage img(1, 6);
  img << 0.2f, 0.3f, 1.0f, 2.2f, 2.5f, std::numeric_limits<float>::quiet_NaN();
  Segmenter seg(Options(), kFocal, kFocal);  // gate 0.30 .. 2.20 m, inclusive
  seg.FindComponents(&img);
  EXPECT_EQ(img(0, 0), 0.0f);
  EXPECT_EQ(img(0, 1), 0.3f);
  EXPECT_EQ(img(0, 2), 1.0f);
  EXPECT_EQ(img(0, 3), 2.2f);
  EXPECT_EQ(img(0, 4), 0.0f);
  EXPECT_EQ(img(0, 5), 0.0f);
  // 0.3, 1.0 and 2.2 differ by more than the 0.08 m step: three separate components.
  EXPECT_EQ(seg.components().size(), 3u);
  EXPECT_EQ(seg.labels()[0], -1);
  EXPECT_EQ(seg.labels()[4], -1);
}

TEST(Segmentation, ComponentsSplitAtAHorizontalDepthStep) {
  DepthImage img(4, 6);
  Fill(&img, 0, 0, 4, 3, 1.0f);
  Fill(&img, 0, 3, 4, 6, 1.2f);  // 0.2 m step >= 0.08 m
  Segmenter seg(Options(), kFocal, kFocal);
  seg.FindComponents(&img);
  ASSERT_EQ(seg.components().size(), 2u);
  const ComponentFeatures& left = seg.components()[0];
  EXPECT_EQ(left.area, 12);
  EXPECT_EQ(left.x0, 0);
  EXPECT_EQ(left.x1, 3);
  EXPECT_EQ(left.y0, 0);
  EXPECT_EQ(left.y1, 4);
  EXPECT_NEAR(left.v[5], 1.0f, 1e-6);  // mean depth
  // Metric area: 12 px * (1.0 m / 10 px)^2 = 0.12 m^2; width 3 px * 0.1 m = 0.3 m.
  EXPECT_NEAR(left.v[0], 0.12f, 1e-6);
  EXPECT_NEAR(left.v[1], 0.3f, 1e-6);
  EXPECT_EQ(seg.components()[1].area, 12);
  EXPECT_NEAR(seg.components()[1].v[5], 1.2f, 1e-6);
  EXPECT_EQ(seg.labels()[0 * 6 + 2], 0);
  EXPECT_EQ(seg.labels()[3 * 6 + 3], 1);
}

TEST(Segmentation, ComponentsJoinAcrossASmallDepthStep) {
  DepthImage img(4, 6);
  Fill(&img, 0, 0, 4, 3, 1.0f);
  Fill(&img, 0, 3, 4, 6, 1.05f);  // 0.05 m < 0.08 m
  Segmenter seg(Options(), kFocal, kFocal);
  seg.FindComponents(&img);
  ASSERT_EQ(seg.components().size(), 1u);
  EXPECT_EQ(seg.components()[0].area, 24);
}

TEST(Segmentation, ComponentsSplitAtAVerticalDepthStep) {
  DepthImage img(4, 4);
  Fill(&img, 0, 0, 2, 4, 1.0f);
  Fill(&img, 2, 0, 4, 4, 1.1f);  // 0.10 m >= the 0.08 m vertical step
  Segmenter seg(Options(), kFocal, kFocal);
  seg.FindComponents(&img);
  ASSERT_EQ(seg.components().size(), 2u);
  EXPECT_EQ(seg.components()[0].y1, 2);
  EXPECT_EQ(seg.components()[1].y0, 2);
}

TEST(Segmentation, KeepsTheLargestComponentAndThoseWithinTheDepthBand) {
  DepthImage img = DepthImage::Zero(10, 10);
  Fill(&img, 0, 0, 5, 4, 1.0f);   // A: 20 px at 1.0 m, the largest
  Fill(&img, 0, 7, 2, 10, 1.3f);  // C: 6 px at 1.3 m, within 0.45 m of A: kept
  Fill(&img, 6, 6, 10, 10, 1.8f); // B: 16 px at 1.8 m, 0.8 m behind A: dropped
  Segmenter seg(Options(), kFocal, kFocal);
  const SegmentationResult r = seg.Segment(&img);
  EXPECT_EQ(r.components_kept, 2);
  EXPECT_EQ(r.foreground_pixels, 26);
  EXPECT_EQ(CountNonZero(img), 26);
  EXPECT_EQ(img(2, 2), 1.0f);
  EXPECT_EQ(img(1, 8), 1.3f);
  EXPECT_EQ(img(8, 8), 0.0f);
}

TEST(Segmentation, DropsComponentsSmallerThanTheMinimumFraction) {
  SegmentationOptions options = Options();
  options.min_component_fraction = 0.05;  // 5 of 100 pixels
  DepthImage img = DepthImage::Zero(10, 10);
  Fill(&img, 0, 0, 2, 2, 1.0f);  // 4 px: dropped
  Fill(&img, 5, 5, 6, 10, 1.0f); // 5 px: kept
  Segmenter seg(options, kFocal, kFocal);
  seg.FindComponents(&img);
  ASSERT_EQ(seg.components().size(), 1u);
  EXPECT_EQ(seg.components()[0].area, 5);
  EXPECT_EQ(img(0, 0), 0.0f);
  EXPECT_EQ(seg.labels()[0], -1);
  EXPECT_EQ(seg.labels()[5 * 10 + 5], 0);
  EXPECT_EQ(CountNonZero(img), 5);
}

// The plain labelling the run-based one must equal: the gate, then a flood fill from each
// unlabelled foreground pixel in scan order, then tiny components dropped and the rest renumbered.
std::vector<int32_t> FloodFillLabels(DepthImage* img, const SegmentationOptions& o) {
  const int rows = static_cast<int>(img->rows()), cols = static_cast<int>(img->cols()), n = rows * cols;
  float* d = img->data();
  for (int i = 0; i < n; ++i) {
    if (!(d[i] >= o.near_m && d[i] <= o.far_m)) d[i] = 0.f;
  }
  std::vector<int32_t> label(n, -1);
  std::vector<int> area;
  for (int start = 0; start < n; ++start) {
    if (d[start] == 0.f || label[start] >= 0) continue;
    const int k = static_cast<int>(area.size());
    area.push_back(0);
    std::vector<int> todo = {start};
    label[start] = k;
    while (!todo.empty()) {
      const int p = todo.back();
      todo.pop_back();
      ++area[k];
      const int r = p / cols, c = p % cols;
      const int nb[4][2] = {{r, c - 1}, {r, c + 1}, {r - 1, c}, {r + 1, c}};
      for (int e = 0; e < 4; ++e) {
        const int qr = nb[e][0], qc = nb[e][1], q = qr * cols + qc;
        if (qr < 0 || qc < 0 || qr >= rows || qc >= cols || label[q] >= 0 || d[q] == 0.f) continue;
        const float limit = static_cast<float>(e < 2 ? o.connect_step_m : o.connect_step_vertical_m);
        if (std::abs(d[q] - d[p]) < limit) {
          label[q] = k;
          todo.push_back(q);
        }
      }
    }
  }
  const int min_size = std::max(1, static_cast<int>(o.min_component_fraction * n));
  std::vector<int> renumber(area.size(), -1);
  int kept = 0;
  for (size_t k = 0; k < area.size(); ++k) {
    if (area[k] >= min_size) renumber[k] = kept++;
  }
  for (int i = 0; i < n; ++i) {
    if (label[i] < 0) continue;
    label[i] = renumber[label[i]];
    if (label[i] < 0) d[i] = 0.f;
  }
  return label;
}

TEST(Segmentation, RunLabellingEqualsAPixelFloodFillOnRandomImages) {
  SegmentationOptions options = Options();
  options.connect_step_vertical_m = 0.05;  // unlike the horizontal step, so each is checked on its axis
  options.min_component_fraction = 0.01;   // 4 of 480 pixels
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  int components = 0, dropped_pixels = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Every fifth image is wider than 64 columns, so rows span several 64-pixel words.
    const int rows = 12 + trial % 13, cols = trial % 5 == 0 ? 60 + trial % 80 : 40 - trial % 17;
    DepthImage img(rows, cols);
    // A few overlapping boxes of constant depth, with noise that sometimes breaks a connection,
    // holes, and pixels outside the gate.
    img.setConstant(1.5f);
    for (int b = 0; b < 6; ++b) {
      const int r0 = static_cast<int>(u(rng) * rows), c0 = static_cast<int>(u(rng) * cols);
      Fill(&img, r0, c0, std::min(rows, r0 + 1 + static_cast<int>(u(rng) * rows / 2)),
           std::min(cols, c0 + 1 + static_cast<int>(u(rng) * cols / 2)), 0.5f + 1.5f * u(rng));
    }
    for (Eigen::Index i = 0; i < img.size(); ++i) {
      const float x = u(rng);
      float& v = img.data()[i];
      if (x < 0.2f) {
        v = 0.f;
      } else if (x < 0.22f) {
        v = std::numeric_limits<float>::quiet_NaN();
      } else if (x < 0.24f) {
        v = 3.0f;
      } else {
        v += 0.09f * (u(rng) - 0.5f);
      }
    }
    DepthImage expected_img = img;
    const std::vector<int32_t> expected = FloodFillLabels(&expected_img, options);
    Segmenter seg(options, kFocal, kFocal);
    seg.FindComponents(&img);
    ASSERT_EQ(seg.labels(), expected) << "trial " << trial;
    for (Eigen::Index i = 0; i < img.size(); ++i) ASSERT_EQ(img.data()[i], expected_img.data()[i]) << "trial " << trial;
    const int kept = expected.empty() ? 0 : *std::max_element(expected.begin(), expected.end()) + 1;
    ASSERT_EQ(static_cast<int>(seg.components().size()), kept) << "trial " << trial;
    components += kept;
    // Each component's area, box, mean depth and top band (rows y0 .. y0 + 0.12 m) from its labels.
    for (int k = 0; k < kept; ++k) {
      int area = 0, x0 = cols, y0 = rows, x1 = 0, y1 = 0;
      double sum = 0;
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
          if (expected[r * cols + c] != k) continue;
          ++area;
          sum += img(r, c);
          x0 = std::min(x0, c), x1 = std::max(x1, c + 1), y0 = std::min(y0, r), y1 = std::max(y1, r + 1);
        }
      }
      const ComponentFeatures& f = seg.components()[k];
      EXPECT_EQ(f.area, area);
      EXPECT_EQ(f.x0, x0);
      EXPECT_EQ(f.x1, x1);
      EXPECT_EQ(f.y0, y0);
      EXPECT_EQ(f.y1, y1);
      const float z = static_cast<float>(sum / area);
      EXPECT_EQ(f.v[5], z);
      const int top_rows = y0 + std::max(1, static_cast<int>(std::lround(0.12 * kFocal / std::max(0.1f, z))));
      int lo = cols, hi = -1;
      for (int r = y0; r < std::min(rows, top_rows); ++r) {
        for (int c = 0; c < cols; ++c) {
          if (expected[r * cols + c] == k) lo = std::min(lo, c), hi = std::max(hi, c);
        }
      }
      EXPECT_FLOAT_EQ(f.v[3], (hi - lo + 1) * z / static_cast<float>(kFocal)) << "trial " << trial << " component " << k;
    }
    for (Eigen::Index i = 0; i < img.size(); ++i) dropped_pixels += expected[i] < 0 && img.data()[i] == 0.f;
  }
  // The images exercise what they are meant to: many components, and tiny ones dropped.
  EXPECT_GT(components, 600);
  EXPECT_GT(dropped_pixels, 0);
}

TEST(Segmentation, BackgroundIsThePerPixelMedianOfValidDepths) {
  std::vector<DepthImage> frames(4, DepthImage::Constant(1, 2, 2.0f));
  frames[0](0, 0) = 2.1f;
  frames[1](0, 0) = 1.9f;
  frames[2](0, 0) = 0.0f;  // invalid: the median of {2.1, 1.9, 2.0} is 2.0
  frames[3](0, 0) = 2.0f;
  frames[0](0, 1) = 0.0f;
  frames[1](0, 1) = 0.0f;
  frames[2](0, 1) = 0.0f;
  frames[3](0, 1) = 0.0f;  // never valid: no background there
  auto bg = BackgroundModel::Learn(frames);
  ASSERT_TRUE(bg.ok()) << bg.status();
  EXPECT_EQ(bg->depth_m()(0, 0), 2.0f);
  EXPECT_EQ(bg->depth_m()(0, 1), 0.0f);
}

TEST(Segmentation, BackgroundLearningRejectsNoFramesAndMixedSizes) {
  EXPECT_EQ(BackgroundModel::Learn({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BackgroundModel::Learn({DepthImage::Constant(2, 2, 1.f), DepthImage::Constant(2, 3, 1.f)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Segmentation, BackgroundModelRemovesStaticPixels) {
  auto bg = BackgroundModel::Learn({DepthImage::Constant(1, 5, 2.0f), DepthImage::Constant(1, 5, 2.0f),
                                    DepthImage::Constant(1, 5, 2.0f)});
  ASSERT_TRUE(bg.ok());
  // Margin 0.06 m: foreground only if nearer than 1.94 m. Neighbours differ by >= 0.08 m so each
  // pixel is its own component.
  DepthImage img(1, 5);
  img << 2.0f, 1.96f, 1.5f, 1.0f, 2.0f;
  Segmenter seg(Options(), kFocal, kFocal);
  seg.FindComponents(&img, &*bg);
  EXPECT_EQ(img(0, 0), 0.0f);
  EXPECT_EQ(img(0, 1), 0.0f);
  EXPECT_EQ(img(0, 2), 1.5f);
  EXPECT_EQ(img(0, 3), 1.0f);
  EXPECT_EQ(img(0, 4), 0.0f);
  EXPECT_EQ(seg.components().size(), 2u);
}

TEST(PersonClassifier, ProbabilityIsTheLogisticOfTheWeightedFeatures) {
  // Logit 2 + (-1) * 1.0 = 1 for a component at 1 m: 1 / (1 + e^-1) = 0.731059.
  const PersonClassifier c = DepthClassifier(2.f, -1.f);
  ComponentFeatures f;
  f.v[5] = 1.0f;
  EXPECT_NEAR(c.Probability(f), 0.731059f, 1e-5);
  f.v[5] = 2.0f;
  EXPECT_NEAR(c.Probability(f), 0.5f, 1e-6);
}

TEST(PersonClassifier, FromParametersRejectsWrongSizesAndNonFiniteValues) {
  const std::vector<float> m(ComponentFeatures::kCount, 0.f), s(ComponentFeatures::kCount, 1.f);
  EXPECT_FALSE(PersonClassifier::FromParameters(m, s, std::vector<float>(3, 0.f)).ok());
  std::vector<float> w(PersonClassifier::kDims, 0.f);
  w[4] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(PersonClassifier::FromParameters(m, s, w).ok());
}

TEST(PersonClassifier, TrainedOnSeparableToyFeaturesClassifiesThem) {
  std::vector<ComponentFeatures> features;
  std::vector<uint8_t> labels;
  for (int i = 0; i < 20; ++i) {
    ComponentFeatures f;
    const bool person = i % 2 == 0;
    // Person components: about 0.15 m^2 at 1 m; clutter: about 0.6 m^2 at 2 m.
    f.v[0] = (person ? 0.15f : 0.6f) + 0.01f * (i % 5);
    f.v[5] = (person ? 1.0f : 2.0f) + 0.02f * (i % 3);
    f.v[7] = 0.5f + 0.01f * i;  // uninformative
    features.push_back(f);
    labels.push_back(person);
  }
  auto c = PersonClassifier::Train(features, labels);
  ASSERT_TRUE(c.ok()) << c.status();
  for (size_t i = 0; i < features.size(); ++i) {
    const float p = c->Probability(features[i]);
    if (labels[i]) {
      EXPECT_GT(p, 0.9f) << "sample " << i;
    } else {
      EXPECT_LT(p, 0.1f) << "sample " << i;
    }
  }
  // Unseen samples of each class.
  ComponentFeatures person, clutter;
  person.v[0] = 0.16f;
  person.v[5] = 1.01f;
  person.v[7] = 0.55f;
  clutter.v[0] = 0.62f;
  clutter.v[5] = 2.01f;
  clutter.v[7] = 0.55f;
  EXPECT_GT(c->Probability(person), 0.9f);
  EXPECT_LT(c->Probability(clutter), 0.1f);
}

TEST(PersonClassifier, TrainingNeedsBothClassesAndOneLabelPerComponent) {
  std::vector<ComponentFeatures> f(4);
  EXPECT_EQ(PersonClassifier::Train(f, {1, 1, 1, 1}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PersonClassifier::Train(f, {0, 0, 0, 0}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PersonClassifier::Train(f, {0, 1}).status().code(), absl::StatusCode::kInvalidArgument);
}

// A large component at 1.8 m (clutter) and a small one at 1.0 m (the person).
DepthImage ClutterAndPerson() {
  DepthImage img = DepthImage::Zero(10, 10);
  Fill(&img, 0, 0, 10, 4, 1.8f);  // 40 px
  Fill(&img, 2, 6, 6, 9, 1.0f);   // 12 px
  return img;
}

TEST(Segmentation, ClassifierOverridesTheLargestComponentRule) {
  DepthImage without = ClutterAndPerson();
  Segmenter seg(Options(), kFocal, kFocal);
  SegmentationResult r = seg.Segment(&without);
  EXPECT_EQ(r.foreground_pixels, 40);  // the largest: the clutter
  EXPECT_EQ(without(3, 7), 0.0f);

  // Logit 15 - 10 d: p(1.0 m) = 0.993, p(1.8 m) = 0.047.
  const PersonClassifier c = DepthClassifier(15.f, -10.f);
  DepthImage with = ClutterAndPerson();
  r = seg.Segment(&with, nullptr, &c);
  EXPECT_EQ(r.foreground_pixels, 12);
  EXPECT_EQ(r.components_kept, 1);
  EXPECT_EQ(with(3, 7), 1.0f);
  EXPECT_EQ(with(5, 1), 0.0f);
}

TEST(Segmentation, ClassifierFallsBackToTheMostProbableComponent) {
  Segmenter seg(Options(), kFocal, kFocal);
  // Logit 9 - 10 d: p(1.0 m) = 0.269 < 0.5 but >= 0.05, p(1.8 m) = 0.0001: keep the person alone.
  const PersonClassifier weak = DepthClassifier(9.f, -10.f);
  DepthImage img = ClutterAndPerson();
  SegmentationResult r = seg.Segment(&img, nullptr, &weak);
  EXPECT_EQ(r.foreground_pixels, 12);
  // Logit 5 - 10 d: p(1.0 m) = 0.0067 < 0.05: nothing is kept.
  const PersonClassifier none = DepthClassifier(5.f, -10.f);
  img = ClutterAndPerson();
  r = seg.Segment(&img, nullptr, &none);
  EXPECT_EQ(r.foreground_pixels, 0);
  EXPECT_EQ(r.components_kept, 0);
  EXPECT_EQ(CountNonZero(img), 0);
}

// A 20 x 20 picture: clutter at 1.8 m in columns 0-3 (80 px) and a person at 1.0 m in columns
// 10-15, rows 6-19 (84 px); the classifier below likes the clutter (p = 0.95) and not the person
// (p = 0.007), as it may a person cut by the picture's edge.
DepthImage ClutterAndEdgePerson() {
  DepthImage img = DepthImage::Zero(20, 20);
  Fill(&img, 0, 0, 20, 4, 1.8f);
  Fill(&img, 6, 10, 20, 16, 1.0f);
  return img;
}

TEST(Segmentation, GuidedByTheOldHeadKeepsTheComponentUnderItAndDropsFurnitureFarFromIt) {
  Segmenter seg(Options(), kFocal, kFocal);
  const PersonClassifier c = DepthClassifier(-15.f, 10.f);
  DepthImage img = ClutterAndEdgePerson();
  SegmentationResult r = seg.Segment(&img, nullptr, &c);
  EXPECT_EQ(r.foreground_pixels, 80);  // unguided: the classifier's choice
  // The old head {10, 6, 16, 12} lies wholly on the person (36 px >= 20 % of the window); the
  // region spans x 4..22, so the clutter (x 0..4) is outside it.
  img = ClutterAndEdgePerson();
  const Window head{10, 6, 16, 12};
  r = seg.Segment(&img, nullptr, &c, &head);
  EXPECT_EQ(r.foreground_pixels, 84);
  EXPECT_EQ(img(10, 12), 1.0f);
  EXPECT_EQ(img(10, 1), 0.0f);
}

TEST(Segmentation, GuidedKeepsTheComponentCoveringMostOfTheOldHeadWhenNoneCoversEnough) {
  Segmenter seg(Options(), kFocal, kFocal);
  const PersonClassifier c = DepthClassifier(-15.f, 10.f);
  // The head has left to the right: of the old window {15, 2, 20, 14} (60 px, so 12 are needed)
  // the person covers only column 15, rows 6-13: 8 px. Nothing qualifies, and the person, with 8
  // px inside, is kept rather than the classifier's clutter.
  DepthImage img = ClutterAndEdgePerson();
  const Window leaving{15, 2, 20, 14};
  SegmentationResult r = seg.Segment(&img, nullptr, &c, &leaving);
  EXPECT_EQ(r.foreground_pixels, 84);
  EXPECT_EQ(r.components_kept, 1);
  EXPECT_EQ(img(10, 1), 0.0f);
  // A window the person does not reach at all (fewer than 3 px inside): segmented as if unguided.
  img = ClutterAndEdgePerson();
  const Window gone{16, 2, 20, 14};
  r = seg.Segment(&img, nullptr, &c, &gone);
  EXPECT_EQ(r.foreground_pixels, 80);
  EXPECT_EQ(img(10, 12), 0.0f);
}

TEST(Segmentation, OptionsRejectAnInvertedGate) {
  SegmentationOptions o = Options();
  o.near_m = 2.0;
  o.far_m = 1.0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Options().Validate().ok());
}

}  // namespace
}  // namespace headtrack
