// Stage 5b: widening the interpolated head window to the segmented head's silhouette.
// Thread safety: free functions; safe from any thread.
// Units: working pixels and metres.
//
// Why: a candidate's correlation reads only the pixels inside its own window, so a representative
// whose window is narrower than the test head (a frontal head against a turned one, whose profile
// is wider) correlates about as well as one of the right width, and the interpolated window comes
// out too narrow: on held-out simulated movies (seed 1) most frames at IoU 0.5 to 0.7 had the
// head's centre within a pixel but a window about 0.7 of the head's width. The sides of a head
// are depth discontinuities against the room behind, so the segmented foreground shows where they
// are. The window is only widened, never narrowed: narrowing it to the silhouette as well cost
// 2 to 5 points of success at IoU >= 0.7 seen and 6 to 11 unseen on seeds 1 to 3 (the segmented
// silhouette tends to be narrower than the labelled head). Its top and bottom are left alone:
// snapping the top to the silhouette's moved success by -0.3 to +1.2 points on seeds 1 to 3 and
// cost the head scan 0.8 to 2.1, and the chin is no silhouette edge (the neck continues below it).
//
// CountSilhouetteRows measures the same centre column for the tracker's checks of what a window
// found (TrackerOptions::require_head_silhouette and the acquire_* options).
#ifndef HEADTRACK_CORE_WINDOW_REFINEMENT_H_
#define HEADTRACK_CORE_WINDOW_REFINEMENT_H_

#include <optional>

#include "core/types.h"

namespace headtrack {

struct WindowRefinementOptions {
  // Off: the interpolated window is returned unchanged.
  bool enabled = true;
  // Head pixels: foreground within this distance of the window's surface depth (SurfaceDepth).
  // Wide enough for the ears and the sides of a turned head, which lie behind the face; a hand in
  // front of the face or a shelf farther back ends the head's run.
  double depth_band_m = 0.12;
  // The sides are read on the rows from the window's top down to this fraction of its height,
  // where a head is widest; lower rows reach the neck and, in a window placed too low, the
  // shoulders.
  double side_rows_fraction = 0.6;
  // A side may move outward by at most this fraction of the window's width; a silhouette edge
  // farther out (the head fused with a hand, an arm or furniture at its depth) leaves it in place.
  double grow_fraction = 0.35;
  // A row whose run of head pixels is wider than this many window widths (1 + 2 grow_fraction: a
  // run that both sides could reach) is not the head (the shoulders, a hand beside the head) and
  // moves neither side.
  double max_run_widths = 1.7;
  // Where the true edge lies beyond the last head pixel. The working image samples depth near
  // each pixel's centre, so that pixel is foreground when the head covers its centre and the
  // pixel's outer border is the unbiased estimate: 0.
  double edge_margin_px = 0.0;
  // Each side is the outermost but `outlier_rank` of the rows that see one, so that a single
  // noisy pixel beside the head does not move it (0: the outermost).
  int outlier_rank = 1;
  // A run that reaches the picture's left or right border is a head that the border cuts: the
  // visible head ends there, so that side may move out to the border (within grow_fraction), as a
  // label clipped to the picture does. Off: such runs move no side. (Choice: on the paper
  // experiment, seeds 1 to 7, success at IoU >= 0.7 went from 81.0 to 81.2 % seen and 86.6 to
  // 86.8 % unseen, and the seen no-head windows from 2.1 to 1.9 %; no seed lost.)
  bool reach_picture_border = true;
};

// Returns `w` with its left and right edges moved outward to the silhouette of the head under the
// window's centre. `foreground` is the segmented working image (0 = background). A side without a
// usable silhouette edge (no foreground under the centre column, a run that lies beyond the allowed
// movement, or one that reaches the picture's border without reach_picture_border) stays where it
// is; the top and bottom always do.
Window RefineWindow(const DepthImage& foreground, const Window& w, const WindowRefinementOptions& options);

// The rows RefineWindow reads (the window's top `side_rows_fraction`), by what the run of head
// pixels through the window's centre column looks like there: at most `max_run_widths` window
// widths wide (a head's), wider (shoulders, a hand beside the head, a board or a chair back in
// front of the head), or absent. All zero when the window is empty, far outside the picture or
// holds no foreground. Ignores `enabled`.
// Also what lies under the window (the neck and shoulders of a person): how many rows the
// foreground (at any depth) in the centre column continues below the window's bottom, counted from
// the run that holds the column's lowest foreground pixel between the window's top and bottom,
// and whether it reaches the picture's bottom row. When the window lies within half a pixel of the
// picture's left or right edge, the head is cut there and its neck need not lie under the window's
// centre: then every column of the window in the picture is measured so, and the most rows below
// (and reaching the bottom in any column) count. And above it: how many rows the foreground in
// the centre column continues above the window's top, counted from the first foreground pixel of
// the read rows. And how many of the read rows have foreground at any depth under the centre
// column; that count is filled in whenever the window is finite and its centre column lies in the
// picture (centre_in_picture), even when the window holds no foreground. And how many of the read
// rows have their run, of either width, reach the picture's left or right edge (at_side_edge).
struct SilhouetteRows {
  int head_wide = 0;
  int wider = 0;
  int at_side_edge = 0;
  int rows_below = 0;
  bool reaches_bottom = false;
  int rows_above = 0;
  int foreground_rows = 0;
  bool centre_in_picture = false;
};
SilhouetteRows CountSilhouetteRows(const DepthImage& foreground, const Window& w,
                                   const WindowRefinementOptions& options);

// Where a head probably is when nothing says so yet: on the top of the foreground. The top row is
// the first with at least two foreground pixels; the window's centre column and its depth are the
// mean column and mean depth of the foreground on that row and the three below it. It is
// `head_width_m` wide at that depth (through `fx_px`), kProposalAspect times as tall, and its top
// lies on that row. Nothing when `foreground` holds fewer than two pixels on every row, or the
// width is not positive.
inline constexpr double kProposalAspect = 1.35;  // the training heads' height over width: 1.20 to 1.51
std::optional<Window> ProposeHeadWindow(const DepthImage& foreground, double fx_px, double head_width_m);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_WINDOW_REFINEMENT_H_
