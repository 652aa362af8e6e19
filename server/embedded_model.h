// The built-in "default" model that a bare headtrackd serves: trained at startup from the
// simulator's "quick" preset with fixed seeds, so every start serves the same model.
// Thread safety: reentrant; blocks for the training time (a few seconds), so call it off the
// serving threads.
// Errors: the simulator's and trainer's errors, unchanged.
#ifndef HEADTRACK_SERVER_EMBEDDED_MODEL_H_
#define HEADTRACK_SERVER_EMBEDDED_MODEL_H_

#include <memory>

#include "absl/status/statusor.h"
#include "core/model.h"

namespace headtrack::server {

inline constexpr char kEmbeddedModelName[] = "default";
inline constexpr char kEmbeddedPreset[] = "quick";
inline constexpr uint64_t kEmbeddedSeed = 1;

// `threads` simulator and trainer threads (>= 1); the result does not depend on it.
absl::StatusOr<std::shared_ptr<const Model>> TrainEmbeddedModel(int threads);

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_EMBEDDED_MODEL_H_
