// A labelled depth movie held in memory: what training, tracking and evaluation consume.
// Thread safety: a plain value; safe to read from many threads.
// Errors: LoadSequence() returns the SequenceReader's errors unchanged; SaveSequence() the writer's.
#ifndef HEADTRACK_CORE_DATASET_H_
#define HEADTRACK_CORE_DATASET_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sequence.h"
#include "core/types.h"

namespace headtrack {

struct LabelledSequence {
  std::string name;            // e.g. the directory's base name
  SequenceInfo info;
  std::vector<DepthImage> frames;   // metres
  std::vector<FrameLabel> labels;   // empty when unlabelled, else one per frame
};

// Reads a whole headtrack-sequence directory into memory.
absl::StatusOr<LabelledSequence> LoadSequence(const std::string& dir);

// Writes `seq` as a headtrack-sequence directory (labels.csv only when labelled). Returns the
// SequenceWriter's errors, or InvalidArgument when labels is neither empty nor one per frame.
absl::Status SaveSequence(const LabelledSequence& seq, const std::string& dir);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_DATASET_H_
