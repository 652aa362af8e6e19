// Realistic inputs for the benchmarks and the MatchIndex tests: simulated paper-preset movies, a
// model trained on them, models grown to an exact representative count, and test signatures.
// Thread safety: the cached accessors build their value once (thread-safe statics) and return
// const references; the other functions are pure. Errors abort: these are test fixtures.
#ifndef HEADTRACK_TESTS_BENCH_BENCH_DATA_H_
#define HEADTRACK_TESTS_BENCH_BENCH_DATA_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "core/dataset.h"
#include "core/model.h"
#include "core/signature.h"
#include "core/trainer.h"

namespace headtrack::bench {

// Simulated labelled movies at width x height with at least `frames` frames in all: the "paper"
// preset with seeds 1, 2, ... concatenated, the last movie cut so the total is exact.
std::vector<LabelledSequence> SimulatedFrames(int64_t frames, int width, int height, uint64_t first_seed = 1);

// `frames` training frames made from `base` by tiling it: copy c of a frame is shifted by
// (c mod 5) - 2 columns (window labels too) and offset by (c mod 7) - 3 cm in depth, so that the
// copies are distinct frames of the same kind. Simulating 100k frames would take far longer than
// the training being measured.
std::vector<LabelledSequence> TiledFrames(const std::vector<LabelledSequence>& base, int64_t frames);

// The paper preset (seed 1, 64x64, 2,287 frames), rendered once per process.
const std::vector<LabelledSequence>& PaperSequences();

// Trainer options used for every benchmark model (defaults, `threads` workers).
TrainerOptions BenchTrainerOptions(int threads);

// The model trained on PaperSequences() with default options, trained once per process.
std::shared_ptr<const Model> PaperModel();

// A model with exactly `count` representatives made from `base`: its representatives in order,
// then copies of them with perturbed signatures (mean and spread +-3 cm, window +-2 px, 1 to 6
// profile signs changed), so distances are distinct and realistic. count < base size keeps a
// prefix that still contains a head representative.
std::shared_ptr<const Model> GrowModel(const Model& base, int count, uint64_t seed);

// A held-out "paper-test" frame as the tracker sees it against a model: the segmented working
// image and its signature, with the labelled window as the previous window.
struct HeldOutFrame {
  DepthImage foreground;
  Signature signature;
};

// Up to `max_count` held-out frames with enough foreground to be matched, in movie order.
std::vector<HeldOutFrame> HeldOutFrames(const Model& model, int max_count);

// Just their signatures.
std::vector<Signature> HeldOutSignatures(const Model& model, int max_count);

// The held-out "paper-test" movies (seed 1) at width x height, at most `max_frames` frames in all,
// rendered once per argument set.
const std::vector<LabelledSequence>& HeldOutSequences(int width, int height, int64_t max_frames = int64_t{1} << 40);

}  // namespace headtrack::bench

#endif  // HEADTRACK_TESTS_BENCH_BENCH_DATA_H_
