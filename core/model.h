// The trained cluster model: representatives (signatures, reduced images, labels), the options
// they were built with, the working camera and a training summary. Immutable once built.
// Thread safety: a Model is immutable; share it as std::shared_ptr<const Model> across threads.
// Errors: Load()/Parse() return InvalidArgument for a corrupt, truncated or foreign file (bad
// magic, unknown version, checksum mismatch, implausible sizes), NotFound for a missing file.
#ifndef HEADTRACK_CORE_MODEL_H_
#define HEADTRACK_CORE_MODEL_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/correlation.h"
#include "core/distance.h"
#include "core/segmentation.h"
#include "core/signature.h"
#include "core/types.h"

namespace headtrack {

// One kept cluster member: the frame nearest its cluster centre.
struct Representative {
  Signature signature;  // rows/cols are not kept; the bits are
  // A frame without a visible head: it votes "no head here" and proposes no window.
  bool negative = false;
  // The representative's image inside its window (working resolution). Correlation reads only
  // these pixels, so the rest of the image is not stored.
  Patch patch;
  // ComputePatchStats(patch): filled in by Model::Create (whatever the caller put here).
  PatchStats patch_stats;
  // Where the head centre sits relative to the window, learned from the labels:
  // u = window centre + head_du * window width, v likewise, z = surface depth + head_dz_m.
  float head_du = 0, head_dv = 0, head_dz_m = 0;
  // The robust surface depth inside the window (SurfaceDepth), so a candidate's window can be
  // rescaled to the depth of the test head.
  float surface_m = 0;
  bool has_orientation = false;
  Orientation orientation;
  // Provenance: which training sequence and frame, and which location bucket.
  int32_t source_sequence = -1, source_frame = -1, bucket = -1;
};

struct TrainingSummary {
  int64_t sequences = 0;
  int64_t frames = 0;
  int64_t visible_frames = 0;
  int64_t location_buckets = 0;
  int64_t representatives = 0;
  int64_t negative_representatives = 0;
  double train_seconds = 0;
  std::string subjects;  // comma-separated
  std::string created_by = "headtrack";
};

// Everything a tracker needs to reproduce training-time processing.
struct ModelConfig {
  int working_width = 64;
  int working_height = 64;
  Intrinsics working_intrinsics;
  SegmentationOptions segmentation;
  SignatureOptions signature;
  DistanceOptions distance;
  // Default surface-to-centre depth offset, used when labels carried no 3D centre.
  double default_head_dz_m = 0.09;
  bool has_orientation = false;
  // Chooses the person's components during segmentation; absent means "largest component".
  std::optional<PersonClassifier> person_classifier;
  // Free-form "key=value" lines describing the training options, for people reading the file.
  std::string training_options_text;
};

class Model {
 public:
  static inline constexpr uint32_t kFormatVersion = 1;

  // Validates and builds a model. Fails on an empty representative set or inconsistent sizes.
  static absl::StatusOr<std::shared_ptr<const Model>> Create(ModelConfig config, TrainingSummary summary,
                                                             std::vector<Representative> reps);
  static absl::StatusOr<std::shared_ptr<const Model>> Load(const std::string& path);
  // `source` names the bytes in error messages.
  static absl::StatusOr<std::shared_ptr<const Model>> Parse(const std::string& bytes, const std::string& source);

  std::string Serialize() const;
  // Writes atomically (temp file, fsync, rename).
  absl::Status Save(const std::string& path) const;

  const ModelConfig& config() const { return config_; }
  const TrainingSummary& summary() const { return summary_; }
  const std::vector<Representative>& representatives() const { return reps_; }
  int profile_words() const { return profile_words_; }
  // A one-paragraph human description (size, representatives, summary).
  std::string Describe() const;
  // Bytes held by the representatives (signatures, patches, labels).
  size_t MemoryBytes() const;

  // Structure-of-arrays copy of the signatures for the distance scan (index = representative).
  struct ScanTable {
    std::vector<float> mean_cm, stddev_cm;
    std::vector<float> window;     // 4 per representative: x0 y0 x1 y1
    std::vector<uint64_t> bits;    // 4 * profile_words per representative: row pos, row neg, col pos, col neg
    std::vector<uint8_t> negative;
  };
  const ScanTable& scan() const { return scan_; }

 private:
  Model() = default;
  void BuildScanTable();

  ModelConfig config_;
  TrainingSummary summary_;
  std::vector<Representative> reps_;
  int profile_words_ = 1;
  ScanTable scan_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_MODEL_H_
