// What stays put in a stream's picture: a per-pixel memory, at the working resolution, of depths
// that have not changed for many frames away from the tracked head. A tracker uses it to tell a
// head from the still clutter beside it: a window whose foreground is mostly depths that stood
// there unchanged while the head was tracked elsewhere is on furniture, not on a head. And with
// no track running, it takes that clutter out of the picture before segmenting (Subtract).
// Thread safety: a StaticScene is one stream's state; use one per Tracker, one thread at a time.
// Units: depths in metres (0 is no data); windows in working pixels.
#ifndef HEADTRACK_CORE_STATIC_SCENE_H_
#define HEADTRACK_CORE_STATIC_SCENE_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "core/types.h"

namespace headtrack {

struct StaticSceneOptions {
  // Off: nothing is learned and no window is ever static.
  bool enabled = true;
  // A pixel keeps its remembered depth while each new depth lies within this of it. It must
  // exceed the sensor's noise: on the paper experiment 0.03 left a tall object 2 m away less
  // than half static, and no frame changed; 0.04 caught part of it, 0.06 and 0.08 all of it.
  double match_m = 0.06;
  // A pixel counts as static once its depth has held for this many updates in a row (half a
  // second at 30 fps; 8 and 30 gave the same results on the paper experiment).
  int stable_frames = 15;
  // Columns within this many head-window widths of the tracked window, left or right, are not
  // learned: the person's shoulders and arms live there. (2 left seed 5's object 3.1 % of the
  // head-less frames; 1 and 1.5 none.)
  double exclude_widths = 1.5;
  // A window is static when at least this fraction of its foreground pixels are static (and it
  // has any foreground at all). (0.5 and 0.85 moved no mean by more than 0.1 points.)
  double max_static_fraction = 0.7;
  // While no track is running, the tracker subtracts the still clutter from the picture before
  // segmentation (StaticScene::Subtract), so that the segmentation cannot keep a large still
  // object beside the person and drop the person, as it did after a loss on seed 6's unseen
  // movie. While a track runs the picture is left whole. (Choice: on the paper experiment, seeds
  // 1 to 7, success at IoU >= 0.7 moved by 0.0 seen (79.7 %), +0.6 unseen (84.4 -> 85.0 %; seed 6
  // +2.4, seed 4 +1.7) and 0.0 on the head scan, and the unseen median recovery went from 0.9 to
  // 0.7 frames; on seeds 8 to 12, never used to choose any default, +0.1 seen, +1.1 unseen, +1.4
  // on the scan and recovery 3.7 -> 1.5 frames (seed 12: 13.5 -> 0.5), with no-head windows
  // 1.3 -> 1.6 % seen. Subtracting on every frame gained more on seeds 1 to 7 (+0.6 seen, +0.8
  // unseen, +1.5 scan) but cost seed 1's unseen subjects 3.3 points, and seeds 8 to 12 0.9
  // unseen: pieces of clutter that were not still enough were kept as person-like components.
  // Subtracting after segmentation, from the kept components only, lost 0.4 seen. Going on
  // subtracting for the first 10 frames of each track gained 0.2 to 0.5 points but gave seed 1's
  // seen movies 3.0 % no-head windows instead of 1.0 %.)
  bool subtract_while_acquiring = true;

  absl::Status Validate() const;
};

class StaticScene {
 public:
  explicit StaticScene(StaticSceneOptions options = {}) : options_(options) {}

  // Forgets everything, e.g. when the stream's scene may have changed.
  void Reset();

  // Learns from `image`, the whole working picture before segmentation, while the head is tracked
  // at `head`. Pixels in the columns within exclude_widths of it are left as they are. A pixel
  // whose depth moved starts over from the new depth; one with no data loses two updates.
  void Update(const DepthImage& image, const Window& head);

  // The fraction of the foreground pixels (depth > 0) of `foreground` inside `window` whose depth
  // matches a static one; 0 when the window holds no foreground or nothing was learned yet.
  double StaticFraction(const DepthImage& foreground, const Window& window) const;

  // Sets to 0 (no data) every pixel of `image` whose depth matches a static one, as
  // StaticFraction counts them; returns how many. Nothing when disabled, when nothing was learned
  // yet, or when `image` is not of the size learned.
  int Subtract(DepthImage* image) const;

  // StaticFraction(foreground, window) >= max_static_fraction, when enabled.
  bool IsStatic(const DepthImage& foreground, const Window& window) const;

  const StaticSceneOptions& options() const { return options_; }

 private:
  // Whether a depth (metres) at pixel i (row-major) matches its static memory: it has held for
  // stable_frames, and the depth lies within match_mm of it.
  bool MatchesStatic(size_t i, float depth_m, int match_mm) const;

  StaticSceneOptions options_;
  int cols_ = 0, rows_ = 0;
  std::vector<uint16_t> depth_mm_;  // remembered depth, millimetres
  std::vector<uint8_t> count_;      // updates it has held for, saturating at 255
  std::vector<uint16_t> static_in_column_;  // per column: pixels with count_ >= stable_frames
};

// One row of StaticScene::Update, exposed so that tests can compare its two paths: learns
// columns [c0, c1) of `in` (metres) into `depth_mm` and `count`, and keeps `static_in_column`
// (per column, the pixels whose count reaches `stable`) up to date. A pixel with a depth in
// (0, 65.5 m) either holds (count + 1, saturating at 255) when within `match_mm` of its memory, or
// starts over (count 1, the new depth); one without (0, negative, NaN or farther) loses two.
// Four pixels at a time in SSE4.1 lanes where the build has them and `lanes` is true, otherwise
// one by one; both give the same integers.
void LearnStaticRow(const float* in, uint16_t* depth_mm, uint8_t* count, uint16_t* static_in_column, int c0, int c1,
                    int match_mm, int stable, bool lanes = true);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_STATIC_SCENE_H_
