#include "core/window_refinement.h"

#include <gtest/gtest.h>

namespace headtrack {
namespace {

// A 32x32 working image with a synthetic head at 1.0 m: columns 10..19 (10 pixels wide) on rows
// 6..17, over a body (rows 18..31, columns 4..27) at 1.05 m.
DepthImage HeadAndBody() {
  DepthImage f = DepthImage::Zero(32, 32);
  f.block(6, 10, 12, 10).setConstant(1.0f);
  f.block(18, 4, 14, 24).setConstant(1.05f);
  return f;
}

void ExpectWindow(const Window& w, double x0, double y0, double x1, double y1) {
  EXPECT_DOUBLE_EQ(w.x0, x0);
  EXPECT_DOUBLE_EQ(w.y0, y0);
  EXPECT_DOUBLE_EQ(w.x1, x1);
  EXPECT_DOUBLE_EQ(w.y1, y1);
}

TEST(WindowRefinement, WidensANarrowWindowToTheSidesOfASyntheticHead) {
  // Window 11.5..18.5 (7 wide) over the head: the run on every row is columns 10..19, so the
  // sides move to 10 and 20 (both within 0.35 * 7 = 2.45 of the window); top and bottom stay.
  const Window w = RefineWindow(HeadAndBody(), Window{11.5, 6.2, 18.5, 18.0}, WindowRefinementOptions{});
  ExpectWindow(w, 10.0, 6.2, 20.0, 18.0);
}

TEST(WindowRefinement, NeverNarrowsAWindowWiderThanTheHead) {
  const Window in{9.0, 6.0, 21.0, 18.0};
  const Window w = RefineWindow(HeadAndBody(), in, WindowRefinementOptions{});
  ExpectWindow(w, 9.0, 6.0, 21.0, 18.0);
}

TEST(WindowRefinement, LeavesASideWhoseSilhouetteIsFartherThanTheAllowedGrowth) {
  // Window 13..17 (4 wide): growth is limited to 0.35 * 4 = 1.4, so neither edge (3 away) moves.
  const Window w = RefineWindow(HeadAndBody(), Window{13.0, 6.0, 17.0, 18.0}, WindowRefinementOptions{});
  ExpectWindow(w, 13.0, 6.0, 17.0, 18.0);
}

TEST(WindowRefinement, IgnoresTheShouldersBelowAWindowPlacedTooLow) {
  // Window rows 12..28 reads rows 12..21 (0.6 of 16 = 9.6, rounded up): rows 18..21 are the body,
  // whose run (columns 4..27, 24 wide) is more than 1.7 window widths (1.7 * 8 = 13.6), so only the
  // head rows 12..17 count: sides 10 and 20.
  const Window w = RefineWindow(HeadAndBody(), Window{11.0, 12.0, 19.0, 28.0}, WindowRefinementOptions{});
  ExpectWindow(w, 10.0, 12.0, 20.0, 28.0);
}

TEST(WindowRefinement, StopsTheHeadsRunAtAHandInFrontOfIt) {
  // A hand 0.3 m in front of the head covers columns 7..10 on rows 6..17: column 10 is then no
  // head pixel (outside the 0.12 m band around the 1.0 m surface), so the left side moves only to
  // column 11; the right side to 20.
  DepthImage f = HeadAndBody();
  f.block(6, 7, 12, 4).setConstant(0.7f);
  const Window w = RefineWindow(f, Window{11.5, 6.0, 18.5, 18.0}, WindowRefinementOptions{});
  ExpectWindow(w, 11.0, 6.0, 20.0, 18.0);
}

TEST(WindowRefinement, OneNoisyPixelBesideTheHeadDoesNotMoveTheSide) {
  // One head-depth pixel at column 9 of row 8 makes that row's run 9..19; with outlier_rank 1 the
  // second-outermost row (10) decides. With outlier_rank 0 the noisy pixel wins.
  // (Window 11..19: growth up to 0.35 * 8 = 2.8, so column 9 would be within reach.)
  DepthImage f = HeadAndBody();
  f(8, 9) = 1.0f;
  const Window in{11.0, 6.0, 19.0, 18.0};
  EXPECT_DOUBLE_EQ(RefineWindow(f, in, WindowRefinementOptions{}).x0, 10.0);
  WindowRefinementOptions outermost;
  outermost.outlier_rank = 0;
  EXPECT_DOUBLE_EQ(RefineWindow(f, in, outermost).x0, 9.0);
}

TEST(WindowRefinement, AHeadCutByThePicturesBorderReachesTheBorder) {
  // The head touches the left border (columns 0..5): the left side moves out to the border, 0
  // (0.5 away, within 0.35 * 4.5), and the right side to 6. The edge margin never passes the
  // border.
  DepthImage f = DepthImage::Zero(32, 32);
  f.block(6, 0, 12, 6).setConstant(1.0f);
  const Window in{0.5, 6.0, 5.0, 18.0};
  ExpectWindow(RefineWindow(f, in, WindowRefinementOptions{}), 0.0, 6.0, 6.0, 18.0);
  WindowRefinementOptions margin;
  margin.edge_margin_px = 0.5;
  ExpectWindow(RefineWindow(f, in, margin), 0.0, 6.0, 6.5, 18.0);
  // The same at the right border (columns 26..31).
  DepthImage g = DepthImage::Zero(32, 32);
  g.block(6, 26, 12, 6).setConstant(1.0f);
  ExpectWindow(RefineWindow(g, Window{27.0, 6.0, 31.5, 18.0}, WindowRefinementOptions{}), 26.0, 6.0, 32.0, 18.0);
}

TEST(WindowRefinement, WithoutReachPictureBorderARunReachingTheBorderMovesNoSide) {
  // As above, but runs that reach the border are ignored: only the right side moves, to 6.
  DepthImage f = DepthImage::Zero(32, 32);
  f.block(6, 0, 12, 6).setConstant(1.0f);
  WindowRefinementOptions o;
  o.reach_picture_border = false;
  ExpectWindow(RefineWindow(f, Window{0.5, 6.0, 5.0, 18.0}, o), 0.5, 6.0, 6.0, 18.0);
}

TEST(WindowRefinement, TheEdgeMarginMovesBothSidesOutward) {
  WindowRefinementOptions o;
  o.edge_margin_px = 0.5;
  const Window w = RefineWindow(HeadAndBody(), Window{11.5, 6.0, 18.5, 18.0}, o);
  ExpectWindow(w, 9.5, 6.0, 20.5, 18.0);
}

TEST(WindowRefinement, DisabledOrWithoutForegroundReturnsTheWindowUnchanged) {
  const Window in{11.5, 6.0, 18.5, 18.0};
  WindowRefinementOptions off;
  off.enabled = false;
  ExpectWindow(RefineWindow(HeadAndBody(), in, off), 11.5, 6.0, 18.5, 18.0);
  ExpectWindow(RefineWindow(DepthImage::Zero(32, 32), in, WindowRefinementOptions{}), 11.5, 6.0, 18.5, 18.0);
}

TEST(SilhouetteRows, CountsTheHeadWideRowsOfAHeadOnABody) {
  // Window 10..20 x 6..18: its upper 0.6 are rows 6..13 (ceil(6 + 7.2) = 14), each with the
  // head's run of 10 columns, at most 1.7 * 10 wide.
  const SilhouetteRows rows = CountSilhouetteRows(HeadAndBody(), Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(rows.head_wide, 8);
  EXPECT_EQ(rows.wider, 0);
}

TEST(SilhouetteRows, CountsTheRowsOfABoardWiderThanTheWindowAsWider) {
  // A board at 1.0 m across columns 2..29 (28 wide) on rows 6..31, hiding the head: with the same
  // window every upper row's run is 28 > 17 columns.
  DepthImage board = DepthImage::Zero(32, 32);
  board.block(6, 2, 26, 28).setConstant(1.0f);
  const SilhouetteRows rows = CountSilhouetteRows(board, Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(rows.head_wide, 0);
  EXPECT_EQ(rows.wider, 8);
}

TEST(SilhouetteRows, CountTheRowsWhoseRunReachesThePicturesSideEdge) {
  // The head of HeadAndBody is whole: no run reaches an edge.
  EXPECT_EQ(CountSilhouetteRows(HeadAndBody(), Window{10, 6, 20, 18}, WindowRefinementOptions{}).at_side_edge, 0);
  // The same head moved to the left edge (columns 0..9): the 8 upper rows reach it.
  DepthImage left = DepthImage::Zero(32, 32);
  left.block(6, 0, 12, 10).setConstant(1.0f);
  const SilhouetteRows at_left = CountSilhouetteRows(left, Window{0, 6, 10, 18}, WindowRefinementOptions{});
  EXPECT_EQ(at_left.at_side_edge, 8);
  EXPECT_EQ(at_left.head_wide, 8);
  // And to the right edge (columns 22..31), with its upper 3 rows one column short of it.
  DepthImage right = DepthImage::Zero(32, 32);
  right.block(6, 22, 12, 10).setConstant(1.0f);
  right.block(6, 31, 3, 1).setZero();
  EXPECT_EQ(CountSilhouetteRows(right, Window{22, 6, 32, 18}, WindowRefinementOptions{}).at_side_edge, 5);
}

TEST(SilhouetteRows, MeasureWhatContinuesBelowTheWindowInItsCentreColumn) {
  // Column 15 holds foreground on rows 6..31: the head, then the body down to the bottom row.
  const SilhouetteRows person = CountSilhouetteRows(HeadAndBody(), Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(person.rows_below, 14);  // rows 18..31 below the window's last row, 17
  EXPECT_TRUE(person.reaches_bottom);
  // A window ending inside the head (last row 13) counts from there.
  const SilhouetteRows short_window = CountSilhouetteRows(HeadAndBody(), Window{10, 6, 20, 14}, WindowRefinementOptions{});
  EXPECT_EQ(short_window.rows_below, 18);

  // A body that ends at row 25: 8 rows below, not reaching the bottom.
  DepthImage seated = HeadAndBody();
  seated.block(26, 0, 6, 32).setZero();
  const SilhouetteRows behind_desk = CountSilhouetteRows(seated, Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(behind_desk.rows_below, 8);
  EXPECT_FALSE(behind_desk.reaches_bottom);

  // The head alone, floating: nothing below it.
  DepthImage head = HeadAndBody();
  head.block(18, 0, 14, 32).setZero();
  const SilhouetteRows floating = CountSilhouetteRows(head, Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(floating.rows_below, 0);
  EXPECT_FALSE(floating.reaches_bottom);
  // A window whose lower half misses the head's bottom rows still finds the head's last row.
  const SilhouetteRows low_window = CountSilhouetteRows(head, Window{10, 6, 20, 24}, WindowRefinementOptions{});
  EXPECT_EQ(low_window.rows_below, 0);
}

TEST(SilhouetteRows, MeasureWhatContinuesBelowAWindowAtThePicturesSideEdgeInAnyOfItsColumns) {
  // A head cut by the right edge (columns 26..31, rows 6..17) over a body that lies left of the
  // window's centre column 28: columns 18..26 on rows 18..31.
  DepthImage cut = DepthImage::Zero(32, 32);
  cut.block(6, 26, 12, 6).setConstant(1.0f);
  cut.block(18, 18, 14, 9).setConstant(1.05f);
  const SilhouetteRows at_edge = CountSilhouetteRows(cut, Window{26, 6, 32, 18}, WindowRefinementOptions{});
  EXPECT_EQ(at_edge.rows_below, 14);  // column 26: rows 18..31
  EXPECT_TRUE(at_edge.reaches_bottom);
  // The same layout two columns in from the edge: only the centre column counts, and nothing
  // continues below the head there.
  DepthImage inside = DepthImage::Zero(32, 32);
  inside.block(6, 24, 12, 6).setConstant(1.0f);
  inside.block(18, 16, 14, 9).setConstant(1.05f);
  const SilhouetteRows in_picture = CountSilhouetteRows(inside, Window{24, 6, 30, 18}, WindowRefinementOptions{});
  EXPECT_EQ(in_picture.rows_below, 0);
  EXPECT_FALSE(in_picture.reaches_bottom);
  // And at the left edge, mirrored.
  const DepthImage left = cut.rowwise().reverse();
  const SilhouetteRows at_left = CountSilhouetteRows(left, Window{0, 6, 6, 18}, WindowRefinementOptions{});
  EXPECT_EQ(at_left.rows_below, 14);
  EXPECT_TRUE(at_left.reaches_bottom);
}

TEST(SilhouetteRows, MeasureWhatContinuesAboveTheWindowAndTheForegroundUnderItsCentre) {
  // Nothing above the synthetic head: its top row is the window's.
  const SilhouetteRows head = CountSilhouetteRows(HeadAndBody(), Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(head.rows_above, 0);
  EXPECT_EQ(head.foreground_rows, 8);  // rows 6..13, all foreground under column 15
  EXPECT_TRUE(head.centre_in_picture);
  // A window two rows lower: rows 6 and 7 of the head lie above it.
  const SilhouetteRows lower = CountSilhouetteRows(HeadAndBody(), Window{10, 8, 20, 20}, WindowRefinementOptions{});
  EXPECT_EQ(lower.rows_above, 2);

  // A window over the background beside the body holds nothing: no foreground rows, but its
  // centre column is in the picture.
  const SilhouetteRows beside = CountSilhouetteRows(HeadAndBody(), Window{0, 2, 4, 12}, WindowRefinementOptions{});
  EXPECT_EQ(beside.foreground_rows, 0);
  EXPECT_TRUE(beside.centre_in_picture);
  const SilhouetteRows outside = CountSilhouetteRows(HeadAndBody(), Window{40, 6, 50, 18}, WindowRefinementOptions{});
  EXPECT_FALSE(outside.centre_in_picture);
}

TEST(SilhouetteRows, AreZeroWithoutForegroundOrForAWindowOutsideThePicture) {
  const SilhouetteRows none = CountSilhouetteRows(DepthImage::Zero(32, 32), Window{10, 6, 20, 18}, WindowRefinementOptions{});
  EXPECT_EQ(none.head_wide + none.wider, 0);
  const SilhouetteRows far = CountSilhouetteRows(HeadAndBody(), Window{1e7, 6, 2e7, 18}, WindowRefinementOptions{});
  EXPECT_EQ(far.head_wide + far.wider, 0);
  const SilhouetteRows beside = CountSilhouetteRows(HeadAndBody(), Window{40, 6, 50, 18}, WindowRefinementOptions{});
  EXPECT_EQ(beside.head_wide + beside.wider, 0);
}

TEST(ProposeHeadWindow, PutsAHeadWideWindowOnTheTopOfTheForeground) {
  // The head's top row is 6; rows 6..9 hold columns 10..19 at 1.0 m: mean column 15.0. With
  // fx = 20, 0.16 m is 3.2 pixels, and the window is 1.35 times as tall.
  const std::optional<Window> w = ProposeHeadWindow(HeadAndBody(), 20.0, 0.16);
  ASSERT_TRUE(w.has_value());
  ExpectWindow(*w, 13.4, 6.0, 16.6, 6.0 + 1.35 * 3.2);
}

TEST(ProposeHeadWindow, StartsOnTheFirstRowWithTwoForegroundPixels) {
  DepthImage f = HeadAndBody();
  f(2, 3) = 1.0f;  // a lone pixel is not the top
  f(3, 14) = f(3, 15) = 2.0f;  // two pixels are: rows 3..6 then hold them and the head's row 6
  const std::optional<Window> w = ProposeHeadWindow(f, 20.0, 0.16);
  ASSERT_TRUE(w.has_value());
  const double z = (2 * 2.0 + 10 * 1.0) / 12, width = 0.16 * 20.0 / z;  // mean column (14.5 + 15.5 + 150) / 12 = 15
  ExpectWindow(*w, 15.0 - width / 2, 3.0, 15.0 + width / 2, 3.0 + 1.35 * width);
}

TEST(ProposeHeadWindow, ProposesNothingWithoutForegroundOrWidth) {
  EXPECT_FALSE(ProposeHeadWindow(DepthImage::Zero(32, 32), 20.0, 0.16).has_value());
  DepthImage lone = DepthImage::Zero(32, 32);
  lone(5, 5) = 1.0f;
  EXPECT_FALSE(ProposeHeadWindow(lone, 20.0, 0.16).has_value());
  EXPECT_FALSE(ProposeHeadWindow(HeadAndBody(), 20.0, 0.0).has_value());
}

}  // namespace
}  // namespace headtrack
