// An exact, pruned replacement for MatchLinear: built once per Model, it returns exactly what the
// linear scan returns (same representatives, order, distances and no-window minima) while
// evaluating only the representatives that a triangle-inequality bound cannot rule out.
// Thread safety: a MatchIndex is immutable after Build(); Match() is const and may run on many
// threads at once. Errors: none at run time; Build() fails only on invalid options.
#ifndef HEADTRACK_CORE_MATCH_INDEX_H_
#define HEADTRACK_CORE_MATCH_INDEX_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/matcher.h"
#include "core/model.h"
#include "core/signature.h"

namespace headtrack {

struct MatchIndexOptions {
  // Average number of representatives per group. Each query measures D to every group centre,
  // then only the members whose bound reaches the current n-th best. 32 suits 0.5k to 100k
  // representatives of 64x64 models.
  int members_per_group = 32;

  absl::Status Validate() const;
};

// What one Match() did, for tests and benchmarks.
struct MatchIndexStats {
  int64_t centres_measured = 0;   // D to a group centre (each is also a representative)
  int64_t members_measured = 0;   // other representatives whose D was computed
  int64_t groups_skipped = 0;     // groups ruled out as a whole
};

class MatchIndex {
 public:
  // Indexes every representative of `model`, which the index keeps alive. Build time grows as
  // (representatives^2 / members_per_group): about 1 s for 100k representatives.
  static absl::StatusOr<std::shared_ptr<const MatchIndex>> Build(std::shared_ptr<const Model> model,
                                                                 MatchIndexOptions options = {});

  // The index of `model` with default options, built on first use and shared while anyone holds
  // it: every Tracker of one model gets the same index. Never null.
  static std::shared_ptr<const MatchIndex> Shared(const std::shared_ptr<const Model>& model);

  // Exactly MatchLinear(model(), test, use_window, n, out). `stats` may be null.
  void Match(const Signature& test, bool use_window, int n, MatchResult* out,
             MatchIndexStats* stats = nullptr) const;

  const Model& model() const { return *model_; }
  // Bytes held by the index (its reordered copy of the scan table and the groups).
  size_t MemoryBytes() const;

  // One metric tree level over a subset of the representatives (head or no-head). Public only so
  // that match_index.cc's free functions can read it.
  struct Partition {
    // Members in group order, each group's centre first and the rest by increasing D0 to it.
    std::vector<float> mean_cm, stddev_cm, window;  // window: 4 per member
    std::vector<uint64_t> bits;                     // 4 * profile words per member, as ScanTable
    std::vector<int32_t> representative;            // index into the model
    std::vector<float> to_centre;                   // D0 (no window term) to the group centre
    // Group g holds members [begin[g], begin[g + 1]); its non-centre members lie at D0 in
    // [min_radius[g], max_radius[g]] from its centre (both 0 when it has none).
    std::vector<int32_t> begin;
    std::vector<float> min_radius, max_radius;
    int groups() const { return static_cast<int>(begin.size()) - 1; }
  };

 private:
  MatchIndex() = default;

  std::shared_ptr<const Model> model_;
  MatchIndexOptions options_;
  Partition heads_, no_heads_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_MATCH_INDEX_H_
