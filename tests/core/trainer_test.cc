// Training-side behaviour of TrainModel that the end-to-end tests do not isolate.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/tracker.h"
#include "core/trainer.h"

namespace headtrack {
namespace {

constexpr int kSize = 64;
constexpr float kShelfDepth = 1.3f;

// A 64x64 scene: a "shelf" block at the right edge, and (when `with_person`) a person at 1.0 m
// whose head is a 10x12 block above a torso, its left edge at column `x`.
DepthImage Scene(int x, bool with_person) {
  DepthImage d = DepthImage::Zero(kSize, kSize);
  for (int r = 8; r < 60; ++r) {
    for (int c = 52; c < 62; ++c) d(r, c) = kShelfDepth + 0.002f * (r % 5);
  }
  if (with_person) {
    for (int r = 14; r < 26; ++r) {
      for (int c = x + 6; c < x + 16; ++c) d(r, c) = 1.0f + 0.004f * std::abs(c - x - 11);
    }
    for (int r = 26; r < kSize; ++r) {
      for (int c = x; c < x + 22; ++c) d(r, c) = 1.05f;
    }
  }
  return d;
}

// Every frame shows the person (so the sequence itself has no head-less frame).
LabelledSequence PersonWithShelf() {
  LabelledSequence s;
  s.name = "person_with_shelf";
  s.info.intrinsics = Intrinsics{55.4, 55.4, 32.0, 32.0};
  for (int f = 0; f < 24; ++f) {
    const int x = 6 + f % 12;
    s.frames.push_back(Scene(x, true));
    FrameLabel l;
    l.frame = f;
    l.visible = true;
    l.window = Window{x + 6.0, 14.0, x + 16.0, 26.0};
    s.labels.push_back(l);
  }
  return s;
}

std::shared_ptr<const Model> Train(int negative_stride) {
  const LabelledSequence seq = PersonWithShelf();
  TrainerOptions o;
  o.threads = 1;
  o.negative_stride = negative_stride;
  o.learn_person_classifier = false;  // keep the largest component and those near its depth
  o.segmentation.keep_depth_band_m = 0.5;
  auto model = TrainModel({&seq}, o);
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? *model : nullptr;
}

TEST(NegativeCopies, AMovieWithoutHeadlessFramesStillTeachesTheRoomWithThePersonTakenOut) {
  const auto without = Train(0);
  const auto with = Train(1);
  ASSERT_TRUE(without && with);
  EXPECT_EQ(without->summary().negative_representatives, 0);
  EXPECT_GT(with->summary().negative_representatives, 0);
  for (const Representative& r : with->representatives()) {
    if (r.negative) {
      EXPECT_TRUE(r.signature.window.empty());
    }
  }
}

TEST(NegativeCopies, TheShelfAloneIsRecognisedAsNoHead) {
  for (const int stride : {0, 1}) {
    const auto model = Train(stride);
    ASSERT_TRUE(model);
    Tracker tracker(model);
    TrackDetail detail;
    auto r = tracker.Track(Scene(0, false), Intrinsics{55.4, 55.4, 32.0, 32.0}, 0, &detail);
    ASSERT_TRUE(r.ok()) << r.status();
    // Only the model that learned the room without the person knows what "no head" looks like.
    EXPECT_EQ(detail.no_head_vote, stride == 1) << "stride " << stride;
  }
  // ... while the person in front of the shelf is still tracked.
  Tracker tracker(Train(1));
  auto p = tracker.Track(Scene(10, true), Intrinsics{55.4, 55.4, 32.0, 32.0});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->status, TrackStatus::kTracking);
}

TEST(ScaleAugment, LearnsHeadsOfTheScaledSizeAboutTheLabelledWindowsCentre) {
  // Every labelled head is 10x12 working pixels; a copy scaled by 0.5 has a 5x6 head with the same
  // centre, and none of the unscaled model's representatives is that small.
  const LabelledSequence seq = PersonWithShelf();
  TrainerOptions o;
  o.threads = 1;
  o.negative_stride = 0;
  o.mirror = false;
  o.learn_person_classifier = false;
  o.segmentation.keep_depth_band_m = 0.5;
  o.scale_augment.clear();
  auto plain = TrainModel({&seq}, o);
  o.scale_augment = {0.5};
  auto scaled = TrainModel({&seq}, o);
  ASSERT_TRUE(plain.ok() && scaled.ok()) << plain.status() << scaled.status();
  auto count_small = [](const Model& m) {
    int small = 0;
    for (const Representative& r : m.representatives()) {
      if (r.negative) continue;
      const Window& w = r.signature.window;
      if (w.width() < 7.5) {
        ++small;
        EXPECT_NEAR(w.width(), 5.0, 0.5);
        EXPECT_NEAR(w.height(), 6.0, 0.5);
        EXPECT_NEAR(w.center_y(), 20.0, 0.5);  // the labelled windows' centre row
      }
    }
    return small;
  };
  EXPECT_EQ(count_small(**plain), 0);
  EXPECT_GT(count_small(**scaled), 0);
  EXPECT_GT((*scaled)->representatives().size(), (*plain)->representatives().size());
}

TEST(PatchMargin, StoredPatchesCoverTheHeadWindowGrownAtTheSidesAndTopButNotTheBottom) {
  // Every labelled head is 10 x 12 working pixels on integer bounds, rows 14 to 26. A margin of
  // 0.15 grows it by 1.5 columns on each side and 1.8 rows at the top: pixel bounds 14 x 14 from
  // row 12. Without a margin the patch is the window itself.
  const LabelledSequence seq = PersonWithShelf();
  TrainerOptions o;
  o.threads = 1;
  o.negative_stride = 0;
  o.learn_person_classifier = false;
  o.segmentation.keep_depth_band_m = 0.5;
  o.scale_augment.clear();
  ASSERT_EQ(o.patch_margin_fraction, 0.15);
  auto grown = TrainModel({&seq}, o);
  o.patch_margin_fraction = 0;
  auto plain = TrainModel({&seq}, o);
  ASSERT_TRUE(grown.ok() && plain.ok()) << grown.status() << plain.status();
  int heads = 0;
  for (const Representative& r : (*grown)->representatives()) {
    if (r.negative) continue;
    ++heads;
    const Window& w = r.signature.window;
    EXPECT_EQ(r.patch.x0, static_cast<int>(std::floor(w.x0 - 1.5)));
    EXPECT_EQ(r.patch.y0, 12);
    EXPECT_EQ(r.patch.width, 14);
    EXPECT_EQ(r.patch.height, 14);
    // The ring holds what lies around the head: the background beside it.
    EXPECT_EQ(r.patch.depth_m[0], 0.f);
  }
  EXPECT_GT(heads, 0);
  for (const Representative& r : (*plain)->representatives()) {
    if (r.negative) continue;
    EXPECT_EQ(r.patch.x0, static_cast<int>(r.signature.window.x0));
    EXPECT_EQ(r.patch.y0, 14);
    EXPECT_EQ(r.patch.width, 10);
    EXPECT_EQ(r.patch.height, 12);
  }
}

// The head centre of every labelled frame placed `behind_m` behind the head block's surface
// (about 1.01 m deep inside the window), on the window's centre ray.
LabelledSequence PersonWithCentresBehind(double behind_m) {
  LabelledSequence s = PersonWithShelf();
  const Intrinsics& k = s.info.intrinsics;
  for (FrameLabel& l : s.labels) {
    const double z = 1.01 + behind_m;
    l.head = Point3{(l.window.center_x() - k.cx_px) * z / k.fx_px, (l.window.center_y() - k.cy_px) * z / k.fy_px, z};
  }
  return s;
}

std::vector<float> LearnedOffsets(double behind_m, double max_head_dz_m) {
  const LabelledSequence seq = PersonWithCentresBehind(behind_m);
  TrainerOptions o;
  o.threads = 1;
  o.negative_stride = 0;
  o.learn_person_classifier = false;
  o.segmentation.keep_depth_band_m = 0.5;
  o.scale_augment.clear();  // the default offset is scaled with a copy's head
  o.max_head_dz_m = max_head_dz_m;
  auto model = TrainModel({&seq}, o);
  EXPECT_TRUE(model.ok()) << model.status();
  std::vector<float> dz;
  if (!model.ok()) return dz;
  for (const Representative& r : (*model)->representatives()) {
    if (!r.negative) dz.push_back(r.head_dz_m);
  }
  return dz;
}

TEST(HeadOffset, IsLearnedFromTheLabelledCentreBehindTheWindowsSurface) {
  const std::vector<float> dz = LearnedOffsets(0.08, 0.15);
  ASSERT_FALSE(dz.empty());
  for (const float d : dz) EXPECT_NEAR(d, 0.08, 0.01);
}

TEST(HeadOffset, FarBeyondTheLimitIsReplacedByTheDefaultSinceTheSurfaceIsThenSomethingInFront) {
  // 0.3 m: the window's surface is an occluder, not the head.
  const std::vector<float> dz = LearnedOffsets(0.30, 0.15);
  ASSERT_FALSE(dz.empty());
  for (const float d : dz) EXPECT_FLOAT_EQ(d, static_cast<float>(TrainerOptions{}.default_head_dz_m));
  // A looser limit keeps what the labels say.
  const std::vector<float> kept = LearnedOffsets(0.30, 0.5);
  ASSERT_FALSE(kept.empty());
  for (const float d : kept) EXPECT_NEAR(d, 0.30, 0.01);
}

TEST(HeadOffset, ANonPositiveLimitIsRejected) {
  for (const double m : {0.0, -0.1, std::nan("")}) {
    TrainerOptions o;
    o.max_head_dz_m = m;
    EXPECT_FALSE(o.Validate().ok()) << m;
  }
}

TEST(PatchMargin, AMarginOutsideZeroToOneIsRejected) {
  for (const double f : {-0.1, 1.5, std::nan("")}) {
    TrainerOptions o;
    o.patch_margin_fraction = f;
    EXPECT_FALSE(o.Validate().ok()) << f;
  }
}

TEST(ScaleAugment, FactorsOutsideHalfToTwiceOrEqualToOneAreRejected) {
  for (const double f : {0.4, 1.0, 2.5, std::nan("")}) {
    TrainerOptions o;
    o.scale_augment = {f};
    EXPECT_FALSE(o.Validate().ok()) << f;
  }
  TrainerOptions ok;
  ok.scale_augment = {0.5, 2.0};
  EXPECT_TRUE(ok.Validate().ok());
}

TEST(TrainerOptions, AThreadCountOutsideZeroTo256IsRejected) {
  TrainerOptions o;
  for (const int threads : {0, 1, 256}) {
    o.threads = threads;
    EXPECT_TRUE(o.Validate().ok()) << threads;
  }
  for (const int threads : {-1, 257, 100000}) {
    o.threads = threads;
    EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument) << threads;
  }
}

TEST(NegativeCopies, ANegativeStrideBelowZeroIsRejected) {
  TrainerOptions o;
  o.negative_stride = -1;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace headtrack
