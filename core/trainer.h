// Training: labelled sequences -> an immutable Model, by knowledge-based clustering.
// Thread safety: TrainModel() is reentrant; it uses `threads` worker threads internally and its
// result does not depend on their scheduling (same inputs and seed give the same model).
// Errors: InvalidArgument for bad options or unlabelled/inconsistent sequences, Cancelled when
// `cancel` becomes true, FailedPrecondition when no frame has a visible head.
#ifndef HEADTRACK_CORE_TRAINER_H_
#define HEADTRACK_CORE_TRAINER_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/clustering.h"
#include "core/dataset.h"
#include "core/model.h"

namespace headtrack {

// The most worker threads a training run takes: more would only be a mistake (or a request meant
// to exhaust the machine's threads).
inline constexpr int kMaxTrainingThreads = 256;

struct TrainerOptions {
  // The model's working resolution. Every frame is reduced to it; the working camera covers the
  // first sequence's horizontal field of view with square pixels.
  int working_width = 64;
  int working_height = 64;
  SegmentationOptions segmentation;
  SignatureOptions signature;
  DistanceOptions distance;
  ClusteringOptions clustering;
  // Keep clustered frames without a visible head as "no head" representatives, so the tracker can
  // recognise an empty scene instead of inventing a window.
  bool learn_no_head = true;
  // With learn_no_head: also learn a "no head" copy of every negative_stride-th labelled frame
  // with a visible head (0: off), with the person taken out of the picture: the components that
  // cover the head window are removed and the rest is segmented again. Whatever furniture the
  // segmentation keeps in an empty room is then learned as "no head here" (mirrored too with
  // `mirror`). The movies' own head-less frames are few (about 5 %), and without these copies a
  // shelf kept in an empty room was given a head window. Paper preset, no-head frames of seen
  // subjects given a window, seeds 1/2/3: 37.4/16.9/18.3 % without, 24.2/5.6/18.3 % with stride 4.
  int negative_stride = 4;
  // Learn which connected components are the person's from the labels (see PersonClassifier);
  // off means "the largest component".
  bool learn_person_classifier = true;
  // Frames with less foreground than this fraction of the image are not learned from.
  double min_foreground_fraction = 0.02;
  // Also learn each frame mirrored left-right (labels mirrored too): doubles the poses seen.
  bool mirror = true;
  // Also learn copies of each frame whose head lies wholly inside the picture shifted by this many
  // working pixels left, right, up and down (0: off). Teaches heads partly out of the picture.
  int shift_augment_px = 0;
  // Also learn copies of each frame whose head lies wholly inside the picture scaled by each of
  // these factors about the head window's centre, depths unchanged: a person that much larger or
  // smaller at the same distance (mirrored too with `mirror`). Copies whose window would leave
  // the picture are skipped. Each factor in [0.5, 2], not 1.
  // (Choice: {0.88} against none on the paper experiment, seeds 1 to 7: success at IoU >= 0.7
  // on unseen subjects up 4 points on average (seed 1: 79.0 -> 80.2 %), on the real head scan,
  // smaller than every procedural head, up 12.5 (seed 1: 31.0 -> 50.6 %), on seen subjects down
  // 0.6 on average (seed 1: 83.3 -> 81.9 %); the unseen median 3D error on seed 1 33.6 -> 25.6 mm.
  // 0.92 gained less, 0.85 and 0.8 gave more no-head windows; with {0.9, 1.1} the scan was worse.
  // With the still scene, {0.88, 0.8} against {0.88}: the head scan 54.1 -> 64.1 % on average
  // (+1.4 to +19.5 points per seed), unseen 83.8 -> 84.4 %, seen 80.3 -> 79.7 % at IoU >= 0.7 but
  // 89.2 -> 90.3 % at 0.5; the median 3D error seen 23.9 -> 25.3 mm; 39 % more representatives
  // and training 100k frames 41 -> 51 s (BENCHMARKS.md). {0.8} alone: unseen 81.9 %; {0.84}:
  // 82.9 %, the scan 61.3 %; {0.88, 0.78}: 8.1 % of seed 1's no-head frames given a window;
  // {0.9, 0.8}: 5.8 % on average; {0.85, 0.75}: seen 78.8 %.)
  std::vector<double> scale_augment = {0.88, 0.8};
  // The stored patch that candidates correlate over is the head window grown by this fraction of
  // its width on the left and right and of its height at the top; the bottom stays at the chin.
  // The ring around the head shows what the head stands out from: a head is surrounded by
  // background or by the farther room, a round object on a shelf or a shelf's edge is not. And
  // correlating only inside the window favoured candidates whose windows hug the face, so windows
  // came out short. (Choice: 0.15 against 0 on the paper experiment, seeds 1 to 7: success at
  // IoU >= 0.7 unseen 79.5 -> 82.2 % on average, the head scan 49.4 -> 53.4 %, seen 79.5 -> 78.9 %
  // (seed 6 alone lost 6.2 points); no-head frames given a window 10.4 -> 4.6 %; the unseen median
  // 3D error 27.9 -> 24.5 mm. 0.1 gave 79.7 / 81.2 / 53.1 % and 7.2 % no-head windows; 0.2 gave
  // 78.5 / 81.6 / 53.0 % and 4.5 %. Growing the bottom as well was worse. A patch holds about
  // 1.3 x 1.15 = 1.5 times the pixels; the early abandon keeps the measured cost lower: see
  // BENCHMARKS.md, "The patch ring's cost".)
  double patch_margin_fraction = 0.15;
  // Surface-to-centre depth offset used when a label has no 3D centre: about half a head's depth.
  double default_head_dz_m = 0.09;
  // A labelled frame whose head centre lies farther than this behind the surface depth in its
  // window learns default_head_dz_m instead: a head's centre lies about half a head's length
  // behind its nearest surface, hair included, so the surface there is something in front of the
  // head, such as a hand or a chair back. Its offset would put the centre of an unhidden head that
  // matches the frame that much too far. (Choice: on the paper experiment, seeds 1 to 7, 239 of
  // seed 7's 1,422 head representatives had more, up to 0.29 m. Against no limit: median 3D error
  // seen 25.1 -> 23.9 mm, unseen 24.5 -> 21.5 mm, seed 7's unseen movies 34.7 -> 23.0 mm, no seed
  // above 26.4 mm, the head scan lower on every seed (seed 7: 51.4 -> 42.4 mm). A variant that
  // tested the scaled copies' offsets gave 23.8 / 21.5 mm at 0.12 and 24.4 / 22.4 mm at 0.18, and
  // clamping the offset at 0.15 instead of replacing it 25.5 / 24.6 mm. Windows do not depend on
  // it.)
  double max_head_dz_m = 0.15;
  // Worker threads for preprocessing and clustering, at most kMaxTrainingThreads; 0 means
  // hardware concurrency.
  int threads = 0;

  absl::Status Validate() const;
  // "key=value" lines, stored in the model for people reading it.
  std::string ToText() const;
};

// Called with (done, total, stage name) as training advances; may be called from worker threads.
using TrainProgressFn = std::function<void(int64_t done, int64_t total, const std::string& stage)>;

absl::StatusOr<std::shared_ptr<const Model>> TrainModel(const std::vector<const LabelledSequence*>& sequences,
                                                        const TrainerOptions& options,
                                                        const TrainProgressFn& progress = nullptr,
                                                        const std::atomic<bool>* cancel = nullptr);

// The working camera for a sequence camera: same horizontal field of view, square pixels, centred.
Intrinsics WorkingIntrinsics(int input_width, int input_height, const Intrinsics& input, int work_width,
                             int work_height);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_TRAINER_H_
