// Plain value types shared by every stage: depth images, intrinsics, windows and labels.
// Thread safety: value types; safe to copy and to read from many threads.
// Conventions (formats.md): pixel (col,row) covers [col,col+1)x[row,row+1); depth is z along the
// optical axis in metres, and 0 means "no measurement".
#ifndef HEADTRACK_CORE_TYPES_H_
#define HEADTRACK_CORE_TYPES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace headtrack {

// A depth image in metres, row-major, rows() == height. 0 (or any value <= 0, or NaN) is invalid.
using DepthImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A raw 16-bit depth image, as stored in PNG files; value v means v * depth_unit_m metres.
using DepthImage16 = Eigen::Matrix<uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Pinhole intrinsics in pixels.
struct Intrinsics {
  double fx_px = 55.4;
  double fy_px = 55.4;
  double cx_px = 32.0;
  double cy_px = 32.0;

  // Returns intrinsics for the same field of view at another resolution.
  Intrinsics Scaled(double sx, double sy) const {
    return Intrinsics{fx_px * sx, fy_px * sy, cx_px * sx, cy_px * sy};
  }
};

// An axis-aligned window in pixels: (x0,y0) top-left, (x1,y1) bottom-right, exclusive.
struct Window {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;

  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  double area() const { return width() > 0 && height() > 0 ? width() * height() : 0.0; }
  double center_x() const { return 0.5 * (x0 + x1); }
  double center_y() const { return 0.5 * (y0 + y1); }
  bool empty() const { return !(x1 > x0 && y1 > y0); }
  // Clips to [0,w) x [0,h).
  Window ClippedTo(double w, double h) const;
  Window Scaled(double sx, double sy) const { return Window{x0 * sx, y0 * sy, x1 * sx, y1 * sy}; }
};

// Intersection over union; 0 when either window is empty.
double IoU(const Window& a, const Window& b);

// A 3D point in camera coordinates (metres): x right, y down, z forward.
struct Point3 {
  double x_m = 0, y_m = 0, z_m = 0;
};

// Head orientation in degrees, formats.md conventions.
struct Orientation {
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
};

// One row of labels.csv.
struct FrameLabel {
  int frame = 0;
  bool visible = false;
  Window window;                       // meaningful only when visible
  std::optional<Point3> head;          // head centre inside the skull
  std::optional<Orientation> orientation;
};

// Tracking status of one frame, formats.md section 2.
enum class TrackStatus { kTracking, kLost, kNoPerson };

const char* TrackStatusName(TrackStatus s);

// One row of the results CSV.
struct TrackResult {
  int frame = 0;
  TrackStatus status = TrackStatus::kNoPerson;
  Window window;                       // meaningful only when tracking
  std::optional<Point3> head;
  std::optional<Orientation> orientation;
  double confidence = 0.0;             // in [0,1]
};

}  // namespace headtrack

#endif  // HEADTRACK_CORE_TYPES_H_
