// The built-in "default" model that a bare headtrackd serves: trained at startup from a simulator
// preset with fixed seeds, so every start serves the same model. "paper" (the default) learns the
// paper preset's movies of subjects s01 to s06, about 1,800 frames in a few seconds, and leaves s07
// and s08 unseen for demonstrations; "quick" learns 3 short movies in well under a second.
// Thread safety: reentrant; blocks for the training time (a few seconds), so call it off the
// serving threads.
// Errors: the simulator's and trainer's errors, unchanged; Cancelled soon after `*cancel` becomes
// true (checked between simulated movies and throughout training).
#ifndef HEADTRACK_SERVER_EMBEDDED_MODEL_H_
#define HEADTRACK_SERVER_EMBEDDED_MODEL_H_

#include <atomic>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/model.h"

namespace headtrack::server {

inline constexpr char kEmbeddedModelName[] = "default";
inline constexpr char kEmbeddedPreset[] = "paper";
inline constexpr uint64_t kEmbeddedSeed = 1;

// `threads` simulator and trainer threads (>= 1); the result does not depend on it.
// InvalidArgument for a preset other than "paper" or "quick". `cancel` may be null.
absl::StatusOr<std::shared_ptr<const Model>> TrainEmbeddedModel(int threads, const std::string& preset = kEmbeddedPreset,
                                                                const std::atomic<bool>* cancel = nullptr);

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_EMBEDDED_MODEL_H_
