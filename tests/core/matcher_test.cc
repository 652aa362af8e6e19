#include "core/matcher.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/distance.h"

namespace headtrack {
namespace {

Representative Rep(float mean_cm, float stddev_cm, const Window& w, bool negative = false) {
  Representative r;
  r.signature.mean_cm = mean_cm;
  r.signature.stddev_cm = stddev_cm;
  r.signature.window = w;
  r.negative = negative;
  return r;
}

std::shared_ptr<const Model> MakeModel(std::vector<Representative> reps, int size = 64) {
  ModelConfig c;
  c.working_width = size;
  c.working_height = size;
  c.distance.k1_mean = 0.5;
  c.distance.k2_stddev = 0.1;
  c.distance.k3_window = 1.0;
  c.distance.k4_rows = 1.0;
  c.distance.k5_cols = 1.0;
  auto m = Model::Create(c, TrainingSummary{}, std::move(reps));
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

Signature TestSig(float mean_cm, float stddev_cm, const Window& w) {
  Signature s;
  s.mean_cm = mean_cm;
  s.stddev_cm = stddev_cm;
  s.window = w;
  return s;
}

TEST(Matcher, ReturnsTheNSmallestDistancesInIncreasingOrder) {
  // K1 = 0.5 per cm of mean depth: D = 5, 1, 3, 2, 4.
  const auto model = MakeModel({Rep(110, 0, {}), Rep(102, 0, {}), Rep(106, 0, {}), Rep(96, 0, {}), Rep(92, 0, {})});
  MatchResult out;
  MatchLinear(*model, TestSig(100, 0, {}), false, 3, &out);
  ASSERT_EQ(out.best.size(), 3u);
  EXPECT_EQ(out.best[0].representative, 1);
  EXPECT_EQ(out.best[1].representative, 3);
  EXPECT_EQ(out.best[2].representative, 2);
  EXPECT_FLOAT_EQ(out.best[0].distance, 1.0f);
  EXPECT_FLOAT_EQ(out.best[1].distance, 2.0f);
  EXPECT_FLOAT_EQ(out.best[2].distance, 3.0f);
  EXPECT_FLOAT_EQ(out.best_head_no_window, 1.0f);
  EXPECT_EQ(out.best_no_head, std::numeric_limits<float>::infinity());
}

TEST(Matcher, BreaksTiesByIndex) {
  const auto model = MakeModel({Rep(104, 0, {}), Rep(96, 0, {}), Rep(104, 0, {}), Rep(102, 0, {})});
  MatchResult out;
  MatchLinear(*model, TestSig(100, 0, {}), false, 4, &out);
  ASSERT_EQ(out.best.size(), 4u);
  EXPECT_EQ(out.best[0].representative, 3);  // D = 1
  EXPECT_EQ(out.best[1].representative, 0);  // D = 2, first of three ties
  EXPECT_EQ(out.best[2].representative, 1);
  EXPECT_EQ(out.best[3].representative, 2);
}

TEST(Matcher, KeepsNoHeadRepresentativesOutOfTheCandidates) {
  const auto model = MakeModel({Rep(100.5f, 0, {}, true), Rep(103, 0, {}), Rep(108, 0, {}, true)});
  MatchResult out;
  MatchLinear(*model, TestSig(100, 0, {}), false, 8, &out);
  ASSERT_EQ(out.best.size(), 1u);
  EXPECT_EQ(out.best[0].representative, 1);
  EXPECT_FLOAT_EQ(out.best_no_head, 0.25f);
  EXPECT_FLOAT_EQ(out.best_head_no_window, 1.5f);
}

TEST(Matcher, WindowTermChangesTheRankingButNotTheNoWindowMinimum) {
  // K3 = 1 per pixel of window distance. Without it representative 0 (D = 0.5) wins; with a test
  // window equal to representative 1's, representative 1 (D = 1.0 + 0) beats 0 (D = 0.5 + 10).
  const auto model = MakeModel({Rep(101, 0, Window{0, 0, 10, 10}), Rep(102, 0, Window{5, 5, 15, 15}),
                                Rep(100, 0, Window{})});
  MatchResult out;
  MatchLinear(*model, TestSig(100, 0, Window{5, 5, 15, 15}), true, 2, &out);
  ASSERT_EQ(out.best.size(), 2u);
  EXPECT_EQ(out.best[0].representative, 1);
  EXPECT_FLOAT_EQ(out.best[0].distance, 1.0f);
  EXPECT_EQ(out.best[1].representative, 0);
  EXPECT_FLOAT_EQ(out.best[1].distance, 10.5f);
  EXPECT_FLOAT_EQ(out.best_head_no_window, 0.0f);  // representative 2, whose window is far off
}

TEST(Matcher, AgreesWithSignatureDistanceOnRandomSignatures) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  auto random_sig = [&](Signature* s) {
    s->mean_cm = 80 + 60 * u(rng);
    s->stddev_cm = 10 * u(rng);
    s->window = Window{40 * u(rng), 40 * u(rng), 40 + 60 * u(rng), 40 + 60 * u(rng)};
    std::vector<float> rows(100), cols(100);
    for (float& v : rows) v = u(rng);
    for (float& v : cols) v = u(rng);
    s->row_bits = MedianSignBits(rows);
    s->col_bits = MedianSignBits(cols);
  };
  std::vector<Representative> reps(50);
  for (Representative& r : reps) random_sig(&r.signature);
  const auto model = MakeModel(reps, 100);  // 2 profile words
  ASSERT_EQ(model->profile_words(), 2);
  Signature test;
  random_sig(&test);
  for (bool use_window : {false, true}) {
    MatchResult out;
    MatchLinear(*model, test, use_window, 50, &out);
    ASSERT_EQ(out.best.size(), 50u);
    for (size_t i = 0; i < out.best.size(); ++i) {
      const Match& m = out.best[i];
      const double d = SignatureDistance(test, model->representatives()[m.representative].signature,
                                         model->config().distance, use_window, 2);
      EXPECT_NEAR(m.distance, d, 1e-3 * (1 + d)) << "representative " << m.representative;
      if (i > 0) {
        EXPECT_LE(out.best[i - 1].distance, m.distance);
      }
    }
  }
}

}  // namespace
}  // namespace headtrack
