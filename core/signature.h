// Stage 1: the depth signature f = [m, sigma, w, r, c] (algorithm.md section 1) and the
// median-sign bit profiles that the distance compares.
// Thread safety: plain values and free functions; safe from any thread.
// Units: m and sigma in centimetres, windows in working-resolution pixels.
#ifndef HEADTRACK_CORE_SIGNATURE_H_
#define HEADTRACK_CORE_SIGNATURE_H_

#include <array>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace headtrack {

// Working images are at most this many rows and columns, so a profile fits in kProfileWords words.
inline constexpr int kMaxWorkingSize = 256;
inline constexpr int kProfileWords = kMaxWorkingSize / 64;

// sign(p[k] - median(p)) for every k, as two bit vectors: `pos` where positive, `neg` where
// negative. Bits past the profile's length are 0.
struct SignBits {
  std::array<uint64_t, kProfileWords> pos{};
  std::array<uint64_t, kProfileWords> neg{};
};

struct SignatureOptions {
  // The constant K of the modified sums r[j] = sum_k [I>0] (K - I). It must exceed every
  // foreground depth so that nearer pixels weigh more; 3 m is beyond the default depth gate.
  double k_depth_m = 3.0;
};

struct Signature {
  float mean_cm = 0;    // m: mean foreground depth
  float stddev_cm = 0;  // sigma: standard deviation of foreground depth
  Window window;        // w: labelled (training) or previous tracked window (tracking)
  std::vector<float> rows;  // r: one value per image row
  std::vector<float> cols;  // c: one value per image column
  SignBits row_bits, col_bits;
};

// Computes the signature of a segmented image (background pixels are 0). Sets window as given.
void ComputeSignature(const DepthImage& foreground, const Window& window, const SignatureOptions& options,
                      Signature* out);

// Median-sign bits of a profile of at most kMaxWorkingSize values. The median of an even-length
// vector is the mean of its two middle values.
SignBits MedianSignBits(const std::vector<float>& profile);

// Sum_k |sign(a_k) - sign(b_k)| computed on the bit vectors with popcount.
int SignProfileDistance(const SignBits& a, const SignBits& b, int words);

inline int ProfileWords(int length) { return (length + 63) / 64; }

}  // namespace headtrack

#endif  // HEADTRACK_CORE_SIGNATURE_H_
