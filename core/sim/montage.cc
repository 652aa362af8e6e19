#include "core/sim/montage.h"

#include <algorithm>
#include <cmath>

#include "core/status_macros.h"

namespace headtrack::sim {
namespace {

struct Rgb {
  uint8_t r, g, b;
};

Rgb DepthColour(double t) {  // t = 0 near ... 1 far
  static constexpr double kStops[5][3] = {
      {255, 250, 205}, {250, 175, 60}, {205, 65, 80}, {95, 35, 125}, {35, 25, 70}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  auto mix = [&](int c) { return static_cast<uint8_t>(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c]) + 0.5); };
  return {mix(0), mix(1), mix(2)};
}

}  // namespace

absl::StatusOr<RgbImage> RenderMontage(const std::vector<SimulatedSequence>& sequences, int max_frames,
                                       const MontageOptions& o) {
  struct Ref {
    const SimulatedSequence* seq;
    int frame;
  };
  std::vector<Ref> all;
  for (const auto& s : sequences) {
    for (int f = 0; f < static_cast<int>(s.seq.frames.size()); ++f) all.push_back({&s, f});
  }
  if (all.empty() || max_frames < 1) return absl::InvalidArgumentError("montage: no frames to show");
  const int n = std::min<int>(max_frames, static_cast<int>(all.size()));
  std::vector<Ref> pick;
  for (int k = 0; k < n; ++k) pick.push_back(all[static_cast<size_t>((k + 0.5) * all.size() / n)]);

  int tile_w = 0, tile_h = 0;
  for (const auto& p : pick) {
    tile_w = std::max(tile_w, static_cast<int>(p.seq->seq.frames[p.frame].cols()) * o.scale);
    tile_h = std::max(tile_h, static_cast<int>(p.seq->seq.frames[p.frame].rows()) * o.scale);
  }
  const int cols = o.columns > 0 ? o.columns : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  constexpr int kGap = 2;
  RgbImage img(cols * (tile_w + kGap) + kGap, rows * (tile_h + kGap) + kGap);
  std::fill(img.rgb.begin(), img.rgb.end(), 60);

  for (int k = 0; k < n; ++k) {
    const SimulatedSequence& sim = *pick[k].seq;
    const int f = pick[k].frame;
    const DepthImage& d = sim.seq.frames[f];
    const int ox = kGap + (k % cols) * (tile_w + kGap), oy = kGap + (k / cols) * (tile_h + kGap);
    // Colour by depth within the tile's own range (robust percentiles), shaded by the local depth
    // gradient so that surface shape (nose, ears, shoulders) shows.
    std::vector<float> valid;
    for (int i = 0; i < d.size(); ++i) {
      if (d.data()[i] > 0) valid.push_back(d.data()[i]);
    }
    double lo = o.near_m, hi = o.far_m;
    if (valid.size() > 10) {
      std::sort(valid.begin(), valid.end());
      lo = valid[valid.size() / 50];
      hi = std::max(lo + 0.5, static_cast<double>(valid[valid.size() * 49 / 50]));
    }
    const Intrinsics& tile_in = sim.seq.info.intrinsics;
    for (int r = 0; r < d.rows(); ++r) {
      for (int c = 0; c < d.cols(); ++c) {
        const float z = d(r, c);
        Rgb col{0, 0, 0};
        if (z > 0) {
          col = DepthColour((z - lo) / (hi - lo));
          // Gradient of the 3x3-smoothed depth, lit from the upper left; smoothing keeps sensor
          // noise from drowning the shape.
          auto smooth = [&](int rr, int cc) {
            double sum = 0;
            int n = 0;
            for (int j = -1; j <= 1; ++j) {
              for (int i = -1; i <= 1; ++i) {
                const int y = std::clamp(rr + j, 0, static_cast<int>(d.rows()) - 1);
                const int x = std::clamp(cc + i, 0, static_cast<int>(d.cols()) - 1);
                const float v = d(y, x);
                if (v > 0 && std::abs(v - z) < 0.1f) {
                  sum += v;
                  ++n;
                }
              }
            }
            return n > 0 ? sum / n : static_cast<double>(z);
          };
          const double px_m = z / tile_in.fx_px;
          const double gx = (smooth(r, c + 1) - smooth(r, c - 1)) / (2 * px_m);
          const double gy = (smooth(r + 1, c) - smooth(r - 1, c)) / (2 * px_m);
          const double shade = std::clamp(0.85 + 0.3 * (-gx - gy) / std::sqrt(1 + gx * gx + gy * gy), 0.45, 1.15);
          col = {static_cast<uint8_t>(std::min(255.0, col.r * shade)), static_cast<uint8_t>(std::min(255.0, col.g * shade)),
                 static_cast<uint8_t>(std::min(255.0, col.b * shade))};
        }
        for (int j = 0; j < o.scale; ++j) {
          for (int i = 0; i < o.scale; ++i) img.Set(ox + c * o.scale + i, oy + r * o.scale + j, col.r, col.g, col.b);
        }
      }
    }
    const FrameLabel& label = sim.seq.labels[f];
    if (label.visible) {
      const int x0 = ox + static_cast<int>(std::floor(label.window.x0 * o.scale));
      const int x1 = ox + static_cast<int>(std::ceil(label.window.x1 * o.scale)) - 1;
      const int y0 = oy + static_cast<int>(std::floor(label.window.y0 * o.scale));
      const int y1 = oy + static_cast<int>(std::ceil(label.window.y1 * o.scale)) - 1;
      for (int x = x0; x <= x1; ++x) {
        img.Set(x, y0, 0, 255, 0);
        img.Set(x, y1, 0, 255, 0);
      }
      for (int y = y0; y <= y1; ++y) {
        img.Set(x0, y, 0, 255, 0);
        img.Set(x1, y, 0, 255, 0);
      }
    }
    if (label.head && label.head->z_m > 0) {
      const Intrinsics& in = sim.seq.info.intrinsics;
      const double u = in.fx_px * label.head->x_m / label.head->z_m + in.cx_px;
      const double v = in.fy_px * label.head->y_m / label.head->z_m + in.cy_px;
      const int cx = ox + static_cast<int>(u * o.scale), cy = oy + static_cast<int>(v * o.scale);
      if (u >= 0 && v >= 0 && u < d.cols() && v < d.rows()) {
        for (int t = -3; t <= 3; ++t) {
          img.Set(cx + t, cy, 255, 0, 0);
          img.Set(cx, cy + t, 255, 0, 0);
        }
      }
    }
    if (f < static_cast<int>(sim.stats.size())) {
      const FrameStats& st = sim.stats[f];
      Rgb flag{0, 0, 0};
      bool flagged = true;
      if (!st.visible) {
        flag = {255, 0, 255};
      } else if (std::abs(st.yaw_deg) > 120) {
        flag = {0, 255, 255};
      } else if (st.hand_cover_frac >= 0.2) {
        flag = {255, 255, 0};
      } else {
        flagged = false;
      }
      if (flagged) {
        for (int j = 0; j < 6; ++j) {
          for (int i = 0; i < 6; ++i) img.Set(ox + i, oy + j, flag.r, flag.g, flag.b);
        }
      }
    }
  }
  return img;
}

absl::Status WriteMontage(const std::vector<SimulatedSequence>& sequences, const std::string& png_path,
                          int max_frames, const MontageOptions& options) {
  HT_ASSIGN_OR_RETURN(RgbImage img, RenderMontage(sequences, max_frames, options));
  return WritePngRgb(png_path, img);
}

}  // namespace headtrack::sim
