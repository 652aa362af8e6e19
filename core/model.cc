#include "core/model.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/binary_io.h"
#include "core/file_util.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

constexpr char kMagic[8] = {'H', 'T', 'M', 'O', 'D', 'E', 'L', '\n'};
constexpr uint32_t kMaxRepresentatives = 50'000'000;

void WriteWindow(ByteWriter& w, const Window& win) {
  w.F64(win.x0);
  w.F64(win.y0);
  w.F64(win.x1);
  w.F64(win.y1);
}

absl::Status ReadWindow(ByteReader& r, Window* win) {
  HT_RETURN_IF_ERROR(r.F64(&win->x0));
  HT_RETURN_IF_ERROR(r.F64(&win->y0));
  HT_RETURN_IF_ERROR(r.F64(&win->x1));
  HT_RETURN_IF_ERROR(r.F64(&win->y1));
  return absl::OkStatus();
}

// Bounds far beyond any trained value, that a corrupt or crafted file still breaks: a patch depth
// in metres, a head offset in window sizes, the head centre's depth behind the surface in metres.
constexpr float kMaxDepthM = 1000.f;
constexpr float kMaxHeadOffset = 100.f;
constexpr float kMaxHeadDzM = 10.f;

bool Finite(const Window& w) {
  return std::isfinite(w.x0) && std::isfinite(w.y0) && std::isfinite(w.x1) && std::isfinite(w.y1);
}

}  // namespace

absl::StatusOr<std::shared_ptr<const Model>> Model::Create(ModelConfig config, TrainingSummary summary,
                                                           std::vector<Representative> reps) {
  const int w = config.working_width, h = config.working_height;
  if (w <= 0 || h <= 0 || w > kMaxWorkingSize || h > kMaxWorkingSize) {
    return absl::InvalidArgumentError(
        absl::StrCat("working size ", w, "x", h, " is outside 1..", kMaxWorkingSize));
  }
  // A working camera of at most 256 pixels a side has a focal length far inside [1e-3, 1e6] pixels
  // for any field of view between 0.1 and 179.9 degrees; anything outside comes from a corrupt file.
  const Intrinsics& k = config.working_intrinsics;
  constexpr double kMinFocalPx = 1e-3, kMaxFocalPx = 1e6;
  if (!(k.fx_px >= kMinFocalPx && k.fx_px <= kMaxFocalPx && k.fy_px >= kMinFocalPx && k.fy_px <= kMaxFocalPx) ||
      !std::isfinite(k.cx_px) || !std::isfinite(k.cy_px)) {
    return absl::InvalidArgumentError(absl::StrCat("working intrinsics need focal lengths in [", kMinFocalPx, ", ",
                                                   kMaxFocalPx, "] px and a finite centre, got fx ", k.fx_px,
                                                   " fy ", k.fy_px, " cx ", k.cx_px, " cy ", k.cy_px));
  }
  HT_RETURN_IF_ERROR(config.segmentation.Validate());
  HT_RETURN_IF_ERROR(config.distance.Validate());
  if (!(std::abs(config.default_head_dz_m) <= kMaxHeadDzM)) {
    return absl::InvalidArgumentError(
        absl::StrCat("default_head_dz_m must be within ", kMaxHeadDzM, " m, got ", config.default_head_dz_m));
  }
  int positives = 0;
  for (size_t i = 0; i < reps.size(); ++i) {
    const Representative& r = reps[i];
    const Patch& p = r.patch;
    // In 64 bits: a corrupt file may carry offsets near INT_MAX.
    if (p.x0 < 0 || p.y0 < 0 || p.width < 0 || p.height < 0 || int64_t{p.x0} + p.width > w ||
        int64_t{p.y0} + p.height > h ||
        p.depth_m.size() != static_cast<size_t>(p.width) * p.height) {
      return absl::InvalidArgumentError(absl::StrCat("representative ", i, " has a patch outside the ", w, "x", h,
                                                     " working image"));
    }
    if (!Finite(r.signature.window) || !std::isfinite(r.signature.mean_cm) ||
        !std::isfinite(r.signature.stddev_cm)) {
      return absl::InvalidArgumentError(absl::StrCat("representative ", i, " has a non-finite signature"));
    }
    for (const float d : p.depth_m) {
      if (!(d >= 0 && d < kMaxDepthM)) {
        return absl::InvalidArgumentError(
            absl::StrCat("representative ", i, " has a patch depth outside [0, ", kMaxDepthM, ") m: ", d));
      }
    }
    // The head offsets are fractions of the window (a head centre lies within about a window of
    // it) and metres behind the surface; far larger values would put inf or NaN in results.
    if (!(std::abs(r.head_du) <= kMaxHeadOffset && std::abs(r.head_dv) <= kMaxHeadOffset &&
          std::abs(r.head_dz_m) <= kMaxHeadDzM)) {
      return absl::InvalidArgumentError(absl::StrCat("representative ", i, " has a head offset (", r.head_du, ", ",
                                                     r.head_dv, ", ", r.head_dz_m, " m) beyond ", kMaxHeadOffset,
                                                     " windows or ", kMaxHeadDzM, " m"));
    }
    if (r.has_orientation &&
        !(std::abs(r.orientation.yaw_deg) <= 360 && std::abs(r.orientation.pitch_deg) <= 360 &&
          std::abs(r.orientation.roll_deg) <= 360)) {
      return absl::InvalidArgumentError(absl::StrCat("representative ", i, " has an orientation angle beyond 360 degrees"));
    }
    positives += !r.negative;
  }
  if (positives == 0) return absl::InvalidArgumentError("a model needs at least one head representative");
  auto* m = new Model();
  m->config_ = std::move(config);
  m->summary_ = std::move(summary);
  m->reps_ = std::move(reps);
  for (auto& r : m->reps_) {
    r.signature.rows.clear();
    r.signature.rows.shrink_to_fit();
    r.signature.cols.clear();
    r.signature.cols.shrink_to_fit();
  }
  m->profile_words_ = ProfileWords(std::max(w, h));
  for (Representative& r : m->reps_) r.patch_stats = ComputePatchStats(r.patch);
  m->BuildScanTable();
  return std::shared_ptr<const Model>(m);
}

void Model::BuildScanTable() {
  const size_t n = reps_.size();
  const int words = profile_words_;
  scan_.mean_cm.resize(n);
  scan_.stddev_cm.resize(n);
  scan_.window.resize(4 * n);
  scan_.bits.resize(4 * words * n);
  scan_.negative.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Signature& s = reps_[i].signature;
    scan_.mean_cm[i] = s.mean_cm;
    scan_.stddev_cm[i] = s.stddev_cm;
    scan_.window[4 * i + 0] = static_cast<float>(s.window.x0);
    scan_.window[4 * i + 1] = static_cast<float>(s.window.y0);
    scan_.window[4 * i + 2] = static_cast<float>(s.window.x1);
    scan_.window[4 * i + 3] = static_cast<float>(s.window.y1);
    uint64_t* b = &scan_.bits[4 * words * i];
    for (int k = 0; k < words; ++k) {
      b[0 * words + k] = s.row_bits.pos[k];
      b[1 * words + k] = s.row_bits.neg[k];
      b[2 * words + k] = s.col_bits.pos[k];
      b[3 * words + k] = s.col_bits.neg[k];
    }
    scan_.negative[i] = reps_[i].negative;
  }
}

std::string Model::Serialize() const {
  ByteWriter p;
  const ModelConfig& c = config_;
  p.I32(c.working_width);
  p.I32(c.working_height);
  p.F64(c.working_intrinsics.fx_px);
  p.F64(c.working_intrinsics.fy_px);
  p.F64(c.working_intrinsics.cx_px);
  p.F64(c.working_intrinsics.cy_px);
  const SegmentationOptions& s = c.segmentation;
  for (double v : {s.near_m, s.far_m, s.background_margin_m, s.connect_step_m, s.min_component_fraction,
                   s.keep_depth_band_m, s.person_probability, s.fallback_probability, s.connect_step_vertical_m}) {
    p.F64(v);
  }
  p.F64(c.signature.k_depth_m);
  const DistanceOptions& d = c.distance;
  for (double v : {d.k1_mean, d.k2_stddev, d.k3_window, d.k4_rows, d.k5_cols}) p.F64(v);
  p.F64(c.default_head_dz_m);
  p.U8(c.has_orientation);
  p.U8(c.person_classifier.has_value());
  if (c.person_classifier) {
    for (const auto* v : {&c.person_classifier->mean(), &c.person_classifier->scale(), &c.person_classifier->weights()}) {
      p.U32(static_cast<uint32_t>(v->size()));
      p.Raw(v->data(), v->size() * sizeof(float));
    }
  }
  p.Str(c.training_options_text);

  const TrainingSummary& t = summary_;
  for (int64_t v : {t.sequences, t.frames, t.visible_frames, t.location_buckets, t.representatives,
                    t.negative_representatives}) {
    p.U64(static_cast<uint64_t>(v));
  }
  p.F64(t.train_seconds);
  p.Str(t.subjects);
  p.Str(t.created_by);

  p.U32(static_cast<uint32_t>(reps_.size()));
  for (const Representative& r : reps_) {
    p.F32(r.signature.mean_cm);
    p.F32(r.signature.stddev_cm);
    WriteWindow(p, r.signature.window);
    for (int k = 0; k < profile_words_; ++k) {
      p.U64(r.signature.row_bits.pos[k]);
      p.U64(r.signature.row_bits.neg[k]);
      p.U64(r.signature.col_bits.pos[k]);
      p.U64(r.signature.col_bits.neg[k]);
    }
    p.U8(r.negative);
    p.I32(r.patch.x0);
    p.I32(r.patch.y0);
    p.I32(r.patch.width);
    p.I32(r.patch.height);
    p.Raw(r.patch.depth_m.data(), r.patch.depth_m.size() * sizeof(float));
    p.F32(r.head_du);
    p.F32(r.head_dv);
    p.F32(r.head_dz_m);
    p.F32(r.surface_m);
    p.U8(r.has_orientation);
    p.F64(r.orientation.yaw_deg);
    p.F64(r.orientation.pitch_deg);
    p.F64(r.orientation.roll_deg);
    p.I32(r.source_sequence);
    p.I32(r.source_frame);
    p.I32(r.bucket);
  }

  const std::string payload = p.Release();
  ByteWriter out;
  out.Raw(kMagic, sizeof(kMagic));
  out.U32(kFormatVersion);
  out.U64(payload.size());
  out.Raw(payload.data(), payload.size());
  out.U32(Crc32(payload));
  return out.Release();
}

absl::Status Model::Save(const std::string& path) const { return WriteFileAtomically(path, Serialize()); }

absl::StatusOr<std::shared_ptr<const Model>> Model::Load(const std::string& path) {
  HT_ASSIGN_OR_RETURN(std::string bytes, ReadFileToString(path));
  return Parse(bytes, path);
}

absl::StatusOr<std::shared_ptr<const Model>> Model::Parse(const std::string& bytes, const std::string& source) {
  ByteReader head(bytes, source);
  char magic[sizeof(kMagic)];
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": not a headtrack model (bad magic)"));
  }
  HT_RETURN_IF_ERROR(head.Raw(magic, sizeof(magic)));
  uint32_t version;
  HT_RETURN_IF_ERROR(head.U32(&version));
  if (version != kFormatVersion) {
    return absl::InvalidArgumentError(
        absl::StrCat(source, ": model format version ", version, " is not supported (this build reads ",
                     kFormatVersion, ")"));
  }
  uint64_t payload_size;
  HT_RETURN_IF_ERROR(head.U64(&payload_size));
  // Compared without adding to payload_size, which may be anything up to 2^64 - 1.
  if (head.remaining() < 4 || payload_size != head.remaining() - 4) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": truncated or padded model file (payload says ",
                                                   payload_size, " bytes, file holds ", head.remaining(), ")"));
  }
  const std::string_view payload(bytes.data() + head.position(), payload_size);
  uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + head.position() + payload_size, 4);
  if (Crc32(payload) != stored_crc) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": checksum mismatch: the model file is corrupt"));
  }

  ByteReader r(payload, source);
  ModelConfig c;
  HT_RETURN_IF_ERROR(r.I32(&c.working_width));
  HT_RETURN_IF_ERROR(r.I32(&c.working_height));
  if (c.working_width <= 0 || c.working_height <= 0 || c.working_width > kMaxWorkingSize ||
      c.working_height > kMaxWorkingSize) {
    return r.Error(absl::StrCat("implausible working size ", c.working_width, "x", c.working_height));
  }
  HT_RETURN_IF_ERROR(r.F64(&c.working_intrinsics.fx_px));
  HT_RETURN_IF_ERROR(r.F64(&c.working_intrinsics.fy_px));
  HT_RETURN_IF_ERROR(r.F64(&c.working_intrinsics.cx_px));
  HT_RETURN_IF_ERROR(r.F64(&c.working_intrinsics.cy_px));
  SegmentationOptions& s = c.segmentation;
  for (double* v : {&s.near_m, &s.far_m, &s.background_margin_m, &s.connect_step_m, &s.min_component_fraction,
                    &s.keep_depth_band_m, &s.person_probability, &s.fallback_probability, &s.connect_step_vertical_m}) {
    HT_RETURN_IF_ERROR(r.F64(v));
  }
  HT_RETURN_IF_ERROR(r.F64(&c.signature.k_depth_m));
  DistanceOptions& d = c.distance;
  for (double* v : {&d.k1_mean, &d.k2_stddev, &d.k3_window, &d.k4_rows, &d.k5_cols}) HT_RETURN_IF_ERROR(r.F64(v));
  HT_RETURN_IF_ERROR(r.F64(&c.default_head_dz_m));
  uint8_t flag;
  HT_RETURN_IF_ERROR(r.U8(&flag));
  c.has_orientation = flag != 0;
  HT_RETURN_IF_ERROR(r.U8(&flag));
  if (flag) {
    std::vector<float> parts[3];
    for (auto& v : parts) {
      uint32_t len;
      HT_RETURN_IF_ERROR(r.U32(&len));
      if (len > 1024) return r.Error("implausible person classifier size");
      v.resize(len);
      HT_RETURN_IF_ERROR(r.Raw(v.data(), len * sizeof(float)));
    }
    auto pc = PersonClassifier::FromParameters(std::move(parts[0]), std::move(parts[1]), std::move(parts[2]));
    if (!pc.ok()) return r.Error(std::string(pc.status().message()));
    c.person_classifier = std::move(*pc);
  }
  HT_RETURN_IF_ERROR(r.Str(&c.training_options_text));

  TrainingSummary t;
  for (int64_t* v : {&t.sequences, &t.frames, &t.visible_frames, &t.location_buckets, &t.representatives,
                     &t.negative_representatives}) {
    uint64_t u;
    HT_RETURN_IF_ERROR(r.U64(&u));
    *v = static_cast<int64_t>(u);
  }
  HT_RETURN_IF_ERROR(r.F64(&t.train_seconds));
  HT_RETURN_IF_ERROR(r.Str(&t.subjects));
  HT_RETURN_IF_ERROR(r.Str(&t.created_by));

  uint32_t n;
  HT_RETURN_IF_ERROR(r.U32(&n));
  if (n > kMaxRepresentatives) return r.Error(absl::StrCat("implausible representative count ", n));
  const int words = ProfileWords(std::max(c.working_width, c.working_height));
  const size_t max_patch = static_cast<size_t>(c.working_width) * c.working_height;
  // Every representative takes at least this many bytes (an empty patch), so a count the payload
  // cannot hold is refused before anything is allocated for it.
  // mean and stddev, window, bit profiles, negative flag, patch geometry, head offsets and surface,
  // orientation flag and angles, provenance.
  const size_t min_rep_bytes =
      2 * 4 + 4 * 8 + static_cast<size_t>(words) * 4 * 8 + 1 + 4 * 4 + 4 * 4 + 1 + 3 * 8 + 3 * 4;
  if (n > r.remaining() / min_rep_bytes) {
    return r.Error(absl::StrCat("implausible representative count ", n, " for ", r.remaining(), " bytes"));
  }
  std::vector<Representative> reps(n);
  for (uint32_t i = 0; i < n; ++i) {
    Representative& rep = reps[i];
    HT_RETURN_IF_ERROR(r.F32(&rep.signature.mean_cm));
    HT_RETURN_IF_ERROR(r.F32(&rep.signature.stddev_cm));
    HT_RETURN_IF_ERROR(ReadWindow(r, &rep.signature.window));
    for (int k = 0; k < words; ++k) {
      HT_RETURN_IF_ERROR(r.U64(&rep.signature.row_bits.pos[k]));
      HT_RETURN_IF_ERROR(r.U64(&rep.signature.row_bits.neg[k]));
      HT_RETURN_IF_ERROR(r.U64(&rep.signature.col_bits.pos[k]));
      HT_RETURN_IF_ERROR(r.U64(&rep.signature.col_bits.neg[k]));
    }
    HT_RETURN_IF_ERROR(r.U8(&flag));
    rep.negative = flag != 0;
    HT_RETURN_IF_ERROR(r.I32(&rep.patch.x0));
    HT_RETURN_IF_ERROR(r.I32(&rep.patch.y0));
    HT_RETURN_IF_ERROR(r.I32(&rep.patch.width));
    HT_RETURN_IF_ERROR(r.I32(&rep.patch.height));
    if (rep.patch.width < 0 || rep.patch.height < 0 ||
        static_cast<size_t>(rep.patch.width) * rep.patch.height > max_patch) {
      return r.Error(absl::StrCat("representative ", i, " has an implausible patch size"));
    }
    rep.patch.depth_m.resize(static_cast<size_t>(rep.patch.width) * rep.patch.height);
    HT_RETURN_IF_ERROR(r.Raw(rep.patch.depth_m.data(), rep.patch.depth_m.size() * sizeof(float)));
    HT_RETURN_IF_ERROR(r.F32(&rep.head_du));
    HT_RETURN_IF_ERROR(r.F32(&rep.head_dv));
    HT_RETURN_IF_ERROR(r.F32(&rep.head_dz_m));
    HT_RETURN_IF_ERROR(r.F32(&rep.surface_m));
    HT_RETURN_IF_ERROR(r.U8(&flag));
    rep.has_orientation = flag != 0;
    HT_RETURN_IF_ERROR(r.F64(&rep.orientation.yaw_deg));
    HT_RETURN_IF_ERROR(r.F64(&rep.orientation.pitch_deg));
    HT_RETURN_IF_ERROR(r.F64(&rep.orientation.roll_deg));
    HT_RETURN_IF_ERROR(r.I32(&rep.source_sequence));
    HT_RETURN_IF_ERROR(r.I32(&rep.source_frame));
    HT_RETURN_IF_ERROR(r.I32(&rep.bucket));
  }
  if (r.remaining() != 0) return r.Error(absl::StrCat(r.remaining(), " unexpected bytes after the representatives"));
  auto model = Create(std::move(c), std::move(t), std::move(reps));
  if (!model.ok()) return absl::InvalidArgumentError(absl::StrCat(source, ": ", model.status().message()));
  return model;
}

std::string Model::Describe() const {
  const auto& c = config_;
  const auto& t = summary_;
  return absl::StrFormat(
      "working size %dx%d (fx %.2f px), %d representatives (%d no-head), %d location buckets; trained on %d "
      "frames (%d with a visible head) from %d sequences [%s] in %.2f s; orientation labels: %s",
      c.working_width, c.working_height, c.working_intrinsics.fx_px, reps_.size(), t.negative_representatives,
      t.location_buckets, t.frames, t.visible_frames, t.sequences, t.subjects, t.train_seconds,
      c.has_orientation ? "yes" : "no");
}

size_t Model::MemoryBytes() const {
  size_t bytes = sizeof(Model) + scan_.mean_cm.capacity() * 4 + scan_.stddev_cm.capacity() * 4 +
                 scan_.window.capacity() * 4 + scan_.bits.capacity() * 8 + scan_.negative.capacity();
  for (const auto& r : reps_) bytes += sizeof(Representative) + r.patch.depth_m.capacity() * sizeof(float);
  return bytes;
}

}  // namespace headtrack
