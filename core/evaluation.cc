#include "core/evaluation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

// The keys and the line of the edge split, empty without one.
std::string EdgeSplitJson(const EvalSummary& s) {
  if (!s.has_edge_split) return "";
  return absl::StrFormat(
      ", \"inside_frames\": %d, \"success_50_inside\": %.4f, \"success_70_inside\": %.4f, "
      "\"lost_rate_inside\": %.4f, \"edge_frames\": %d, \"success_50_edge\": %.4f, \"success_70_edge\": %.4f, "
      "\"lost_rate_edge\": %.4f",
      s.inside_frames, s.success_50_inside, s.success_70_inside, s.lost_rate_inside, s.edge_frames,
      s.success_50_edge, s.success_70_edge, s.lost_rate_edge);
}

std::string EdgeSplitText(const EvalSummary& s) {
  if (!s.has_edge_split) return "";
  return absl::StrFormat(
      "head inside the picture %d frames: IoU>=0.5 %.1f %%   IoU>=0.7 %.1f %%   lost %.1f %%\n"
      "head at its edge        %d frames: IoU>=0.5 %.1f %%   IoU>=0.7 %.1f %%   lost %.1f %%\n",
      s.inside_frames, 100 * s.success_50_inside, 100 * s.success_70_inside, 100 * s.lost_rate_inside,
      s.edge_frames, 100 * s.success_50_edge, 100 * s.success_70_edge, 100 * s.lost_rate_edge);
}

// A tracking result's window must be one a tracker can report: clipped to the picture (formats.md
// section 2; 0.01 px of slack for the CSV's four decimals), or within 1e6 px without a picture
// size. Scores of anything else would be silent garbage (a centre error of 1e300 px).
absl::Status CheckResultWindow(const std::string& name, const TrackResult& r, int width, int height) {
  constexpr double kSlackPx = 0.01, kFarPx = 1e6;
  const Window& w = r.window;
  const double lo = width > 0 ? -kSlackPx : -kFarPx;
  const double hi_x = width > 0 ? width + kSlackPx : kFarPx, hi_y = height > 0 ? height + kSlackPx : kFarPx;
  if (w.x0 <= w.x1 && w.y0 <= w.y1 && w.x0 >= lo && w.y0 >= lo && w.x1 <= hi_x && w.y1 <= hi_y) {
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s: frame %d: window (%g,%g)-(%g,%g) is not a window %s", name, r.frame, w.x0, w.y0, w.x1, w.y1,
      width > 0 ? absl::StrFormat("clipped to the %dx%d picture", width, height) : std::string("within 1e6 px")));
}

}  // namespace

absl::StatusOr<SequenceScores> ScoreSequence(const std::string& name, const std::vector<TrackResult>& results,
                                             const std::vector<FrameLabel>& labels, int width, int height) {
  if ((width > 0) != (height > 0) || width < 0 || height < 0) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": picture size ", width, "x", height,
                                                   " needs both sides positive, or both 0"));
  }
  if (results.size() != labels.size()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", results.size(), " results for ", labels.size(),
                                                   " labelled frames"));
  }
  SequenceScores s;
  s.name = name;
  s.frames = static_cast<int>(labels.size());
  int pending_event = -1;  // frames since the head reappeared, -1 when no event is open
  bool seen_invisible = false;
  for (size_t i = 0; i < labels.size(); ++i) {
    const FrameLabel& l = labels[i];
    const TrackResult& r = results[i];
    if (r.frame != l.frame) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": result row ", i, " is frame ", r.frame,
                                                     " but the label is frame ", l.frame));
    }
    const bool tracking = r.status == TrackStatus::kTracking;
    if (tracking) HT_RETURN_IF_ERROR(CheckResultWindow(name, r, width, height));
    if (!l.visible) {
      ++s.no_head_frames;
      s.false_windows += tracking;
      if (pending_event >= 0) ++s.unrecovered;  // the head left again before recovery
      pending_event = -1;
      seen_invisible = true;
      continue;
    }
    ++s.visible_frames;
    const double iou = tracking ? IoU(r.window, l.window) : 0.0;
    s.iou.push_back(iou);
    if (width > 0) {
      constexpr double kEdgePx = 0.5;
      const Window& w = l.window;
      const bool at_edge = w.x0 <= kEdgePx || w.y0 <= kEdgePx || w.x1 >= width - kEdgePx || w.y1 >= height - kEdgePx;
      s.at_edge.push_back(at_edge);
      s.lost_at_edge += at_edge && !tracking;
    }
    if (!tracking) ++s.lost_visible;
    if (tracking) {
      s.center_error_px.push_back(std::hypot(r.window.center_x() - l.window.center_x(),
                                             r.window.center_y() - l.window.center_y()));
      if (l.head && r.head) {
        s.error_3d_mm.push_back(1000.0 * std::sqrt(std::pow(r.head->x_m - l.head->x_m, 2) +
                                                   std::pow(r.head->y_m - l.head->y_m, 2) +
                                                   std::pow(r.head->z_m - l.head->z_m, 2)));
      }
    }
    if (seen_invisible && (i == 0 || !labels[i - 1].visible)) pending_event = 0;
    if (pending_event >= 0) {
      if (tracking && iou >= kRecoveryIoU) {
        s.recovery_frames.push_back(pending_event);
        pending_event = -1;
      } else {
        ++pending_event;
      }
    }
  }
  if (pending_event >= 0) ++s.unrecovered;
  return s;
}

std::vector<double> SuccessCurve(const std::vector<double>& iou, int points) {
  std::vector<double> curve(points, 0.0);
  if (iou.empty()) return curve;
  for (int p = 0; p < points; ++p) {
    const double t = points == 1 ? 0.0 : static_cast<double>(p) / (points - 1);
    int n = 0;
    for (double x : iou) n += x >= t - 1e-12;
    curve[p] = static_cast<double>(n) / iou.size();
  }
  return curve;
}

EvalSummary Summarize(const std::vector<SequenceScores>& scores) {
  EvalSummary out;
  std::vector<double> iou, center, e3d, recovery;
  int false_windows = 0, lost = 0, lost_at_edge = 0;
  // The edge split: IoU of the visible frames inside the picture and at its edge.
  std::vector<double> inside, edge;
  out.has_edge_split = !scores.empty();
  for (const SequenceScores& s : scores) {
    if (s.at_edge.size() != s.iou.size()) out.has_edge_split = false;
  }
  for (const SequenceScores& s : scores) {
    if (out.has_edge_split) {
      for (size_t i = 0; i < s.iou.size(); ++i) (s.at_edge[i] ? edge : inside).push_back(s.iou[i]);
      lost_at_edge += s.lost_at_edge;
    }
    ++out.sequences;
    out.frames += s.frames;
    out.visible_frames += s.visible_frames;
    out.no_head_frames += s.no_head_frames;
    iou.insert(iou.end(), s.iou.begin(), s.iou.end());
    center.insert(center.end(), s.center_error_px.begin(), s.center_error_px.end());
    e3d.insert(e3d.end(), s.error_3d_mm.begin(), s.error_3d_mm.end());
    for (int r : s.recovery_frames) recovery.push_back(r);
    false_windows += s.false_windows;
    lost += s.lost_visible;
    out.unrecovered += s.unrecovered;
  }
  auto frac = [](const std::vector<double>& v, double t) {
    if (v.empty()) return 0.0;
    int n = 0;
    for (double x : v) n += x >= t;
    return static_cast<double>(n) / v.size();
  };
  out.success_50 = frac(iou, 0.5);
  out.success_60 = frac(iou, 0.6);
  out.success_70 = frac(iou, 0.7);
  if (out.has_edge_split) {
    out.inside_frames = static_cast<int>(inside.size());
    out.edge_frames = static_cast<int>(edge.size());
    out.success_50_inside = frac(inside, 0.5);
    out.success_70_inside = frac(inside, 0.7);
    out.success_50_edge = frac(edge, 0.5);
    out.success_70_edge = frac(edge, 0.7);
    out.lost_rate_inside = inside.empty() ? 0.0 : static_cast<double>(lost - lost_at_edge) / inside.size();
    out.lost_rate_edge = edge.empty() ? 0.0 : static_cast<double>(lost_at_edge) / edge.size();
  }
  const std::vector<double> curve = SuccessCurve(iou);
  out.auc = Mean(curve);
  out.center_error_px_median = Median(center);
  out.center_error_px_mean = Mean(center);
  out.error_3d_mm_median = Median(e3d);
  out.error_3d_mm_mean = Mean(e3d);
  out.error_3d_frames = static_cast<int>(e3d.size());
  out.false_window_rate = out.no_head_frames ? static_cast<double>(false_windows) / out.no_head_frames : 0.0;
  out.lost_rate = out.visible_frames ? static_cast<double>(lost) / out.visible_frames : 0.0;
  out.recovery_frames_median = Median(recovery);
  out.recovery_events = static_cast<int>(recovery.size()) + out.unrecovered;
  return out;
}

std::string SummaryToJson(const EvalSummary& s) {
  return absl::StrFormat(
      "{\"sequences\": %d, \"frames\": %d, \"visible_frames\": %d, \"no_head_frames\": %d, "
      "\"success_50\": %.4f, \"success_60\": %.4f, \"success_70\": %.4f, \"auc\": %.4f, "
      "\"center_error_px_median\": %.3f, \"center_error_px_mean\": %.3f, \"error_3d_mm_median\": %.2f, "
      "\"error_3d_mm_mean\": %.2f, \"error_3d_frames\": %d, \"false_window_rate\": %.4f, \"lost_rate\": %.4f, "
      "\"recovery_frames_median\": %.1f, \"recovery_events\": %d, \"unrecovered\": %d%s}",
      s.sequences, s.frames, s.visible_frames, s.no_head_frames, s.success_50, s.success_60, s.success_70, s.auc,
      s.center_error_px_median, s.center_error_px_mean, s.error_3d_mm_median, s.error_3d_mm_mean,
      s.error_3d_frames, s.false_window_rate, s.lost_rate, s.recovery_frames_median, s.recovery_events,
      s.unrecovered, EdgeSplitJson(s));
}

std::string SummaryToText(const EvalSummary& s) {
  return absl::StrFormat(
      "sequences %d, frames %d (head visible %d, no head %d)\n"
      "success  IoU>=0.5 %.1f %%   IoU>=0.6 %.1f %%   IoU>=0.7 %.1f %%   AUC %.3f\n"
      "centre error  median %.2f px, mean %.2f px\n"
      "3D error      median %.1f mm, mean %.1f mm (%d frames)\n"
      "no-head frames given a window %.1f %%; visible frames lost %.1f %%\n"
      "recovery after reappearance: median %.1f frames over %d events (%d never recovered)\n%s",
      s.sequences, s.frames, s.visible_frames, s.no_head_frames, 100 * s.success_50, 100 * s.success_60,
      100 * s.success_70, s.auc, s.center_error_px_median, s.center_error_px_mean, s.error_3d_mm_median,
      s.error_3d_mm_mean, s.error_3d_frames, 100 * s.false_window_rate, 100 * s.lost_rate,
      s.recovery_frames_median, s.recovery_events, s.unrecovered, EdgeSplitText(s));
}

std::string SuccessCurvesSvg(const std::vector<SequenceScores>& scores, const std::string& title) {
  constexpr int kW = 520, kH = 400, kL = 60, kR = 150, kT = 40, kB = 50;
  const int pw = kW - kL - kR, ph = kH - kT - kB;
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                  "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<text x=\"%d\" y=\"22\" font-size=\"14\">%s</text>\n",
      kW, kH, kL, title);
  for (int i = 0; i <= 10; ++i) {
    const double x = kL + pw * i / 10.0, y = kT + ph * (1 - i / 10.0);
    absl::StrAppendFormat(&svg,
                          "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#eee\"/>\n"
                          "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#eee\"/>\n"
                          "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%.1f</text>\n"
                          "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%.1f</text>\n",
                          x, kT, x, kT + ph, kL, y, kL + pw, y, x, kT + ph + 16, i / 10.0, kL - 6, y + 4, i / 10.0);
  }
  absl::StrAppendFormat(&svg,
                        "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n"
                        "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">overlap (IoU) with the labelled window</text>\n"
                        "<text x=\"16\" y=\"%d\" transform=\"rotate(-90 16 %d)\" text-anchor=\"middle\">fraction of "
                        "frames with at least that overlap</text>\n",
                        kL, kT, pw, ph, kL + pw / 2, kH - 12, kT + ph / 2, kT + ph / 2);
  for (size_t s = 0; s < scores.size(); ++s) {
    const std::vector<double> curve = SuccessCurve(scores[s].iou);
    std::string pts;
    for (size_t p = 0; p < curve.size(); ++p) {
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", kL + pw * p / (curve.size() - 1.0), kT + ph * (1 - curve[p]));
    }
    const char* color = kColors[s % 10];
    absl::StrAppendFormat(&svg,
                          "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"%s\"/>\n"
                          "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"2\"/>\n"
                          "<text x=\"%d\" y=\"%d\">%s</text>\n",
                          color, pts, kL + pw + 10, kT + 10 + 18 * static_cast<int>(s), kL + pw + 30,
                          kT + 10 + 18 * static_cast<int>(s), color, kL + pw + 34, kT + 14 + 18 * static_cast<int>(s),
                          scores[s].name);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace headtrack
