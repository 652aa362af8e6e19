// The Biwi Kinect Head Pose database (formats.md section 3): decoding one sequence folder's files and
// converting the folder into a headtrack-sequence. Thread safety: free functions without shared state.
// Errors: InvalidArgument for a malformed file, NotFound for a missing one; every message names the
// file. ConvertBiwiSequence() also returns SequenceWriter's errors for the output directory.
#ifndef HEADTRACK_CORE_BIWI_H_
#define HEADTRACK_CORE_BIWI_H_

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/types.h"

namespace headtrack {

// ---- depth.cal --------------------------------------------------------------------------------------

struct BiwiCalibration {
  Intrinsics intrinsics;
  int width_px = 0;
  int height_px = 0;
};

// Exactly 27 numbers: the 3x3 intrinsic matrix (fx 0 cx / 0 fy cy / 0 0 1, which is checked), 4
// distortion values, a 3x3 rotation and a 3-vector translation (all three ignored), width and height.
absl::StatusOr<BiwiCalibration> ParseBiwiCalibration(const std::string& text, const std::string& path);
absl::StatusOr<BiwiCalibration> ReadBiwiCalibration(const std::string& path);

// ---- frame_NNNNN_depth.bin ------------------------------------------------------------------------

// Decodes the run-length depth image to millimetres (0 = no measurement). Rejects sides outside
// 1..8192, negative run counts, a run that overflows width x height, a negative depth value, a
// truncated file and bytes after the last run. `name` prefixes error messages.
absl::StatusOr<DepthImage16> DecodeBiwiDepth(const std::string& bytes, const std::string& name);
absl::StatusOr<DepthImage16> ReadBiwiDepth(const std::string& path);

// ---- frame_NNNNN_pose.txt / .bin ----------------------------------------------------------------

struct BiwiPose {
  Point3 head;              // the head centre, converted from millimetres to metres
  Orientation orientation;  // formats.md conventions
};

// pose.txt: four non-blank lines of three numbers (the rotation's rows, then the centre in mm); blank
// lines are ignored. The rotation must be orthonormal with determinant +1 (to 0.02) and the centre in
// front of the camera (z > 0).
absl::StatusOr<BiwiPose> ParseBiwiPoseText(const std::string& text, const std::string& path);
// pose.bin: exactly 24 bytes, six little-endian float32: centre x y z (mm), pitch, yaw, roll (deg).
// The angles are taken to be in formats.md conventions already.
absl::StatusOr<BiwiPose> DecodeBiwiPoseBin(const std::string& bytes, const std::string& path);
// Reads a .txt or .bin pose file, chosen by the extension.
absl::StatusOr<BiwiPose> ReadBiwiPose(const std::string& path);

// ---- orientation conventions ----------------------------------------------------------------------
// A head rotation R maps head coordinates to camera coordinates (x right, y down, z forward); with
// R = I the face looks straight into the camera, along -z. Biwi's pose.txt rows, as written, are R.
// R = Ry(-yaw) * Rx(pitch) * Rz(roll), where Ra(t) is the right-handed rotation by t about axis a:
//   - positive yaw turns the face (-z) toward +x;
//   - positive pitch turns the face toward +y, i.e. down;
//   - positive roll turns the top of the head (-y) toward +x: clockwise as seen by the camera.
// Hence pitch = asin(-R(1,2)), yaw = atan2(-R(0,2), R(2,2)), roll = atan2(R(1,0), R(1,1)); pitch is in
// [-90, 90] and yaw, roll in (-180, 180]. At pitch = +-90 degrees roll is reported as 0.
Eigen::Matrix3d RotationFromOrientation(const Orientation& orientation);
Orientation OrientationFromRotation(const Eigen::Matrix3d& rotation);

// ---- head window ----------------------------------------------------------------------------------

// The head box used to derive windows: 0.20 m wide, 0.24 m tall, its centre 0.02 m above (smaller y
// than) the Biwi head centre. It matches the data well.
constexpr double kBiwiHeadWidthM = 0.20;
constexpr double kBiwiHeadHeightM = 0.24;
constexpr double kBiwiHeadRaiseM = 0.02;

// Projects the head box at the centre's depth with `intrinsics` and clips it to the picture. Returns an
// empty window when the centre is not in front of the camera or the box misses the picture.
Window BiwiHeadWindow(const Point3& head, const Intrinsics& intrinsics, int width_px, int height_px);

// ---- a sequence folder ----------------------------------------------------------------------------

struct BiwiFrameFiles {
  int number = 0;          // from the file name, e.g. 3 for frame_00003_depth.bin
  std::string depth_path;  // frame_NNNNN_depth.bin
  std::string pose_path;   // frame_NNNNN_pose.txt, or pose.bin when there is no .txt
};

// Lists the frames of `dir` in increasing number order: one per frame_N_depth.bin (N one or more
// digits), each with its pose file. NotFound when `dir` has no depth file or a depth file has no pose
// file; InvalidArgument when two depth files carry the same number. Other files are ignored.
absl::StatusOr<std::vector<BiwiFrameFiles>> ListBiwiFrames(const std::string& dir);

struct BiwiConvertSummary {
  std::string subject;      // the source folder's name
  int frames = 0;           // frames written
  int visible_frames = 0;   // frames whose head window is inside the picture
  int first_biwi_frame = 0;
  int last_biwi_frame = 0;
};

// Called after each frame with (frames done, frames in all).
using BiwiProgressFn = std::function<void(int done, int total)>;

// Converts the Biwi folder `src_dir` into a headtrack-sequence at `dst_dir` (which must not exist or
// be empty). Frames are renumbered 000000.. in Biwi-number order; labels.csv `frame` is the new index,
// and sequence.json's extra key "biwi_frame_numbers" lists the original numbers in that order. The
// sequence has sensor "biwi-kinect", subject = the folder's name, depth_unit_m 0.001, fps 30, and
// intrinsics and size from depth.cal; every depth frame must have that size. Each label has the head
// centre and orientation, and visible = 1 with the BiwiHeadWindow() when that is not empty. On error,
// `dst_dir` may hold a partial sequence without sequence.json.
absl::StatusOr<BiwiConvertSummary> ConvertBiwiSequence(const std::string& src_dir, const std::string& dst_dir,
                                                       const BiwiProgressFn& progress = nullptr);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_BIWI_H_
