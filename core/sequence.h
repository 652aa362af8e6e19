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
  // parses labels.csv when present. Does not decode frames. NotFound when the directory, sequence.json,
  // depth/ or a frame in the numbering is missing; InvalidArgument when there are no frames, a .png in
  // depth/ is misnamed, labels.csv has not exactly one row per frame, or a visible window is not
  // clipped to the picture. Files in depth/ not ending in .png are ignored.
  static absl::StatusOr<SequenceReader> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return num_frames_; }
  bool has_labels() const { return !labels_.empty(); }
  // One label per frame, indexed by frame number; empty when the sequence is unlabelled.
  const std::vector<FrameLabel>& labels() const { return labels_; }

  // Decodes frame `index` to metres. Fails if the PNG is malformed, not 16-bit gray, or its size
  // disagrees with sequence.json (InvalidArgument naming the frame file); OutOfRange for a bad index.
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
  // Creates `dir` and `dir/depth`. AlreadyExists if `dir` exists and is not empty; InvalidArgument
  // if `info` fails ValidateSequenceInfo().
  static absl::StatusOr<std::unique_ptr<SequenceWriter>> Create(const std::string& dir,
                                                                const SequenceInfo& info);

  // Quantizes metres by info.depth_unit_m (invalid -> 0, clamped to 65535) and writes the next frame.
  // InvalidArgument when the size differs from info; FailedPrecondition after Finish().
  absl::Status WriteFrame(const DepthImage& depth_m);
  absl::Status WriteFrameRaw(const DepthImage16& raw);
  // Records the label of the most recently written frame (label.frame is overwritten). A visible
  // window is clipped to the picture; InvalidArgument when it has x1 < x0, y1 < y0, no area inside the
  // picture, or any value is non-finite. FailedPrecondition before the first frame.
  absl::Status SetLabel(const FrameLabel& label);
  // Writes labels.csv when any label was set (frames never labelled get visible = 0), then
  // sequence.json. FailedPrecondition when no frame was written or when called twice.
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

// labels.csv and results CSV (formats.md sections 1 and 2). `path` is used in error messages, which
// read "<path>: line N: ..." for a bad row (the header is line 1).
// Written precision: windows %.4f px, positions %.5f m, angles %.3f deg, confidence %.4f. Values must be
// finite: a non-finite one is written as "nan"/"inf", which the parsers reject.
//
// ParseLabelsCsv: rows must number the frames 0, 1, 2, ... in order; visible is 0 or 1; a visible row
// has a window with x0 <= x1 and y0 <= y1, an invisible row has empty window fields; the head position
// and the orientation are each all given or all empty. Fields may carry surrounding spaces.
absl::StatusOr<std::vector<FrameLabel>> ParseLabelsCsv(const std::string& text, const std::string& path);
// Writes label.frame as given; the window only when visible.
std::string FormatLabelsCsv(const std::vector<FrameLabel>& labels);
// ParseResultsCsv: frames are non-negative and strictly increasing; the window (required) and the head
// position (optional) appear only when status is tracking; the orientation is optional in any status;
// confidence is required and in [0, 1].
absl::StatusOr<std::vector<TrackResult>> ParseResultsCsv(const std::string& text, const std::string& path);
// Writes the window and position only when tracking; clamps confidence into [0, 1] (NaN becomes 0).
std::string FormatResultsCsv(const std::vector<TrackResult>& results);

// sequence.json. "format" must be "headtrack-sequence" and "version" 1; width and height are integers
// in 1..32768; fps, depth_unit_m, fx_px and fy_px are positive; subject and sensor are optional strings.
// Unknown top-level keys land in extra_json with their exact source text.
absl::StatusOr<SequenceInfo> ParseSequenceJson(const std::string& text, const std::string& path);
// Pretty-printed, two-space indent; subject/sensor only when non-empty; extra_json values verbatim
// (they must be valid JSON; keys that shadow a standard key are skipped).
std::string FormatSequenceJson(const SequenceInfo& info);
// The checks ParseSequenceJson applies to values, for an info built in code; also rejects extra_json
// values that are not valid JSON. InvalidArgument on failure.
absl::Status ValidateSequenceInfo(const SequenceInfo& info);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SEQUENCE_H_
