#include "core/biwi.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include <Eigen/Dense>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

constexpr int kMaxBiwiSidePx = 8192;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRotationTolerance = 0.02;

absl::Status Bad(const std::string& path, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": ", what));
}

// Parses whitespace-separated numbers; fails on anything that is not a finite number.
absl::StatusOr<std::vector<double>> ParseNumbers(absl::string_view text, const std::string& path) {
  std::vector<double> values;
  for (absl::string_view token : absl::StrSplit(text, absl::ByAnyChar(" \t\r\n"), absl::SkipEmpty())) {
    double v = 0;
    if (!absl::SimpleAtod(token, &v) || !std::isfinite(v)) {
      return Bad(path, absl::StrCat("'", token, "' is not a number"));
    }
    values.push_back(v);
  }
  return values;
}

// Reads little-endian values from a byte string; every read is bounds-checked.
class LittleEndianReader {
 public:
  explicit LittleEndianReader(const std::string& bytes) : bytes_(bytes) {}

  size_t remaining() const { return bytes_.size() - pos_; }
  size_t position() const { return pos_; }

  bool ReadInt32(int32_t* v) {
    uint32_t u = 0;
    if (!ReadUnsigned(4, &u)) return false;
    std::memcpy(v, &u, 4);
    return true;
  }
  bool ReadInt16(int16_t* v) {
    uint32_t u = 0;
    if (!ReadUnsigned(2, &u)) return false;
    const uint16_t u16 = static_cast<uint16_t>(u);
    std::memcpy(v, &u16, 2);
    return true;
  }
  bool ReadFloat32(float* v) {
    uint32_t u = 0;
    if (!ReadUnsigned(4, &u)) return false;
    std::memcpy(v, &u, 4);
    return true;
  }

 private:
  bool ReadUnsigned(int size, uint32_t* v) {
    if (remaining() < static_cast<size_t>(size)) return false;
    uint32_t u = 0;
    for (int i = size - 1; i >= 0; --i) u = (u << 8) | static_cast<uint8_t>(bytes_[pos_ + static_cast<size_t>(i)]);
    pos_ += static_cast<size_t>(size);
    *v = u;
    return true;
  }

  const std::string& bytes_;
  size_t pos_ = 0;
};

// Splits "frame_00012_depth.bin" into 12 and "depth.bin"; false for any other name.
bool ParseBiwiFileName(absl::string_view name, int* number, absl::string_view* kind) {
  if (!absl::ConsumePrefix(&name, "frame_")) return false;
  const size_t underscore = name.find('_');
  if (underscore == absl::string_view::npos || underscore == 0 || underscore > 9) return false;
  const absl::string_view digits = name.substr(0, underscore);
  if (digits.find_first_not_of("0123456789") != absl::string_view::npos) return false;
  if (!absl::SimpleAtoi(digits, number)) return false;
  *kind = name.substr(underscore + 1);
  return true;
}

}  // namespace

// ---- depth.cal ------------------------------------------------------------------------------------

absl::StatusOr<BiwiCalibration> ParseBiwiCalibration(const std::string& text, const std::string& path) {
  HT_ASSIGN_OR_RETURN(const std::vector<double> v, ParseNumbers(text, path));
  if (v.size() != 27) {
    return Bad(path, absl::StrCat("expected 27 numbers (intrinsics 9, distortion 4, rotation 9, translation 3, "
                                  "width and height), found ",
                                  v.size()));
  }
  if (v[1] != 0 || v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1) {
    return Bad(path, "the first 9 numbers must be an intrinsic matrix fx 0 cx / 0 fy cy / 0 0 1");
  }
  BiwiCalibration cal;
  cal.intrinsics = Intrinsics{v[0], v[4], v[2], v[5]};
  if (!(cal.intrinsics.fx_px > 0) || !(cal.intrinsics.fy_px > 0)) {
    return Bad(path, absl::StrCat("focal lengths must be positive, got fx ", v[0], " fy ", v[4]));
  }
  const double w = v[25], h = v[26];
  if (w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > kMaxBiwiSidePx || h > kMaxBiwiSidePx) {
    return Bad(path, absl::StrCat("image size ", w, "x", h, " must be whole numbers in 1..", kMaxBiwiSidePx));
  }
  cal.width_px = static_cast<int>(w);
  cal.height_px = static_cast<int>(h);
  return cal;
}

absl::StatusOr<BiwiCalibration> ReadBiwiCalibration(const std::string& path) {
  HT_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  return ParseBiwiCalibration(text, path);
}

// ---- depth.bin ------------------------------------------------------------------------------------

absl::StatusOr<DepthImage16> DecodeBiwiDepth(const std::string& bytes, const std::string& name) {
  LittleEndianReader in(bytes);
  int32_t width = 0, height = 0;
  if (!in.ReadInt32(&width) || !in.ReadInt32(&height)) {
    return Bad(name, "truncated: shorter than the 8-byte width and height header");
  }
  if (width < 1 || height < 1 || width > kMaxBiwiSidePx || height > kMaxBiwiSidePx) {
    return Bad(name, absl::StrCat("image size ", width, "x", height, " is outside 1..", kMaxBiwiSidePx));
  }
  const int64_t total = int64_t{width} * height;
  DepthImage16 image = DepthImage16::Zero(height, width);
  uint16_t* pixels = image.data();
  int64_t filled = 0;
  int run = 0;
  while (filled < total) {
    const size_t run_offset = in.position();
    int32_t empty = 0, full = 0;
    if (!in.ReadInt32(&empty) || !in.ReadInt32(&full)) {
      return Bad(name, absl::StrCat("truncated at byte ", run_offset, ": run ", run, " header is incomplete after ",
                                    filled, " of ", total, " pixels"));
    }
    if (empty < 0 || full < 0) {
      return Bad(name, absl::StrCat("run ", run, " at byte ", run_offset, " has a negative count (empty ", empty,
                                    ", full ", full, ")"));
    }
    if (int64_t{empty} + full > total - filled) {
      return Bad(name, absl::StrCat("run ", run, " at byte ", run_offset, " (empty ", empty, ", full ", full,
                                    ") overflows the ", width, "x", height, " image after ", filled, " pixels"));
    }
    filled += empty;
    if (in.remaining() < static_cast<size_t>(full) * 2) {
      return Bad(name, absl::StrCat("truncated: run ", run, " at byte ", run_offset, " needs ", full,
                                    " depth values but the file ends first"));
    }
    for (int32_t i = 0; i < full; ++i) {
      int16_t mm = 0;
      in.ReadInt16(&mm);
      if (mm < 0) {
        return Bad(name, absl::StrCat("negative depth ", mm, " mm at pixel ", filled, " (row ", filled / width,
                                      ", column ", filled % width, ")"));
      }
      pixels[filled++] = static_cast<uint16_t>(mm);
    }
    ++run;
  }
  if (in.remaining() != 0) {
    return Bad(name, absl::StrCat(in.remaining(), " unexpected bytes after the last run (at byte ", in.position(),
                                  "); the file must end exactly at the end of the last run"));
  }
  return image;
}

absl::StatusOr<DepthImage16> ReadBiwiDepth(const std::string& path) {
  HT_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(path));
  return DecodeBiwiDepth(bytes, path);
}

// ---- pose ---------------------------------------------------------------------------------------------

absl::StatusOr<BiwiPose> ParseBiwiPoseText(const std::string& text, const std::string& path) {
  std::vector<std::vector<double>> rows;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    HT_ASSIGN_OR_RETURN(std::vector<double> values, ParseNumbers(line, path));
    if (values.size() != 3) {
      return Bad(path, absl::StrCat("line '", absl::StripAsciiWhitespace(line), "' has ", values.size(),
                                    " numbers; each line holds 3"));
    }
    rows.push_back(std::move(values));
  }
  if (rows.size() != 4) {
    return Bad(path, absl::StrCat("expected 4 lines of 3 numbers (3 rotation rows, then the centre), found ",
                                  rows.size()));
  }
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = rows[static_cast<size_t>(i)][static_cast<size_t>(j)];
  }
  const double orthogonality_error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality_error > kRotationTolerance || std::abs(r.determinant() - 1.0) > kRotationTolerance) {
    return Bad(path, absl::StrCat("the 3x3 matrix is not a rotation (|R^T R - I| = ", orthogonality_error,
                                  ", det = ", r.determinant(), ")"));
  }
  BiwiPose pose;
  pose.head = Point3{rows[3][0] / 1000.0, rows[3][1] / 1000.0, rows[3][2] / 1000.0};
  if (!(pose.head.z_m > 0)) return Bad(path, absl::StrCat("head centre z ", rows[3][2], " mm is not in front of the camera"));
  pose.orientation = OrientationFromRotation(r);
  return pose;
}

absl::StatusOr<BiwiPose> DecodeBiwiPoseBin(const std::string& bytes, const std::string& path) {
  if (bytes.size() != 24) {
    return Bad(path, absl::StrCat("is ", bytes.size(), " bytes; a pose.bin holds exactly 6 float32 (24 bytes)"));
  }
  LittleEndianReader in(bytes);
  float v[6];
  for (float& x : v) {
    in.ReadFloat32(&x);
    if (!std::isfinite(x)) return Bad(path, "holds a non-finite value");
  }
  BiwiPose pose;
  pose.head = Point3{v[0] / 1000.0, v[1] / 1000.0, v[2] / 1000.0};
  if (!(pose.head.z_m > 0)) return Bad(path, absl::StrCat("head centre z ", v[2], " mm is not in front of the camera"));
  pose.orientation = Orientation{/*yaw_deg=*/v[4], /*pitch_deg=*/v[3], /*roll_deg=*/v[5]};
  return pose;
}

absl::StatusOr<BiwiPose> ReadBiwiPose(const std::string& path) {
  if (absl::EndsWith(path, ".txt")) {
    HT_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
    return ParseBiwiPoseText(text, path);
  }
  if (absl::EndsWith(path, ".bin")) {
    HT_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(path));
    return DecodeBiwiPoseBin(bytes, path);
  }
  return absl::InvalidArgumentError(absl::StrCat(path, ": a pose file ends in .txt or .bin"));
}

// ---- orientation --------------------------------------------------------------------------------------

Eigen::Matrix3d RotationFromOrientation(const Orientation& o) {
  const double yaw = o.yaw_deg / kDegPerRad, pitch = o.pitch_deg / kDegPerRad, roll = o.roll_deg / kDegPerRad;
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return ry * rx * rz;
}

Orientation OrientationFromRotation(const Eigen::Matrix3d& r) {
  Orientation o;
  o.pitch_deg = std::asin(std::clamp(-r(1, 2), -1.0, 1.0)) * kDegPerRad;
  const double cos_pitch = std::hypot(r(1, 0), r(1, 1));
  if (cos_pitch < 1e-9) {
    // Gimbal lock: yaw and roll turn about the same axis; put it all in yaw.
    o.yaw_deg = std::atan2(r(2, 0), r(0, 0)) * kDegPerRad;
    o.roll_deg = 0;
  } else {
    o.yaw_deg = std::atan2(-r(0, 2), r(2, 2)) * kDegPerRad;
    o.roll_deg = std::atan2(r(1, 0), r(1, 1)) * kDegPerRad;
  }
  return o;
}

// ---- head window ----------------------------------------------------------------------------------------

Window BiwiHeadWindow(const Point3& head, const Intrinsics& k, int width_px, int height_px) {
  if (!(head.z_m > 0)) return Window{};
  const double cy_m = head.y_m - kBiwiHeadRaiseM;
  const Window box{k.fx_px * (head.x_m - 0.5 * kBiwiHeadWidthM) / head.z_m + k.cx_px,
                   k.fy_px * (cy_m - 0.5 * kBiwiHeadHeightM) / head.z_m + k.cy_px,
                   k.fx_px * (head.x_m + 0.5 * kBiwiHeadWidthM) / head.z_m + k.cx_px,
                   k.fy_px * (cy_m + 0.5 * kBiwiHeadHeightM) / head.z_m + k.cy_px};
  const Window clipped = box.ClippedTo(width_px, height_px);
  return clipped.empty() ? Window{} : clipped;
}

// ---- a sequence folder ----------------------------------------------------------------------------

absl::StatusOr<std::vector<BiwiFrameFiles>> ListBiwiFrames(const std::string& dir) {
  HT_ASSIGN_OR_RETURN(const std::vector<std::string> names, ListDirectory(dir));
  std::map<int, std::string> depth_files, pose_txt, pose_bin;
  for (const std::string& name : names) {
    int number = 0;
    absl::string_view kind;
    if (!ParseBiwiFileName(name, &number, &kind)) continue;
    std::map<int, std::string>* files = kind == "depth.bin" ? &depth_files
                                        : kind == "pose.txt" ? &pose_txt
                                        : kind == "pose.bin" ? &pose_bin
                                                             : nullptr;
    if (files == nullptr) continue;
    const std::string path = JoinPath(dir, name);
    auto [it, inserted] = files->emplace(number, path);
    if (!inserted) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": has the same frame number as ", it->second));
    }
  }
  if (depth_files.empty()) {
    return absl::NotFoundError(absl::StrCat(dir, ": no frame_NNNNN_depth.bin files; not a Biwi sequence folder"));
  }
  std::vector<BiwiFrameFiles> frames;
  for (const auto& [number, depth_path] : depth_files) {
    BiwiFrameFiles f;
    f.number = number;
    f.depth_path = depth_path;
    if (auto txt = pose_txt.find(number); txt != pose_txt.end()) {
      f.pose_path = txt->second;
    } else if (auto bin = pose_bin.find(number); bin != pose_bin.end()) {
      f.pose_path = bin->second;
    } else {
      const std::string expected = depth_path.substr(0, depth_path.size() - std::string("depth.bin").size());
      return absl::NotFoundError(absl::StrCat(expected, "pose.txt: missing; ", depth_path,
                                              " has neither a pose.txt nor a pose.bin"));
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

absl::StatusOr<BiwiConvertSummary> ConvertBiwiSequence(const std::string& src_dir, const std::string& dst_dir,
                                                       const BiwiProgressFn& progress) {
  if (!IsDirectory(src_dir)) return absl::NotFoundError(absl::StrCat(src_dir, ": no such Biwi sequence folder"));
  HT_ASSIGN_OR_RETURN(const BiwiCalibration cal, ReadBiwiCalibration(JoinPath(src_dir, "depth.cal")));
  HT_ASSIGN_OR_RETURN(const std::vector<BiwiFrameFiles> frames, ListBiwiFrames(src_dir));

  BiwiConvertSummary summary;
  summary.subject = PathBasename(src_dir);
  summary.first_biwi_frame = frames.front().number;
  summary.last_biwi_frame = frames.back().number;

  SequenceInfo info;
  info.width = cal.width_px;
  info.height = cal.height_px;
  info.fps = 30.0;  // the Kinect's nominal rate; Biwi gaps are dropped frames
  info.depth_unit_m = 0.001;
  info.intrinsics = cal.intrinsics;
  info.subject = summary.subject;
  info.sensor = "biwi-kinect";
  std::vector<int> numbers;
  for (const BiwiFrameFiles& f : frames) numbers.push_back(f.number);
  info.extra_json["biwi_frame_numbers"] = absl::StrCat("[", absl::StrJoin(numbers, ","), "]");

  HT_ASSIGN_OR_RETURN(std::unique_ptr<SequenceWriter> writer, SequenceWriter::Create(dst_dir, info));
  const int total = static_cast<int>(frames.size());
  for (int i = 0; i < total; ++i) {
    const BiwiFrameFiles& f = frames[static_cast<size_t>(i)];
    HT_ASSIGN_OR_RETURN(const DepthImage16 depth_mm, ReadBiwiDepth(f.depth_path));
    if (depth_mm.cols() != cal.width_px || depth_mm.rows() != cal.height_px) {
      return absl::InvalidArgumentError(absl::StrCat(f.depth_path, ": is ", depth_mm.cols(), "x", depth_mm.rows(),
                                                     " but depth.cal says ", cal.width_px, "x", cal.height_px));
    }
    HT_ASSIGN_OR_RETURN(const BiwiPose pose, ReadBiwiPose(f.pose_path));
    FrameLabel label;
    label.window = BiwiHeadWindow(pose.head, cal.intrinsics, cal.width_px, cal.height_px);
    label.visible = !label.window.empty();
    label.head = pose.head;
    label.orientation = pose.orientation;
    HT_RETURN_IF_ERROR(writer->WriteFrameRaw(depth_mm));
    HT_RETURN_IF_ERROR(writer->SetLabel(label));
    summary.frames += 1;
    summary.visible_frames += label.visible ? 1 : 0;
    if (progress) progress(i + 1, total);
  }
  HT_RETURN_IF_ERROR(writer->Finish());
  return summary;
}

}  // namespace headtrack
