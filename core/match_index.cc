#include "core/match_index.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"

// D0 below is the metric D without the window term: a weighted sum of |dm|, |dsigma| and two L1
// distances between sign vectors. The index is one level of a metric tree: groups of members
// around a centre with each member's D0 to it stored, so that the triangle inequality
//   D(test, x) >= D0(test, x) >= |D0(test, centre) - D0(x, centre)|
// rules members out without touching their bits. Every D that is reported is computed with the
// same float expression, in the same order, as MatchLinear, so the results are bit-identical.

// Hot loops compiled twice, with and without the popcnt instruction, and picked at load time by an
// ifunc resolver. ThreadSanitizer instruments that resolver too, and it then runs before the
// sanitizer's runtime is set up and crashes the program at start, so a TSan build keeps one version.
#if defined(__SANITIZE_THREAD__)
#define HT_TSAN_BUILD 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define HT_TSAN_BUILD 1
#endif
#endif
#ifdef HT_TSAN_BUILD
#define HT_POPCNT_CLONES
#else
#define HT_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#endif

namespace headtrack {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Computed D0 values differ from the exact metric by a few float roundings (about 1e-6 relative);
// every bound is lowered by this much more, relative to the values it was made from.
constexpr float kSlack = 1e-4f;

struct Weights {
  float k1, k2, k3, k4, k5;
  int words;
};

// A signature in the scan table's layout.
struct Probe {
  float mean_cm, stddev_cm;
  float window[4];
  uint64_t bits[4 * kProfileWords];
};

Probe ProbeOf(const Signature& s, int words) {
  Probe p;
  p.mean_cm = s.mean_cm;
  p.stddev_cm = s.stddev_cm;
  p.window[0] = static_cast<float>(s.window.x0);
  p.window[1] = static_cast<float>(s.window.y0);
  p.window[2] = static_cast<float>(s.window.x1);
  p.window[3] = static_cast<float>(s.window.y1);
  for (int w = 0; w < words; ++w) {
    p.bits[0 * words + w] = s.row_bits.pos[w];
    p.bits[1 * words + w] = s.row_bits.neg[w];
    p.bits[2 * words + w] = s.col_bits.pos[w];
    p.bits[3 * words + w] = s.col_bits.neg[w];
  }
  return p;
}

// D0 exactly as MatchLinear computes it (same operations, same order). Forced inline so that each
// clone of the callers below gets its own popcnt code.
[[gnu::always_inline]] inline float NoWindowDistance(const Weights& k, const Probe& q, float mean_cm, float stddev_cm, const uint64_t* b) {
  const int words = k.words;
  int rows = 0, cols = 0;
  for (int w = 0; w < words; ++w) {
    const uint64_t rp = b[w], rn = b[words + w], cp = b[2 * words + w], cn = b[3 * words + w];
    const uint64_t trp = q.bits[w], trn = q.bits[words + w];
    const uint64_t tcp = q.bits[2 * words + w], tcn = q.bits[3 * words + w];
    rows += __builtin_popcountll((rp | rn) ^ (trp | trn)) + 2 * __builtin_popcountll((rp & trn) | (rn & trp));
    cols += __builtin_popcountll((cp | cn) ^ (tcp | tcn)) + 2 * __builtin_popcountll((cp & tcn) | (cn & tcp));
  }
  return k.k1 * std::abs(q.mean_cm - mean_cm) + k.k2 * std::abs(q.stddev_cm - stddev_cm) + k.k4 * rows +
         k.k5 * cols;
}

// D0 + K3 * window term, exactly as MatchLinear adds it.
[[gnu::always_inline]] inline float WithWindow(const Weights& k, const Probe& q, float d0, const float* w) {
  const float a = q.window[0] - w[0], bb = q.window[1] - w[1], c = q.window[2] - w[2], e = q.window[3] - w[3];
  return d0 + k.k3 * std::sqrt(a * a + bb * bb + c * c + e * e);
}

// The n smallest (D, representative) pairs, kept sorted as MatchLinear keeps them.
void Insert(std::vector<Match>* best, int n, float d, int rep) {
  auto pos = std::upper_bound(best->begin(), best->end(), Match{rep, d}, [](const Match& x, const Match& y) {
    return x.distance < y.distance || (x.distance == y.distance && x.representative < y.representative);
  });
  best->insert(pos, Match{rep, d});
  if (static_cast<int>(best->size()) > n) best->pop_back();
}

[[gnu::always_inline]] inline void Offer(std::vector<Match>* best, int n, float d, int rep) {
  if (static_cast<int>(best->size()) == n) {
    const Match& last = best->back();
    if (!(d < last.distance || (d == last.distance && rep < last.representative))) return;
  }
  Insert(best, n, d, rep);
}

// Scratch for the group order, reused by each thread.
std::vector<uint64_t>& GroupOrderScratch() {
  thread_local std::vector<uint64_t> order;
  return order;
}
std::vector<float>& BoundScratch() {
  thread_local std::vector<float> b;
  return b;
}
std::vector<float>& CentreDistanceScratch() {
  thread_local std::vector<float> d;
  return d;
}

// Searches one partition. For heads (`best` not null): offers every member that may be among the
// n best by D and lowers *best_d0 to the smallest D0 seen. For no-heads (`best` null): only the
// smallest D0. Compiled twice (HT_POPCNT_CLONES).
HT_POPCNT_CLONES void SearchPartition(
    const MatchIndex::Partition& p, const Weights& k, const Probe& q, bool use_window, int n,
    std::vector<Match>* best, float* best_d0, MatchIndexStats* stats) {
  const int groups = p.groups();
  if (groups <= 0) return;
  const int stride = 4 * k.words;
  auto measure = [&](int j) __attribute__((always_inline)) -> float {
    const float d0 = NoWindowDistance(k, q, p.mean_cm[j], p.stddev_cm[j], &p.bits[static_cast<size_t>(j) * stride]);
    if (d0 < *best_d0) *best_d0 = d0;
    if (best) {
      const float d = use_window ? WithWindow(k, q, d0, &p.window[4 * static_cast<size_t>(j)]) : d0;
      Offer(best, n, d, p.representative[j]);
    }
    return d0;
  };
  // Every report is at least D0, so one threshold serves both the n best and the smallest D0.
  auto threshold = [&]() __attribute__((always_inline)) -> float {
    if (!best) return *best_d0;
    const float tau_n = static_cast<int>(best->size()) == n ? best->back().distance : kInf;
    return std::max(tau_n, *best_d0);
  };

  std::vector<float>& to_centre = CentreDistanceScratch();
  std::vector<float>& bound = BoundScratch();
  std::vector<uint64_t>& order = GroupOrderScratch();
  to_centre.resize(groups);
  bound.resize(groups);
  for (int g = 0; g < groups; ++g) {
    const float dc = measure(p.begin[g]);
    to_centre[g] = dc;
    const float slack = kSlack * (dc + p.max_radius[g] + 1.f);
    float lb = std::max(dc - p.max_radius[g], p.min_radius[g] - dc) - slack;
    if (p.begin[g + 1] - p.begin[g] <= 1) lb = kInf;  // nothing but the centre, already measured
    bound[g] = std::max(lb, 0.f);
  }
  if (stats) stats->centres_measured += groups;
  // The centres already give a threshold; only groups within it need ordering (the threshold
  // only falls from here on).
  const float after_centres = threshold();
  order.clear();
  for (int g = 0; g < groups; ++g) {
    if (bound[g] > after_centres) continue;
    // Non-negative floats order like their bit patterns: sort (bound, group) as one integer.
    uint32_t bits;
    std::memcpy(&bits, &bound[g], sizeof(bits));
    order.push_back((static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(g));
  }
  if (stats) stats->groups_skipped += groups - static_cast<int64_t>(order.size());
  std::sort(order.begin(), order.end());
  const int candidates = static_cast<int>(order.size());
  for (int o = 0; o < candidates; ++o) {
    const uint32_t lb_bits = static_cast<uint32_t>(order[o] >> 32);
    float lb;
    std::memcpy(&lb, &lb_bits, sizeof(lb));
    if (lb > threshold()) {
      if (stats) stats->groups_skipped += candidates - o;
      break;
    }
    const int g = static_cast<int>(order[o] & 0xffffffffu);
    const float dc = to_centre[g];
    const float slack = kSlack * (dc + p.max_radius[g] + 1.f);
    const int first = p.begin[g] + 1, end = p.begin[g + 1];
    const float* radius = p.to_centre.data();
    const int mid = static_cast<int>(std::lower_bound(radius + first, radius + end, dc) - radius);
    int measured = 0;
    // Members nearer the centre than the test: bound dc - r grows as r falls.
    for (int j = mid - 1; j >= first; --j) {
      if (dc - radius[j] - slack > threshold()) break;
      measure(j);
      ++measured;
    }
    // Members farther than the test: bound r - dc grows with r.
    for (int j = mid; j < end; ++j) {
      if (radius[j] - dc - slack > threshold()) break;
      measure(j);
      ++measured;
    }
    if (stats) stats->members_measured += measured;
  }
}

// D0 from representative `from` (a probe) to every listed member, into `out`.
HT_POPCNT_CLONES void DistancesFrom(const Weights& k, const Probe& from, const Model::ScanTable& t,
                                    const std::vector<int32_t>& members, std::vector<float>* out) {
  const int stride = 4 * k.words;
  for (size_t i = 0; i < members.size(); ++i) {
    const int r = members[i];
    (*out)[i] = NoWindowDistance(k, from, t.mean_cm[r], t.stddev_cm[r], &t.bits[static_cast<size_t>(r) * stride]);
  }
}

Probe ProbeOfScan(const Model::ScanTable& t, int r, int words) {
  Probe p;
  p.mean_cm = t.mean_cm[r];
  p.stddev_cm = t.stddev_cm[r];
  for (int c = 0; c < 4; ++c) p.window[c] = t.window[4 * static_cast<size_t>(r) + c];
  std::copy_n(&t.bits[static_cast<size_t>(r) * 4 * words], 4 * words, p.bits);
  return p;
}

// Groups `members` (representative indices) around centres chosen by farthest-point traversal,
// which covers outliers with their own centres so that no group's radius is huge.
MatchIndex::Partition BuildPartition(const Model& model, const Weights& k, const std::vector<int32_t>& members,
                                     int members_per_group) {
  MatchIndex::Partition p;
  const int m = static_cast<int>(members.size());
  p.begin.push_back(0);
  if (m == 0) return p;
  const Model::ScanTable& t = model.scan();
  const int groups = std::max(1, (m + members_per_group - 1) / members_per_group);
  std::vector<float> nearest(m, kInf), d(m);
  std::vector<int32_t> owner(m, 0), centres;
  int next = 0;  // the first member starts; then always the farthest from every centre so far
  for (int g = 0; g < groups; ++g) {
    centres.push_back(next);
    DistancesFrom(k, ProbeOfScan(t, members[next], k.words), t, members, &d);
    for (int i = 0; i < m; ++i) {
      if (d[i] < nearest[i]) {
        nearest[i] = d[i];
        owner[i] = g;
      }
    }
    nearest[next] = -1.f;  // a centre stays its own group's centre
    owner[next] = g;
    next = static_cast<int>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    if (!(nearest[next] > 0)) break;  // every member coincides with a centre
  }
  // Order: by group, centre first, then by D0 to the centre (ties by representative).
  std::vector<int32_t> order(m);
  for (int i = 0; i < m; ++i) order[i] = i;
  std::vector<uint8_t> is_centre(m, 0);
  for (int c : centres) is_centre[c] = 1;
  for (int c : centres) nearest[c] = 0.f;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (owner[a] != owner[b]) return owner[a] < owner[b];
    if (is_centre[a] != is_centre[b]) return is_centre[a] > is_centre[b];
    if (nearest[a] != nearest[b]) return nearest[a] < nearest[b];
    return members[a] < members[b];
  });
  const int stride = 4 * k.words;
  p.mean_cm.resize(m);
  p.stddev_cm.resize(m);
  p.window.resize(4 * static_cast<size_t>(m));
  p.bits.resize(static_cast<size_t>(m) * stride);
  p.representative.resize(m);
  p.to_centre.resize(m);
  p.begin.clear();
  for (int j = 0; j < m; ++j) {
    const int i = order[j];
    const int r = members[i];
    if (j == 0 || owner[i] != owner[order[j - 1]]) {
      p.begin.push_back(j);
      p.min_radius.push_back(kInf);
      p.max_radius.push_back(0.f);
    } else {
      p.min_radius.back() = std::min(p.min_radius.back(), nearest[i]);
      p.max_radius.back() = std::max(p.max_radius.back(), nearest[i]);
    }
    p.mean_cm[j] = t.mean_cm[r];
    p.stddev_cm[j] = t.stddev_cm[r];
    std::copy_n(&t.window[4 * static_cast<size_t>(r)], 4, &p.window[4 * static_cast<size_t>(j)]);
    std::copy_n(&t.bits[static_cast<size_t>(r) * stride], stride, &p.bits[static_cast<size_t>(j) * stride]);
    p.representative[j] = r;
    p.to_centre[j] = nearest[i];
  }
  for (float& r : p.min_radius) {
    if (r == kInf) r = 0.f;
  }
  p.begin.push_back(m);
  return p;
}

Weights WeightsOf(const Model& model) {
  const DistanceOptions& d = model.config().distance;
  return Weights{static_cast<float>(d.k1_mean),   static_cast<float>(d.k2_stddev), static_cast<float>(d.k3_window),
                 static_cast<float>(d.k4_rows),   static_cast<float>(d.k5_cols),   model.profile_words()};
}

bool Finite(const Signature& s, bool use_window) {
  if (!std::isfinite(s.mean_cm) || !std::isfinite(s.stddev_cm)) return false;
  if (!use_window) return true;
  for (double v : {s.window.x0, s.window.y0, s.window.x1, s.window.y1}) {
    if (!std::isfinite(static_cast<float>(v))) return false;
  }
  return true;
}

template <typename T>
size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

size_t PartitionBytes(const MatchIndex::Partition& p) {
  return Bytes(p.mean_cm) + Bytes(p.stddev_cm) + Bytes(p.window) + Bytes(p.bits) + Bytes(p.representative) +
         Bytes(p.to_centre) + Bytes(p.begin) + Bytes(p.min_radius) + Bytes(p.max_radius);
}

}  // namespace

absl::Status MatchIndexOptions::Validate() const {
  if (members_per_group < 1 || members_per_group > 1'000'000) {
    return absl::InvalidArgumentError(absl::StrCat("members_per_group must be in 1..1000000, not ", members_per_group));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<const MatchIndex>> MatchIndex::Build(std::shared_ptr<const Model> model,
                                                                    MatchIndexOptions options) {
  if (!model) return absl::InvalidArgumentError("MatchIndex::Build needs a model");
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  auto* index = new MatchIndex();
  std::shared_ptr<const MatchIndex> owned(index);
  index->model_ = std::move(model);
  index->options_ = options;
  const Model::ScanTable& t = index->model_->scan();
  std::vector<int32_t> heads, no_heads;
  for (size_t i = 0; i < t.negative.size(); ++i) (t.negative[i] ? no_heads : heads).push_back(static_cast<int32_t>(i));
  const Weights k = WeightsOf(*index->model_);
  index->heads_ = BuildPartition(*index->model_, k, heads, options.members_per_group);
  index->no_heads_ = BuildPartition(*index->model_, k, no_heads, options.members_per_group);
  return owned;
}

std::shared_ptr<const MatchIndex> MatchIndex::Shared(const std::shared_ptr<const Model>& model) {
  static std::mutex mu;
  // A live index keeps its model alive, so a live entry's key cannot name a reused address.
  static auto* cache = new std::map<const Model*, std::weak_ptr<const MatchIndex>>();
  std::lock_guard<std::mutex> lock(mu);
  for (auto it = cache->begin(); it != cache->end();) {
    it = it->second.expired() ? cache->erase(it) : std::next(it);
  }
  if (auto it = cache->find(model.get()); it != cache->end()) {
    if (std::shared_ptr<const MatchIndex> index = it->second.lock()) return index;
  }
  // Default options are valid, so Build cannot fail here.
  std::shared_ptr<const MatchIndex> index = *Build(model);
  (*cache)[model.get()] = index;
  return index;
}

void MatchIndex::Match(const Signature& test, bool use_window, int n, MatchResult* out,
                       MatchIndexStats* stats) const {
  if (!Finite(test, use_window)) {
    // Comparisons with NaN order nothing; the linear scan defines what that gives.
    MatchLinear(*model_, test, use_window, n, out);
    return;
  }
  const Weights k = WeightsOf(*model_);
  const Probe q = ProbeOf(test, k.words);
  out->best.clear();
  out->best_head_no_window = kInf;
  out->best_no_head = kInf;
  n = std::max(n, 1);
  out->best.reserve(n + 1);
  SearchPartition(heads_, k, q, use_window, n, &out->best, &out->best_head_no_window, stats);
  SearchPartition(no_heads_, k, q, use_window, n, nullptr, &out->best_no_head, stats);
}

size_t MatchIndex::MemoryBytes() const { return sizeof(*this) + PartitionBytes(heads_) + PartitionBytes(no_heads_); }

}  // namespace headtrack
