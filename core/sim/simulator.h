// `headtrack simulate` in memory: renders labelled time-of-flight depth movies of a seated person
// (procedural or scanned head, neck, torso, arms, hands) in a cluttered room. This header is the
// simulator's public entry point; it also brings in presets, difficulty statistics and montages.
// Thread safety: Simulate() is a pure function of its spec (it may use worker threads internally;
// results never depend on scheduling), safe to call from many threads at once.
// Errors: InvalidArgument for a bad spec or a malformed head mesh, NotFound for a missing mesh.
#ifndef HEADTRACK_CORE_SIM_SIMULATOR_H_
#define HEADTRACK_CORE_SIM_SIMULATOR_H_

#include "absl/status/statusor.h"
#include "core/sim/difficulty.h"
#include "core/sim/montage.h"
#include "core/sim/presets.h"
#include "core/sim/spec.h"

namespace headtrack::sim {

// Renders one movie. The same spec gives bit-identical output for any `num_threads` >= 1.
//
// Labels (formats.md): the window is the bounding box of the projected head mesh vertices (head
// and hair, not the neck) clipped to the image; the head centre is the head model's origin in
// camera coordinates (see head_model.h); yaw, pitch and roll are the head's absolute orientation.
// `visible` means at least one pixel's centre sample shows the head and the clipped window is not
// empty; otherwise the window is left empty (centre and orientation are still given).
// `num_threads` must be in 1..kMaxSimulationThreads.
inline constexpr int kMaxSimulationThreads = 256;
absl::StatusOr<SimulatedSequence> Simulate(const SequenceSpec& spec, int num_threads = 1);

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_SIMULATOR_H_
