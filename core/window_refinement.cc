#include "core/window_refinement.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/head_position.h"

namespace headtrack {
namespace {

// The `rank`-th smallest of v[0..n) (the largest when n <= rank); n > 0.
double RankedSmallest(double* v, int n, int rank) {
  const int k = std::min(rank, n - 1);
  std::nth_element(v, v + k, v + n);
  return v[k];
}

// The runs of head pixels through a window's centre column, on the rows both functions below read
// (the window's top `side_rows_fraction`). Head pixels: foreground within `depth_band_m` of the
// window's surface depth.
class CentreRuns {
 public:
  // False when there is nothing to read: the window is empty, far outside the picture or not
  // finite (checked before any coordinate is converted to int), its centre column lies outside the
  // picture, or it holds no foreground. in_picture() tells the last case from the others.
  bool Init(const DepthImage& f, const Window& w, const WindowRefinementOptions& o) {
    in_picture_ = false;
    if (w.empty()) return false;
    constexpr double kFar = 1e6;
    for (const double v : {w.x0, w.y0, w.x1, w.y1}) {
      if (!(std::abs(v) < kFar)) return false;
    }
    f_ = &f;
    cols_ = static_cast<int>(f.cols());
    cx_ = static_cast<int>(std::floor(w.center_x()));
    if (cx_ < 0 || cx_ >= cols_) return false;
    r0_ = std::max(0, static_cast<int>(std::floor(w.y0)));
    r1_ = std::min(static_cast<int>(f.rows()), static_cast<int>(std::ceil(w.y0 + o.side_rows_fraction * w.height())));
    in_picture_ = true;
    const std::optional<float> surface = SurfaceDepth(f, w);
    if (!surface) return false;
    near_ = *surface - static_cast<float>(o.depth_band_m);
    far_ = *surface + static_cast<float>(o.depth_band_m);
    return true;
  }
  // The window is finite and its centre column lies in the picture (first_row(), end_row() and
  // Foreground() may be used), whether or not it holds foreground.
  bool in_picture() const { return in_picture_; }
  // Foreground at any depth under the centre column on row r.
  bool Foreground(int r) const { return (*f_)(r, cx_) > 0.f; }
  // How many rows the foreground (at any depth) in the centre column continues above the window's
  // first row, counted from the first foreground pixel of the read rows; 0 when there is none.
  int RowsAboveWindow() const {
    int r = r0_;
    while (r < r1_ && !Foreground(r)) ++r;
    if (r >= r1_) return 0;
    int top = r;
    while (top > 0 && Foreground(top - 1)) --top;
    return std::max(0, r0_ - top);
  }
  int first_row() const { return r0_; }
  int end_row() const { return r1_; }
  int cols() const { return cols_; }
  // The foreground (at any depth) in column c below row y1, contiguous with the last foreground
  // pixel of the read rows or below them, down to row y1: how many rows it continues past y1, and
  // whether it reaches the picture's bottom. c lies in the picture.
  void BelowWindow(int c, double y1, int* rows_below, bool* reaches_bottom) const {
    const int rows = static_cast<int>(f_->rows());
    const int last = std::clamp(static_cast<int>(std::ceil(y1)) - 1, -1, rows - 1);
    auto foreground = [&](int r) { return (*f_)(r, c) > 0.f; };
    *rows_below = 0;
    *reaches_bottom = false;
    int r = last;
    while (r >= r0_ && !foreground(r)) --r;
    if (r < r0_ || r < 0) return;
    while (r + 1 < rows && foreground(r + 1)) ++r;
    *rows_below = std::max(0, r - last);
    *reaches_bottom = r + 1 == rows;
  }
  int centre_column() const { return cx_; }
  // The run [*a, *b] on row r; false when the centre column's pixel there is no head pixel.
  bool Run(int r, int* a, int* b) const {
    if (!Head(r, cx_)) return false;
    *a = *b = cx_;
    while (*a > 0 && Head(r, *a - 1)) --*a;
    while (*b + 1 < cols_ && Head(r, *b + 1)) ++*b;
    return true;
  }

 private:
  bool Head(int r, int c) const {
    const float d = (*f_)(r, c);
    return d > 0.f && d >= near_ && d <= far_;
  }
  const DepthImage* f_ = nullptr;
  int cols_ = 0, cx_ = 0, r0_ = 0, r1_ = 0;
  bool in_picture_ = false;
  float near_ = 0.f, far_ = 0.f;
};

}  // namespace

SilhouetteRows CountSilhouetteRows(const DepthImage& f, const Window& w, const WindowRefinementOptions& o) {
  SilhouetteRows out;
  CentreRuns runs;
  const bool has_foreground = runs.Init(f, w, o);
  if (runs.in_picture()) {
    out.centre_in_picture = true;
    for (int r = runs.first_row(); r < runs.end_row(); ++r) out.foreground_rows += runs.Foreground(r);
  }
  if (!has_foreground) return out;
  for (int r = runs.first_row(), a, b; r < runs.end_row(); ++r) {
    if (!runs.Run(r, &a, &b)) continue;
    ++(b + 1 - a > o.max_run_widths * w.width() ? out.wider : out.head_wide);
    out.at_side_edge += a == 0 || b + 1 == runs.cols();
  }
  runs.BelowWindow(runs.centre_column(), w.y1, &out.rows_below, &out.reaches_bottom);
  // A head that the picture's side edge cuts has its centre, and its neck, beyond the window's
  // centre column: every column of the window in the picture may show what is below.
  constexpr double kEdgePx = 0.5;
  if (w.x0 <= kEdgePx || w.x1 >= runs.cols() - kEdgePx) {
    const int c0 = std::max(0, static_cast<int>(std::floor(w.x0)));
    const int c1 = std::min(runs.cols(), static_cast<int>(std::ceil(w.x1)));
    for (int c = c0; c < c1; ++c) {
      int rows_below = 0;
      bool reaches_bottom = false;
      runs.BelowWindow(c, w.y1, &rows_below, &reaches_bottom);
      out.rows_below = std::max(out.rows_below, rows_below);
      out.reaches_bottom |= reaches_bottom;
    }
  }
  out.rows_above = runs.RowsAboveWindow();
  return out;
}

Window RefineWindow(const DepthImage& f, const Window& w, const WindowRefinementOptions& o) {
  if (!o.enabled) return w;
  CentreRuns runs;
  if (!runs.Init(f, w, o)) return w;
  const double width = w.width();
  const double left_lo = w.x0 - o.grow_fraction * width, right_hi = w.x1 + o.grow_fraction * width;
  constexpr int kMaxRows = 256;
  double lefts[kMaxRows], rights[kMaxRows];
  int nl = 0, nr = 0;
  for (int r = runs.first_row(), a, b; r < runs.end_row() && r - runs.first_row() < kMaxRows; ++r) {
    if (!runs.Run(r, &a, &b) || b + 1 - a > o.max_run_widths * width) continue;
    const double left = a - o.edge_margin_px, right = b + 1 + o.edge_margin_px;
    // A run reaching the picture's border ends there: the visible head does too, but the head's
    // own edge lies beyond it. The border itself is never overshot by the margin.
    const bool at_left = a == 0, at_right = b + 1 == runs.cols();
    const double l = at_left ? 0.0 : left, rt = at_right ? runs.cols() : right;
    if ((!at_left || o.reach_picture_border) && l >= left_lo && l < w.x0) lefts[nl++] = l;
    if ((!at_right || o.reach_picture_border) && rt <= right_hi && rt > w.x1) rights[nr++] = -rt;
  }
  Window out = w;
  if (nl > 0) out.x0 = RankedSmallest(lefts, nl, o.outlier_rank);
  if (nr > 0) out.x1 = -RankedSmallest(rights, nr, o.outlier_rank);
  return out;
}

std::optional<Window> ProposeHeadWindow(const DepthImage& f, double fx_px, double head_width_m) {
  if (!(head_width_m > 0 && fx_px > 0)) return std::nullopt;
  const int rows = static_cast<int>(f.rows()), cols = static_cast<int>(f.cols());
  int top = -1;
  for (int r = 0; r < rows && top < 0; ++r) {
    int n = 0;
    for (int c = 0; c < cols; ++c) n += f(r, c) > 0.f;
    if (n >= 2) top = r;
  }
  if (top < 0) return std::nullopt;
  constexpr int kRows = 4;
  double sum_c = 0, sum_z = 0;
  int n = 0;
  for (int r = top; r < std::min(rows, top + kRows); ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!(f(r, c) > 0.f)) continue;
      sum_c += c + 0.5;
      sum_z += f(r, c);
      ++n;
    }
  }
  const double cx = sum_c / n, z = sum_z / n;
  const double w = head_width_m * fx_px / z, h = kProposalAspect * w;
  return Window{cx - 0.5 * w, static_cast<double>(top), cx + 0.5 * w, top + h};
}

}  // namespace headtrack
