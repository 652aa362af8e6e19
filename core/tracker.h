// The per-stream tracker: recognition plus correlation-weighted interpolation (algorithm.md
// sections 3 to 7) against an immutable Model.
// Thread safety: a Tracker holds one stream's temporal state and scratch buffers, so use one per
// stream and one thread at a time. Many Trackers may share one Model from any threads.
// Errors: InvalidArgument for a frame or intrinsics that cannot be used (empty, wrong size).
#ifndef HEADTRACK_CORE_TRACKER_H_
#define HEADTRACK_CORE_TRACKER_H_

#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/correlation.h"
#include "core/match_index.h"
#include "core/model.h"
#include "core/reduce.h"
#include "core/segmentation.h"
#include "core/signature.h"
#include "core/smoothing.h"
#include "core/static_scene.h"
#include "core/types.h"
#include "core/window_refinement.h"

namespace headtrack {

enum class InterpolationMode {
  kFull,              // weights (D^K6 C^K7)^-1: the method
  kNearestOnly,       // ablation: the single nearest representative's window
  kWithoutCorrelation // ablation: weights D^-K6, no correlation term
};

struct TrackerOptions {
  // At most this many candidates (the n smallest D) enter correlation and interpolation.
  // (Choice: D ranks the representatives only roughly by how well they will correlate. With 128
  // candidates, those ranked beyond the 48th carried 45 % of the interpolation weight on average
  // (seeds 1, 3 and 5, seen movies). On the paper experiment, success at IoU >= 0.7 against 48,
  // seeds 1 to 7 seen / unseen / head scan: 80.0 / 85.7 / 64.3 % with 48, 81.1 / 86.7 / 67.1 %
  // with 96 and 81.4 / 86.7 / 68.7 % with 128; 256 gained nothing more. On seeds 8 to 12, never used
  // to choose: 79.5 / 75.7 / 52.0 % with 48, 81.1 / 77.7 / 58.6 % with 96 and 81.4 / 76.8 / 60.0 %
  // with 128. Seen no-head frames given a window: 1.7 -> 2.6 % (seed 7: 2.5 -> 6.2 %) on seeds 1 to
  // 7, 1.6 -> 1.2 % on seeds 8 to 12. Each candidate costs an alignment, so a frame costs about 1.4
  // times as much as with 48: see BENCHMARKS.md.)
  int max_candidates = 96;
  // Candidates with D above candidate_ratio * (best D) are dropped.
  double candidate_ratio = 4.0;
  // Exponents of the interpolation weights (D^K6 C^K7)^-1. The paper gives 1 to 5; a strong
  // correlation exponent over many candidates tracked best on held-out simulated movies (unseen
  // subjects, IoU >= 0.7: 78.8 % with 48 candidates and K7 = 8 against 72.6 % with 8 and K7 = 4).
  double k6 = 1.0;
  double k7 = 8.0;
  // A candidate whose alignment finds no shift of the coarse grid with C below this many times the
  // smallest C of the candidates before it is dropped (weight 0) without finishing its search.
  // The candidates come in order of D, so its weight would be at most ratio^-K7 times that
  // candidate's (2.5^-8 = 0.07 % with the defaults), unless the fine step found a C below the
  // bound that the coarse grid missed. Only in InterpolationMode::kFull; 0 turns it off, and every
  // candidate is then aligned to the end. (Choice: on the paper experiment, seeds 1 to 7, 2.5 moved
  // success at IoU >= 0.7 by -0.1 to +0.3 points per seed seen, 0.0 unseen and -0.3 to +0.5 on
  // the head scan, and cut the instructions of a frame by 14 %; 2 cut 18 % but cost 0.3 points
  // seen and 0.4 unseen on average; 3 cut 10 %.)
  double drop_correlation_ratio = 2.5;
  // Guards D and C away from zero in the weights.
  double weight_epsilon = 1e-3;
  InterpolationMode mode = InterpolationMode::kFull;
  // Each candidate's patch is slid by up to this many working pixels to where it correlates best,
  // and proposes its window at that place (0: the paper's fixed windows).
  int align_radius_px = 4;
  // Refine each alignment to a fraction of a pixel (parabola through the correlation minimum).
  bool subpixel = true;
  // Search shifts coarse-to-fine (AlignPatchCoarseToFine) instead of exhaustively.
  bool coarse_to_fine = true;
  // Rescale each candidate's window by (its surface depth / the test surface depth in the window),
  // so a representative seen nearer or farther proposes a window of the right size.
  bool depth_scaling = false;
  // A candidate whose trained window lies on the picture's top or bottom border (its head was cut
  // there) keeps that edge on the border after its alignment shift and depth scaling, instead of
  // moving it into the picture: the visible part of a head that the border cuts ends there, as its
  // label does. The left and right borders likewise, but only while a track runs. The 3D centre
  // is still taken from the window the candidates' own edges give, since their learned offsets
  // are relative to those. (Choice: on the paper experiment, seeds 1 to 7, with
  // refinement.reach_picture_border, success at IoU >= 0.7 went from 81.2 to 82.2 % seen and from
  // 86.8 to 87.2 % unseen; the frames whose head the border cuts from 31.6 to 41.2 % seen and
  // 32.8 to 37.2 % unseen. The top and bottom alone gave 81.7 and 87.0 %. The sides while starting
  // a track too gave 82.2 and 87.4 %, but seed 4's seen movies gave 19.7 % of their head-less
  // frames a window instead of 4.0 %: tracks started on clutter that the side border cuts.
  // Seeds 8 to 12: 81.1 -> 81.9 % seen, 77.7 -> 79.3 % unseen, no no-head rate moved.)
  bool keep_border_edges = true;
  // Fewer foreground pixels than this fraction of the working image: status no_person.
  double min_foreground_fraction = 0.02;
  // While tracking, that floor is lowered to this fraction of the previous window's area (0: it is
  // not lowered). A head alone (a chair back hides the torso, the torso is split off at the neck)
  // covers only 1.5 to 2 % of a 64x64 picture, and guided segmentation keeps just its component.
  // (On seeds 1 to 7, 0.5 against the plain floor: success at IoU >= 0.7 seen +0.0 to +1.9
  // points, mean 78.6 -> 79.5 %; unseen +0.0 to +0.3; the head scan +0.0 to +2.7; no-head windows
  // unchanged on every seed.)
  double min_tracked_foreground_window_fraction = 0.5;
  // When even the best candidate's C exceeds this, the head is reported lost.
  double lost_correlation = 0.5;
  // Starting a track (the first frame, or after a loss) needs the best C at or below this, which is
  // stricter than lost_correlation: hysteresis, so that clutter or a headless torso that
  // resembles a head only loosely is not picked up while a real head, once found, keeps its track.
  // (Choice: when this was the only rule for starting a track, 0.3 against 0.5, i.e. none, on the
  // paper experiment: no-head frames given a window 24.2 -> 14.1 % seen (seeds 2, 3: 7.0 -> 7.0,
  // 18.3 -> 16.7 %), at a cost of 0.1 to 0.7 points of success at IoU >= 0.7 and 0.5. With the
  // acquisition checks below, 0.4 against 0.3 on seeds 1 to 7: success at IoU >= 0.7 seen 79.5 ->
  // 80.1 %, unseen 83.0 -> 83.7 %, at IoU >= 0.5 seen 88.0 -> 88.9 %, unseen 87.1 -> 88.1 %, no
  // seed lower on any of them; no-head frames given a window 2.7 -> 2.9 % (one frame of seed 7);
  // 0.45 gave 3.3 %. With 96 candidates, the best C of clutter is lower too: 0.36 against 0.4
  // gave seed 7's seen no-head frames a window on 2.5 % instead of 6.2 % (a round plant at the
  // person's depth, C 0.36 to 0.39) and seed 11's on 5.0 instead of 6.2 %; means over seeds 1 to 7
  // at IoU >= 0.7 81.1 -> 81.0 % seen, 86.7 -> 86.6 % unseen, 67.1 -> 66.9 % on the head scan;
  // seeds 8 to 12 unchanged but for the scan, 58.6 -> 58.5 %. 0.38 left seed 7 at 5.0 % and seed
  // 11 at 6.2 %. Seed 11 is one of the seeds 8 to 12 kept out of choosing defaults, and was looked
  // at here.)
  double acquire_correlation = 0.36;
  // A "no head" representative nearer than no_head_margin times the best head representative's D
  // (both without the window term) reports the head lost. One nearer than no_head_doubt_margin
  // times it, but not that near, casts doubt: the frame must then pass what starting a track
  // passes (acquire_correlation and the acquisition checks below), even while tracking. A pose the
  // training movies lack puts every representative far, and there the nearest no-head one often
  // wins narrowly while the head candidates still correlate well. (Choice: on the paper
  // experiment, seeds 1 to 7, margins 0.8 and 1.0 against the plain vote at 1.0: success at
  // IoU >= 0.7 seen 78.9 -> 79.5 % (+0.0 to +1.1 points per seed), unseen 82.8 -> 83.0 %, at
  // IoU >= 0.5 seen 87.2 -> 88.0 %; no-head frames given a window 2.7 % before and after, on every
  // seed. A plain vote at 0.8 gained as much seen but gave 3.2 % of the no-head frames a window.)
  double no_head_margin = 0.8;
  double no_head_doubt_margin = 1.0;
  // Free the per-frame buffers (working image, summed-area table, component labels: about 90 KB
  // at 64x64) after every frame, so that a tracker between frames holds only its temporal state.
  // For servers with many open, mostly idle streams; costs a few allocations per frame, and
  // last_foreground() is then empty.
  bool release_buffers = false;
  // Use the previous window in D (the K3 term). Never on the first frame or after a loss; there
  // the term takes acquire_proposal_head_width_m's proposal instead. Off: no window term at all.
  bool use_previous_window = true;
  // While no track runs, the K3 term uses instead a window of this width (metres) on the top of
  // the segmented foreground (ProposeHeadWindow), so that the candidates come from
  // representatives whose heads were near there; 0 matches without a window term, as the paper
  // does. Only with use_previous_window. (Choice: 0.16 against 0 on the paper experiment, seeds 1
  // to 7: success at IoU >= 0.7 seen 79.7 -> 80.0 %, unseen 85.5 -> 85.7 %, head scan 64.1 ->
  // 64.3 %; no-head windows seen 1.6 -> 1.7 %. Seeds 8 to 12: seen 79.1 -> 79.5 %, unseen 75.5 ->
  // 75.7 %, scan 52.1 -> 52.0 %, unseen median recovery 1.5 -> 1.1 frames, no-head windows
  // unchanged. Widths 0.13 and 0.2 gave 79.9 / 85.7 % on seeds 1 to 7, 0.13 with 1.9 % no-head
  // windows.)
  double acquire_proposal_head_width_m = 0.16;
  // Let the previous window guide segmentation (see Segmenter::Segment) while tracking.
  bool guided_segmentation = true;
  // Widen the interpolated window's sides to the segmented head's silhouette (RefineWindow; on by
  // default, refinement.enabled = false keeps the interpolated window). Applied in every
  // interpolation mode, before the 3D centre, smoothing and the next frame's window term.
  WindowRefinementOptions refinement;
  // Report the head lost when the run of head pixels through the window's centre column is wider
  // than a head (refinement.max_run_widths window widths) on every one of the window's upper rows
  // that has one (CountSilhouetteRows): what the window found is the top of something wide, such
  // as a board or a chair back hiding the head, or shoulders whose head is out of the picture.
  // (Choice: on the paper experiment, no-head frames given a window went from 14.1 to 7.1 % seen
  // and 3.8 to 0 % unseen, seeds 2 and 3: 7.0 to 7.0 and 16.7 to 11.7 % seen; success at
  // IoU >= 0.7 and 0.5 moved by -0.2 to +0.2 points.)
  bool require_head_silhouette = true;
  // With require_head_silhouette, also report the head lost when nothing lies under the window's
  // centre column on its upper rows (a track that drifted onto the background beside an object),
  // and when the foreground under the centre column continues above the window's top for more
  // than `max_above_heights` window heights: a head has the room, a hand or the picture's top
  // above it, not a torso bent toward the camera with its head out of the picture. (Choice: on
  // the paper experiment, seeds 1 to 7, no-head frames of the seen movies given a window went from
  // 14.4 to 10.4 % on average, seed 6 from 33.3 to 8.3 %; success at IoU >= 0.7 moved by -0.9 to
  // +0.2 points, -0.1 on average seen and +0.1 unseen; 1.5 heights caught none of these frames.)
  double max_above_heights = 0.75;
  // Starting a track (not keeping one) also needs something under the window: foreground in the
  // window's centre column that continues at least this many window heights below its bottom (a
  // neck and shoulders), or to the picture's bottom. A round object on a shelf at head height has
  // nothing below it. 0 turns the check off. (Choice: on the paper experiment, seeds 1, 2 and 3,
  // no-head frames given a window went from 7.1, 7.0 and 11.7 % to 1.0, 7.0 and 0.0 % seen, success
  // at IoU >= 0.7 moved by -0.1 to 0.0 points seen and 0.0 to -0.5 unseen; 0.8 missed seed 3's
  // object, 1.5 lost people whose torso a desk hides, about 1.2 window heights of it visible.)
  // At the picture's side edge every column of the window is read (CountSilhouetteRows): on seed
  // 6's unseen seq06_s07, a head half out at the right edge, whose arm hid the body under the
  // window's centre column, went from lost on frames 12 to 28 to lost on 12 to 14 only; unseen
  // success at IoU >= 0.7 on seeds 1 to 7 85.0 -> 85.5 % (seed 6 82.1 -> 85.4, no other seed
  // moved), seen and no-head windows unchanged; on seeds 8 to 12 only seed 12's seen movies
  // moved, 79.3 -> 79.0 % at IoU >= 0.7 and 85.7 -> 86.2 % at 0.5.
  double acquire_body_below_heights = 1.0;
  // Starting a track also reports the head lost when more than this fraction of the window's
  // upper rows that have head pixels under its centre are wider than a head (a keeping track needs
  // only one head-wide row, require_head_silhouette); 1 turns it off. The top of a large round
  // object, a chair back or a plant is narrow on a row or two and wide below. (Choice: with the
  // trainer's scale augmentation, seed 3 of the paper experiment gave 41 % of the unseen
  // movies' head-less frames a window on such an object with 1, 0 % with 0.5; 0.3 changed nothing
  // more; on seeds 1 and 2, 0.5 left success unchanged.)
  double acquire_max_wider_fraction = 0.5;
  // Starting a track needs the best C at or below this (or acquire_correlation, when that is
  // lower) when the run of head pixels under the window's centre column reaches the picture's left
  // or right edge on any of the window's upper rows (SilhouetteRows::at_side_edge): a tall object
  // that the edge cuts, left in the picture by a person who walked out beside it, passes for a head
  // more easily than a whole one. A head coming back in at the edge still starts a track when it
  // matches closely. (Choice: on the paper experiment, seeds 1 to 7, against none: no-head frames
  // of the seen movies given a window 4.6 -> 2.7 % on average (seed 5: 22.4 -> 10.2 %); unseen
  // success at IoU >= 0.7 82.2 -> 82.8 % (seed 6, whose unseen track had stayed on a round
  // object: 73.5 -> 77.6 %) and the median recovery 1.5 -> 1.0 frames (seed 6: 4.0 -> 0.5);
  // seen success 78.9 % on average before and after (-0.3 to +0.5 points per seed). 0.25 moved
  // the no-head rate only to 4.3 %; 0.15 cost 0.3 points seen; refusing every such start cost
  // 0.9 points seen.)
  double acquire_edge_correlation = 0.2;
  // Candidates whose aligned window lies on still clutter are dropped (weight 0, and their C does
  // not count toward the best one): a window whose foreground is mostly depths that stood
  // unchanged for many frames while the head was tracked elsewhere (StaticScene). A tall object
  // beside the person looks like a head once the person has gone, and a track used to stay on it.
  // The memory learns from the whole working picture, before segmentation, only while a head is
  // tracked, and never in the columns around it; it holds 3 bytes per working pixel (12 KB at
  // 64x64) for as long as the tracker lives. While no track runs, the clutter it knows is also
  // taken out of the picture before segmentation (static_scene.subtract_while_acquiring).
  // static_scene.enabled = false turns both off.
  // (Choice: on the paper experiment, seeds 1 to 7, against none: no-head frames given a window
  // 2.9 -> 1.4 % seen (seed 5: 10.2 -> 0.0 %) and 7.6 -> 0.5 % unseen (seed 6: 50 -> 0 %);
  // success at IoU >= 0.7 seen 80.1 -> 80.3 %, unseen 83.7 -> 83.8 %, head scan 53.9 -> 54.1 %,
  // no seed lower on any of them. Dropping only the interpolated window instead of candidates
  // cost seed 6's unseen movies 1.5 points, whose person came back while the object still matched.)
  StaticSceneOptions static_scene;
  // One-euro smoothing of the window and 3D centre; reset on re-acquisition.
  bool smoothing = false;
  OneEuroOptions smoothing_options;

  absl::Status Validate() const;
};

// One candidate of a tracked frame, for rendering and inspection.
struct Candidate {
  int representative = -1;
  double distance = 0;     // D
  double correlation = 0;  // C
  double weight = 0;       // normalized interpolation weight
  Window window;           // input pixels
  // Dropped (weight 0). By TrackerOptions::drop_correlation_ratio: the window is the unshifted
  // one, and `correlation` is the bound that no shift of its coarse grid got below. On still
  // clutter (TrackerOptions::static_scene): `correlation` is its C, the window unshifted too.
  bool dropped = false;
};

struct StageTimes {
  double reduce_us = 0, segment_us = 0, match_us = 0, correlate_us = 0, total_us = 0;
};

struct TrackDetail {
  std::vector<Candidate> candidates;
  int foreground_pixels = 0;
  bool no_head_vote = false;
  // Smallest D (without the window term) to a head and to a no-head representative, and the
  // smallest C among the candidates (kNoCorrelation when none was correlated).
  double best_head_distance = 0, best_no_head_distance = 0, best_correlation = 0;
  StageTimes times;
};

class Tracker {
 public:
  Tracker(std::shared_ptr<const Model> model, TrackerOptions options = {});

  // Tracks one frame (metres) from a camera with `intrinsics`. `dt_s` is the time since the
  // previous frame (for smoothing; <= 0 means 1/30 s). `detail` may be null.
  absl::StatusOr<TrackResult> Track(const DepthImage& frame, const Intrinsics& intrinsics, double dt_s = 0,
                                    TrackDetail* detail = nullptr);

  // Forgets the previous window, as after a loss, and what it learned of the still scene.
  void Reset();
  // Seeds the previous window (input pixels), e.g. from a stateless request. A window with a
  // non-finite coordinate is ignored; coordinates beyond the picture by more than its size are
  // limited to that distance.
  void SetPreviousWindow(const Window& input_window, const Intrinsics& intrinsics, int width, int height);

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& model_ptr() const { return model_; }
  const TrackerOptions& options() const { return options_; }
  // The working-resolution foreground of the last frame (for rendering); empty with
  // options().release_buffers.
  const DepthImage& last_foreground() const { return work_; }

 private:
  absl::StatusOr<TrackResult> TrackFrame(const DepthImage& frame, const Intrinsics& intrinsics, double dt_s,
                                         TrackDetail* detail);
  absl::Status PrepareMapping(int width, int height, const Intrinsics& intrinsics);

  std::shared_ptr<const Model> model_;
  // The pruned exact search over model_'s representatives, shared by every Tracker of the model.
  std::shared_ptr<const MatchIndex> index_;
  TrackerOptions options_;
  Segmenter segmenter_;
  std::optional<CameraMapping> mapping_;
  DepthImage work_;
  CorrelationFrame frame_;
  Signature signature_;
  bool has_previous_ = false;
  Window previous_work_;
  bool was_tracking_ = false;
  OneEuroFilter<7> filter_;
  StaticScene static_scene_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_TRACKER_H_
