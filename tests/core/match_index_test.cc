#include "core/match_index.h"

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/matcher.h"
#include "core/sim/simulator.h"
#include "core/tracker.h"
#include "core/trainer.h"
#include "gtest/gtest.h"

namespace headtrack {
namespace {

// A random ternary profile of `length` signs.
SignBits RandomBits(std::mt19937_64& rng, int length) {
  SignBits b;
  for (int k = 0; k < length; ++k) {
    const uint64_t bit = uint64_t{1} << (k % 64);
    switch (rng() % 3) {
      case 0: b.pos[k / 64] |= bit; break;
      case 1: b.neg[k / 64] |= bit; break;
      default: break;
    }
  }
  return b;
}

// Changes `flips` random signs of a profile.
void Perturb(std::mt19937_64& rng, int length, int flips, SignBits* b) {
  for (int f = 0; f < flips; ++f) {
    const int k = static_cast<int>(rng() % length);
    const uint64_t bit = uint64_t{1} << (k % 64);
    b->pos[k / 64] &= ~bit;
    b->neg[k / 64] &= ~bit;
    const int s = static_cast<int>(rng() % 3);
    if (s == 0) b->pos[k / 64] |= bit;
    if (s == 1) b->neg[k / 64] |= bit;
  }
}

Signature RandomSignature(std::mt19937_64& rng, int width, int height) {
  std::uniform_real_distribution<float> mean(60.f, 180.f), spread(2.f, 40.f), px(0.f, 40.f);
  Signature s;
  s.mean_cm = mean(rng);
  s.stddev_cm = spread(rng);
  const double x0 = px(rng), y0 = px(rng);
  s.window = Window{x0, y0, x0 + 8 + px(rng) / 2, y0 + 8 + px(rng) / 2};
  s.row_bits = RandomBits(rng, height);
  s.col_bits = RandomBits(rng, width);
  return s;
}

// A model whose representatives cluster around `clusters` random centres (as trained ones do),
// with `duplicates` exact copies mixed in and one in `negative_every` a no-head frame (0: none).
std::shared_ptr<const Model> ClusteredModel(uint64_t seed, int count, int clusters, int duplicates,
                                            int negative_every, int width = 64, int height = 64) {
  std::mt19937_64 rng(seed);
  std::vector<Signature> centres;
  for (int c = 0; c < clusters; ++c) centres.push_back(RandomSignature(rng, width, height));
  std::normal_distribution<float> jitter(0.f, 2.f);
  std::vector<Representative> reps;
  for (int i = 0; i < count; ++i) {
    Representative r;
    if (i >= duplicates && duplicates > 0 && i % 5 == 0) {
      r = reps[rng() % duplicates];
    } else {
      r.signature = centres[rng() % centres.size()];
      r.signature.mean_cm += jitter(rng);
      r.signature.stddev_cm = std::max(0.f, r.signature.stddev_cm + jitter(rng));
      r.signature.window.x0 += jitter(rng);
      r.signature.window.x1 += jitter(rng);
      Perturb(rng, height, static_cast<int>(rng() % 8), &r.signature.row_bits);
      Perturb(rng, width, static_cast<int>(rng() % 8), &r.signature.col_bits);
      r.negative = negative_every > 0 && i % negative_every == negative_every - 1;
    }
    reps.push_back(r);
  }
  reps[0].negative = false;  // a model needs a head representative
  ModelConfig config;
  config.working_width = width;
  config.working_height = height;
  auto model = Model::Create(config, TrainingSummary{}, std::move(reps));
  EXPECT_TRUE(model.ok()) << model.status();
  return *model;
}

// Queries near the model's representatives (the realistic case) and far from all of them.
std::vector<Signature> Queries(const Model& model, uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  const int w = model.config().working_width, h = model.config().working_height;
  std::vector<Signature> out;
  for (int i = 0; i < count; ++i) {
    if (i % 4 == 3) {
      out.push_back(RandomSignature(rng, w, h));
      continue;
    }
    Signature s = model.representatives()[rng() % model.representatives().size()].signature;
    s.mean_cm += static_cast<float>(rng() % 100) / 20.f - 2.5f;
    s.window.y0 += static_cast<double>(rng() % 7) - 3;
    Perturb(rng, h, static_cast<int>(rng() % 10), &s.row_bits);
    Perturb(rng, w, static_cast<int>(rng() % 10), &s.col_bits);
    out.push_back(s);
  }
  return out;
}

// Bit-identical equality with the linear scan, with a readable failure.
void ExpectSameAsLinear(const Model& model, const MatchIndex& index, const Signature& s, bool use_window, int n,
                        const std::string& where) {
  MatchResult linear, pruned;
  MatchLinear(model, s, use_window, n, &linear);
  index.Match(s, use_window, n, &pruned);
  ASSERT_EQ(linear.best.size(), pruned.best.size()) << where;
  for (size_t i = 0; i < linear.best.size(); ++i) {
    EXPECT_EQ(linear.best[i].representative, pruned.best[i].representative) << where << " rank " << i;
    EXPECT_EQ(linear.best[i].distance, pruned.best[i].distance) << where << " rank " << i;
  }
  EXPECT_EQ(linear.best_head_no_window, pruned.best_head_no_window) << where;
  EXPECT_EQ(linear.best_no_head, pruned.best_no_head) << where;
}

void ExpectSameAsLinearOnQueries(const std::shared_ptr<const Model>& model, const std::vector<Signature>& queries,
                                 MatchIndexOptions options = {}) {
  auto index = MatchIndex::Build(model, options);
  ASSERT_TRUE(index.ok()) << index.status();
  for (size_t q = 0; q < queries.size(); ++q) {
    for (bool use_window : {false, true}) {
      for (int n : {1, 3, 8, 48}) {
        ExpectSameAsLinear(*model, **index, queries[q], use_window, n,
                           "query " + std::to_string(q) + (use_window ? " with" : " without") + " window, n " +
                               std::to_string(n));
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
}

TEST(MatchIndex, ReturnsExactlyWhatTheLinearScanReturnsOnClusteredRandomModels) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    auto model = ClusteredModel(seed, 3000, 60, 0, 17);
    ExpectSameAsLinearOnQueries(model, Queries(*model, seed + 100, 150));
  }
}

TEST(MatchIndex, ReturnsExactlyWhatTheLinearScanReturnsOnUnstructuredModels) {
  // One representative per cluster: no structure for the bounds to use.
  auto model = ClusteredModel(4, 800, 800, 0, 9);
  ExpectSameAsLinearOnQueries(model, Queries(*model, 104, 100));
}

TEST(MatchIndex, BreaksTiesByRepresentativeIndexLikeTheLinearScan) {
  // Exact copies give equal distances, so only the tie rule decides the order.
  auto model = ClusteredModel(5, 1500, 10, 300, 11);
  ExpectSameAsLinearOnQueries(model, Queries(*model, 105, 150));
}

TEST(MatchIndex, ReturnsEveryHeadRepresentativeWhenNExceedsTheModel) {
  auto model = ClusteredModel(6, 30, 5, 0, 4);
  auto index = MatchIndex::Build(model);
  ASSERT_TRUE(index.ok());
  for (const Signature& s : Queries(*model, 106, 20)) {
    ExpectSameAsLinear(*model, **index, s, true, 1000, "n beyond the model");
  }
}

TEST(MatchIndex, ReportsInfinityForNoHeadWhenTheModelHasNoNegatives) {
  auto model = ClusteredModel(7, 200, 10, 0, 0);
  auto index = MatchIndex::Build(model);
  ASSERT_TRUE(index.ok());
  MatchResult r;
  (*index)->Match(Queries(*model, 107, 1)[0], true, 8, &r);
  EXPECT_EQ(r.best_no_head, std::numeric_limits<float>::infinity());
  EXPECT_EQ(r.best.size(), 8u);
}

TEST(MatchIndex, TreatsNonPositiveNAsOneLikeTheLinearScan) {
  auto model = ClusteredModel(8, 300, 10, 0, 7);
  auto index = MatchIndex::Build(model);
  ASSERT_TRUE(index.ok());
  for (int n : {0, -3}) ExpectSameAsLinear(*model, **index, Queries(*model, 108, 1)[0], true, n, "n <= 0");
}

TEST(MatchIndex, MatchesTheLinearScanForAnyGroupSize) {
  auto model = ClusteredModel(9, 1000, 30, 100, 13);
  const auto queries = Queries(*model, 109, 40);
  for (int members : {1, 2, 7, 100, 5000}) ExpectSameAsLinearOnQueries(model, queries, MatchIndexOptions{members});
}

TEST(MatchIndex, MatchesTheLinearScanForProfilesLongerThanOneWord) {
  // 160x96 working images: 3 profile words.
  auto model = ClusteredModel(10, 1200, 40, 0, 10, 160, 96);
  ASSERT_EQ(model->profile_words(), 3);
  ExpectSameAsLinearOnQueries(model, Queries(*model, 110, 60));
}

TEST(MatchIndex, MatchesTheLinearScanWithZeroWeightsOnSomeTerms) {
  std::mt19937_64 rng(11);
  auto base = ClusteredModel(11, 1000, 20, 0, 9);
  ModelConfig config = base->config();
  config.distance.k1_mean = 0;
  config.distance.k3_window = 2.5;
  config.distance.k5_cols = 0;
  auto model = Model::Create(config, TrainingSummary{}, base->representatives());
  ASSERT_TRUE(model.ok());
  ExpectSameAsLinearOnQueries(*model, Queries(**model, 111, 60));
}

TEST(MatchIndex, FallsBackToTheLinearScanForNonFiniteSignatures) {
  auto model = ClusteredModel(12, 200, 10, 0, 7);
  auto index = MatchIndex::Build(model);
  ASSERT_TRUE(index.ok());
  Signature s = Queries(*model, 112, 1)[0];
  s.window.x0 = std::numeric_limits<double>::infinity();
  MatchResult linear, pruned;
  MatchLinear(*model, s, true, 8, &linear);
  (*index)->Match(s, true, 8, &pruned);
  ASSERT_EQ(linear.best.size(), pruned.best.size());
  for (size_t i = 0; i < linear.best.size(); ++i) {
    EXPECT_EQ(linear.best[i].representative, pruned.best[i].representative);
  }
}

TEST(MatchIndex, MeasuresOnlyPartOfAClusteredModel) {
  auto model = ClusteredModel(13, 20000, 100, 0, 50);
  auto index = MatchIndex::Build(model);
  ASSERT_TRUE(index.ok());
  MatchIndexStats stats;
  const auto queries = Queries(*model, 113, 50);
  MatchResult r;
  for (const Signature& s : queries) (*index)->Match(s, true, 8, &r, &stats);
  const double measured = static_cast<double>(stats.centres_measured + stats.members_measured);
  EXPECT_LT(measured, 0.5 * static_cast<double>(queries.size()) * 20000);
}

TEST(MatchIndex, SharedGivesOneIndexPerLiveModel) {
  auto a = ClusteredModel(14, 100, 5, 0, 7);
  auto b = ClusteredModel(15, 100, 5, 0, 7);
  auto ia = MatchIndex::Shared(a);
  EXPECT_EQ(ia.get(), MatchIndex::Shared(a).get());
  EXPECT_NE(ia.get(), MatchIndex::Shared(b).get());
  EXPECT_EQ(&ia->model(), a.get());
}

TEST(MatchIndex, RejectsAMissingModelAndBadOptions) {
  EXPECT_EQ(MatchIndex::Build(nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  auto model = ClusteredModel(16, 10, 2, 0, 0);
  EXPECT_EQ(MatchIndex::Build(model, MatchIndexOptions{0}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MatchIndex, ReturnsExactlyWhatTheLinearScanReturnsOnSimulatedFrames) {
  auto specs = sim::PresetSpecs("quick", 3);
  ASSERT_TRUE(specs.ok());
  std::vector<LabelledSequence> movies;
  for (const sim::SequenceSpec& spec : *specs) {
    auto s = sim::Simulate(spec, 2);
    ASSERT_TRUE(s.ok()) << s.status();
    movies.push_back(std::move(s->seq));
  }
  // Train on the first two movies, query with every frame of all three.
  TrainerOptions options;
  options.threads = 2;
  auto model = TrainModel({&movies[0], &movies[1]}, options);
  ASSERT_TRUE(model.ok()) << model.status();
  std::vector<Signature> queries;
  Tracker tracker(*model);
  for (const LabelledSequence& m : movies) {
    for (size_t f = 0; f < m.frames.size(); ++f) {
      ASSERT_TRUE(tracker.Track(m.frames[f], m.info.intrinsics).ok());
      Signature s;
      ComputeSignature(tracker.last_foreground(), m.labels[f].visible ? m.labels[f].window : Window{},
                       (*model)->config().signature, &s);
      queries.push_back(s);
    }
  }
  ExpectSameAsLinearOnQueries(*model, queries);
}

}  // namespace
}  // namespace headtrack
