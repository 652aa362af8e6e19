// The headtrack-sequence v1 directory format (formats.md section 1): reading and writing.
// Thread safety: SequenceReader is immutable after Open() and safe to read from many threads;
// SequenceWriter is not thread-safe.
// Errors: InvalidArgument for malformed content, NotFound for a missing file or directory; every
// message names the file (and the row of labels.csv where there is one).
#ifndef HEADTRACK_CORE_SEQUENCE_H_
#define HEADTRACK_CORE_SEQUENCE_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

// The contents of sequence.json.
struct SequenceInfo {
  int width = 64;
  int height = 64;
  double fps = 30.0;
  double depth_unit_m = 0.001;
  Intrinsics intrinsics;
  std::string subject;  // optional; empty when absent
  std::string sensor;   // optional; empty when absent
  // Unknown top-level keys, kept verbatim (serialized JSON values) so copies preserve them.
  std::map<std::string, std::string> extra_json;
};

// Reads a sequence directory. Frames are decoded on demand.
class SequenceReader {
 public:
  // Opens `dir`: parses sequence.json, counts depth/NNNNNN.png (numbered from 0, no gaps) and
  // parses labels.csv when present. Does not decode frames.
  static absl::StatusOr<SequenceReader> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return num_frames_; }
  bool has_labels() const { return !labels_.empty(); }
  // One label per frame, indexed by frame number; empty when the sequence is unlabelled.
  const std::vector<FrameLabel>& labels() const { return labels_; }

  // Decodes frame `index` to metres. Fails if the PNG is malformed, not 16-bit gray, or its size
  // disagrees with sequence.json.
  absl::StatusOr<DepthImage> ReadFrame(int index) const;
  absl::StatusOr<DepthImage16> ReadFrameRaw(int index) const;

  std::string FramePath(int index) const;

 private:
  std::string dir_;
  SequenceInfo info_;
  int num_frames_ = 0;
  std::vector<FrameLabel> labels_;
};

// Writes a sequence directory. Frames must be written in order, then Finish() writes
// sequence.json and labels.csv (when any label was given).
class SequenceWriter {
 public:
  // Creates `dir` and `dir/depth`. Fails if `dir` exists and is not empty.
  static absl::StatusOr<std::unique_ptr<SequenceWriter>> Create(const std::string& dir,
                                                                const SequenceInfo& info);

  // Quantizes metres by info.depth_unit_m (invalid -> 0, clamped to 65535) and writes the next frame.
  absl::Status WriteFrame(const DepthImage& depth_m);
  absl::Status WriteFrameRaw(const DepthImage16& raw);
  // Records the label of the most recently written frame (label.frame is overwritten).
  absl::Status SetLabel(const FrameLabel& label);
  absl::Status Finish();

  int frames_written() const { return frames_written_; }

 private:
  SequenceWriter(std::string dir, SequenceInfo info) : dir_(std::move(dir)), info_(std::move(info)) {}
  std::string dir_;
  SequenceInfo info_;
  int frames_written_ = 0;
  std::vector<FrameLabel> labels_;
  bool finished_ = false;
};

// labels.csv and results CSV (formats.md sections 1 and 2). `path` is used in error messages.
absl::StatusOr<std::vector<FrameLabel>> ParseLabelsCsv(const std::string& text, const std::string& path);
std::string FormatLabelsCsv(const std::vector<FrameLabel>& labels);
absl::StatusOr<std::vector<TrackResult>> ParseResultsCsv(const std::string& text, const std::string& path);
std::string FormatResultsCsv(const std::vector<TrackResult>& results);

// sequence.json.
absl::StatusOr<SequenceInfo> ParseSequenceJson(const std::string& text, const std::string& path);
std::string FormatSequenceJson(const SequenceInfo& info);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SEQUENCE_H_
