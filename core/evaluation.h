// Scoring tracking results against labels (algorithm.md section 8): success at IoU thresholds,
// the success curve and its area, centre and 3D errors, false windows and recovery.
// Thread safety: pure functions on values; safe from any thread.
// Errors: InvalidArgument when results and labels disagree in length or frame numbers.
#ifndef HEADTRACK_CORE_EVALUATION_H_
#define HEADTRACK_CORE_EVALUATION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

// Per-frame scores of one sequence. Frames with a visible head count for success; a frame that
// is not `tracking` scores IoU 0 there.
struct SequenceScores {
  std::string name;
  int frames = 0;
  int visible_frames = 0;
  int no_head_frames = 0;
  std::vector<double> iou;                 // one per visible frame
  // With the picture's size: one per visible frame, 1 when the label window lies within half a
  // pixel of the picture's border (the edge cuts the head, or is about to). Empty without it.
  std::vector<uint8_t> at_edge;
  int lost_at_edge = 0;                    // of lost_visible, those with at_edge
  std::vector<double> center_error_px;     // visible and tracking frames
  std::vector<double> error_3d_mm;         // visible, tracking, with a labelled 3D centre
  int false_windows = 0;                   // no-head frames that got a window
  int lost_visible = 0;                    // visible frames reported lost or no_person
  std::vector<int> recovery_frames;        // per reappearance of the head
  int unrecovered = 0;                     // reappearances never recovered while visible
};

// The summary of one or more sequences, pooled over frames.
struct EvalSummary {
  int sequences = 0, frames = 0, visible_frames = 0, no_head_frames = 0;
  double success_50 = 0, success_60 = 0, success_70 = 0;  // fractions of visible frames
  double auc = 0;                                         // mean success over IoU thresholds 0..1
  double center_error_px_median = 0, center_error_px_mean = 0;
  double error_3d_mm_median = 0, error_3d_mm_mean = 0;
  int error_3d_frames = 0;
  double false_window_rate = 0;  // of no-head frames
  double lost_rate = 0;          // of visible frames
  double recovery_frames_median = 0;
  int recovery_events = 0, unrecovered = 0;
  // The visible frames split by where the head lies: wholly inside the picture, or at its edge
  // (SequenceScores::at_edge). Only when every sequence was scored with its picture's size.
  bool has_edge_split = false;
  int inside_frames = 0, edge_frames = 0;
  double success_50_inside = 0, success_70_inside = 0, lost_rate_inside = 0;
  double success_50_edge = 0, success_70_edge = 0, lost_rate_edge = 0;
};

// A frame is "recovered" when it is tracking with IoU >= this.
inline constexpr double kRecoveryIoU = 0.5;

// `width` and `height`: the picture's size in the labels' pixels, for SequenceScores::at_edge;
// 0 leaves it empty. InvalidArgument when only one of them is positive, and when a tracking
// result's window is not clipped to the picture (within 1e6 px without a size).
absl::StatusOr<SequenceScores> ScoreSequence(const std::string& name, const std::vector<TrackResult>& results,
                                             const std::vector<FrameLabel>& labels, int width = 0, int height = 0);

EvalSummary Summarize(const std::vector<SequenceScores>& scores);

// Fraction of `iou` at or above each of `points` thresholds evenly spaced over [0, 1].
std::vector<double> SuccessCurve(const std::vector<double>& iou, int points = 101);

// {"sequences":..., "success_70":..., ...} on one line.
std::string SummaryToJson(const EvalSummary& s);
// A readable multi-line report.
std::string SummaryToText(const EvalSummary& s);

// An SVG plot in the style of the paper's Figures 10 and 11: one success curve per sequence.
std::string SuccessCurvesSvg(const std::vector<SequenceScores>& scores, const std::string& title);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_EVALUATION_H_
