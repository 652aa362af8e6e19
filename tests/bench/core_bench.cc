// Benchmarks of the core algorithm: each per-frame stage on its own, the whole Track, scaling
// with the number of representatives (linear scan and MatchIndex), input size, training time and
// memory. Run through scripts/bench.sh, which builds Release and takes medians of repetitions.
// Inputs are simulated (tests/bench/bench_data.h), so runs are repeatable.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/correlation.h"
#include "core/match_index.h"
#include "core/matcher.h"
#include "core/model.h"
#include "core/reduce.h"
#include "core/segmentation.h"
#include "core/signature.h"
#include "core/tracker.h"
#include "core/trainer.h"
#include "tests/bench/bench_data.h"

namespace headtrack::bench {
namespace {

// The trained paper model has fewer representatives than the paper's 1,443; every model of a
// given count is the trained one grown (or cut) to exactly that count by GrowModel.
constexpr int kPaperRepresentatives = 1443;
constexpr uint64_t kGrowSeed = 7;
// The tracker's default number of candidates (TrackerOptions::max_candidates).
const int kCandidates = TrackerOptions{}.max_candidates;

std::shared_ptr<const Model> ModelWith(int count) {
  static std::mutex mu;
  static auto* cache = new std::map<int, std::shared_ptr<const Model>>();
  std::lock_guard<std::mutex> lock(mu);
  auto& m = (*cache)[count];
  if (!m) m = GrowModel(*PaperModel(), count, kGrowSeed);
  return m;
}

std::shared_ptr<const MatchIndex> IndexFor(int count) {
  static std::mutex mu;
  static auto* cache = new std::map<int, std::shared_ptr<const MatchIndex>>();
  std::shared_ptr<const Model> model = ModelWith(count);
  std::lock_guard<std::mutex> lock(mu);
  auto& i = (*cache)[count];
  if (!i) i = *MatchIndex::Build(model);
  return i;
}

// Held-out frames against the paper model (segmentation does not depend on the count).
const std::vector<HeldOutFrame>& Frames() {
  static const auto* frames = new std::vector<HeldOutFrame>(HeldOutFrames(*ModelWith(kPaperRepresentatives), 512));
  return *frames;
}

void RepresentativeCounts(benchmark::internal::Benchmark* b) {
  for (int count : {500, 1443, 5000, 20000, 100000}) b->Arg(count);
  b->ArgName("reps");
}

// Stage 0: segmentation of a 64x64 held-out frame with the model's person classifier, guided by
// the labelled window as the tracker is while it tracks (each iteration first copies the frame,
// 16 KB, since segmentation works in place).
void BM_Segment(benchmark::State& state) {
  const auto model = ModelWith(kPaperRepresentatives);
  const ModelConfig& cfg = model->config();
  const auto& movies = HeldOutSequences(cfg.working_width, cfg.working_height);
  std::vector<const DepthImage*> frames;
  std::vector<Window> previous;
  for (const LabelledSequence& s : movies) {
    for (size_t f = 0; f < s.frames.size(); ++f) {
      frames.push_back(&s.frames[f]);
      previous.push_back(s.labels.empty() || !s.labels[f].visible ? Window{} : s.labels[f].window);
    }
  }
  Segmenter segmenter(cfg.segmentation, cfg.working_intrinsics.fx_px, cfg.working_intrinsics.fy_px);
  const PersonClassifier* classifier = cfg.person_classifier ? &*cfg.person_classifier : nullptr;
  DepthImage work;
  size_t i = 0;
  int64_t components = 0;
  for (auto _ : state) {
    const size_t k = i++ % frames.size();
    work = *frames[k];
    const SegmentationResult r =
        segmenter.Segment(&work, nullptr, classifier, previous[k].empty() ? nullptr : &previous[k]);
    components += static_cast<int64_t>(segmenter.components().size());
    benchmark::DoNotOptimize(r);
  }
  state.counters["components"] = benchmark::Counter(static_cast<double>(components), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Segment)->Unit(benchmark::kMicrosecond);

// Stage 1: the signature of a segmented 64x64 frame.
void BM_Signature(benchmark::State& state) {
  const auto& frames = Frames();
  const SignatureOptions options = ModelWith(kPaperRepresentatives)->config().signature;
  Signature sig;
  size_t i = 0;
  for (auto _ : state) {
    const HeldOutFrame& f = frames[i++ % frames.size()];
    ComputeSignature(f.foreground, f.signature.window, options, &sig);
    benchmark::DoNotOptimize(sig.row_bits);
  }
}
BENCHMARK(BM_Signature);

// Stage 3 by linear scan (MatchLinear, what the tracker calls today), with the window term.
void BM_LinearScan(benchmark::State& state) {
  const auto model = ModelWith(static_cast<int>(state.range(0)));
  const auto& frames = Frames();
  MatchResult r;
  size_t i = 0;
  for (auto _ : state) {
    const Signature& s = frames[i++ % frames.size()].signature;
    MatchLinear(*model, s, !s.window.empty(), kCandidates, &r);
    benchmark::DoNotOptimize(r.best.data());
  }
  // Seconds per representative scanned (shown in the console as e.g. "5n/s" meaning 5 ns).
  state.counters["per_rep"] = benchmark::Counter(static_cast<double>(state.iterations()) * state.range(0),
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LinearScan)->Apply(RepresentativeCounts)->Unit(benchmark::kMicrosecond);

// Stage 3 by MatchIndex: the same results (tests/core/match_index_test.cc), with the fraction of
// representatives it had to measure.
void BM_MatchIndex(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const auto index = IndexFor(count);
  const auto& frames = Frames();
  MatchResult r;
  MatchIndexStats stats;
  size_t i = 0;
  for (auto _ : state) {
    const Signature& s = frames[i++ % frames.size()].signature;
    index->Match(s, !s.window.empty(), kCandidates, &r, &stats);
    benchmark::DoNotOptimize(r.best.data());
  }
  state.counters["measured_fraction"] =
      static_cast<double>(stats.centres_measured + stats.members_measured) / (static_cast<double>(state.iterations()) * count);
}
BENCHMARK(BM_MatchIndex)->Apply(RepresentativeCounts)->Unit(benchmark::kMicrosecond);

// The same without the window term (the paper's first frame and recovery; the tracker then uses a
// proposal window unless TrackerOptions::acquire_proposal_head_width_m is 0): only D0 bounds the search.
void BM_MatchIndexNoWindow(benchmark::State& state) {
  const auto index = IndexFor(static_cast<int>(state.range(0)));
  const auto& frames = Frames();
  MatchResult r;
  size_t i = 0;
  for (auto _ : state) {
    index->Match(frames[i++ % frames.size()].signature, false, kCandidates, &r);
    benchmark::DoNotOptimize(r.best.data());
  }
}
BENCHMARK(BM_MatchIndexNoWindow)->Apply(RepresentativeCounts)->Unit(benchmark::kMicrosecond);

// Stage 4: aligning one candidate's patch over the frame as the tracker does by default
// (TrackerOptions: align_radius_px, coarse_to_fine).
void BM_AlignPatch(benchmark::State& state) {
  const auto model = ModelWith(kPaperRepresentatives);
  const auto& frames = Frames();
  // The best candidate of each frame, as the tracker would correlate it.
  std::vector<const Patch*> patches;
  for (const HeldOutFrame& f : frames) {
    MatchResult r;
    MatchLinear(*model, f.signature, !f.signature.window.empty(), 1, &r);
    patches.push_back(r.best.empty() ? &model->representatives()[0].patch
                                     : &model->representatives()[r.best[0].representative].patch);
  }
  const TrackerOptions o;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % frames.size();
    benchmark::DoNotOptimize(o.coarse_to_fine ? AlignPatchCoarseToFine(frames[k].foreground, *patches[k], o.align_radius_px)
                                              : AlignPatch(frames[k].foreground, *patches[k], o.align_radius_px));
  }
}
BENCHMARK(BM_AlignPatch);

// Stage 5 directly: the weights (D^K6 C^K7)^-1 of 8 candidates (those within the candidate ratio) and the weighted window and labels
// (algorithm.md section 5), with the tracker's default K6 and K7.
void BM_Interpolation(benchmark::State& state) {
  const auto model = ModelWith(kPaperRepresentatives);
  const auto& reps = model->representatives();
  const TrackerOptions o;
  struct Scored {
    double d, c;
    const Representative* rep;
  };
  std::vector<Scored> scored;
  for (int i = 0; i < 8; ++i) scored.push_back(Scored{2.0 + 0.3 * i, 0.1 + 0.02 * i, &reps[i * 7]});
  for (auto _ : state) {
    double total = 0, w[8];
    for (int i = 0; i < 8; ++i) {
      w[i] = 1.0 / (std::pow(std::max(scored[i].d, o.weight_epsilon), o.k6) *
                    std::pow(std::max(scored[i].c, o.weight_epsilon), o.k7));
      total += w[i];
    }
    Window win;
    double du = 0, dv = 0, dz = 0, ys = 0, yc = 0;
    for (int i = 0; i < 8; ++i) {
      const double k = w[i] / total;
      const Representative& r = *scored[i].rep;
      win.x0 += k * r.signature.window.x0;
      win.y0 += k * r.signature.window.y0;
      win.x1 += k * r.signature.window.x1;
      win.y1 += k * r.signature.window.y1;
      du += k * r.head_du;
      dv += k * r.head_dv;
      dz += k * r.head_dz_m;
      ys += k * std::sin(r.orientation.yaw_deg * M_PI / 180);
      yc += k * std::cos(r.orientation.yaw_deg * M_PI / 180);
    }
    benchmark::DoNotOptimize(win);
    benchmark::DoNotOptimize(du + dv + dz + ys + yc);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Interpolation);

// Tracks the movies frame after frame (state carries over, as in a stream) and reports the
// tracker's own stage times as per-frame means.
void TrackMovies(benchmark::State& state, const std::vector<LabelledSequence>& movies,
                 std::shared_ptr<const Model> model, const TrackerOptions& options = {}) {
  Tracker tracker(std::move(model), options);
  TrackDetail detail;
  StageTimes sum;
  size_t movie = 0, frame = 0;
  int64_t tracking = 0, candidates = 0, dropped = 0;
  for (auto _ : state) {
    if (frame == movies[movie].frames.size()) {
      frame = 0;
      movie = (movie + 1) % movies.size();
      tracker.Reset();
    }
    const LabelledSequence& s = movies[movie];
    auto r = tracker.Track(s.frames[frame++], s.info.intrinsics, 0, &detail);
    tracking += r.ok() && r->status == TrackStatus::kTracking;
    candidates += static_cast<int64_t>(detail.candidates.size());
    for (const Candidate& c : detail.candidates) dropped += c.dropped;
    sum.reduce_us += detail.times.reduce_us;
    sum.segment_us += detail.times.segment_us;
    sum.match_us += detail.times.match_us;
    sum.correlate_us += detail.times.correlate_us;
    sum.total_us += detail.times.total_us;
  }
  using C = benchmark::Counter;
  state.counters["reduce_us"] = C(sum.reduce_us, C::kAvgIterations);
  state.counters["segment_us"] = C(sum.segment_us, C::kAvgIterations);
  state.counters["match_us"] = C(sum.match_us, C::kAvgIterations);
  state.counters["correlate_us"] = C(sum.correlate_us, C::kAvgIterations);
  // Everything after correlation: interpolation, 3D position, mapping back.
  state.counters["rest_us"] = C(sum.total_us - sum.reduce_us - sum.segment_us - sum.match_us - sum.correlate_us,
                                C::kAvgIterations);
  // Total minus the linear match: add BM_MatchIndex to get the tracker with the index.
  state.counters["without_match_us"] = C(sum.total_us - sum.match_us, C::kAvgIterations);
  state.counters["tracking_fraction"] = C(static_cast<double>(tracking), C::kAvgIterations);
  // Candidates correlated per frame (on average over all frames, lost ones included).
  state.counters["candidates"] = C(static_cast<double>(candidates), C::kAvgIterations);
  // Of those, the ones dropped by TrackerOptions::drop_correlation_ratio.
  state.counters["dropped"] = C(static_cast<double>(dropped), C::kAvgIterations);
}

// The whole per-frame Track of 64x64 held-out frames against models of each size.
void BM_Track(benchmark::State& state) {
  TrackMovies(state, HeldOutSequences(64, 64), ModelWith(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_Track)->Apply(RepresentativeCounts)->Unit(benchmark::kMicrosecond);

// The same at 1,443 representatives with patches that are the head windows themselves
// (TrainerOptions::patch_margin_fraction = 0): what the ring around the head costs, in one run.
void BM_TrackWithoutPatchMargin(benchmark::State& state) {
  static const auto* model = new std::shared_ptr<const Model>([] {
    std::vector<const LabelledSequence*> use;
    for (const LabelledSequence& s : PaperSequences()) use.push_back(&s);
    TrainerOptions o = BenchTrainerOptions(2);
    o.patch_margin_fraction = 0;
    auto trained = TrainModel(use, o);
    if (!trained.ok()) {
      std::fprintf(stderr, "train: %s\n", trained.status().ToString().c_str());
      std::abort();
    }
    return GrowModel(**trained, kPaperRepresentatives, kGrowSeed);
  }());
  TrackMovies(state, HeldOutSequences(64, 64), *model);
}
BENCHMARK(BM_TrackWithoutPatchMargin)->Unit(benchmark::kMicrosecond);

// The same at 1,443 representatives with every candidate aligned to the end
// (TrackerOptions::drop_correlation_ratio = 0): what dropping the ones that cannot weigh saves.
void BM_TrackWithoutDropping(benchmark::State& state) {
  TrackerOptions o;
  o.drop_correlation_ratio = 0;
  TrackMovies(state, HeldOutSequences(64, 64), ModelWith(kPaperRepresentatives), o);
}
BENCHMARK(BM_TrackWithoutDropping)->Unit(benchmark::kMicrosecond);

// The same at 1,443 representatives with other numbers of candidates
// (TrackerOptions::max_candidates, `headtrack track --candidates N`): the time side of the
// trade-off whose accuracy side BENCHMARKS.md tabulates.
void BM_TrackCandidates(benchmark::State& state) {
  TrackerOptions o;
  o.max_candidates = static_cast<int>(state.range(0));
  TrackMovies(state, HeldOutSequences(64, 64), ModelWith(kPaperRepresentatives), o);
}
BENCHMARK(BM_TrackCandidates)->Arg(16)->Arg(24)->Arg(48)->Arg(96)->Arg(128)->ArgName("candidates")->Unit(benchmark::kMicrosecond);

// End to end from larger inputs, reduced to the 64x64 working size (1,443 representatives).
void BM_TrackInput(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  // Rendering 640x480 is slow; a few hundred frames are enough for a per-frame time.
  TrackMovies(state, HeldOutSequences(w, h, w > 64 ? 300 : int64_t{1} << 40), ModelWith(kPaperRepresentatives));
}
BENCHMARK(BM_TrackInput)->Args({64, 64})->Args({320, 240})->Args({640, 480})->ArgNames({"w", "h"})->Unit(benchmark::kMicrosecond);

// End to end as a camera or the service delivers a frame: 16-bit millimetres (what the sequence
// files and the RAW_UINT16 and PNG16 encodings carry), converted to float metres exactly as
// SequenceReader and the server's decoder do, then tracked. BM_TrackInput instead hands the tracker
// float frames that were rendered long before, so each one comes from memory with cold TLB
// entries (hundreds of megabytes of them); here only the 16-bit frame, half the bytes, does, and
// the float frame the tracker reads was just written.
void BM_TrackInputFromMillimetres(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const std::vector<LabelledSequence>& movies = HeldOutSequences(w, h, w > 64 ? 300 : int64_t{1} << 40);
  std::vector<std::vector<DepthImage16>> raw(movies.size());
  for (size_t m = 0; m < movies.size(); ++m) {
    for (const DepthImage& f : movies[m].frames) {
      // Quantized like SequenceWriter: invalid -> 0, millimetres rounded, clamped to 65535.
      DepthImage16 q(f.rows(), f.cols());
      for (Eigen::Index i = 0; i < f.size(); ++i) {
        const float d = f.data()[i];
        q.data()[i] = d > 0 && std::isfinite(d) ? static_cast<uint16_t>(std::min(std::lround(d * 1000.0), 65535L)) : 0;
      }
      raw[m].push_back(std::move(q));
    }
  }
  Tracker tracker(ModelWith(kPaperRepresentatives));
  TrackDetail detail;
  size_t movie = 0, frame = 0;
  double reduce_us = 0;
  for (auto _ : state) {
    if (frame == raw[movie].size()) {
      frame = 0;
      movie = (movie + 1) % raw.size();
      tracker.Reset();
    }
    const DepthImage metres(raw[movie][frame++].cast<float>() * 0.001f);
    auto r = tracker.Track(metres, movies[movie].info.intrinsics, 0, &detail);
    benchmark::DoNotOptimize(r);
    reduce_us += detail.times.reduce_us;
  }
  state.counters["reduce_us"] = benchmark::Counter(reduce_us, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackInputFromMillimetres)
    ->Args({64, 64})
    ->Args({320, 240})
    ->Args({640, 480})
    ->ArgNames({"w", "h"})
    ->Unit(benchmark::kMicrosecond);

// Reduce alone, from a w x h input to the 64x64 working camera with the same field of view, on
// synthetic frames (a near person-sized blob, a far wall, an invalid band). `frames` distinct
// frames are cycled: 1 keeps the frame in cache, as when it was just decoded; 64 frames of
// 640x480 (79 MB) come from memory every time.
void BM_Reduce(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int frames = static_cast<int>(state.range(2));
  const Intrinsics work{55.4256, 55.4256, 32.0, 32.0};
  const double scale = w / 64.0;
  const Intrinsics in{work.fx_px * scale, work.fy_px * scale, w / 2.0, h / 2.0};
  auto mapping = CameraMapping::Create(w, h, in, 64, 64, work);
  if (!mapping.ok()) {
    state.SkipWithError(std::string(mapping.status().message()).c_str());
    return;
  }
  std::vector<DepthImage> inputs(frames);
  for (int f = 0; f < frames; ++f) {
    DepthImage& d = inputs[f];
    d.resize(h, w);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double dx = (x - w * (0.4 + 0.002 * f)) / w, dy = (y - h * 0.6) / h;
        float v = dx * dx + dy * dy < 0.06 ? 1.0f + 0.1f * static_cast<float>(dx) : 2.8f;
        if (x < w / 16) v = 0.f;
        d(y, x) = v;
      }
    }
  }
  DepthImage out;
  int64_t i = 0;
  for (auto _ : state) {
    mapping->Reduce(inputs[i++ % frames], &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["ns_per_input_pixel"] = benchmark::Counter(
      static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Reduce)
    ->Args({320, 240, 1})
    ->Args({640, 480, 1})
    ->Args({640, 480, 64})
    ->ArgNames({"w", "h", "frames"})
    ->Unit(benchmark::kMicrosecond);

// Training time (wall clock) on `frames` frames with 1 or 2 worker threads.
void BM_Train(benchmark::State& state) {
  const int64_t frames = state.range(0);
  const int threads = static_cast<int>(state.range(1));
  static std::mutex mu;
  static auto* cache = new std::map<int64_t, std::vector<LabelledSequence>>();
  std::vector<const LabelledSequence*> use;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (cache->count(frames) == 0) {
      cache->clear();  // one set at a time: 100k frames are 1.6 GB
      (*cache)[frames] = frames <= 2287 ? SimulatedFrames(frames, 64, 64) : TiledFrames(PaperSequences(), frames);
    }
    for (const LabelledSequence& s : (*cache)[frames]) use.push_back(&s);
  }
  int64_t reps = 0;
  for (auto _ : state) {
    auto model = TrainModel(use, BenchTrainerOptions(threads));
    if (!model.ok()) {
      state.SkipWithError(std::string(model.status().message()).c_str());
      return;
    }
    reps = (*model)->summary().representatives;
  }
  state.counters["representatives"] = static_cast<double>(reps);
}
BENCHMARK(BM_Train)
    ->ArgsProduct({{2287, 20000, 100000}, {1, 2}})
    ->ArgNames({"frames", "threads"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// Memory of a model (Model::MemoryBytes) and of its index. Time is meaningless here.
void BM_Memory(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const auto model = ModelWith(count);
  const auto index = IndexFor(count);
  for (auto _ : state) benchmark::DoNotOptimize(model->MemoryBytes());
  state.counters["model_bytes"] = static_cast<double>(model->MemoryBytes());
  state.counters["bytes_per_rep"] = static_cast<double>(model->MemoryBytes()) / count;
  state.counters["index_bytes"] = static_cast<double>(index->MemoryBytes());
  state.counters["index_bytes_per_rep"] = static_cast<double>(index->MemoryBytes()) / count;
}
BENCHMARK(BM_Memory)->Apply(RepresentativeCounts)->Iterations(1);

}  // namespace
}  // namespace headtrack::bench

BENCHMARK_MAIN();
