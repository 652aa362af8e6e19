#include "core/evaluation.h"

#include <gtest/gtest.h>

#include "absl/strings/match.h"

namespace headtrack {
namespace {

FrameLabel Visible(int frame, const Window& w) {
  FrameLabel l;
  l.frame = frame;
  l.visible = true;
  l.window = w;
  return l;
}

FrameLabel Hidden(int frame) {
  FrameLabel l;
  l.frame = frame;
  return l;
}

TrackResult Tracking(int frame, const Window& w) {
  TrackResult r;
  r.frame = frame;
  r.status = TrackStatus::kTracking;
  r.window = w;
  r.confidence = 0.9;
  return r;
}

TrackResult NotTracking(int frame, TrackStatus s = TrackStatus::kLost) {
  TrackResult r;
  r.frame = frame;
  r.status = s;
  return r;
}

const Window kHead{0, 0, 10, 10};

// Eight frames: the head is seen (0-2), leaves (3-4) and comes back (5-7).
//   0: exact                    IoU 1       centre error 0
//   1: top half                 IoU 0.5     centre error 2.5
//   2: shifted 2 px right       IoU 80/120  centre error 2
//   3: no head, but a window    false window
//   4: no head, lost
//   5: back, still lost         IoU 0       lost
//   6: shifted 5 px right       IoU 50/150  centre error 5   (not yet recovered)
//   7: exact                    IoU 1       recovered after 2 frames
struct Movie {
  std::vector<FrameLabel> labels;
  std::vector<TrackResult> results;
};

Movie HandMovie() {
  Movie m;
  m.labels = {Visible(0, kHead), Visible(1, kHead), Visible(2, kHead), Hidden(3),
              Hidden(4),         Visible(5, kHead), Visible(6, kHead), Visible(7, kHead)};
  m.results = {Tracking(0, kHead),
               Tracking(1, Window{0, 0, 10, 5}),
               Tracking(2, Window{2, 0, 12, 10}),
               Tracking(3, Window{0, 0, 5, 5}),
               NotTracking(4),
               NotTracking(5),
               Tracking(6, Window{5, 0, 15, 10}),
               Tracking(7, kHead)};
  m.labels[0].head = Point3{0.0, 0.0, 1.0};
  m.results[0].head = Point3{0.003, 0.004, 1.0};  // 5 mm off
  m.labels[1].head = Point3{0.0, 0.0, 1.0};       // no tracked centre: not scored in 3D
  return m;
}

TEST(Evaluation, ScoresAHandBuiltSequence) {
  const Movie m = HandMovie();
  auto s = ScoreSequence("hand", m.results, m.labels);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->name, "hand");
  EXPECT_EQ(s->frames, 8);
  EXPECT_EQ(s->visible_frames, 6);
  EXPECT_EQ(s->no_head_frames, 2);
  ASSERT_EQ(s->iou.size(), 6u);
  EXPECT_DOUBLE_EQ(s->iou[0], 1.0);
  EXPECT_DOUBLE_EQ(s->iou[1], 0.5);
  EXPECT_NEAR(s->iou[2], 80.0 / 120.0, 1e-12);
  EXPECT_DOUBLE_EQ(s->iou[3], 0.0);
  EXPECT_NEAR(s->iou[4], 50.0 / 150.0, 1e-12);
  EXPECT_DOUBLE_EQ(s->iou[5], 1.0);
  EXPECT_EQ(s->center_error_px, (std::vector<double>{0.0, 2.5, 2.0, 5.0, 0.0}));
  ASSERT_EQ(s->error_3d_mm.size(), 1u);
  EXPECT_NEAR(s->error_3d_mm[0], 5.0, 1e-9);
  EXPECT_EQ(s->false_windows, 1);
  EXPECT_EQ(s->lost_visible, 1);
  EXPECT_EQ(s->recovery_frames, (std::vector<int>{2}));
  EXPECT_EQ(s->unrecovered, 0);
}

TEST(Evaluation, SummarizeGivesSuccessAtEachIouThreshold) {
  const Movie m = HandMovie();
  auto s = ScoreSequence("hand", m.results, m.labels);
  ASSERT_TRUE(s.ok());
  const EvalSummary e = Summarize({*s});
  EXPECT_EQ(e.sequences, 1);
  EXPECT_EQ(e.frames, 8);
  EXPECT_EQ(e.visible_frames, 6);
  EXPECT_EQ(e.no_head_frames, 2);
  // IoU values 1, 0.5, 0.667, 0, 0.333, 1: an IoU of exactly 0.5 counts at 0.5.
  EXPECT_DOUBLE_EQ(e.success_50, 4.0 / 6);
  EXPECT_DOUBLE_EQ(e.success_60, 3.0 / 6);
  EXPECT_DOUBLE_EQ(e.success_70, 2.0 / 6);
  // Thresholds p/100 at or below each IoU: 101, 51, 67, 1, 34, 101 = 355 of 6 * 101.
  EXPECT_NEAR(e.auc, 355.0 / 606.0, 1e-12);
  // Centre errors 0, 0, 2, 2.5, 5.
  EXPECT_DOUBLE_EQ(e.center_error_px_median, 2.0);
  EXPECT_DOUBLE_EQ(e.center_error_px_mean, 1.9);
  EXPECT_NEAR(e.error_3d_mm_median, 5.0, 1e-9);
  EXPECT_EQ(e.error_3d_frames, 1);
  EXPECT_DOUBLE_EQ(e.false_window_rate, 0.5);
  EXPECT_DOUBLE_EQ(e.lost_rate, 1.0 / 6);
  EXPECT_DOUBLE_EQ(e.recovery_frames_median, 2.0);
  EXPECT_EQ(e.recovery_events, 1);
  EXPECT_EQ(e.unrecovered, 0);
}

TEST(Evaluation, SummarizePoolsFramesAcrossSequences) {
  auto a = ScoreSequence("a", {Tracking(0, kHead)}, {Visible(0, kHead)});
  auto b = ScoreSequence("b", {NotTracking(0), NotTracking(1), NotTracking(2, TrackStatus::kNoPerson)},
                         {Visible(0, kHead), Visible(1, kHead), Visible(2, kHead)});
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  const EvalSummary e = Summarize({*a, *b});
  EXPECT_EQ(e.sequences, 2);
  EXPECT_EQ(e.visible_frames, 4);
  EXPECT_DOUBLE_EQ(e.success_50, 0.25);  // 1 of 4 frames, not the mean of 1 and 0
  EXPECT_DOUBLE_EQ(e.lost_rate, 0.75);   // no_person counts as lost on a visible frame
  EXPECT_EQ(e.false_window_rate, 0.0);   // no no-head frames
}

TEST(Evaluation, SummaryOfNothingIsZero) {
  const EvalSummary e = Summarize({});
  EXPECT_EQ(e.sequences, 0);
  EXPECT_EQ(e.success_50, 0.0);
  EXPECT_EQ(e.auc, 0.0);
  EXPECT_EQ(e.recovery_events, 0);
}

TEST(Evaluation, ImmediateRecoveryCountsZeroFrames) {
  auto s = ScoreSequence("r", {NotTracking(0), Tracking(1, kHead)}, {Hidden(0), Visible(1, kHead)});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->recovery_frames, (std::vector<int>{0}));
  EXPECT_EQ(s->unrecovered, 0);
}

TEST(Evaluation, ARecoveryNeedsIouOfAtLeastOneHalf) {
  // Back at frame 1 with IoU 1/3, then IoU 0.5 at frame 2: recovered after 1 frame.
  auto s = ScoreSequence("r", {NotTracking(0), Tracking(1, Window{5, 0, 15, 10}), Tracking(2, Window{0, 0, 10, 5})},
                         {Hidden(0), Visible(1, kHead), Visible(2, kHead)});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->recovery_frames, (std::vector<int>{1}));
}

TEST(Evaluation, CountsReappearancesThatAreNeverRecovered) {
  // Reappears at 1 but the head leaves at 2 before recovery; reappears at 3 and the movie ends.
  auto s = ScoreSequence("u", {NotTracking(0), NotTracking(1), NotTracking(2), Tracking(3, Window{8, 8, 20, 20})},
                         {Hidden(0), Visible(1, kHead), Hidden(2), Visible(3, kHead)});
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->recovery_frames.empty());
  EXPECT_EQ(s->unrecovered, 2);
  EXPECT_EQ(Summarize({*s}).recovery_events, 2);
}

TEST(Evaluation, AHeadVisibleFromTheStartIsNotARecoveryEvent) {
  auto s = ScoreSequence("v", {NotTracking(0), Tracking(1, kHead)}, {Visible(0, kHead), Visible(1, kHead)});
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->recovery_frames.empty());
  EXPECT_EQ(s->unrecovered, 0);
}

TEST(Evaluation, RejectsResultsThatDoNotMatchTheLabels) {
  auto n = ScoreSequence("bad", {Tracking(0, kHead)}, {Visible(0, kHead), Visible(1, kHead)});
  EXPECT_EQ(n.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(n.status().message(), "bad"));
  auto f = ScoreSequence("bad", {Tracking(0, kHead), Tracking(2, kHead)}, {Visible(0, kHead), Visible(1, kHead)});
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Evaluation, RejectsResultWindowsThatAreNotClippedToThePicture) {
  // Within a 20x20 picture a tracker reports clipped windows; without a size, within 1e6 px.
  EXPECT_TRUE(ScoreSequence("ok", {Tracking(0, Window{0, 0, 20, 20})}, {Visible(0, kHead)}, 20, 20).ok());
  for (const Window& w : {Window{-1, 0, 10, 10}, Window{0, 0, 20.5, 10}, Window{0, 0, 10, 21}, Window{5, 5, 4, 8}}) {
    auto s = ScoreSequence("clip", {Tracking(0, w)}, {Visible(0, kHead)}, 20, 20);
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << w.x0 << "," << w.y0 << "," << w.x1;
    EXPECT_TRUE(absl::StrContains(s.status().message(), "clipped to the 20x20 picture")) << s.status();
  }
  auto far = ScoreSequence("far", {Tracking(0, Window{-1e300, 0, 10, 10})}, {Visible(0, kHead)});
  EXPECT_EQ(far.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(ScoreSequence("near", {Tracking(0, Window{-5, 0, 10, 10})}, {Visible(0, kHead)}).ok());
}

// Six frames of a 20x20 picture. Inside: 0 (IoU 1), 3 (IoU 0.5), 5 (x1 = 19.4: IoU 1). At the edge
// (within half a pixel of the border): 1 (x0 = 0: IoU 1), 2 (x1 = 20: lost), 4 (x1 = 19.6: IoU 1).
Movie EdgeMovie() {
  Movie m;
  const Window w0{2, 2, 8, 8}, w1{0, 5, 6, 12}, w2{12, 4, 20, 10}, w3{5, 5, 10, 10}, w4{3, 3, 19.6, 9},
      w5{3, 3, 19.4, 9};
  m.labels = {Visible(0, w0), Visible(1, w1), Visible(2, w2), Visible(3, w3), Visible(4, w4), Visible(5, w5)};
  m.results = {Tracking(0, w0), Tracking(1, w1), NotTracking(2),
               Tracking(3, Window{5, 5, 10, 7.5}), Tracking(4, w4), Tracking(5, w5)};
  return m;
}

TEST(Evaluation, SplitsTheVisibleFramesBetweenHeadsInsideThePictureAndHeadsAtItsEdge) {
  const Movie m = EdgeMovie();
  auto s = ScoreSequence("edge", m.results, m.labels, 20, 20);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->at_edge, (std::vector<uint8_t>{0, 1, 1, 0, 1, 0}));
  EXPECT_EQ(s->lost_at_edge, 1);
  const EvalSummary e = Summarize({*s});
  ASSERT_TRUE(e.has_edge_split);
  EXPECT_EQ(e.inside_frames, 3);
  EXPECT_EQ(e.edge_frames, 3);
  EXPECT_DOUBLE_EQ(e.success_50_inside, 1.0);
  EXPECT_DOUBLE_EQ(e.success_70_inside, 2.0 / 3);
  EXPECT_DOUBLE_EQ(e.lost_rate_inside, 0.0);
  EXPECT_DOUBLE_EQ(e.success_50_edge, 2.0 / 3);
  EXPECT_DOUBLE_EQ(e.success_70_edge, 2.0 / 3);
  EXPECT_DOUBLE_EQ(e.lost_rate_edge, 1.0 / 3);
  EXPECT_DOUBLE_EQ(e.success_70, 4.0 / 6);  // the pooled figure is unchanged by the split
  EXPECT_TRUE(absl::StrContains(SummaryToJson(e), "\"edge_frames\": 3, \"success_50_edge\": 0.6667"));
  EXPECT_TRUE(absl::StrContains(SummaryToText(e), "head at its edge        3 frames: IoU>=0.5 66.7 %"));
}

TEST(Evaluation, LeavesTheEdgeSplitOutWithoutEverySequencesPictureSize) {
  const Movie m = EdgeMovie();
  auto unsized = ScoreSequence("edge", m.results, m.labels);
  auto sized = ScoreSequence("edge", m.results, m.labels, 20, 20);
  ASSERT_TRUE(unsized.ok());
  ASSERT_TRUE(sized.ok());
  EXPECT_TRUE(unsized->at_edge.empty());
  for (const EvalSummary& e : {Summarize({*unsized}), Summarize({*sized, *unsized})}) {
    EXPECT_FALSE(e.has_edge_split);
    EXPECT_EQ(e.edge_frames, 0);
    EXPECT_FALSE(absl::StrContains(SummaryToJson(e), "edge_frames"));
    EXPECT_FALSE(absl::StrContains(SummaryToText(e), "at its edge"));
  }
  EXPECT_EQ(Summarize({*sized, *sized}).edge_frames, 6);
}

TEST(Evaluation, RejectsAPictureSizeWithOnlyOneSide) {
  const Movie m = EdgeMovie();
  for (auto [w, h] : {std::pair{20, 0}, std::pair{0, 20}, std::pair{-1, 20}}) {
    auto s = ScoreSequence("edge", m.results, m.labels, w, h);
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << w << "x" << h;
  }
}

TEST(Evaluation, SuccessCurveCountsIousAtOrAboveEachThreshold) {
  const std::vector<double> c = SuccessCurve({0.25, 0.5, 1.0}, 5);  // thresholds 0, .25, .5, .75, 1
  ASSERT_EQ(c.size(), 5u);
  EXPECT_DOUBLE_EQ(c[0], 1.0);
  EXPECT_DOUBLE_EQ(c[1], 1.0);
  EXPECT_DOUBLE_EQ(c[2], 2.0 / 3);
  EXPECT_DOUBLE_EQ(c[3], 1.0 / 3);
  EXPECT_DOUBLE_EQ(c[4], 1.0 / 3);
  const std::vector<double> d = SuccessCurve({0.0, 0.7});
  ASSERT_EQ(d.size(), 101u);
  EXPECT_DOUBLE_EQ(d[0], 1.0);
  EXPECT_DOUBLE_EQ(d[1], 0.5);
  EXPECT_DOUBLE_EQ(d[70], 0.5);
  EXPECT_DOUBLE_EQ(d[71], 0.0);
  EXPECT_EQ(SuccessCurve({}, 3), (std::vector<double>{0, 0, 0}));
}

TEST(Evaluation, IouOfHandWindows) {
  EXPECT_DOUBLE_EQ(IoU(kHead, kHead), 1.0);
  EXPECT_DOUBLE_EQ(IoU(kHead, Window{5, 5, 15, 15}), 25.0 / 175.0);
  EXPECT_DOUBLE_EQ(IoU(kHead, Window{10, 0, 20, 10}), 0.0);  // touching edges
  EXPECT_DOUBLE_EQ(IoU(kHead, Window{}), 0.0);
}

}  // namespace
}  // namespace headtrack
