// The simulated depth camera's geometry: image size and pinhole intrinsics, camera coordinates in
// metres with x right, y down and z forward along the optical axis.
// Thread safety: a plain value. Errors: Validate() returns InvalidArgument for a bad size or lens.
#ifndef HEADTRACK_CORE_SIM_CAMERA_H_
#define HEADTRACK_CORE_SIM_CAMERA_H_

#include <cmath>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/types.h"

namespace headtrack::sim {

struct CameraModel {
  int width = 64;
  int height = 64;
  Intrinsics intrinsics;  // default: 64x64 with a 60 degree horizontal field of view

  // Square pixels, principal point at the image centre, fx = (width/2) / tan(hfov/2).
  static CameraModel FromHorizontalFov(int width, int height, double hfov_deg) {
    CameraModel c;
    c.width = width;
    c.height = height;
    const double f = 0.5 * width / std::tan(0.5 * hfov_deg * 3.14159265358979323846 / 180.0);
    c.intrinsics = Intrinsics{f, f, 0.5 * width, 0.5 * height};
    return c;
  }

  // Pixel coordinates (continuous; pixel (c, r) covers [c, c+1) x [r, r+1)) of a point with z > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_m) const {
    return {intrinsics.fx_px * p_m.x() / p_m.z() + intrinsics.cx_px,
            intrinsics.fy_px * p_m.y() / p_m.z() + intrinsics.cy_px};
  }

  absl::Status Validate() const {
    if (width < 4 || height < 4 || width > 8192 || height > 8192) {
      return absl::InvalidArgumentError(absl::StrCat("image size ", width, "x", height, " outside 4..8192"));
    }
    if (!(intrinsics.fx_px > 0) || !(intrinsics.fy_px > 0)) {
      return absl::InvalidArgumentError("focal lengths must be positive");
    }
    return absl::OkStatus();
  }
};

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_CAMERA_H_
