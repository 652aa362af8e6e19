#include "core/static_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/correlation.h"

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace headtrack {

namespace {

constexpr uint8_t kMaxCount = 255;
// The bits of the float 65.5f: a positive float is below it exactly when its bits are.
constexpr int32_t kBitsOf65_5m = 0x42830000;

// A depth in (0, 65.5 m) in whole millimetres, at least 1; 0 for none (0, negative, NaN or
// farther). The SSE lanes below compute the same.
int Millimetres(float depth_m) {
  if (!(depth_m > 0 && depth_m < 65.5f)) return 0;
  return std::max(1, static_cast<int>(depth_m * 1000.f + 0.5f));
}

int MatchMillimetres(const StaticSceneOptions& o) { return static_cast<int>(std::lround(o.match_m * 1000)); }

}  // namespace

void LearnStaticRow(const float* in, uint16_t* depth, uint8_t* count, uint16_t* columns, int c0, int c1, int match_mm,
                    int stable, bool lanes) {
  (void)lanes;  // without SSE4.1 there is only the one-by-one loop
  int c = c0;
#if defined(__SSE4_1__)
  const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi32(1), two = _mm_set1_epi32(2);
  const __m128i max_count = _mm_set1_epi32(kMaxCount), limit_bits = _mm_set1_epi32(kBitsOf65_5m);
  const __m128i match = _mm_set1_epi32(match_mm), below_stable = _mm_set1_epi32(stable - 1);
  const __m128 thousand = _mm_set1_ps(1000.f), half = _mm_set1_ps(0.5f);
  for (; lanes && c + 4 <= c1; c += 4) {
    const __m128 d = _mm_loadu_ps(in + c);
    const __m128i bits = _mm_castps_si128(d);
    const __m128i valid = _mm_and_si128(_mm_cmpgt_epi32(bits, zero), _mm_cmplt_epi32(bits, limit_bits));
    const __m128 kept = _mm_and_ps(d, _mm_castsi128_ps(valid));
    const __m128i mm = _mm_max_epi32(_mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(kept, thousand), half)), one);
    int32_t packed_count;
    std::memcpy(&packed_count, count + c, sizeof packed_count);
    const __m128i before = _mm_cvtepu8_epi32(_mm_cvtsi32_si128(packed_count));
    const __m128i old = _mm_cvtepu16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(depth + c)));
    const __m128i far = _mm_cmpgt_epi32(_mm_abs_epi32(_mm_sub_epi32(mm, old)), match);
    const __m128i held = _mm_andnot_si128(far, _mm_and_si128(valid, _mm_cmpgt_epi32(before, zero)));
    const __m128i restart = _mm_andnot_si128(held, valid);
    const __m128i grown = _mm_min_epi32(_mm_add_epi32(before, one), max_count);
    const __m128i shrunk = _mm_max_epi32(_mm_sub_epi32(before, two), zero);
    const __m128i after = _mm_or_si128(_mm_or_si128(_mm_and_si128(grown, held), _mm_and_si128(one, restart)),
                                       _mm_andnot_si128(valid, shrunk));
    const __m128i new_depth = _mm_blendv_epi8(old, mm, restart);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(depth + c), _mm_packus_epi32(new_depth, new_depth));
    const __m128i words = _mm_packus_epi32(after, after);
    packed_count = _mm_cvtsi128_si32(_mm_packus_epi16(words, words));
    std::memcpy(count + c, &packed_count, sizeof packed_count);
    // +1 where the pixel became static, -1 where it stopped being (the compares give -1 for true).
    const __m128i delta = _mm_sub_epi32(_mm_cmpgt_epi32(before, below_stable), _mm_cmpgt_epi32(after, below_stable));
    const __m128i col = _mm_cvtepu16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(columns + c)));
    const __m128i col_after = _mm_add_epi32(col, delta);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(columns + c), _mm_packus_epi32(col_after, col_after));
  }
#endif
  for (; c < c1; ++c) {
    const int mm = Millimetres(in[c]);
    const bool valid = mm > 0;
    const int before = count[c];
    const int diff = mm - depth[c];
    const bool held = valid && before > 0 && diff <= match_mm && diff >= -match_mm;
    const int after = held ? std::min<int>(before + 1, kMaxCount) : valid ? 1 : std::max(0, before - 2);
    if (valid && !held) depth[c] = static_cast<uint16_t>(mm);
    count[c] = static_cast<uint8_t>(after);
    columns[c] = static_cast<uint16_t>(columns[c] + (after >= stable) - (before >= stable));
  }
}

absl::Status StaticSceneOptions::Validate() const {
  if (!(match_m > 0 && match_m < 1)) return absl::InvalidArgumentError("static scene match_m must be in (0, 1)");
  if (stable_frames < 1 || stable_frames > kMaxCount) {
    return absl::InvalidArgumentError("static scene stable_frames must be in 1..255");
  }
  if (!(exclude_widths >= 0 && exclude_widths <= 64)) {
    return absl::InvalidArgumentError("static scene exclude_widths must be in [0, 64]");
  }
  if (!(max_static_fraction > 0 && max_static_fraction <= 1)) {
    return absl::InvalidArgumentError("static scene max_static_fraction must be in (0, 1]");
  }
  return absl::OkStatus();
}

void StaticScene::Reset() {
  cols_ = rows_ = 0;
  depth_mm_.clear();
  count_.clear();
  static_in_column_.clear();
}

void StaticScene::Update(const DepthImage& image, const Window& head) {
  if (!options_.enabled || head.empty()) return;
  const int cols = static_cast<int>(image.cols()), rows = static_cast<int>(image.rows());
  if (cols != cols_ || rows != rows_) {
    cols_ = cols;
    rows_ = rows;
    depth_mm_.assign(static_cast<size_t>(cols) * rows, 0);
    count_.assign(static_cast<size_t>(cols) * rows, 0);
    static_in_column_.assign(cols, 0);
  }
  // The band: every column that overlaps [x0 - margin, x1 + margin); band0 <= band1.
  const double margin = options_.exclude_widths * head.width();
  const int band0 = static_cast<int>(std::clamp(std::floor(head.x0 - margin), 0.0, static_cast<double>(cols)));
  const int band1 = static_cast<int>(std::clamp(std::ceil(head.x1 + margin), 0.0, static_cast<double>(cols)));
  const int match_mm = MatchMillimetres(options_);
  const int stable = options_.stable_frames;
  uint16_t* columns = static_in_column_.data();
  for (int r = 0; r < rows; ++r) {
    const float* in = image.data() + static_cast<Eigen::Index>(r) * cols;
    uint16_t* depth = depth_mm_.data() + static_cast<size_t>(r) * cols;
    uint8_t* count = count_.data() + static_cast<size_t>(r) * cols;
    LearnStaticRow(in, depth, count, columns, 0, band0, match_mm, stable);
    LearnStaticRow(in, depth, count, columns, band1, cols, match_mm, stable);
  }
}

bool StaticScene::MatchesStatic(size_t i, float depth_m, int match_mm) const {
  const int mm = Millimetres(depth_m);
  const int diff = mm - depth_mm_[i];
  return mm > 0 && count_[i] >= options_.stable_frames && diff <= match_mm && diff >= -match_mm;
}

double StaticScene::StaticFraction(const DepthImage& foreground, const Window& window) const {
  const int cols = static_cast<int>(foreground.cols()), rows = static_cast<int>(foreground.rows());
  if (cols != cols_ || rows != rows_ || cols == 0) return 0.0;
  int x0, y0, x1, y1;
  WindowPixelBounds(window, cols, rows, &x0, &y0, &x1, &y1);
  // Most windows have no static pixel in their columns at all.
  bool any = false;
  for (int c = x0; c < x1 && !any; ++c) any = static_in_column_[c] > 0;
  if (!any) return 0.0;
  const int match_mm = MatchMillimetres(options_);
  int total = 0, still = 0;
  for (int r = y0; r < y1; ++r) {
    const float* in = foreground.data() + static_cast<Eigen::Index>(r) * cols;
    const size_t row = static_cast<size_t>(r) * cols;
    for (int c = x0; c < x1; ++c) {
      if (!(in[c] > 0)) continue;
      ++total;
      still += MatchesStatic(row + c, in[c], match_mm);
    }
  }
  return total > 0 ? static_cast<double>(still) / total : 0.0;
}

int StaticScene::Subtract(DepthImage* image) const {
  const int cols = static_cast<int>(image->cols()), rows = static_cast<int>(image->rows());
  if (!options_.enabled || cols != cols_ || rows != rows_ || cols == 0) return 0;
  const int match_mm = MatchMillimetres(options_);
  int removed = 0;
  for (int r = 0; r < rows; ++r) {
    float* in = image->data() + static_cast<Eigen::Index>(r) * cols;
    const size_t row = static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) {
      if (static_in_column_[c] == 0) continue;
      if (MatchesStatic(row + c, in[c], match_mm)) {
        in[c] = 0.f;
        ++removed;
      }
    }
  }
  return removed;
}

bool StaticScene::IsStatic(const DepthImage& foreground, const Window& window) const {
  return options_.enabled && StaticFraction(foreground, window) >= options_.max_static_fraction;
}

}  // namespace headtrack
