#include "core/clustering.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"

namespace headtrack {
namespace {

// Uniform double in [0, 1) from a 64-bit engine, identical on every standard library.
double Uniform(std::mt19937_64& rng) { return (rng() >> 11) * (1.0 / 9007199254740992.0); }

// Squared distances of every row of x to every row of c: n x k.
Eigen::MatrixXf SquaredDistances(const Eigen::MatrixXf& x, const Eigen::MatrixXf& c) {
  Eigen::MatrixXf d = -2.0f * x * c.transpose();
  d.colwise() += x.rowwise().squaredNorm();
  d.rowwise() += c.rowwise().squaredNorm().transpose();
  return d.cwiseMax(0.0f);
}

// The squared distance of every row of x to `c`: (x.rowwise() - c).rowwise().squaredNorm(), with
// each row's terms added in the same order (column 0 first), so bit for bit the same, but read
// column by column: x is column-major, and a row-by-row walk strides through memory (it was most
// of the k-means++ seeding's time on large buckets).
void RowDistancesTo(const Eigen::MatrixXf& x, const Eigen::RowVectorXf& c, Eigen::VectorXf* out) {
  const Eigen::Index n = x.rows(), dims = x.cols();
  out->resize(n);
  if (dims == 0) {
    out->setZero();
    return;
  }
  float* acc = out->data();
  const float* col = x.data();
  const float c0 = c[0];
  for (Eigen::Index i = 0; i < n; ++i) {
    const float t = col[i] - c0;
    acc[i] = t * t;
  }
  for (Eigen::Index d = 1; d < dims; ++d) {
    col = x.data() + d * n;
    const float cd = c[d];
    for (Eigen::Index i = 0; i < n; ++i) {
      const float t = col[i] - cd;
      acc[i] += t * t;
    }
  }
}

Eigen::MatrixXf KMeansPlusPlus(const Eigen::MatrixXf& x, int k, std::mt19937_64& rng) {
  const int n = static_cast<int>(x.rows());
  Eigen::MatrixXf c(k, x.cols());
  int first = static_cast<int>(Uniform(rng) * n);
  c.row(0) = x.row(first);
  Eigen::VectorXf best, next;
  RowDistancesTo(x, c.row(0), &best);
  for (int j = 1; j < k; ++j) {
    const double total = best.cast<double>().sum();
    int pick = 0;
    if (total <= 0) {
      pick = static_cast<int>(Uniform(rng) * n);
    } else {
      double target = Uniform(rng) * total, acc = 0;
      for (pick = 0; pick < n - 1; ++pick) {
        acc += best[pick];
        if (acc > target) break;
      }
    }
    c.row(j) = x.row(pick);
    RowDistancesTo(x, c.row(j), &next);
    best = best.cwiseMin(next);
  }
  return c;
}

// Lloyd iterations from `centres`; fills `assign`. Empty clusters keep their centre.
void Lloyd(const Eigen::MatrixXf& x, Eigen::MatrixXf* centres, std::vector<int>* assign, int iterations) {
  const int n = static_cast<int>(x.rows());
  const int k = static_cast<int>(centres->rows());
  assign->assign(n, 0);
  // Both loops below walk the column-major matrices column by column, and give what walking them
  // row by row gives (d.row(i).minCoeff's first smallest centre; each sum added in the order of i).
  std::vector<float> nearest(n);
  std::vector<int> which(n);
  for (int it = 0; it < std::max(1, iterations); ++it) {
    const Eigen::MatrixXf d = SquaredDistances(x, *centres);
    const float* first = d.data();
    for (int i = 0; i < n; ++i) {
      nearest[i] = first[i];
      which[i] = 0;
    }
    for (int j = 1; j < k; ++j) {
      const float* col = d.data() + static_cast<Eigen::Index>(j) * n;
      for (int i = 0; i < n; ++i) {
        if (col[i] < nearest[i]) {
          nearest[i] = col[i];
          which[i] = j;
        }
      }
    }
    bool changed = it == 0;
    for (int i = 0; i < n; ++i) {
      if ((*assign)[i] != which[i]) changed = true;
      (*assign)[i] = which[i];
    }
    Eigen::MatrixXf sum = Eigen::MatrixXf::Zero(k, x.cols());
    std::vector<int> count(k, 0);
    for (int i = 0; i < n; ++i) ++count[(*assign)[i]];
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      const float* xc = x.data() + c * n;
      float* sc = sum.data() + c * k;
      for (int i = 0; i < n; ++i) sc[(*assign)[i]] += xc[i];
    }
    for (int j = 0; j < k; ++j) {
      if (count[j] > 0) centres->row(j) = sum.row(j) / static_cast<float>(count[j]);
    }
    if (!changed) break;
  }
}

}  // namespace

absl::Status ClusteringOptions::Validate() const {
  if (!(grid_px > 0)) return absl::InvalidArgumentError("clustering grid_px must be positive");
  if (!(depth_bin_m > 0)) return absl::InvalidArgumentError("clustering depth_bin_m must be positive");
  if (!(initial_k_fraction > 0 && initial_k_fraction <= 1)) {
    return absl::InvalidArgumentError("clustering initial_k_fraction must be in (0, 1]");
  }
  if (max_initial_k < 1) return absl::InvalidArgumentError("clustering max_initial_k must be >= 1");
  if (min_members < 1) return absl::InvalidArgumentError("clustering min_members must be >= 1");
  if (max_iterations < 1) return absl::InvalidArgumentError("clustering max_iterations must be >= 1");
  if (threads < 0 || threads > 256) {  // TrainerOptions' kMaxTrainingThreads
    return absl::InvalidArgumentError(absl::StrCat("clustering threads must be in 0..256, got ", threads));
  }
  return absl::OkStatus();
}

BucketKey MakeBucketKey(double cx, double cy, double depth_m, const ClusteringOptions& o) {
  return BucketKey{static_cast<int32_t>(std::floor(cx / o.grid_px)), static_cast<int32_t>(std::floor(cy / o.grid_px)),
                   static_cast<int32_t>(std::floor(depth_m / o.depth_bin_m))};
}

std::vector<Cluster> IterativeKMeans(const Eigen::MatrixXf& x, const ClusteringOptions& o, uint64_t seed) {
  const int n = static_cast<int>(x.rows());
  std::vector<Cluster> out;
  if (n == 0) return out;
  std::vector<int> assign(n, 0);
  Eigen::MatrixXf centres;
  if (n < o.min_members || n == 1) {
    centres = x.colwise().mean();
  } else {
    std::mt19937_64 rng(seed);
    int k = std::clamp(static_cast<int>(std::ceil(o.initial_k_fraction * n)), 1, std::min(n, o.max_initial_k));
    // Every cluster must be able to reach min_members.
    k = std::min(k, std::max(1, n / o.min_members));
    centres = KMeansPlusPlus(x, k, rng);
    while (true) {
      Lloyd(x, &centres, &assign, o.max_iterations);
      std::vector<int> count(centres.rows(), 0);
      for (int a : assign) ++count[a];
      std::vector<int> keep;
      for (int j = 0; j < centres.rows(); ++j) {
        if (count[j] >= o.min_members) keep.push_back(j);
      }
      if (static_cast<Eigen::Index>(keep.size()) == centres.rows()) break;
      if (keep.empty()) {
        centres = x.colwise().mean();
        continue;
      }
      Eigen::MatrixXf kept(keep.size(), x.cols());
      for (size_t j = 0; j < keep.size(); ++j) kept.row(j) = centres.row(keep[j]);
      centres = std::move(kept);
    }
  }
  if (centres.rows() == 1) assign.assign(n, 0);
  const Eigen::MatrixXf d = SquaredDistances(x, centres);
  out.resize(centres.rows());
  for (int i = 0; i < n; ++i) out[assign[i]].members.push_back(i);
  for (int j = 0; j < static_cast<int>(out.size()); ++j) {
    float best = std::numeric_limits<float>::infinity();
    for (int i : out[j].members) {
      if (d(i, j) < best) {
        best = d(i, j);
        out[j].representative = i;
      }
    }
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const Cluster& c) { return c.members.empty(); }), out.end());
  std::sort(out.begin(), out.end(), [](const Cluster& a, const Cluster& b) { return a.representative < b.representative; });
  return out;
}

absl::StatusOr<ClusteringResult> ClusterByLocation(const Eigen::MatrixXf& features, const std::vector<BucketKey>& keys,
                                                   const ClusteringOptions& options) {
  if (auto s = options.Validate(); !s.ok()) return s;
  if (static_cast<Eigen::Index>(keys.size()) != features.rows()) {
    return absl::InvalidArgumentError(
        absl::StrCat("clustering got ", features.rows(), " feature rows but ", keys.size(), " bucket keys"));
  }
  std::map<BucketKey, std::vector<int>> by_bucket;
  for (size_t i = 0; i < keys.size(); ++i) by_bucket[keys[i]].push_back(static_cast<int>(i));
  ClusteringResult result;
  std::vector<const std::vector<int>*> members;
  for (const auto& [key, idx] : by_bucket) {
    result.buckets.push_back(key);
    members.push_back(&idx);
  }
  const int nb = static_cast<int>(members.size());
  std::vector<std::vector<Cluster>> per_bucket(nb);
  std::atomic<int> next{0};
  auto work = [&]() {
    for (int b = next++; b < nb; b = next++) {
      const std::vector<int>& idx = *members[b];
      Eigen::MatrixXf x(idx.size(), features.cols());
      for (size_t i = 0; i < idx.size(); ++i) x.row(i) = features.row(idx[i]);
      const BucketKey& k = result.buckets[b];
      const uint64_t seed = options.seed * 0x9E3779B97F4A7C15ULL ^ (static_cast<uint64_t>(k.gx) * 73856093ULL) ^
                            (static_cast<uint64_t>(k.gy) * 19349663ULL) ^ (static_cast<uint64_t>(k.gz) * 83492791ULL);
      std::vector<Cluster> local = IterativeKMeans(x, options, seed);
      for (Cluster& c : local) {
        c.bucket = b;
        for (int& m : c.members) m = idx[m];
        c.representative = idx[c.representative];
      }
      per_bucket[b] = std::move(local);
    }
  };
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, nb));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (auto& v : per_bucket) {
    for (auto& c : v) result.clusters.push_back(std::move(c));
  }
  return result;
}

}  // namespace headtrack
