// Stage 2: knowledge-based clustering (algorithm.md section 2): bucket by head location, then
// iterative k-means inside each bucket that drops clusters with too few members.
// Thread safety: ClusterByLocation() is a pure function of its inputs; it may use several threads
// internally, and its result does not depend on how they are scheduled.
// Errors: InvalidArgument for bad options or inconsistent feature sizes.
#ifndef HEADTRACK_CORE_CLUSTERING_H_
#define HEADTRACK_CORE_CLUSTERING_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"

namespace headtrack {

struct ClusteringOptions {
  // Location buckets: the window centre quantized to grid_px working pixels, and the head depth
  // to depth_bin_m. A finer grid keeps more distinct locations (the paper kept 274).
  double grid_px = 4.0;
  double depth_bin_m = 0.15;
  // k-means starts with k = ceil(initial_k_fraction * bucket size): "a relatively large k".
  double initial_k_fraction = 0.8;
  // ... but at most this many, so that a crowded bucket costs O(n k) rather than O(n^2): with
  // 100k training frames some buckets hold thousands of near-duplicate frames. No bucket of the
  // paper preset reaches 256; 64 cut into them and cost 3D accuracy.
  int max_initial_k = 256;
  // Clusters with fewer members are eliminated, lowering k, until every cluster has at least this
  // many. A bucket smaller than this becomes a single cluster of all its frames, so that every
  // location is kept.
  int min_members = 2;
  // Lloyd iterations per k-means run.
  int max_iterations = 15;
  // Seed of the k-means++ initialization.
  uint64_t seed = 1;
  // Worker threads; 0 means std::thread::hardware_concurrency().
  int threads = 0;

  absl::Status Validate() const;
};

// A location bucket key: quantized window centre and depth.
struct BucketKey {
  int32_t gx = 0, gy = 0, gz = 0;
  bool operator<(const BucketKey& o) const {
    return gx != o.gx ? gx < o.gx : gy != o.gy ? gy < o.gy : gz < o.gz;
  }
  bool operator==(const BucketKey& o) const { return gx == o.gx && gy == o.gy && gz == o.gz; }
};

BucketKey MakeBucketKey(double center_x_px, double center_y_px, double depth_m, const ClusteringOptions& options);

struct Cluster {
  int bucket = 0;                // index into ClusteringResult::buckets
  std::vector<int> members;      // sample indices
  int representative = -1;       // the member nearest the cluster centre
};

struct ClusteringResult {
  std::vector<BucketKey> buckets;  // sorted
  std::vector<Cluster> clusters;   // ordered by bucket, then by representative index
};

// `features` holds one sample per row; `keys[i]` is sample i's bucket.
absl::StatusOr<ClusteringResult> ClusterByLocation(const Eigen::MatrixXf& features,
                                                   const std::vector<BucketKey>& keys,
                                                   const ClusteringOptions& options);

// Iterative k-means on the rows of `x` (exposed for tests): returns clusters of row indices, each
// with at least min(min_members, rows) members.
std::vector<Cluster> IterativeKMeans(const Eigen::MatrixXf& x, const ClusteringOptions& options, uint64_t seed);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_CLUSTERING_H_
