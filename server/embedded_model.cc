#include "server/embedded_model.h"

#include <algorithm>
#include <vector>

#include "core/sim/simulator.h"
#include "core/status_macros.h"
#include "core/trainer.h"

namespace headtrack::server {

absl::StatusOr<std::shared_ptr<const Model>> TrainEmbeddedModel(int threads, const std::string& preset,
                                                                const std::atomic<bool>* cancel) {
  threads = std::max(threads, 1);
  if (preset != "paper" && preset != "quick") {
    return absl::InvalidArgumentError("the embedded model preset must be paper or quick, got '" + preset + "'");
  }
  HT_ASSIGN_OR_RETURN(const std::vector<sim::SequenceSpec> specs, sim::PresetSpecs(preset, kEmbeddedSeed));
  std::vector<LabelledSequence> sequences;
  sequences.reserve(specs.size());
  for (const sim::SequenceSpec& spec : specs) {
    if (preset == "paper" && (spec.subject == "s07" || spec.subject == "s08")) continue;
    if (cancel != nullptr && cancel->load()) return absl::CancelledError("training cancelled");
    HT_ASSIGN_OR_RETURN(sim::SimulatedSequence simulated, sim::Simulate(spec, threads));
    sequences.push_back(std::move(simulated.seq));
  }
  std::vector<const LabelledSequence*> use;
  for (const LabelledSequence& s : sequences) use.push_back(&s);
  TrainerOptions options;
  options.threads = threads;
  options.clustering.threads = threads;
  return TrainModel(use, options, nullptr, cancel);
}

}  // namespace headtrack::server
