#include "tests/bench/bench_data.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <tuple>
#include <utility>

#include "core/reduce.h"
#include "core/sim/simulator.h"
#include "core/tracker.h"

namespace headtrack::bench {
namespace {

template <typename T>
T OrDie(absl::StatusOr<T> v, const char* what) {
  if (!v.ok()) {
    std::fprintf(stderr, "bench data: %s: %s\n", what, std::string(v.status().message()).c_str());
    std::abort();
  }
  return *std::move(v);
}

std::vector<LabelledSequence> Render(const std::vector<sim::SequenceSpec>& specs, int width, int height,
                                     int64_t max_frames) {
  std::vector<LabelledSequence> out;
  int64_t total = 0;
  for (sim::SequenceSpec spec : specs) {
    if (total >= max_frames) break;
    spec.width = width;
    spec.height = height;
    spec.num_frames = static_cast<int>(std::min<int64_t>(spec.num_frames, max_frames - total));
    out.push_back(OrDie(sim::Simulate(spec, 2), "simulate").seq);
    total += spec.num_frames;
  }
  return out;
}

}  // namespace

std::vector<LabelledSequence> SimulatedFrames(int64_t frames, int width, int height, uint64_t first_seed) {
  std::vector<LabelledSequence> out;
  int64_t total = 0;
  for (uint64_t seed = first_seed; total < frames; ++seed) {
    for (LabelledSequence& s : Render(OrDie(sim::PresetSpecs("paper", seed), "preset"), width, height, frames - total)) {
      total += static_cast<int64_t>(s.frames.size());
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<LabelledSequence> TiledFrames(const std::vector<LabelledSequence>& base, int64_t frames) {
  std::vector<LabelledSequence> out;
  int64_t total = 0;
  for (int copy = 0; total < frames; ++copy) {
    for (const LabelledSequence& s : base) {
      if (total >= frames) break;
      const int shift = copy % 5 - 2;
      const float offset_m = 0.01f * static_cast<float>(copy % 7 - 3);
      LabelledSequence t;
      t.name = s.name + "_copy" + std::to_string(copy);
      t.info = s.info;
      const size_t n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(s.frames.size()), frames - total));
      for (size_t f = 0; f < n; ++f) {
        const DepthImage& src = s.frames[f];
        DepthImage img = DepthImage::Zero(src.rows(), src.cols());
        for (Eigen::Index r = 0; r < src.rows(); ++r) {
          for (Eigen::Index c = 0; c < src.cols(); ++c) {
            const Eigen::Index from = c - shift;
            if (from < 0 || from >= src.cols()) continue;
            const float d = src(r, from);
            img(r, c) = d > 0 ? d + offset_m : d;
          }
        }
        t.frames.push_back(std::move(img));
        FrameLabel label = s.labels[f];
        if (label.visible) {
          label.window = Window{label.window.x0 + shift, label.window.y0, label.window.x1 + shift, label.window.y1}
                             .ClippedTo(src.cols(), src.rows());
          label.visible = !label.window.empty();
        }
        if (label.head) label.head->z_m += offset_m;
        t.labels.push_back(label);
      }
      total += static_cast<int64_t>(n);
      out.push_back(std::move(t));
    }
  }
  return out;
}

const std::vector<LabelledSequence>& PaperSequences() {
  static const auto* seqs = new std::vector<LabelledSequence>(
      Render(OrDie(sim::PresetSpecs("paper", 1), "preset"), 64, 64, int64_t{1} << 40));
  return *seqs;
}

TrainerOptions BenchTrainerOptions(int threads) {
  TrainerOptions o;
  o.threads = threads;
  return o;
}

std::shared_ptr<const Model> PaperModel() {
  static const auto* model = new std::shared_ptr<const Model>([] {
    std::vector<const LabelledSequence*> use;
    for (const LabelledSequence& s : PaperSequences()) use.push_back(&s);
    return OrDie(TrainModel(use, BenchTrainerOptions(2)), "train");
  }());
  return *model;
}

std::shared_ptr<const Model> GrowModel(const Model& base, int count, uint64_t seed) {
  const std::vector<Representative>& src = base.representatives();
  std::vector<Representative> reps;
  reps.reserve(count);
  const int kept = std::min<int>(count, static_cast<int>(src.size()));
  reps.assign(src.begin(), src.begin() + kept);
  // A prefix needs a head representative to make a valid model.
  if (std::none_of(reps.begin(), reps.end(), [](const Representative& r) { return !r.negative; })) {
    auto head = std::find_if(src.begin(), src.end(), [](const Representative& r) { return !r.negative; });
    reps.back() = *head;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> cm(-3.f, 3.f);
  std::uniform_real_distribution<double> px(-2.0, 2.0);
  std::uniform_int_distribution<int> flips(1, 6);
  const int length = std::max(base.config().working_width, base.config().working_height);
  while (static_cast<int>(reps.size()) < count) {
    Representative r = src[rng() % src.size()];
    Signature& s = r.signature;
    s.mean_cm = std::max(1.f, s.mean_cm + cm(rng));
    s.stddev_cm = std::max(0.f, s.stddev_cm + cm(rng));
    const double dx = px(rng), dy = px(rng);
    s.window = Window{s.window.x0 + dx, s.window.y0 + dy, s.window.x1 + dx, s.window.y1 + dy};
    for (int f = flips(rng); f > 0; --f) {
      SignBits& b = (rng() & 1) ? s.row_bits : s.col_bits;
      const int k = static_cast<int>(rng() % (length > 0 ? length : 1));
      const uint64_t bit = uint64_t{1} << (k % 64);
      // Cycle the sign of profile entry k: + -> - -> 0 -> +.
      const bool pos = b.pos[k / 64] & bit, neg = b.neg[k / 64] & bit;
      b.pos[k / 64] &= ~bit;
      b.neg[k / 64] &= ~bit;
      if (pos) b.neg[k / 64] |= bit;
      if (!pos && !neg) b.pos[k / 64] |= bit;
    }
    reps.push_back(std::move(r));
  }
  TrainingSummary summary = base.summary();
  summary.representatives = count;
  return OrDie(Model::Create(base.config(), summary, std::move(reps)), "grow model");
}

const std::vector<LabelledSequence>& HeldOutSequences(int width, int height, int64_t max_frames) {
  static std::mutex mu;
  static auto* cache = new std::map<std::tuple<int, int, int64_t>, std::vector<LabelledSequence>>();
  std::lock_guard<std::mutex> lock(mu);
  const auto key = std::make_tuple(width, height, max_frames);
  auto it = cache->find(key);
  if (it == cache->end()) {
    it = cache->emplace(key, Render(OrDie(sim::PresetSpecs("paper-test", 1), "preset"), width, height, max_frames))
             .first;
  }
  return it->second;
}

std::vector<HeldOutFrame> HeldOutFrames(const Model& model, int max_count) {
  std::vector<HeldOutFrame> out;
  // A tracker gives the segmented working image exactly as tracking sees it.
  auto unowned = std::shared_ptr<const Model>(std::shared_ptr<const Model>{}, &model);
  Tracker tracker(unowned);
  for (const LabelledSequence& s : HeldOutSequences(model.config().working_width, model.config().working_height)) {
    for (size_t f = 0; f < s.frames.size() && static_cast<int>(out.size()) < max_count; ++f) {
      TrackDetail detail;
      if (!tracker.Track(s.frames[f], s.info.intrinsics, 0, &detail).ok()) continue;
      if (detail.foreground_pixels < 0.02 * tracker.last_foreground().size()) continue;
      HeldOutFrame h;
      h.foreground = tracker.last_foreground();
      const Window w = s.labels.empty() || !s.labels[f].visible ? Window{} : s.labels[f].window;
      ComputeSignature(h.foreground, w, model.config().signature, &h.signature);
      out.push_back(std::move(h));
    }
  }
  return out;
}

std::vector<Signature> HeldOutSignatures(const Model& model, int max_count) {
  std::vector<Signature> out;
  for (HeldOutFrame& h : HeldOutFrames(model, max_count)) out.push_back(std::move(h.signature));
  return out;
}

}  // namespace headtrack::bench
