#include "core/clustering.h"

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

namespace headtrack {
namespace {

// Samples in a handful of buckets of very different sizes (1 to 40), with 3 features each.
struct Data {
  Eigen::MatrixXf features;
  std::vector<BucketKey> keys;
};

Data MixedBuckets(uint64_t seed) {
  const std::vector<std::pair<BucketKey, int>> buckets = {
      {{0, 0, 6}, 1}, {{1, 0, 6}, 2}, {{1, 2, 6}, 3}, {{3, 3, 7}, 7}, {{5, 1, 5}, 40}, {{-2, 4, 6}, 15}};
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.f, 1.f);
  Data d;
  int total = 0;
  for (const auto& b : buckets) total += b.second;
  d.features.resize(total, 3);
  int row = 0;
  // Interleave buckets so bucket members are not contiguous.
  std::vector<BucketKey> order;
  for (const auto& b : buckets) {
    for (int i = 0; i < b.second; ++i) order.push_back(b.first);
  }
  std::shuffle(order.begin(), order.end(), rng);
  for (const BucketKey& k : order) {
    d.keys.push_back(k);
    // Two modes per bucket, so k-means has structure to find.
    const float mode = (row % 2) ? 5.f : -5.f;
    d.features.row(row) << mode + noise(rng), noise(rng), static_cast<float>(k.gz) + 0.1f * noise(rng);
    ++row;
  }
  return d;
}

ClusteringOptions Options(int min_members) {
  ClusteringOptions o;
  o.min_members = min_members;
  o.threads = 1;
  return o;
}

TEST(Clustering, MakeBucketKeyQuantizesCentreAndDepth) {
  ClusteringOptions o;
  o.grid_px = 4.0;
  o.depth_bin_m = 0.15;
  const BucketKey k = MakeBucketKey(9.9, 12.0, 0.95, o);
  EXPECT_EQ(k.gx, 2);
  EXPECT_EQ(k.gy, 3);
  EXPECT_EQ(k.gz, 6);
  const BucketKey neg = MakeBucketKey(-0.1, 3.99, 0.0, o);
  EXPECT_EQ(neg.gx, -1);
  EXPECT_EQ(neg.gy, 0);
  EXPECT_EQ(neg.gz, 0);
}

TEST(Clustering, KeepsEveryBucket) {
  for (int min_members : {1, 2, 3, 5}) {
    const Data d = MixedBuckets(7);
    auto r = ClusterByLocation(d.features, d.keys, Options(min_members));
    ASSERT_TRUE(r.ok()) << r.status();
    const std::set<BucketKey> expected(d.keys.begin(), d.keys.end());
    EXPECT_EQ(r->buckets.size(), expected.size());
    EXPECT_TRUE(std::is_sorted(r->buckets.begin(), r->buckets.end()));
    std::set<int> buckets_with_clusters;
    for (const Cluster& c : r->clusters) buckets_with_clusters.insert(c.bucket);
    for (const BucketKey& k : expected) {
      const auto it = std::find(r->buckets.begin(), r->buckets.end(), k);
      ASSERT_NE(it, r->buckets.end()) << "bucket " << k.gx << "," << k.gy << "," << k.gz << " lost";
      EXPECT_EQ(buckets_with_clusters.count(static_cast<int>(it - r->buckets.begin())), 1u)
          << "bucket " << k.gx << "," << k.gy << "," << k.gz << " has no cluster, min_members " << min_members;
    }
  }
}

TEST(Clustering, EveryClusterHasEnoughMembersAndEverySampleOneCluster) {
  for (int min_members : {1, 2, 3, 5}) {
    const Data d = MixedBuckets(11);
    auto r = ClusterByLocation(d.features, d.keys, Options(min_members));
    ASSERT_TRUE(r.ok());
    std::map<BucketKey, int> bucket_size;
    for (const BucketKey& k : d.keys) ++bucket_size[k];
    std::vector<int> seen(d.keys.size(), 0);
    for (const Cluster& c : r->clusters) {
      const BucketKey& key = r->buckets[c.bucket];
      EXPECT_GE(static_cast<int>(c.members.size()), std::min(min_members, bucket_size[key]))
          << "min_members " << min_members;
      for (int m : c.members) {
        ++seen[m];
        EXPECT_TRUE(d.keys[m] == key) << "sample " << m << " is in a cluster of another bucket";
      }
    }
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << "sample " << i;
  }
}

TEST(Clustering, RepresentativeIsTheMemberNearestTheClusterCentre) {
  const Data d = MixedBuckets(3);
  auto r = ClusterByLocation(d.features, d.keys, Options(2));
  ASSERT_TRUE(r.ok());
  for (const Cluster& c : r->clusters) {
    ASSERT_FALSE(c.members.empty());
    ASSERT_NE(std::find(c.members.begin(), c.members.end(), c.representative), c.members.end());
    Eigen::RowVectorXf centre = Eigen::RowVectorXf::Zero(d.features.cols());
    for (int m : c.members) centre += d.features.row(m);
    centre /= static_cast<float>(c.members.size());
    const float rep_d = (d.features.row(c.representative) - centre).squaredNorm();
    for (int m : c.members) {
      EXPECT_LE(rep_d, (d.features.row(m) - centre).squaredNorm() + 1e-3f)
          << "member " << m << " is nearer the centre than representative " << c.representative;
    }
  }
}

TEST(Clustering, RepresentativeOfAHandBuiltBucket) {
  // One bucket, features 0, 1, 10 and min_members 3: one cluster, centre 11/3, nearest member 1.
  Eigen::MatrixXf x(3, 1);
  x << 10.f, 0.f, 1.f;
  const std::vector<BucketKey> keys(3, BucketKey{1, 1, 1});
  auto r = ClusterByLocation(x, keys, Options(3));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->clusters.size(), 1u);
  EXPECT_EQ(r->clusters[0].representative, 2);
  std::vector<int> members = r->clusters[0].members;
  std::sort(members.begin(), members.end());
  EXPECT_EQ(members, (std::vector<int>{0, 1, 2}));
}

TEST(Clustering, ABucketSmallerThanMinMembersBecomesOneCluster) {
  Eigen::MatrixXf x(2, 2);
  x << 0.f, 0.f, 100.f, 100.f;
  auto r = ClusterByLocation(x, {BucketKey{0, 0, 0}, BucketKey{0, 0, 0}}, Options(5));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->clusters.size(), 1u);
  EXPECT_EQ(r->clusters[0].members.size(), 2u);
}

TEST(Clustering, SeparatesWellSeparatedGroupsWithinABucket) {
  // Two tight groups of 4 far apart: k-means must not merge them.
  Eigen::MatrixXf x(8, 1);
  x << 0.f, 0.1f, 0.2f, 0.3f, 50.f, 50.1f, 50.2f, 50.3f;
  std::vector<Cluster> clusters = IterativeKMeans(x, Options(4), 5);
  ASSERT_EQ(clusters.size(), 2u);
  for (const Cluster& c : clusters) {
    ASSERT_EQ(c.members.size(), 4u);
    const bool low = x(c.members[0], 0) < 25;
    for (int m : c.members) EXPECT_EQ(x(m, 0) < 25, low);
  }
  // Ordered by representative: the low group's (0.1 or 0.2) first.
  EXPECT_LT(clusters[0].representative, clusters[1].representative);
}

TEST(Clustering, ResultDoesNotDependOnTheThreadCount) {
  const Data d = MixedBuckets(5);
  ClusteringOptions one = Options(2), many = Options(2);
  many.threads = 4;
  auto a = ClusterByLocation(d.features, d.keys, one);
  auto b = ClusterByLocation(d.features, d.keys, many);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(a->clusters.size(), b->clusters.size());
  for (size_t i = 0; i < a->clusters.size(); ++i) {
    EXPECT_EQ(a->clusters[i].bucket, b->clusters[i].bucket);
    EXPECT_EQ(a->clusters[i].representative, b->clusters[i].representative);
    EXPECT_EQ(a->clusters[i].members, b->clusters[i].members);
  }
}

TEST(Clustering, RejectsMismatchedKeysAndBadOptions) {
  Eigen::MatrixXf x(3, 2);
  x.setZero();
  EXPECT_EQ(ClusterByLocation(x, {BucketKey{}}, Options(2)).status().code(), absl::StatusCode::kInvalidArgument);
  ClusteringOptions bad = Options(0);
  EXPECT_EQ(ClusterByLocation(x, std::vector<BucketKey>(3), bad).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad = Options(2);
  bad.grid_px = 0;
  EXPECT_EQ(ClusterByLocation(x, std::vector<BucketKey>(3), bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace headtrack
