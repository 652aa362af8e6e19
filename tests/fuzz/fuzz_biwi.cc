// Fuzz target: the Biwi Kinect Head Pose readers (core/biwi.h): depth.cal (ParseBiwiCalibration),
// frame_N_depth.bin (DecodeBiwiDepth), frame_N_pose.txt (ParseBiwiPoseText) and frame_N_pose.bin
// (DecodeBiwiPoseBin). Every input goes through all four; the corpus holds real files of each kind.
// Property: each reader rejects with InvalidArgument or returns values inside its documented limits.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/biwi.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

void CheckPose(const absl::StatusOr<headtrack::BiwiPose>& pose) {
  if (!pose.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(pose.status()), pose.status().ToString());
    return;
  }
  HT_FUZZ_CHECK(pose->head.z_m > 0 && std::isfinite(pose->head.x_m) && std::isfinite(pose->head.y_m) &&
                    std::isfinite(pose->head.z_m),
                "pose centre must be finite and in front of the camera");
  const headtrack::Orientation& o = pose->orientation;
  HT_FUZZ_CHECK(std::isfinite(o.yaw_deg) && std::isfinite(o.pitch_deg) && std::isfinite(o.roll_deg),
                "pose angles must be finite");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = headtrack::fuzz::AsString(data, size);

  const auto cal = headtrack::ParseBiwiCalibration(bytes, "depth.cal");
  if (cal.ok()) {
    HT_FUZZ_CHECK(cal->width_px >= 1 && cal->width_px <= 8192 && cal->height_px >= 1 && cal->height_px <= 8192,
                  "calibration size outside 1..8192");
    HT_FUZZ_CHECK(cal->intrinsics.fx_px > 0 && cal->intrinsics.fy_px > 0, "calibration focal lengths not positive");
  } else {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(cal.status()), cal.status().ToString());
  }

  const auto depth = headtrack::DecodeBiwiDepth(bytes, "depth.bin");
  if (depth.ok()) {
    HT_FUZZ_CHECK(depth->rows() >= 1 && depth->rows() <= 8192 && depth->cols() >= 1 && depth->cols() <= 8192,
                  "depth size outside 1..8192");
    HT_FUZZ_CHECK(depth->maxCoeff() <= 32767, "depth above the int16 range");
  } else {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(depth.status()), depth.status().ToString());
  }

  CheckPose(headtrack::ParseBiwiPoseText(bytes, "pose.txt"));
  CheckPose(headtrack::DecodeBiwiPoseBin(bytes, "pose.bin"));
  return 0;
}
