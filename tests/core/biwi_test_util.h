// Writers for Biwi Kinect Head Pose files, built byte by byte from formats.md section 3, so the
// readers are tested against the specification rather than against themselves.
// Thread safety: stateless functions. Errors: reported through GoogleTest.
#ifndef HEADTRACK_TESTS_CORE_BIWI_TEST_UTIL_H_
#define HEADTRACK_TESTS_CORE_BIWI_TEST_UTIL_H_

#include <cstdio>
#include <string>
#include <vector>

#include "tests/core/io_test_util.h"

namespace headtrack::io_test {

struct BiwiRun {
  int32_t empty;
  std::vector<int16_t> full;
};

// frame_N_depth.bin bytes: width, height, then each run as (empty, full count, values).
inline std::string BiwiDepthBytes(int32_t width, int32_t height, const std::vector<BiwiRun>& runs) {
  std::string out;
  AppendInt32Le(&out, width);
  AppendInt32Le(&out, height);
  for (const BiwiRun& run : runs) {
    AppendInt32Le(&out, run.empty);
    AppendInt32Le(&out, static_cast<int32_t>(run.full.size()));
    for (int16_t v : run.full) AppendInt16Le(&out, v);
  }
  return out;
}

// A depth.cal as the database ships it: K, distortion, R, t, then the size.
inline std::string BiwiCalText(double f, double cx, double cy, int width, int height) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%g 0 %g \n0 %g %g \n0 0 1 \n\n0 0 0 0 \n\n1 0 0 \n0 1 0 \n0 0 1 \n\n0 0 0 \n\n%d %d\n", f, cx, f, cy,
                width, height);
  return buf;
}

// A pose.txt: three rotation rows, a blank line, the centre in mm.
inline std::string BiwiPoseText(const double r[9], double x_mm, double y_mm, double z_mm) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%.9f %.9f %.9f \n%.9f %.9f %.9f \n%.9f %.9f %.9f \n\n%.6f %.6f %.6f \n", r[0],
                r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], x_mm, y_mm, z_mm);
  return buf;
}

inline std::string BiwiPoseBin(float x_mm, float y_mm, float z_mm, float pitch, float yaw, float roll) {
  std::string out;
  for (float v : {x_mm, y_mm, z_mm, pitch, yaw, roll}) AppendFloat32Le(&out, v);
  return out;
}

inline std::string BiwiFrameName(int number, const char* kind) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "frame_%05d_%s", number, kind);
  return buf;
}

}  // namespace headtrack::io_test

#endif  // HEADTRACK_TESTS_CORE_BIWI_TEST_UTIL_H_
