// Reduction of an input depth frame of any size to a model's working resolution, and the mapping
// of windows and points between the two cameras.
// Thread safety: CameraMapping is an immutable value; Reduce() writes only to its output.
// Errors: InvalidArgument for empty frames or non-positive intrinsics.
#ifndef HEADTRACK_CORE_REDUCE_H_
#define HEADTRACK_CORE_REDUCE_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

// Maps pixels of an input camera to the working camera through the intrinsics: both cameras share
// the optical centre and axis, so u_work = (u_in - cx_in) * fx_work / fx_in + cx_work.
class CameraMapping {
 public:
  static absl::StatusOr<CameraMapping> Create(int input_width, int input_height, const Intrinsics& input,
                                              int work_width, int work_height, const Intrinsics& work);

  int input_width() const { return in_w_; }
  int input_height() const { return in_h_; }
  int work_width() const { return work_w_; }
  int work_height() const { return work_h_; }
  const Intrinsics& input_intrinsics() const { return in_; }
  const Intrinsics& work_intrinsics() const { return work_; }
  // True when the input already is the working camera (no resampling needed).
  bool identity() const { return identity_; }

  Window WorkToInput(const Window& w) const;
  Window InputToWork(const Window& w) const;

  // Reduces `input` (metres) to the working resolution. Each working pixel averages the valid
  // input pixels of its footprint; where the footprint straddles a depth edge (spread above
  // `edge_m`) only the pixels within `edge_m` of the nearest one are averaged, so no flying
  // pixels are invented. A working pixel needs at least `min_valid_fraction` of its footprint
  // valid, else it is 0.
  void Reduce(const DepthImage& input, DepthImage* work, float edge_m = 0.10f,
              float min_valid_fraction = 0.25f) const;

 private:
  int in_w_ = 0, in_h_ = 0, work_w_ = 0, work_h_ = 0;
  Intrinsics in_, work_;
  bool identity_ = false;
  // Footprint of each working column/row in input pixels: [begin, end).
  std::vector<int> col_begin_, col_end_, row_begin_, row_end_;
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_REDUCE_H_
