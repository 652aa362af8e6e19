// A person-like synthetic depth scene for smoke tests and deployment drivers: a wall at 3 m, a
// torso and a head at about 1.2 m that sway with the frame number. 64x64, little-endian uint16 mm.
// Thread safety: pure function.
#ifndef HEADTRACK_DEPLOY_PROBE_SYNTHETIC_SCENE_H_
#define HEADTRACK_DEPLOY_PROBE_SYNTHETIC_SCENE_H_

#include <cmath>
#include <cstdint>
#include <string>

namespace headtrack::probe {

inline constexpr int kSceneWidthPx = 64;
inline constexpr int kSceneHeightPx = 64;

inline std::string SyntheticDepth(int64_t frame_id) {
  std::string bytes(kSceneWidthPx * kSceneHeightPx * 2, '\0');
  const double sway_px = 4.0 * std::sin(static_cast<double>(frame_id) * 0.1);
  const double head_x = 32.0 + sway_px, head_y = 20.0, head_r = 7.0;
  for (int y = 0; y < kSceneHeightPx; ++y) {
    for (int x = 0; x < kSceneWidthPx; ++x) {
      int mm = 3000;
      const double dx = x - head_x, dy = y - head_y;
      if (dx * dx + dy * dy <= head_r * head_r) {
        mm = 1150 + static_cast<int>(dx * dx + dy * dy);
      } else if (y >= 29 && x >= 18 + sway_px / 2 && x < 46 + sway_px / 2) {
        mm = 1300;
      }
      bytes[2 * (y * kSceneWidthPx + x)] = static_cast<char>(mm & 0xff);
      bytes[2 * (y * kSceneWidthPx + x) + 1] = static_cast<char>((mm >> 8) & 0xff);
    }
  }
  return bytes;
}

}  // namespace headtrack::probe

#endif  // HEADTRACK_DEPLOY_PROBE_SYNTHETIC_SCENE_H_
