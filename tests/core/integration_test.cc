// End to end on simulated movies: train on labelled 64x64 movies, track a held-out one, score it.
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/evaluation.h"
#include "core/sim/simulator.h"
#include "core/track_sequence.h"
#include "core/tracker.h"
#include "core/trainer.h"

namespace headtrack {
namespace {

constexpr uint64_t kSeed = 1;
constexpr int kSimThreads = 2;

struct Shared {
  std::vector<sim::SimulatedSequence> movies;  // the "quick" preset at 64x64
  sim::SimulatedSequence held_out_vga;         // the last movie again, rendered at 320x240
  std::shared_ptr<const Model> model;          // trained on all movies but the last
};

class Integration : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto s = std::make_unique<Shared>();
    auto specs = sim::PresetSpecs("quick", kSeed);
    ASSERT_TRUE(specs.ok()) << specs.status();
    ASSERT_EQ(specs->size(), 3u);
    for (const sim::SequenceSpec& spec : *specs) {
      auto movie = sim::Simulate(spec, kSimThreads);
      ASSERT_TRUE(movie.ok()) << movie.status();
      s->movies.push_back(std::move(*movie));
    }
    sim::SequenceSpec vga = specs->back();
    vga.width = 320;
    vga.height = 240;  // same hfov_deg: the same horizontal field of view
    auto movie = sim::Simulate(vga, kSimThreads);
    ASSERT_TRUE(movie.ok()) << movie.status();
    s->held_out_vga = std::move(*movie);

    std::vector<const LabelledSequence*> train;
    for (size_t i = 0; i + 1 < s->movies.size(); ++i) train.push_back(&s->movies[i].seq);
    TrainerOptions options;
    options.threads = 2;
    auto model = TrainModel(train, options);
    ASSERT_TRUE(model.ok()) << model.status();
    s->model = *model;
    shared_ = s.release();
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }

  static EvalSummary TrackAndScore(const LabelledSequence& seq) {
    auto results = TrackSequence(shared_->model, seq, TrackerOptions{});
    EXPECT_TRUE(results.ok()) << results.status();
    if (!results.ok()) return {};
    auto scores = ScoreSequence(seq.name, *results, seq.labels);
    EXPECT_TRUE(scores.ok()) << scores.status();
    if (!scores.ok()) return {};
    return Summarize({*scores});
  }

  static Shared* shared_;
};

Shared* Integration::shared_ = nullptr;

TEST_F(Integration, TracksTheHeldOutQuickMovieAboveTheAccuracyFloor) {
  ASSERT_NE(shared_, nullptr);
  const LabelledSequence& test = shared_->movies.back().seq;
  const EvalSummary e = TrackAndScore(test);
  RecordProperty("success_50", std::to_string(e.success_50));
  RecordProperty("success_70", std::to_string(e.success_70));
  RecordProperty("lost_rate", std::to_string(e.lost_rate));
  ASSERT_EQ(e.visible_frames, 57);
  // Measured with 96 candidates: 0.807 (46 of 57 visible frames at IoU >= 0.5; 0.789 at IoU >= 0.7)
  // in the GCC Release build; 0.509 and 0.211 when this test was written.
  EXPECT_GE(e.success_50, 0.45);
  EXPECT_LT(e.lost_rate, 0.30);  // measured 0.193
}

TEST_F(Integration, ModelTrainedAt64x64TracksThe320x240RenderingOfTheSameScene) {
  ASSERT_NE(shared_, nullptr);
  const EvalSummary small = TrackAndScore(shared_->movies.back().seq);
  const EvalSummary vga = TrackAndScore(shared_->held_out_vga.seq);
  RecordProperty("success_50_320x240", std::to_string(vga.success_50));
  ASSERT_EQ(vga.visible_frames, small.visible_frames);
  // Measured with 96 candidates, at IoU >= 0.5, the 64x64 movie and then its 320x240 rendering:
  // 0.807 and 0.860 (46 and 49 of 57 frames) in the GCC Release build, 0.877 and 0.789 (50 and 45)
  // in the clang ASan build. The two round floats differently, and a track through one 57-frame
  // movie follows the difference by a few frames either way (0.509 and 0.632 when this test was
  // written).
  EXPECT_GE(vga.success_50, 0.70);
  // Reducing the larger frame must not cost accuracy beyond that spread (0.1: 6 frames).
  EXPECT_GE(vga.success_50, small.success_50 - 0.10);
}

TEST_F(Integration, ReleasingTheBuffersBetweenFramesChangesNoResult) {
  const LabelledSequence& seq = shared_->movies.back().seq;
  TrackerOptions keep, release;
  release.release_buffers = true;
  Tracker a(shared_->model, keep), b(shared_->model, release);
  int tracked = 0;
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    auto ra = a.Track(seq.frames[f], seq.info.intrinsics);
    auto rb = b.Track(seq.frames[f], seq.info.intrinsics);
    ASSERT_TRUE(ra.ok() && rb.ok());
    ASSERT_EQ(ra->status, rb->status) << "frame " << f;
    EXPECT_EQ(ra->confidence, rb->confidence) << "frame " << f;
    if (ra->status != TrackStatus::kTracking) continue;
    ++tracked;
    EXPECT_EQ(ra->window.x0, rb->window.x0) << "frame " << f;
    EXPECT_EQ(ra->window.y0, rb->window.y0) << "frame " << f;
    EXPECT_EQ(ra->window.x1, rb->window.x1) << "frame " << f;
    EXPECT_EQ(ra->window.y1, rb->window.y1) << "frame " << f;
  }
  EXPECT_GT(tracked, static_cast<int>(seq.frames.size()) / 2);
  EXPECT_GT(a.last_foreground().size(), 0);
  EXPECT_EQ(b.last_foreground().size(), 0);  // nothing held between frames
}

}  // namespace
}  // namespace headtrack
