#include "core/tracker.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/distance.h"
#include "core/head_position.h"
#include "core/signature.h"

namespace headtrack {
namespace {

// A hand-built 16x16 model. The working camera is also the test camera, so no resampling happens
// and every number below can be followed by hand.
const Intrinsics kK{16.0, 16.0, 8.0, 8.0};
constexpr int kSize = 16;

// The test frame: an 8x8 block at 1.0 m (rows and columns 4..11). Its signature has mean 100 cm
// and spread 0.
DepthImage BlockFrame() {
  DepthImage f = DepthImage::Zero(kSize, kSize);
  f.block(4, 4, 8, 8).setConstant(1.0f);
  return f;
}

Signature FrameSignature() {
  Signature s;
  ComputeSignature(BlockFrame(), Window{}, SignatureOptions{}, &s);
  return s;
}

// An 8x8 patch over the block whose top half is 1.0 m and bottom half `bottom_m`. Against the
// uniform test block, N_i = 1 and N_j = 2 v / (1 + bottom), so C = (bottom - 1) / (bottom + 1).
Patch HalfPatch(int x0, int y0, float bottom_m) {
  Patch p;
  p.x0 = x0;
  p.y0 = y0;
  p.width = 8;
  p.height = 8;
  p.depth_m.assign(64, 1.0f);
  for (int i = 32; i < 64; ++i) p.depth_m[i] = bottom_m;
  return p;
}

// A head representative with the frame's profile bits, so that D = K1 |m - 100 cm| = 0.5 |dm|.
Representative Rep(float mean_cm, const Window& w, const Patch& patch, float du = 0, float yaw = 0) {
  const Signature s = FrameSignature();
  Representative r;
  r.signature.mean_cm = mean_cm;
  r.signature.stddev_cm = 0;
  r.signature.window = w;
  r.signature.row_bits = s.row_bits;
  r.signature.col_bits = s.col_bits;
  r.patch = patch;
  r.head_du = du;
  r.head_dz_m = 0.1f;
  r.surface_m = 1.0f;
  r.has_orientation = true;
  r.orientation.yaw_deg = yaw;
  return r;
}

std::shared_ptr<const Model> MakeModel(std::vector<Representative> reps) {
  ModelConfig c;
  c.working_width = kSize;
  c.working_height = kSize;
  c.working_intrinsics = kK;
  c.has_orientation = true;
  c.distance.k1_mean = 0.5;
  c.distance.k2_stddev = 0.1;
  c.distance.k3_window = 1.0;
  c.distance.k4_rows = 1.0;
  c.distance.k5_cols = 1.0;
  c.segmentation = SegmentationOptions{};
  c.segmentation.near_m = 0.3;
  c.segmentation.far_m = 2.2;
  c.segmentation.min_component_fraction = 0.004;
  c.signature.k_depth_m = 3.0;
  auto m = Model::Create(c, TrainingSummary{}, std::move(reps));
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

// Three candidates with D = 1.0, 1.5, 2.0 and C = 1/11, 1/5, 1/3.
std::shared_ptr<const Model> ThreeCandidateModel() {
  return MakeModel({Rep(102.f, Window{3, 3, 11, 11}, HalfPatch(4, 4, 1.2f), 0.0f, 10.f),
                    Rep(97.f, Window{4, 4, 12, 12}, HalfPatch(4, 4, 1.5f), 0.1f, 20.f),
                    Rep(104.f, Window{5, 4, 13, 13}, HalfPatch(4, 4, 2.0f), -0.1f, 40.f)});
}

// Every option the expectations below depend on, spelled out.
TrackerOptions HandOptions(InterpolationMode mode = InterpolationMode::kFull) {
  TrackerOptions o;
  o.max_candidates = 8;
  o.candidate_ratio = 2.5;  // keep all three candidates (2.0 <= 2.5 * 1.0)
  o.k6 = 1.0;
  o.k7 = 2.0;
  o.weight_epsilon = 1e-3;
  o.mode = mode;
  o.align_radius_px = 0;  // fixed windows: the paper's method, hand-computable
  o.drop_correlation_ratio = 0;  // every candidate weighted, as the paper does
  o.subpixel = true;
  o.depth_scaling = false;
  o.min_foreground_fraction = 0.02;
  o.lost_correlation = 0.6;
  o.acquire_correlation = 0.6;
  o.no_head_margin = 1.0;
  o.use_previous_window = true;
  o.acquire_proposal_head_width_m = 0;  // the first frame matches without a window term, as the paper does
  o.smoothing = false;
  o.refinement.enabled = false;  // the interpolated window itself
  o.require_head_silhouette = true;
  o.acquire_body_below_heights = 0;  // the test block floats: no body under it
  o.acquire_max_wider_fraction = 1;   // starting and keeping a track need the same silhouette
  o.acquire_edge_correlation = 0.6;   // likewise at the picture's edge
  return o;
}

TEST(Tracker, ReportsTheHandComputedDistancesAndCorrelations) {
  Tracker tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kFull));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(detail.foreground_pixels, 64);
  EXPECT_FALSE(detail.no_head_vote);
  ASSERT_EQ(detail.candidates.size(), 3u);
  const double d[3] = {1.0, 1.5, 2.0};
  const double c[3] = {1.0 / 11, 1.0 / 5, 1.0 / 3};
  const int rep[3] = {0, 1, 2};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(detail.candidates[i].representative, rep[i]);
    EXPECT_NEAR(detail.candidates[i].distance, d[i], 1e-5) << i;
    EXPECT_NEAR(detail.candidates[i].correlation, c[i], 1e-6) << i;
  }
}

TEST(Tracker, InterpolatesWindowsWithInverseDistanceTimesSquaredCorrelationWeights) {
  Tracker tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kFull));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->status, TrackStatus::kTracking);
  ASSERT_EQ(detail.candidates.size(), 3u);

  // The weights (D^K6 C^K7)^-1 from the reported D and C, normalized.
  double w[3], total = 0;
  for (int i = 0; i < 3; ++i) {
    const Candidate& k = detail.candidates[i];
    w[i] = 1.0 / (std::pow(k.distance, 1.0) * std::pow(k.correlation, 2.0));
    total += w[i];
  }
  Window expected;
  for (int i = 0; i < 3; ++i) {
    w[i] /= total;
    EXPECT_NEAR(detail.candidates[i].weight, w[i], 1e-9) << i;
    const Window& cw = detail.candidates[i].window;
    expected.x0 += w[i] * cw.x0;
    expected.y0 += w[i] * cw.y0;
    expected.x1 += w[i] * cw.x1;
    expected.y1 += w[i] * cw.y1;
  }
  EXPECT_NEAR(r->window.x0, expected.x0, 1e-9);
  EXPECT_NEAR(r->window.y0, expected.y0, 1e-9);
  EXPECT_NEAR(r->window.x1, expected.x1, 1e-9);
  EXPECT_NEAR(r->window.y1, expected.y1, 1e-9);

  // By hand: weights 121, 50/3 and 9/2, i.e. 726, 100 and 27 out of 853.
  EXPECT_NEAR(w[0], 726.0 / 853, 1e-6);
  EXPECT_NEAR(w[1], 100.0 / 853, 1e-6);
  EXPECT_NEAR(w[2], 27.0 / 853, 1e-6);
  EXPECT_NEAR(r->window.x0, 2713.0 / 853, 1e-5);  // (3*726 + 4*100 + 5*27) / 853
  EXPECT_NEAR(r->window.y0, 2686.0 / 853, 1e-5);  // (3*726 + 4*100 + 4*27) / 853
  EXPECT_NEAR(r->window.x1, 9537.0 / 853, 1e-5);  // (11*726 + 12*100 + 13*27) / 853
  EXPECT_NEAR(r->window.y1, 9537.0 / 853, 1e-5);
  // Confidence 1 - 0.5 * best C / lost_correlation = 1 - 0.5 * (1/11) / 0.6 = 61/66.
  EXPECT_NEAR(r->confidence, 61.0 / 66, 1e-6);
}

TEST(Tracker, InterpolatesTheHeadCentreAndOrientationWithTheSameWeights) {
  Tracker tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kFull));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->head.has_value());
  const double w0 = 726.0 / 853, w1 = 100.0 / 853, w2 = 27.0 / 853;
  // u = window centre + (sum w du) * width; z = surface depth 1.0 m + head_dz 0.1 m.
  const double du = w0 * 0.0 + w1 * 0.1 + w2 * -0.1;
  const double u = r->window.center_x() + du * r->window.width();
  const double v = r->window.center_y();
  const Point3 expected = BackProject(u, v, 1.1, kK);
  EXPECT_NEAR(r->head->x_m, expected.x_m, 1e-6);
  EXPECT_NEAR(r->head->y_m, expected.y_m, 1e-6);
  EXPECT_NEAR(r->head->z_m, 1.1, 1e-6);
  ASSERT_TRUE(r->orientation.has_value());
  const double k = M_PI / 180;
  const double yaw = std::atan2(w0 * std::sin(10 * k) + w1 * std::sin(20 * k) + w2 * std::sin(40 * k),
                                w0 * std::cos(10 * k) + w1 * std::cos(20 * k) + w2 * std::cos(40 * k)) / k;
  // C is computed in float, so the weights carry a relative error near 1e-7: 1e-4 degrees.
  EXPECT_NEAR(r->orientation->yaw_deg, yaw, 1e-4);
}

TEST(Tracker, NearestOnlyModeReturnsTheNearestRepresentativesWindow) {
  Tracker tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kNearestOnly));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->status, TrackStatus::kTracking);
  ASSERT_EQ(detail.candidates.size(), 1u);
  EXPECT_EQ(detail.candidates[0].representative, 0);
  EXPECT_DOUBLE_EQ(detail.candidates[0].weight, 1.0);
  EXPECT_DOUBLE_EQ(r->window.x0, 3);
  EXPECT_DOUBLE_EQ(r->window.y0, 3);
  EXPECT_DOUBLE_EQ(r->window.x1, 11);
  EXPECT_DOUBLE_EQ(r->window.y1, 11);
}

TEST(Tracker, WidensTheInterpolatedWindowToTheHeadsSilhouetteWhenRefinementIsOn) {
  // The nearest representative proposes 3..11 x 3..11 over the block at columns and rows 4..11.
  // Refinement reads rows 3..7 (0.6 of the height, rounded up); rows 4..7 hold the block's run
  // 4..11, so the right side moves out to 12 (within 0.35 * 8 = 2.8); the left side, already
  // outside the block at 3, is not narrowed; top and bottom stay.
  TrackerOptions o = HandOptions(InterpolationMode::kNearestOnly);
  o.refinement.enabled = true;
  Tracker tracker(ThreeCandidateModel(), o);
  auto r = tracker.Track(BlockFrame(), kK, 0);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(r->window.x0, 3);
  EXPECT_DOUBLE_EQ(r->window.y0, 3);
  EXPECT_DOUBLE_EQ(r->window.x1, 12);
  EXPECT_DOUBLE_EQ(r->window.y1, 11);
}

TEST(Tracker, WithoutCorrelationModeWeightsByInverseDistanceOnly) {
  Tracker tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kWithoutCorrelation));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->status, TrackStatus::kTracking);
  ASSERT_EQ(detail.candidates.size(), 3u);
  // Weights 1/1, 1/1.5, 1/2 = 6/13, 4/13, 3/13.
  EXPECT_NEAR(detail.candidates[0].weight, 6.0 / 13, 1e-6);
  EXPECT_NEAR(detail.candidates[1].weight, 4.0 / 13, 1e-6);
  EXPECT_NEAR(detail.candidates[2].weight, 3.0 / 13, 1e-6);
  EXPECT_NEAR(r->window.x0, 49.0 / 13, 1e-5);   // (3*6 + 4*4 + 5*3) / 13
  EXPECT_NEAR(r->window.y0, 46.0 / 13, 1e-5);   // (3*6 + 4*4 + 4*3) / 13
  EXPECT_NEAR(r->window.x1, 153.0 / 13, 1e-5);  // (11*6 + 12*4 + 13*3) / 13
  EXPECT_NEAR(r->window.y1, 153.0 / 13, 1e-5);
}

TEST(Tracker, DropsCandidatesWorseThanTheRatioOfTheBest) {
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.candidate_ratio = 1.5;  // D = 2.0 > 1.5 * 1.0 is dropped; D = 1.5 is kept
  Tracker tracker(ThreeCandidateModel(), o);
  TrackDetail detail;
  ASSERT_TRUE(tracker.Track(BlockFrame(), kK, 0, &detail).ok());
  ASSERT_EQ(detail.candidates.size(), 2u);
  EXPECT_EQ(detail.candidates[1].representative, 1);
  // 121 and 50/3 out of 413/3.
  EXPECT_NEAR(detail.candidates[0].weight, 363.0 / 413, 1e-6);
}

TEST(Tracker, DropsACandidateThatCannotCorrelateBelowTheRatioTimesTheBestOneBeforeIt) {
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.drop_correlation_ratio = 2.5;  // bound 2.5 / 11 = 0.227: C = 1/5 stays, C = 1/3 is dropped
  Tracker tracker(ThreeCandidateModel(), o);
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->status, TrackStatus::kTracking);
  ASSERT_EQ(detail.candidates.size(), 3u);
  EXPECT_FALSE(detail.candidates[0].dropped);
  EXPECT_FALSE(detail.candidates[1].dropped);
  const Candidate& gone = detail.candidates[2];
  EXPECT_TRUE(gone.dropped);
  EXPECT_EQ(gone.representative, 2);
  EXPECT_EQ(gone.weight, 0.0);
  EXPECT_NEAR(gone.correlation, 2.5 / 11, 1e-6);  // the bound it did not get below
  EXPECT_EQ(gone.window.x0, 5);                    // its own window, unshifted
  EXPECT_EQ(gone.window.y1, 13);
  // The two left share the weight: 121 and 50/3 out of 413/3.
  EXPECT_NEAR(detail.candidates[0].weight, 363.0 / 413, 1e-6);
  EXPECT_NEAR(detail.candidates[1].weight, 50.0 / 413, 1e-6);
  EXPECT_NEAR(r->window.x0, 1289.0 / 413, 1e-5);  // (3*363 + 4*50) / 413

  // A ratio the worst one gets below (4 / 11 > 1/3), or the ablation without the correlation term,
  // keeps all three.
  o.drop_correlation_ratio = 4;
  Tracker loose(ThreeCandidateModel(), o);
  ASSERT_TRUE(loose.Track(BlockFrame(), kK, 0, &detail).ok());
  ASSERT_EQ(detail.candidates.size(), 3u);
  EXPECT_FALSE(detail.candidates[2].dropped);
  EXPECT_GT(detail.candidates[2].weight, 0.0);
  TrackerOptions without = HandOptions(InterpolationMode::kWithoutCorrelation);
  without.drop_correlation_ratio = 2.5;
  Tracker ablation(ThreeCandidateModel(), without);
  ASSERT_TRUE(ablation.Track(BlockFrame(), kK, 0, &detail).ok());
  ASSERT_EQ(detail.candidates.size(), 3u);
  EXPECT_FALSE(detail.candidates[2].dropped);
}

TEST(Tracker, UsesThePreviousWindowInTheDistanceAfterTheFirstFrame) {
  const auto model = ThreeCandidateModel();
  Tracker tracker(model, HandOptions(InterpolationMode::kFull));
  auto first = tracker.Track(BlockFrame(), kK);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->status, TrackStatus::kTracking);
  TrackDetail detail;
  auto second = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(second.ok());
  // D now adds K3 ||w_prev - w_j|| (the working camera is the input camera here).
  const double dm[3] = {1.0, 1.5, 2.0};
  std::vector<double> expected;
  for (int j = 0; j < 3; ++j) {
    expected.push_back(dm[j] + model->config().distance.k3_window *
                                   WindowDistance(first->window, model->representatives()[j].signature.window));
  }
  ASSERT_FALSE(detail.candidates.empty());
  for (const Candidate& k : detail.candidates) {
    EXPECT_NEAR(k.distance, expected[k.representative], 1e-4) << "representative " << k.representative;
  }
  // After Reset() the window term is gone again.
  tracker.Reset();
  ASSERT_TRUE(tracker.Track(BlockFrame(), kK, 0, &detail).ok());
  ASSERT_EQ(detail.candidates.size(), 3u);
  EXPECT_NEAR(detail.candidates[0].distance, 1.0, 1e-5);
}

TEST(Tracker, AnEmptyFrameGivesNoPersonWithZeroConfidence) {
  Tracker tracker(ThreeCandidateModel(), HandOptions());
  TrackDetail detail;
  auto r = tracker.Track(DepthImage::Zero(kSize, kSize), kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status, TrackStatus::kNoPerson);
  EXPECT_EQ(r->confidence, 0.0);
  EXPECT_EQ(detail.foreground_pixels, 0);
  EXPECT_TRUE(detail.candidates.empty());
}

TEST(Tracker, TooLittleForegroundGivesNoPerson) {
  // 5 pixels < 2 % of 256 = 5.12.
  DepthImage f = DepthImage::Zero(kSize, kSize);
  f.block(6, 6, 1, 5).setConstant(1.0f);
  Tracker tracker(ThreeCandidateModel(), HandOptions());
  auto r = tracker.Track(f, kK);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, TrackStatus::kNoPerson);
  EXPECT_EQ(r->confidence, 0.0);
  // 6 pixels are enough.
  f(6, 11) = 1.0f;
  auto r2 = tracker.Track(f, kK);
  ASSERT_TRUE(r2.ok());
  EXPECT_NE(r2->status, TrackStatus::kNoPerson);
}

TEST(Tracker, ARunningTrackKeepsAHeadSmallerThanTheForegroundFloorWhenItFillsHalfTheOldWindow) {
  // The same 5 pixels, under a running track whose window (1 x 5 pixels) they fill: the floor is
  // then min(5.12, 0.5 * 5) = 2.5 pixels, so the frame reaches the matcher.
  DepthImage f = DepthImage::Zero(kSize, kSize);
  f.block(6, 6, 5, 1).setConstant(1.0f);
  const Window old_head{6, 6, 7, 11};
  TrackerOptions o = HandOptions();
  ASSERT_EQ(o.min_tracked_foreground_window_fraction, 0.5);
  Tracker running(ThreeCandidateModel(), o);
  running.SetPreviousWindow(old_head, kK, kSize, kSize);
  TrackDetail detail;
  auto r = running.Track(f, kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(detail.foreground_pixels, 5);
  EXPECT_NE(r->status, TrackStatus::kNoPerson);
  EXPECT_FALSE(detail.candidates.empty());

  // Without the lowered floor, or without a running track, the plain floor applies.
  o.min_tracked_foreground_window_fraction = 0;
  Tracker plain(ThreeCandidateModel(), o);
  plain.SetPreviousWindow(old_head, kK, kSize, kSize);
  auto p = plain.Track(f, kK);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->status, TrackStatus::kNoPerson);
  Tracker fresh(ThreeCandidateModel(), HandOptions());
  auto q = fresh.Track(f, kK);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->status, TrackStatus::kNoPerson);
}

TEST(Tracker, ReportsLostWhenTheCandidatesCorrelateBadly) {
  // A uniform 8x8 patch over rows and columns 0..7, where only the block's 4x4 corner lies: test
  // N_i = 4 on 16 pixels and 0 on 48, stored N_j = 1, so C = (16 * 3 + 48 * 1) / 64 = 1.5 > 0.6.
  Patch p;
  p.width = 8;
  p.height = 8;
  p.depth_m.assign(64, 1.0f);
  const auto model = MakeModel({Rep(100.f, Window{0, 0, 8, 8}, p)});
  Tracker tracker(model, HandOptions(InterpolationMode::kFull));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, TrackStatus::kLost);
  // Confidence 0.5 * lost_correlation / C = 0.5 * 0.6 / 1.5 = 0.2.
  EXPECT_NEAR(r->confidence, 0.2, 1e-6);
  ASSERT_EQ(detail.candidates.size(), 1u);
  EXPECT_NEAR(detail.candidates[0].correlation, 1.5, 1e-6);
}

TEST(Tracker, StartingATrackNeedsTheStricterAcquireCorrelationButAStartedTrackKeepsTheLostOne) {
  // The best candidate's C is 1/11 (see above): between an acquire limit of 0.05 and the lost limit of 0.6.
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.acquire_correlation = 0.05;
  ASSERT_TRUE(o.Validate().ok());
  Tracker fresh(ThreeCandidateModel(), o);
  TrackDetail detail;
  auto r = fresh.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status, TrackStatus::kLost);
  EXPECT_NEAR(detail.best_correlation, 1.0 / 11, 1e-6);
  // Confidence 0.5 * acquire_correlation / C = 0.5 * 0.05 * 11 = 0.275.
  EXPECT_NEAR(r->confidence, 0.275, 1e-6);

  // The same frame with a track already running (the window a previous frame found) keeps it.
  Tracker running(ThreeCandidateModel(), o);
  running.SetPreviousWindow(Window{3, 3, 11, 11}, kK, static_cast<int>(BlockFrame().cols()),
                            static_cast<int>(BlockFrame().rows()));
  auto kept = running.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->status, TrackStatus::kTracking);
  // And the following frame, tracked, no longer needs the acquire limit.
  auto next = running.Track(BlockFrame(), kK);
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->status, TrackStatus::kTracking);
}

TEST(Tracker, ReportsLostWhenTheWindowSitsOnTopOfSomethingWiderThanAHead) {
  // The block widened into a band across the whole picture (rows 4..11): every row of the
  // window's upper part has a run of 16 pixels, twice the window's width of 8.
  DepthImage band = DepthImage::Zero(kSize, kSize);
  band.block(4, 0, 8, kSize).setConstant(1.0f);
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.require_head_silhouette = false;
  Tracker without_check(ThreeCandidateModel(), o);
  auto tracked = without_check.Track(band, kK);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  ASSERT_EQ(tracked->status, TrackStatus::kTracking);  // without the check, the band gets a head

  o.require_head_silhouette = true;
  Tracker with_check(ThreeCandidateModel(), o);
  TrackDetail detail;
  auto r = with_check.Track(band, kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, TrackStatus::kLost);
  EXPECT_EQ(r->confidence, 0.0);
  EXPECT_FALSE(detail.candidates.empty());  // what was considered is still reported
  // The block itself, as wide as the window, is a head.
  auto block = with_check.Track(BlockFrame(), kK);
  ASSERT_TRUE(block.ok());
  EXPECT_EQ(block->status, TrackStatus::kTracking);
}

TEST(Tracker, StartsATrackOnlyWhereSomethingContinuesBelowTheWindowButKeepsARunningOne) {
  // The window is rows 3..11 (8 high); the floating block ends at row 11, with nothing below it.
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.acquire_body_below_heights = 1.0;
  ASSERT_TRUE(o.Validate().ok());
  Tracker floating(ThreeCandidateModel(), o);
  TrackDetail detail;
  auto lost = floating.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(lost.ok()) << lost.status();
  EXPECT_EQ(lost->status, TrackStatus::kLost);
  EXPECT_EQ(lost->confidence, 0.0);
  EXPECT_FALSE(detail.candidates.empty());  // what was considered is still reported

  // A body under the block, at its depth, down to the picture's bottom: the track starts.
  DepthImage on_body = BlockFrame();
  on_body.block(12, 6, 4, 4).setConstant(1.0f);
  Tracker person(ThreeCandidateModel(), o);
  auto started = person.Track(on_body, kK);
  ASSERT_TRUE(started.ok()) << started.status();
  EXPECT_EQ(started->status, TrackStatus::kTracking);

  // A track already running on the floating block keeps it: the check is for starting one.
  Tracker running(ThreeCandidateModel(), o);
  running.SetPreviousWindow(Window{3, 3, 11, 11}, kK, kSize, kSize);
  auto kept = running.Track(BlockFrame(), kK);
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->status, TrackStatus::kTracking);
}

TEST(Tracker, StartsATrackOnlyWhereMostOfTheWindowsUpperRowsAreHeadWide) {
  // The block's rows 5..11 widened into a band across the picture: of the window's upper rows
  // with head pixels (4..7), row 4 is 8 wide and rows 5..7 are 16, twice the window's width.
  DepthImage shoulders = BlockFrame();
  shoulders.block(5, 0, 7, kSize).setConstant(1.0f);
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.acquire_max_wider_fraction = 1.0;  // off: one head-wide row is enough
  Tracker without_check(ThreeCandidateModel(), o);
  auto tracked = without_check.Track(shoulders, kK);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  ASSERT_EQ(tracked->status, TrackStatus::kTracking);

  o.acquire_max_wider_fraction = 0.5;  // 3 of 4 rows wider: lost
  Tracker with_check(ThreeCandidateModel(), o);
  auto lost = with_check.Track(shoulders, kK);
  ASSERT_TRUE(lost.ok());
  EXPECT_EQ(lost->status, TrackStatus::kLost);
  o.acquire_max_wider_fraction = 0.75;  // 3 of 4 is not more than 0.75
  Tracker lenient(ThreeCandidateModel(), o);
  auto kept = lenient.Track(shoulders, kK);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->status, TrackStatus::kTracking);

  // A running track is kept: the stricter rule is for starting one.
  o.acquire_max_wider_fraction = 0.5;
  Tracker running(ThreeCandidateModel(), o);
  running.SetPreviousWindow(Window{3, 3, 11, 11}, kK, kSize, kSize);
  auto running_result = running.Track(shoulders, kK);
  ASSERT_TRUE(running_result.ok());
  EXPECT_EQ(running_result->status, TrackStatus::kTracking);
}

TEST(Tracker, StartsATrackCutByThePicturesEdgeOnlyOnACloseMatch) {
  // The block's rows widened to the right edge (columns 4..15): its runs under the window's
  // centre column are 12 wide, head-wide (at most 1.7 * 8), and reach the edge. The candidates'
  // patches cover columns 4..11 only, so the best C is the block's, 1/11.
  DepthImage cut = BlockFrame();
  cut.block(4, 12, 8, 4).setConstant(1.0f);
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  Tracker without_check(ThreeCandidateModel(), o);
  TrackDetail detail;
  auto tracked = without_check.Track(cut, kK, 0, &detail);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  ASSERT_EQ(tracked->status, TrackStatus::kTracking);
  ASSERT_NEAR(detail.best_correlation, 1.0 / 11, 1e-6);

  o.acquire_edge_correlation = 0.05;  // below 1/11: not close enough at the edge
  ASSERT_TRUE(o.Validate().ok());
  Tracker strict(ThreeCandidateModel(), o);
  auto lost = strict.Track(cut, kK, 0, &detail);
  ASSERT_TRUE(lost.ok());
  EXPECT_EQ(lost->status, TrackStatus::kLost);
  EXPECT_EQ(lost->confidence, 0.0);
  EXPECT_FALSE(detail.candidates.empty());  // what was considered is still reported
  // The whole block, away from the edge, starts a track under the same options.
  Tracker whole(ThreeCandidateModel(), o);
  auto started = whole.Track(BlockFrame(), kK);
  ASSERT_TRUE(started.ok());
  EXPECT_EQ(started->status, TrackStatus::kTracking);
  // A running track reaching the edge is kept: the rule is for starting one.
  Tracker running(ThreeCandidateModel(), o);
  running.SetPreviousWindow(Window{3, 3, 11, 11}, kK, kSize, kSize);
  auto kept = running.Track(cut, kK);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->status, TrackStatus::kTracking);

  o.acquire_edge_correlation = 0.1;  // above 1/11
  Tracker lenient(ThreeCandidateModel(), o);
  auto close = lenient.Track(cut, kK);
  ASSERT_TRUE(close.ok());
  EXPECT_EQ(close->status, TrackStatus::kTracking);

  o.acquire_edge_correlation = 0;
  EXPECT_FALSE(o.Validate().ok());
}

// One representative whose head the picture's border cut when it was trained: its window lies on
// the border (within half a pixel), and its patch is that head, an 8x8 block at 1.0 m. The test
// frame holds the same block `shift` pixels farther from the border, so the alignment moves the
// candidate by `shift` (C = 0 there).
struct BorderCase {
  DepthImage frame = DepthImage::Zero(kSize, kSize);
  std::shared_ptr<const Model> model;
};
Patch Block8(int x0, int y0) {
  Patch p;
  p.x0 = x0;
  p.y0 = y0;
  p.width = p.height = 8;
  p.depth_m.assign(64, 1.0f);
  return p;
}
BorderCase TopBorderCase(int shift) {
  BorderCase b;
  b.frame.block(shift, 4, 8, 8).setConstant(1.0f);
  b.model = MakeModel({Rep(100.f, Window{4, 0.3, 12, 8}, Block8(4, 0))});
  return b;
}
BorderCase LeftBorderCase(int shift) {
  BorderCase b;
  b.frame.block(4, shift, 8, 8).setConstant(1.0f);
  b.model = MakeModel({Rep(100.f, Window{0.3, 4, 8, 12}, Block8(0, 4))});
  return b;
}
TrackerOptions BorderOptions(bool keep) {
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.align_radius_px = 2;
  o.subpixel = false;
  o.keep_border_edges = keep;
  return o;
}

TEST(Tracker, ACandidateCutByThePicturesTopKeepsItsTopOnTheBorderWhereverItsAlignmentMovesIt) {
  // Trained 0.3 px from the top and aligned 2 px down onto the block: without the rule the top
  // lands at 2.3, with it at 0.
  const BorderCase b = TopBorderCase(2);
  Tracker kept(b.model, BorderOptions(true)), free(b.model, BorderOptions(false));
  TrackDetail detail;
  auto on = kept.Track(b.frame, kK, 0, &detail);
  ASSERT_TRUE(on.ok()) << on.status();
  ASSERT_EQ(on->status, TrackStatus::kTracking);
  ASSERT_NEAR(detail.best_correlation, 0.0, 1e-6);  // aligned exactly onto the block
  auto off = free.Track(b.frame, kK);
  ASSERT_TRUE(off.ok()) << off.status();
  ASSERT_EQ(off->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(off->window.y0, 2.3);
  EXPECT_DOUBLE_EQ(on->window.y0, 0.0);
  // Only the edge on the border moves.
  EXPECT_DOUBLE_EQ(on->window.y1, off->window.y1);
  EXPECT_DOUBLE_EQ(on->window.x0, off->window.x0);
  EXPECT_DOUBLE_EQ(on->window.x1, off->window.x1);
  // The 3D centre comes from the window before the edge was kept: the learned offsets belong to it.
  ASSERT_TRUE(on->head.has_value() && off->head.has_value());
  EXPECT_DOUBLE_EQ(on->head->y_m, off->head->y_m);
  EXPECT_DOUBLE_EQ(on->head->z_m, off->head->z_m);
}

TEST(Tracker, ACandidateCutByThePicturesSideKeepsItsSideOnTheBorderOnlyWhileATrackRuns) {
  const BorderCase b = LeftBorderCase(2);
  // Starting a track: the side moves with the alignment (to 2.3), as the edge of clutter that the
  // border cuts would.
  Tracker starting(b.model, BorderOptions(true));
  auto first = starting.Track(b.frame, kK);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_EQ(first->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(first->window.x0, 2.3);
  // The next frame of the same track keeps it on the border.
  auto second = starting.Track(b.frame, kK);
  ASSERT_TRUE(second.ok()) << second.status();
  ASSERT_EQ(second->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(second->window.x0, 0.0);
  EXPECT_DOUBLE_EQ(second->window.x1, first->window.x1);
  // Without the rule it moves with the alignment on every frame.
  Tracker free(b.model, BorderOptions(false));
  ASSERT_TRUE(free.Track(b.frame, kK).ok());
  auto again = free.Track(b.frame, kK);
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(again->window.x0, 2.3);
}

TEST(Tracker, ReportsLostWhenNothingLiesUnderTheWindowsCentreColumn) {
  // The block with column 7 (the window's centre column) emptied: the window's upper rows have
  // no foreground there.
  DepthImage split = BlockFrame();
  split.col(7).setZero();
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.require_head_silhouette = false;
  Tracker without_check(ThreeCandidateModel(), o);
  auto tracked = without_check.Track(split, kK);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  ASSERT_EQ(tracked->status, TrackStatus::kTracking);
  o.require_head_silhouette = true;
  Tracker with_check(ThreeCandidateModel(), o);
  auto lost = with_check.Track(split, kK);
  ASSERT_TRUE(lost.ok());
  EXPECT_EQ(lost->status, TrackStatus::kLost);
}

TEST(Tracker, ReportsLostWhenTheForegroundContinuesFarAboveTheWindow) {
  // The block grown up to the picture's top: rows 0..2 lie above the window's first row, 3.
  DepthImage tall = BlockFrame();
  tall.block(0, 4, 4, 8).setConstant(1.0f);
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.max_above_heights = 0.5;  // 3 rows <= 0.5 * 8: a head
  Tracker lenient(ThreeCandidateModel(), o);
  auto tracked = lenient.Track(tall, kK);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  ASSERT_EQ(tracked->status, TrackStatus::kTracking);
  o.max_above_heights = 0.25;  // 3 rows > 0.25 * 8: something taller than a head
  Tracker strict(ThreeCandidateModel(), o);
  auto lost = strict.Track(tall, kK);
  ASSERT_TRUE(lost.ok());
  EXPECT_EQ(lost->status, TrackStatus::kLost);
}

TEST(Tracker, StartsATrackWithTheWindowTermOnAProposalAtTheTopOfTheForeground) {
  // Two representatives that differ only in their windows, so that without a window term they tie
  // and the first, low one is the nearest. The block's top row is 4 and its mean column there 8.0,
  // at 1.0 m: a 0.16 m proposal is 2.56 pixels wide, {6.72, 4, 9.28, 7.456}, which the second
  // window, {6.5, 4, 9.5, 7.5}, all but covers.
  const Window low{4, 8, 12, 12}, high{6.5, 4, 9.5, 7.5};
  const auto model = MakeModel({Rep(102.f, low, HalfPatch(4, 4, 1.2f)), Rep(102.f, high, HalfPatch(4, 4, 1.2f))});
  TrackerOptions o = HandOptions(InterpolationMode::kNearestOnly);
  o.require_head_silhouette = false;  // a window narrower than the block
  Tracker plain(model, o);
  auto a = plain.Track(BlockFrame(), kK);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(a->window.y0, low.y0);
  o.acquire_proposal_head_width_m = 0.16;
  Tracker proposing(model, o);
  auto b = proposing.Track(BlockFrame(), kK);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(b->window.x0, high.x0);
  EXPECT_DOUBLE_EQ(b->window.y0, high.y0);
  EXPECT_DOUBLE_EQ(b->window.y1, high.y1);
}

TEST(TrackerOptions, RejectAProposalWidthOutsideZeroToOneMetre) {
  TrackerOptions o;
  for (double w : {-0.1, 1.5}) {
    o.acquire_proposal_head_width_m = w;
    EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument) << w;
  }
  o.acquire_proposal_head_width_m = 0;
  EXPECT_TRUE(o.Validate().ok());
}

TEST(TrackerOptions, RejectANoHeadMarginBeyondTheDoubtMargin) {
  TrackerOptions o;
  o.no_head_margin = o.no_head_doubt_margin + 0.1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o.no_head_margin = -0.1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o.no_head_margin = o.no_head_doubt_margin;
  EXPECT_TRUE(o.Validate().ok());
}

TEST(TrackerOptions, RejectAnAcquireCorrelationLooserThanTheLostOne) {
  TrackerOptions o;
  o.acquire_correlation = o.lost_correlation * 2;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o.acquire_correlation = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o.acquire_correlation = o.lost_correlation;
  EXPECT_TRUE(o.Validate().ok());
}

TEST(Tracker, ANearerNoHeadRepresentativeReportsLost) {
  Representative no_head = Rep(100.5f, Window{}, HalfPatch(4, 4, 1.0f));
  no_head.negative = true;  // D = 0.25 < the best head's 1.0
  const auto model = MakeModel({Rep(102.f, Window{3, 3, 11, 11}, HalfPatch(4, 4, 1.2f)), no_head});
  Tracker tracker(model, HandOptions(InterpolationMode::kFull));
  TrackDetail detail;
  auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, TrackStatus::kLost);
  EXPECT_EQ(r->confidence, 0.0);
  EXPECT_TRUE(detail.no_head_vote);
  // A no-head representative farther than the best head one does not vote.
  Representative far_no_head = no_head;
  far_no_head.signature.mean_cm = 110.f;  // D = 5
  Tracker tracker2(MakeModel({Rep(102.f, Window{3, 3, 11, 11}, HalfPatch(4, 4, 1.2f)), far_no_head}),
                   HandOptions(InterpolationMode::kFull));
  auto r2 = tracker2.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->status, TrackStatus::kTracking);
  EXPECT_FALSE(detail.no_head_vote);
}

TEST(Tracker, KeepsARunningTrackThatANearNoHeadRepresentativeDoubtsOnlyOnAnAcquiringCorrelation) {
  // The head representative has D = 1.0 and C = 1/11; the no-head one D = 0.9: inside the doubt
  // band [0.8, 1.0) of the best head D, so it casts doubt but does not vote.
  Representative doubting = Rep(101.8f, Window{}, HalfPatch(4, 4, 1.0f));
  doubting.negative = true;
  const Representative head = Rep(102.f, Window{3, 3, 11, 11}, HalfPatch(4, 4, 1.2f));
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.no_head_margin = 0.8;
  o.no_head_doubt_margin = 1.0;
  o.acquire_correlation = 0.05;  // below C = 1/11, which the lost limit of 0.6 keeps
  ASSERT_TRUE(o.Validate().ok());
  const DepthImage frame = BlockFrame();
  const int cols = static_cast<int>(frame.cols()), rows = static_cast<int>(frame.rows());
  auto track_running = [&](std::vector<Representative> reps, const TrackerOptions& options, TrackDetail* detail) {
    Tracker tracker(MakeModel(std::move(reps)), options);
    tracker.SetPreviousWindow(Window{3, 3, 11, 11}, kK, cols, rows);
    return tracker.Track(frame, kK, 0, detail);
  };
  TrackDetail detail;
  auto doubted = track_running({head, doubting}, o, &detail);
  ASSERT_TRUE(doubted.ok()) << doubted.status();
  EXPECT_FALSE(detail.no_head_vote);
  EXPECT_NEAR(detail.best_no_head_distance, 0.9, 1e-4);
  EXPECT_NEAR(detail.best_head_distance, 1.0, 1e-4);
  EXPECT_EQ(doubted->status, TrackStatus::kLost);
  // Confidence 0.5 * acquire_correlation / C = 0.5 * 0.05 * 11 = 0.275.
  EXPECT_NEAR(doubted->confidence, 0.275, 1e-6);

  // Without the doubt band the same running track is kept on the lost limit.
  TrackerOptions plain = o;
  plain.no_head_doubt_margin = 0.8;
  auto kept = track_running({head, doubting}, plain, &detail);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->status, TrackStatus::kTracking);
  // And with the doubt, a correlation within the acquire limit keeps it too.
  TrackerOptions loose = o;
  loose.acquire_correlation = 0.1;
  auto close = track_running({head, doubting}, loose, &detail);
  ASSERT_TRUE(close.ok());
  EXPECT_EQ(close->status, TrackStatus::kTracking);
  // A no-head representative below the vote margin reports the head lost whatever C is.
  Representative voting = doubting;
  voting.signature.mean_cm = 101.4f;  // D = 0.7 < 0.8
  auto voted = track_running({head, voting}, loose, &detail);
  ASSERT_TRUE(voted.ok());
  EXPECT_EQ(voted->status, TrackStatus::kLost);
  EXPECT_TRUE(detail.no_head_vote);
}

TEST(Tracker, DropsCandidatesOnDepthsThatStoodStillWhileTheHeadWasTrackedElsewhere) {
  // The block stands still while the tracked head is said to be at the top right, beyond the
  // columns the still scene leaves out around it (none here). After stable_frames frames the
  // block is still clutter: every candidate is dropped, and the head is lost.
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.static_scene.exclude_widths = 0;
  o.static_scene.stable_frames = 5;
  const Window elsewhere{13, 0, 16, 3};
  Tracker tracker(ThreeCandidateModel(), o);
  TrackDetail detail;
  for (int i = 1; i < 5; ++i) {
    tracker.SetPreviousWindow(elsewhere, kK, kSize, kSize);
    auto r = tracker.Track(BlockFrame(), kK, 0, &detail);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->status, TrackStatus::kTracking) << "frame " << i;
  }
  tracker.SetPreviousWindow(elsewhere, kK, kSize, kSize);
  auto still = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still->status, TrackStatus::kLost);
  ASSERT_EQ(detail.candidates.size(), 3u);
  for (const Candidate& c : detail.candidates) {
    EXPECT_TRUE(c.dropped);
    EXPECT_EQ(c.weight, 0.0);
  }
  EXPECT_NEAR(detail.candidates[0].correlation, 1.0 / 11, 1e-6);  // its C is still reported
  EXPECT_EQ(detail.best_correlation, kNoCorrelation);

  // Without the still scene the same frames keep their track.
  o.static_scene.enabled = false;
  Tracker blind(ThreeCandidateModel(), o);
  for (int i = 0; i < 5; ++i) {
    blind.SetPreviousWindow(elsewhere, kK, kSize, kSize);
    auto r = blind.Track(BlockFrame(), kK);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, TrackStatus::kTracking) << "frame " << i;
  }
  // Reset() forgets the still scene as well.
  tracker.Reset();
  tracker.SetPreviousWindow(elsewhere, kK, kSize, kSize);
  auto fresh = tracker.Track(BlockFrame(), kK);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(fresh->status, TrackStatus::kTracking);
}

TEST(Tracker, TakesTheStillSceneOutOfThePictureOnlyWhileNoTrackRuns) {
  // As above, the block becomes still clutter while the head is said to be elsewhere, and the
  // track is lost on it. The next frames start a track: the block is taken out before
  // segmentation, so nothing is left, unless it moved.
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.static_scene.exclude_widths = 0;
  o.static_scene.stable_frames = 5;
  const Window elsewhere{13, 0, 16, 3};
  auto learn = [&](Tracker& tracker) {
    for (int i = 1; i <= 5; ++i) {
      tracker.SetPreviousWindow(elsewhere, kK, kSize, kSize);
      auto r = tracker.Track(BlockFrame(), kK);
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->status, i < 5 ? TrackStatus::kTracking : TrackStatus::kLost) << "frame " << i;
    }
  };
  Tracker tracker(ThreeCandidateModel(), o);
  learn(tracker);
  TrackDetail detail;
  auto empty = tracker.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->status, TrackStatus::kNoPerson);
  EXPECT_EQ(detail.foreground_pixels, 0);
  // The block 30 cm nearer is no longer the still one: it is segmented and tracked again.
  DepthImage moved = BlockFrame();
  moved.block(4, 4, 8, 8).setConstant(0.7f);
  auto found = tracker.Track(moved, kK, 0, &detail);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(detail.foreground_pixels, 64);
  EXPECT_EQ(found->status, TrackStatus::kTracking);

  // Without the subtraction the still block stays in the picture, and its candidates are dropped.
  o.static_scene.subtract_while_acquiring = false;
  Tracker whole(ThreeCandidateModel(), o);
  learn(whole);
  auto kept = whole.Track(BlockFrame(), kK, 0, &detail);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->status, TrackStatus::kLost);
  EXPECT_EQ(detail.foreground_pixels, 64);
}

TEST(Tracker, KeepsTheTrackOfAHeadThatSitsStill) {
  // The tracked head itself is never learned as still, however long it stays put.
  TrackerOptions o = HandOptions(InterpolationMode::kFull);
  o.static_scene.exclude_widths = 0;
  o.static_scene.stable_frames = 2;
  Tracker tracker(ThreeCandidateModel(), o);
  for (int i = 0; i < 30; ++i) {
    auto r = tracker.Track(BlockFrame(), kK);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->status, TrackStatus::kTracking) << "frame " << i;
  }
}

TEST(Tracker, TracksAHigherResolutionFrameInInputPixels) {
  // The same scene seen by a 32x32 camera with the same field of view: every working pixel
  // covers 2x2 input pixels, so the reduced frame equals BlockFrame() and the window doubles.
  DepthImage big = DepthImage::Zero(32, 32);
  big.block(8, 8, 16, 16).setConstant(1.0f);
  const Intrinsics big_k{32.0, 32.0, 16.0, 16.0};
  Tracker small_tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kFull));
  Tracker big_tracker(ThreeCandidateModel(), HandOptions(InterpolationMode::kFull));
  auto a = small_tracker.Track(BlockFrame(), kK);
  auto b = big_tracker.Track(big, big_k);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->status, TrackStatus::kTracking);
  EXPECT_NEAR(b->window.x0, 2 * a->window.x0, 1e-6);
  EXPECT_NEAR(b->window.y0, 2 * a->window.y0, 1e-6);
  EXPECT_NEAR(b->window.x1, 2 * a->window.x1, 1e-6);
  EXPECT_NEAR(b->window.y1, 2 * a->window.y1, 1e-6);
  // The 3D centre does not depend on the camera's resolution.
  EXPECT_NEAR(b->head->x_m, a->head->x_m, 1e-6);
  EXPECT_NEAR(b->head->z_m, a->head->z_m, 1e-6);
}

TEST(Tracker, SmoothingPassesTheFirstFrameThroughAndHoldsAConstantTrack) {
  TrackerOptions raw = HandOptions(InterpolationMode::kFull);
  raw.use_previous_window = false;  // identical frames then give identical raw windows
  TrackerOptions smooth = raw;
  smooth.smoothing = true;
  Tracker a(ThreeCandidateModel(), raw), b(ThreeCandidateModel(), smooth);
  for (int i = 0; i < 3; ++i) {
    auto ra = a.Track(BlockFrame(), kK);
    auto rb = b.Track(BlockFrame(), kK);
    ASSERT_TRUE(ra.ok());
    ASSERT_TRUE(rb.ok());
    EXPECT_NEAR(rb->window.x0, ra->window.x0, 1e-9) << "frame " << i;
    EXPECT_NEAR(rb->window.y1, ra->window.y1, 1e-9) << "frame " << i;
    EXPECT_NEAR(rb->head->z_m, ra->head->z_m, 1e-9) << "frame " << i;
  }
}

TEST(Tracker, RejectsAnEmptyFrameAndBadIntrinsics) {
  Tracker tracker(ThreeCandidateModel(), HandOptions());
  EXPECT_EQ(tracker.Track(DepthImage(), kK).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(tracker.Track(BlockFrame(), Intrinsics{0, 16, 8, 8}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TrackerOptions, ValidateRejectsOutOfRangeValues) {
  EXPECT_TRUE(TrackerOptions{}.Validate().ok());
  TrackerOptions o;
  o.align_radius_px = 17;
  EXPECT_FALSE(o.Validate().ok());
  o = TrackerOptions{};
  o.candidate_ratio = 0.5;
  EXPECT_FALSE(o.Validate().ok());
  o = TrackerOptions{};
  o.max_candidates = 0;
  EXPECT_FALSE(o.Validate().ok());
  for (const double ratio : {0.5, -1.0, std::nan("")}) {
    o = TrackerOptions{};
    o.drop_correlation_ratio = ratio;
    EXPECT_FALSE(o.Validate().ok()) << ratio;
  }
  o.drop_correlation_ratio = 0;
  EXPECT_TRUE(o.Validate().ok());
  for (const double heights : {-1.0, 17.0, std::nan("")}) {
    o = TrackerOptions{};
    o.acquire_body_below_heights = heights;
    EXPECT_FALSE(o.Validate().ok()) << heights;
  }
  for (const double fraction : {-0.1, 1.1, std::nan("")}) {
    o = TrackerOptions{};
    o.min_tracked_foreground_window_fraction = fraction;
    EXPECT_FALSE(o.Validate().ok()) << fraction;
  }
  o = TrackerOptions{};
  o.max_above_heights = -1;
  EXPECT_FALSE(o.Validate().ok());
  for (const double fraction : {-0.1, 1.1, std::nan("")}) {
    o = TrackerOptions{};
    o.acquire_max_wider_fraction = fraction;
    EXPECT_FALSE(o.Validate().ok()) << fraction;
  }
  o = TrackerOptions{};
  o.static_scene.stable_frames = 0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace headtrack
