// Signature matching: the n representatives nearest a test signature by D, found by a scan of the
// model's structure-of-arrays table.
// Thread safety: pure functions of (model, signature); safe from any thread.
#ifndef HEADTRACK_CORE_MATCHER_H_
#define HEADTRACK_CORE_MATCHER_H_

#include <vector>

#include "core/model.h"
#include "core/signature.h"

namespace headtrack {

struct Match {
  int representative = -1;
  float distance = 0;  // D, with the window term when requested
};

struct MatchResult {
  // Head representatives in increasing D (ties by index), at most n.
  std::vector<Match> best;
  // Smallest D without the window term among head and among no-head representatives
  // (infinity when there is none).
  float best_head_no_window = 0;
  float best_no_head = 0;
};

// Linear scan over every representative.
void MatchLinear(const Model& model, const Signature& test, bool use_window, int n, MatchResult* out);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_MATCHER_H_
