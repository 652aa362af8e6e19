// Stage 6: the head's 3D position from its window (algorithm.md section 6).
// Thread safety: free functions; safe from any thread.
// Units: working pixels in, metres out (camera frame: x right, y down, z forward).
#ifndef HEADTRACK_CORE_HEAD_POSITION_H_
#define HEADTRACK_CORE_HEAD_POSITION_H_

#include <optional>

#include "core/types.h"

namespace headtrack {

// A robust depth of the visible surface inside `w`: the median foreground depth of the window's
// central 70 % (a 15 % margin of the width and height on every side, on whole pixels); if that
// holds no foreground, the median of the whole window. Empty when the window holds no foreground
// at all. (Choice: against the central half, the 70 % region lowered the median 3D error on
// held-out simulated movies from 36.4 to 34.1 mm for unseen subjects, 31.5 to 28.3 mm for seen.)
std::optional<float> SurfaceDepth(const DepthImage& foreground, const Window& w);

// X = (u - cx) Z / fx, Y = (v - cy) Z / fy.
Point3 BackProject(double u_px, double v_px, double z_m, const Intrinsics& k);

// u = fx X / Z + cx, v = fy Y / Z + cy. Requires z > 0.
void Project(const Point3& p, const Intrinsics& k, double* u_px, double* v_px);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_HEAD_POSITION_H_
