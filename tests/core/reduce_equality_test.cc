// CameraMapping::Reduce against a plain reference (a row-major loop over each footprint, copied
// below) on random frames with NaN, infinities, zeros, negative depths and depth edges, at several
// sizes and intrinsics (uneven footprints, upsampling, footprints cut by the image border). Reduce
// sums each footprint column by column, so the two agree up to float rounding: the same pixels are
// empty, every decision (too few valid pixels, depth edge) is the same since minimum, maximum and
// counts are exact, and the values differ by a few units in the last place at most.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/reduce.h"

namespace headtrack {
namespace {

// The footprints the mapping uses, recomputed as CameraMapping::Create does.
std::vector<int> Footprint(int n_work, int n_in, double c_work, double c_in, double s, bool end) {
  std::vector<int> v(n_work);
  for (int i = 0; i < n_work; ++i) {
    const double lo = (i - c_work) * s + c_in, hi = (i + 1 - c_work) * s + c_in;
    auto round_index = [n_in](double x) {
      x = std::floor(x + 0.5);
      if (!(x > -1.0)) return -1;
      if (x > n_in + 1.0) return n_in + 1;
      return static_cast<int>(x);
    };
    int bi = round_index(lo), ei = round_index(hi);
    if (ei <= bi) ei = bi + 1;
    v[i] = std::clamp(end ? ei : bi, 0, n_in);
  }
  return v;
}

DepthImage ReferenceReduce(const DepthImage& input, const Intrinsics& in, int work_w, int work_h,
                           const Intrinsics& work_k, float edge_m, float min_valid_fraction) {
  const auto cb = Footprint(work_w, input.cols(), work_k.cx_px, in.cx_px, in.fx_px / work_k.fx_px, false);
  const auto ce = Footprint(work_w, input.cols(), work_k.cx_px, in.cx_px, in.fx_px / work_k.fx_px, true);
  const auto rb = Footprint(work_h, input.rows(), work_k.cy_px, in.cy_px, in.fy_px / work_k.fy_px, false);
  const auto re = Footprint(work_h, input.rows(), work_k.cy_px, in.cy_px, in.fy_px / work_k.fy_px, true);
  DepthImage work = DepthImage::Zero(work_h, work_w);
  for (int r = 0; r < work_h; ++r) {
    const int r0 = rb[r], r1 = re[r];
    if (r1 <= r0) continue;
    for (int c = 0; c < work_w; ++c) {
      const int c0 = cb[c], c1 = ce[c];
      if (c1 <= c0) continue;
      float lo = 1e30f, hi = 0.f, sum = 0.f;
      int n = 0;
      for (int y = r0; y < r1; ++y) {
        for (int x = c0; x < c1; ++x) {
          const float d = input(y, x);
          if (d > 0.f && d < 1e6f) {
            lo = std::min(lo, d);
            hi = std::max(hi, d);
            sum += d;
            ++n;
          }
        }
      }
      const int area = (r1 - r0) * (c1 - c0);
      if (n == 0 || n < min_valid_fraction * area) continue;
      if (hi - lo <= edge_m) {
        work(r, c) = sum / n;
        continue;
      }
      float s2 = 0.f;
      int n2 = 0;
      for (int y = r0; y < r1; ++y) {
        for (int x = c0; x < c1; ++x) {
          const float d = input(y, x);
          if (d > 0.f && d <= lo + edge_m) {
            s2 += d;
            ++n2;
          }
        }
      }
      work(r, c) = s2 / n2;
    }
  }
  return work;
}

// A person-like blob in front of a wall, with a near object, noise and every kind of bad pixel.
DepthImage RandomFrame(std::mt19937* rng, int w, int h) {
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  DepthImage img(h, w);
  const float cx = w * unit(*rng), cy = h * unit(*rng), radius = 0.1f * w + 0.4f * w * unit(*rng);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      float d = 2.5f + 0.01f * unit(*rng);
      if ((c - cx) * (c - cx) + (r - cy) * (r - cy) < radius * radius) d = 1.0f + 0.05f * unit(*rng);
      if (c < w / 5 && r > h / 2) d = 0.6f;
      const float u = unit(*rng);
      if (u < 0.05f) d = 0.f;
      else if (u < 0.06f) d = std::numeric_limits<float>::quiet_NaN();
      else if (u < 0.07f) d = std::numeric_limits<float>::infinity();
      else if (u < 0.075f) d = -std::numeric_limits<float>::infinity();
      else if (u < 0.08f) d = -0.5f;
      else if (u < 0.085f) d = 2e6f;
      else if (u < 0.09f) d = -0.f;
      img(r, c) = d;
    }
  }
  // Some frames mostly invalid, so the valid-fraction rule is exercised.
  if (unit(*rng) < 0.2f) {
    for (Eigen::Index i = 0; i < img.size(); ++i) {
      if (unit(*rng) < 0.7f) img.data()[i] = 0.f;
    }
  }
  return img;
}

TEST(ReduceEquality, FastPathAgreesWithTheReferenceUpToSummationOrderOnRandomFrames) {
  std::mt19937 rng(9);
  struct Size {
    int w, h;
  };
  const Size inputs[] = {{640, 480}, {320, 240}, {100, 75}, {64, 64}, {30, 20}, {203, 157}};
  const Intrinsics work_k{55.4256, 55.4256, 32.0, 32.0};
  int frames = 0, nonzero = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Size in = inputs[trial % 6];
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // Focal lengths that give even, uneven and upsampled footprints; centres off the middle, so
    // that some footprints fall partly or wholly outside the input.
    const double scale = in.w / 64.0 * (0.7 + 0.6 * unit(rng));
    const Intrinsics in_k{work_k.fx_px * scale, work_k.fy_px * scale * (0.9 + 0.2 * unit(rng)),
                          in.w * (0.35 + 0.3 * unit(rng)), in.h * (0.35 + 0.3 * unit(rng))};
    auto mapping = CameraMapping::Create(in.w, in.h, in_k, 64, 64, work_k);
    ASSERT_TRUE(mapping.ok()) << mapping.status();
    if (mapping->identity()) continue;
    const DepthImage input = RandomFrame(&rng, in.w, in.h);
    const float edge = trial % 3 == 0 ? 0.10f : 0.02f + 0.5f * static_cast<float>(unit(rng));
    const float fraction = trial % 4 == 0 ? 0.25f : static_cast<float>(unit(rng));
    DepthImage got;
    mapping->Reduce(input, &got, edge, fraction);
    const DepthImage want = ReferenceReduce(input, in_k, 64, 64, work_k, edge, fraction);
    ASSERT_EQ(got.rows(), want.rows());
    ASSERT_EQ(got.cols(), want.cols());
    for (Eigen::Index i = 0; i < want.size(); ++i) {
      const float g = got.data()[i], v = want.data()[i];
      ASSERT_EQ(g == 0.f, v == 0.f) << "trial " << trial << " pixel " << i << ": " << g << " vs " << v;
      // A sum of at most a few hundred positive floats: the order changes it by far less than 1e-5.
      ASSERT_LE(std::abs(g - v), 1e-5f * v) << "trial " << trial << " pixel " << i << ": " << g << " vs " << v;
      nonzero += v > 0.f;
    }
    ++frames;
  }
  EXPECT_GT(frames, 50);
  EXPECT_GT(nonzero, 50 * 1000);
}

}  // namespace
}  // namespace headtrack
