#include "core/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <functional>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/correlation.h"
#include "core/head_position.h"
#include "core/reduce.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

// One training frame after preprocessing (working resolution).
struct Sample {
  int sequence = 0, frame = 0;
  bool mirrored = false;
  bool usable = false;  // enough foreground
  bool visible = false;
  Signature signature;
  Patch patch;
  float head_du = 0, head_dv = 0, head_dz_m = 0, surface_m = 0;
  bool has_orientation = false;
  Orientation orientation;
  double bucket_depth_m = 0;
};

// How one training copy of a frame is made from the working image.
struct Transform {
  bool mirror = false;
  int dx = 0, dy = 0;  // shift in working pixels, applied after mirroring
  // Size factor about the head window's centre, applied after mirroring (with no shift): the
  // same scene with everything `scale` times as large, at unchanged depths.
  double scale = 1.0;
};

// `img` scaled by `s` about (cx, cy) with nearest-neighbour sampling; pixels whose source lies
// outside the picture repeat its nearest border pixel, so that a torso reaching the bottom still
// reaches it.
DepthImage ScaleAbout(const DepthImage& img, double s, double cx, double cy) {
  const int rows = static_cast<int>(img.rows()), cols = static_cast<int>(img.cols());
  DepthImage out(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const int sr = std::clamp(static_cast<int>(std::floor(cy + (r + 0.5 - cy) / s)), 0, rows - 1);
    for (int c = 0; c < cols; ++c) {
      const int sc = std::clamp(static_cast<int>(std::floor(cx + (c + 0.5 - cx) / s)), 0, cols - 1);
      out(r, c) = img(sr, sc);
    }
  }
  return out;
}

DepthImage Apply(const DepthImage& src, const Transform& t, const Window& head = Window{}) {
  DepthImage img = t.mirror ? DepthImage(src.rowwise().reverse()) : src;
  if (t.scale != 1.0) return ScaleAbout(img, t.scale, head.center_x(), head.center_y());
  if (t.dx == 0 && t.dy == 0) return img;
  DepthImage out = DepthImage::Zero(img.rows(), img.cols());
  for (int r = 0; r < img.rows(); ++r) {
    const int sr = r - t.dy;
    if (sr < 0 || sr >= img.rows()) continue;
    for (int c = 0; c < img.cols(); ++c) {
      const int sc = c - t.dx;
      if (sc >= 0 && sc < img.cols()) out(r, c) = img(sr, sc);
    }
  }
  return out;
}

Window MirrorWindow(const Window& w, int cols) { return Window{cols - w.x1, w.y0, cols - w.x0, w.y1}; }

// The learned "no head" copies of one frame with a visible head at `head` (working pixels), from
// its reduced, not yet segmented image `raw` (TrainerOptions::negative_stride): out[0] is the frame
// with the person taken out, out[1] its mirror when mirroring. A copy with too little foreground
// stays unusable.
void MakeNegativeCopies(const DepthImage& raw, const Window& head, Segmenter& segmenter, const PersonClassifier* pc,
                        int min_fg, const TrainerOptions& options, Sample* out, int sequence, int frame) {
  const int W = static_cast<int>(raw.cols()), H = static_cast<int>(raw.rows());
  // Drop every component covering part of the head window (as the person classifier's labels
  // do), then segment what is left as the tracker would.
  DepthImage img = raw;
  segmenter.FindComponents(&img);
  int x0, y0, x1, y1;
  WindowPixelBounds(head, W, H, &x0, &y0, &x1, &y1);
  const std::vector<int32_t>& lab = segmenter.labels();
  std::vector<int> inside(segmenter.components().size(), 0);
  for (int r = y0; r < y1; ++r) {
    for (int c = x0; c < x1; ++c) {
      const int k = lab[r * W + c];
      if (k >= 0) ++inside[k];
    }
  }
  const double need = std::max(3.0, 0.2 * (x1 - x0) * (y1 - y0));
  for (int i = 0; i < W * H; ++i) {
    if (lab[i] >= 0 && inside[lab[i]] >= need) img.data()[i] = 0.f;
  }
  const SegmentationResult seg = segmenter.Segment(&img, nullptr, pc);
  std::vector<double> scales = {1.0};
  scales.insert(scales.end(), options.scale_augment.begin(), options.scale_augment.end());
  const int mirrors = options.mirror ? 2 : 1;
  for (size_t k = 0; k < scales.size(); ++k) {
    for (int m = 0; m < mirrors; ++m) {
      Sample& o = out[k * mirrors + m];
      o.sequence = sequence;
      o.frame = frame;
      o.mirrored = m == 1;
      o.visible = false;
      o.usable = seg.foreground_pixels >= min_fg;
      if (o.usable) {
        const Window h = m == 1 ? MirrorWindow(head, W) : head;
        ComputeSignature(Apply(img, Transform{m == 1, 0, 0, scales[k]}, h), Window{}, options.signature, &o.signature);
      }
    }
  }
}

int ResolveThreads(int t) { return t > 0 ? t : std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace

absl::Status TrainerOptions::Validate() const {
  if (working_width < 8 || working_height < 8 || working_width > kMaxWorkingSize ||
      working_height > kMaxWorkingSize) {
    return absl::InvalidArgumentError(absl::StrCat("working size ", working_width, "x", working_height,
                                                   " is outside 8..", kMaxWorkingSize));
  }
  HT_RETURN_IF_ERROR(segmentation.Validate());
  HT_RETURN_IF_ERROR(distance.Validate());
  HT_RETURN_IF_ERROR(clustering.Validate());
  if (!(signature.k_depth_m > segmentation.far_m)) {
    return absl::InvalidArgumentError("signature k_depth_m must exceed the depth gate's far_m");
  }
  if (!(min_foreground_fraction >= 0 && min_foreground_fraction < 1)) {
    return absl::InvalidArgumentError("min_foreground_fraction must be in [0, 1)");
  }
  if (!(max_head_dz_m > 0)) return absl::InvalidArgumentError("max_head_dz_m must be positive");
  if (!(patch_margin_fraction >= 0 && patch_margin_fraction <= 1)) {
    return absl::InvalidArgumentError("patch_margin_fraction must be in [0, 1]");
  }
  if (threads < 0 || threads > kMaxTrainingThreads) {
    return absl::InvalidArgumentError(
        absl::StrCat("threads must be in 0..", kMaxTrainingThreads, " (0: every core), got ", threads));
  }
  if (negative_stride < 0) return absl::InvalidArgumentError("negative_stride must be >= 0");
  for (const double f : scale_augment) {
    if (!(f >= 0.5 && f <= 2.0) || f == 1.0) {
      return absl::InvalidArgumentError(absl::StrCat("scale_augment factor ", f, " is not in [0.5, 2] without 1"));
    }
  }
  return absl::OkStatus();
}

std::string TrainerOptions::ToText() const {
  const auto& s = segmentation;
  const auto& d = distance;
  const auto& c = clustering;
  return absl::StrFormat(
      "working_size=%dx%d\nsegmentation.near_m=%g\nsegmentation.far_m=%g\nsegmentation.connect_step_m=%g\n"
      "segmentation.min_component_fraction=%g\nsegmentation.keep_depth_band_m=%g\nsignature.k_depth_m=%g\n"
      "distance.k1..k5=%g,%g,%g,%g,%g\nclustering.grid_px=%g\nclustering.depth_bin_m=%g\n"
      "clustering.initial_k_fraction=%g\nclustering.min_members=%d\nclustering.max_iterations=%d\n"
      "clustering.seed=%d\nlearn_no_head=%d\nnegative_stride=%d\nmirror=%d\nscale_augment=%s\n"
      "min_foreground_fraction=%g\npatch_margin_fraction=%g\ndefault_head_dz_m=%g\nmax_head_dz_m=%g\n",
      working_width, working_height, s.near_m, s.far_m, s.connect_step_m, s.min_component_fraction,
      s.keep_depth_band_m, signature.k_depth_m, d.k1_mean, d.k2_stddev, d.k3_window, d.k4_rows, d.k5_cols,
      c.grid_px, c.depth_bin_m, c.initial_k_fraction, c.min_members, c.max_iterations, c.seed, learn_no_head,
      negative_stride, mirror, scale_augment.empty() ? "none" : absl::StrJoin(scale_augment, ","),
      min_foreground_fraction, patch_margin_fraction, default_head_dz_m, max_head_dz_m);
}

Intrinsics WorkingIntrinsics(int input_width, int input_height, const Intrinsics& in, int work_width,
                             int work_height) {
  const double s = static_cast<double>(work_width) / input_width;
  Intrinsics k;
  k.fx_px = in.fx_px * s;
  k.fy_px = in.fx_px * s;  // square working pixels
  k.cx_px = in.cx_px * s;
  // Centre the input's rows in the working image when the aspect ratios differ.
  k.cy_px = in.cy_px * s + 0.5 * (work_height - input_height * s);
  return k;
}

absl::StatusOr<std::shared_ptr<const Model>> TrainModel(const std::vector<const LabelledSequence*>& sequences,
                                                        const TrainerOptions& options,
                                                        const TrainProgressFn& progress,
                                                        const std::atomic<bool>* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  HT_RETURN_IF_ERROR(options.Validate());
  if (sequences.empty()) return absl::InvalidArgumentError("training needs at least one sequence");
  for (const LabelledSequence* s : sequences) {
    if (s->labels.size() != s->frames.size()) {
      return absl::InvalidArgumentError(absl::StrCat("sequence '", s->name, "' has ", s->frames.size(),
                                                     " frames but ", s->labels.size(),
                                                     " labels: training needs labelled sequences"));
    }
  }
  const int W = options.working_width, H = options.working_height;
  const SequenceInfo& first = sequences[0]->info;
  const Intrinsics work_k = WorkingIntrinsics(first.width, first.height, first.intrinsics, W, H);
  std::vector<CameraMapping> mappings;
  std::vector<std::pair<int, int>> jobs;  // (sequence, frame)
  bool any_orientation = false, any_head = false;
  std::set<std::string> subjects;
  for (size_t si = 0; si < sequences.size(); ++si) {
    const LabelledSequence& s = *sequences[si];
    HT_ASSIGN_OR_RETURN(CameraMapping m, CameraMapping::Create(s.info.width, s.info.height, s.info.intrinsics, W, H,
                                                               work_k));
    mappings.push_back(std::move(m));
    for (size_t f = 0; f < s.frames.size(); ++f) {
      if (s.frames[f].cols() != s.info.width || s.frames[f].rows() != s.info.height) {
        return absl::InvalidArgumentError(absl::StrCat("sequence '", s.name, "' frame ", f, " is ",
                                                       s.frames[f].cols(), "x", s.frames[f].rows(), ", expected ",
                                                       s.info.width, "x", s.info.height));
      }
      jobs.emplace_back(static_cast<int>(si), static_cast<int>(f));
      any_orientation |= s.labels[f].orientation.has_value();
      any_head |= s.labels[f].head.has_value();
    }
    if (!s.info.subject.empty()) subjects.insert(s.info.subject);
  }

  std::vector<Transform> transforms = {Transform{}};
  if (options.mirror) transforms.push_back(Transform{true, 0, 0});
  if (options.shift_augment_px > 0) {
    const int d = options.shift_augment_px;
    for (bool m : options.mirror ? std::vector<bool>{false, true} : std::vector<bool>{false}) {
      for (auto [dx, dy] : {std::pair{-d, 0}, std::pair{d, 0}, std::pair{0, -d}, std::pair{0, d}}) {
        transforms.push_back(Transform{m, dx, dy});
      }
    }
  }
  for (const double f : options.scale_augment) {
    for (bool m : options.mirror ? std::vector<bool>{false, true} : std::vector<bool>{false}) {
      transforms.push_back(Transform{m, 0, 0, f});
    }
  }
  const int copies = static_cast<int>(transforms.size());
  // Learned "no head" copies per frame: the person removed, plain and mirrored.
  const bool augment_negatives = options.learn_no_head && options.negative_stride > 0;
  const int negative_copies =
      augment_negatives ? (options.mirror ? 2 : 1) * (1 + static_cast<int>(options.scale_augment.size())) : 0;
  const int slots = copies + negative_copies;
  std::vector<Sample> samples(jobs.size() * slots);
  const int threads = ResolveThreads(options.threads);
  std::atomic<bool> cancelled{false};
  const int min_fg = static_cast<int>(options.min_foreground_fraction * W * H);
  auto run_parallel = [&](const std::function<void(int64_t, Segmenter&, DepthImage&)>& body) {
    std::atomic<int64_t> next{0};
    auto worker = [&]() {
      Segmenter segmenter(options.segmentation, work_k.fx_px, work_k.fy_px);
      DepthImage work;
      for (int64_t j = next++; j < static_cast<int64_t>(jobs.size()); j = next++) {
        if (cancel && cancel->load()) {
          cancelled = true;
          return;
        }
        body(j, segmenter, work);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  };

  // Pass 1: which connected components are the person's? A component is when it covers part of the
  // labelled head window.
  std::optional<PersonClassifier> classifier;
  if (options.learn_person_classifier) {
    std::vector<std::vector<ComponentFeatures>> feats(jobs.size());
    std::vector<std::vector<uint8_t>> is_person(jobs.size());
    run_parallel([&](int64_t j, Segmenter& segmenter, DepthImage& work) {
      const auto [si, f] = jobs[j];
      const LabelledSequence& s = *sequences[si];
      mappings[si].Reduce(s.frames[f], &work);
      segmenter.FindComponents(&work);
      const auto& comps = segmenter.components();
      feats[j] = comps;
      is_person[j].assign(comps.size(), 0);
      const FrameLabel& label = s.labels[f];
      if (!label.visible) return;
      const Window w = mappings[si].InputToWork(label.window).ClippedTo(W, H);
      int x0, y0, x1, y1;
      WindowPixelBounds(w, W, H, &x0, &y0, &x1, &y1);
      std::vector<int> inside(comps.size(), 0);
      const auto& lab = segmenter.labels();
      for (int r = y0; r < y1; ++r) {
        for (int c = x0; c < x1; ++c) {
          const int k = lab[r * W + c];
          if (k >= 0) ++inside[k];
        }
      }
      const double need = std::max(3.0, 0.2 * (x1 - x0) * (y1 - y0));
      for (size_t k = 0; k < comps.size(); ++k) is_person[j][k] = inside[k] >= need;
    });
    if (cancelled) return absl::CancelledError("training cancelled");
    std::vector<ComponentFeatures> all;
    std::vector<uint8_t> all_labels;
    for (size_t j = 0; j < jobs.size(); ++j) {
      all.insert(all.end(), feats[j].begin(), feats[j].end());
      all_labels.insert(all_labels.end(), is_person[j].begin(), is_person[j].end());
    }
    auto pc = PersonClassifier::Train(all, all_labels);
    if (pc.ok()) classifier = std::move(*pc);
    if (progress) progress(1, 1, "person classifier");
  }
  const PersonClassifier* pc = classifier ? &*classifier : nullptr;

  std::atomic<int64_t> done{0};
  run_parallel([&](int64_t j, Segmenter& segmenter, DepthImage& work) {
      const auto [si, f] = jobs[j];
      const LabelledSequence& s = *sequences[si];
      const FrameLabel& label = s.labels[f];
      mappings[si].Reduce(s.frames[f], &work);
      const Window base = mappings[si].InputToWork(label.window).ClippedTo(W, H);
      if (negative_copies > 0 && label.visible && !base.empty() && f % options.negative_stride == 0) {
        const DepthImage raw = work;
        MakeNegativeCopies(raw, base, segmenter, pc, min_fg, options, &samples[j * slots + copies], si, f);
      }
      const SegmentationResult seg = segmenter.Segment(&work, nullptr, pc);
      // Shifted copies only of heads wholly inside the picture: a clipped label cannot be moved.
      const bool interior = base.x0 > 0.5 && base.y0 > 0.5 && base.x1 < W - 0.5 && base.y1 < H - 0.5;
      for (int copy = 0; copy < copies; ++copy) {
        const Transform& t = transforms[copy];
        Sample& out = samples[j * slots + copy];
        out.sequence = si;
        out.frame = f;
        out.mirrored = t.mirror;
        out.usable = false;
        if ((t.dx != 0 || t.dy != 0 || t.scale != 1.0) && !(label.visible && interior)) continue;
        Window w = t.mirror ? MirrorWindow(base, W) : base;
        const double cx = w.center_x(), cy = w.center_y();
        const DepthImage img = Apply(work, t, w);
        out.usable = seg.foreground_pixels >= min_fg;
        if (t.scale != 1.0) {
          w = Window{cx + t.scale * (w.x0 - cx), cy + t.scale * (w.y0 - cy), cx + t.scale * (w.x1 - cx),
                     cy + t.scale * (w.y1 - cy)};
          if (w.x0 < 0 || w.y0 < 0 || w.x1 > W || w.y1 > H) continue;  // grown out of the picture
        }
        w = Window{w.x0 + t.dx, w.y0 + t.dy, w.x1 + t.dx, w.y1 + t.dy}.ClippedTo(W, H);
        out.visible = label.visible && !w.empty();
        if (!out.visible) w = Window{};
        ComputeSignature(img, w, options.signature, &out.signature);
        if (!out.visible) continue;
        const double mx = options.patch_margin_fraction * w.width(), my = options.patch_margin_fraction * w.height();
        out.patch = CutPatch(img, Window{w.x0 - mx, w.y0 - my, w.x1 + mx, w.y1}.ClippedTo(W, H));
        const std::optional<float> surface = SurfaceDepth(img, w);
        out.surface_m = surface.value_or(0.f);
        out.bucket_depth_m = label.head ? label.head->z_m : surface.value_or(0.f);
        if (label.head && surface && label.head->z_m > 0) {
          // The label's centre, seen by the working camera, moved like the image.
          double u, v;
          Project(*label.head, s.info.intrinsics, &u, &v);
          const Window p = mappings[si].InputToWork(Window{u, v, u, v});
          double uw = (t.mirror ? W - p.x0 : p.x0) + t.dx, vw = p.y0 + t.dy;
          if (t.scale != 1.0) {  // scaled copies are never shifted
            uw = cx + t.scale * (uw - cx);
            vw = cy + t.scale * (vw - cy);
          }
          out.head_du = static_cast<float>((uw - w.center_x()) / std::max(1.0, w.width()));
          out.head_dv = static_cast<float>((vw - w.center_y()) / std::max(1.0, w.height()));
          // A head `scale` times as large has its centre that much farther behind its surface.
          const double dz = label.head->z_m - *surface;
          out.head_dz_m = static_cast<float>(t.scale * (dz <= options.max_head_dz_m ? dz : options.default_head_dz_m));
        } else {
          out.head_dz_m = static_cast<float>(options.default_head_dz_m);
        }
        if (label.orientation) {
          out.has_orientation = true;
          out.orientation = *label.orientation;
          if (t.mirror) {
            out.orientation.yaw_deg = -out.orientation.yaw_deg;
            out.orientation.roll_deg = -out.orientation.roll_deg;
          }
        }
      }
      const int64_t d = ++done;
      if (progress && (d % 256 == 0 || d == static_cast<int64_t>(jobs.size()))) {
        progress(d, static_cast<int64_t>(jobs.size()), "signatures");
      }
  });
  if (cancelled) return absl::CancelledError("training cancelled");

  // k-means features: the signature scaled so squared distances follow D's weights.
  const int dim = 6 + H + W;
  auto feature = [&](const Sample& s, Eigen::Ref<Eigen::RowVectorXf, 0, Eigen::InnerStride<>> x) {
    const DistanceOptions& d = options.distance;
    x[0] = static_cast<float>(d.k1_mean * s.signature.mean_cm);
    x[1] = static_cast<float>(d.k2_stddev * s.signature.stddev_cm);
    const Window& w = s.signature.window;
    const float k3 = static_cast<float>(d.k3_window);
    x[2] = k3 * w.x0;
    x[3] = k3 * w.y0;
    x[4] = k3 * w.x1;
    x[5] = k3 * w.y1;
    const float k4 = std::sqrt(static_cast<float>(d.k4_rows)), k5 = std::sqrt(static_cast<float>(d.k5_cols));
    for (int r = 0; r < H; ++r) {
      const uint64_t bit = uint64_t{1} << (r % 64);
      x[6 + r] = k4 * ((s.signature.row_bits.pos[r / 64] & bit) ? 1.f : (s.signature.row_bits.neg[r / 64] & bit) ? -1.f : 0.f);
    }
    for (int c = 0; c < W; ++c) {
      const uint64_t bit = uint64_t{1} << (c % 64);
      x[6 + H + c] = k5 * ((s.signature.col_bits.pos[c / 64] & bit) ? 1.f : (s.signature.col_bits.neg[c / 64] & bit) ? -1.f : 0.f);
    }
  };

  std::vector<int> pos_idx, neg_idx;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].usable) continue;
    (samples[i].visible ? pos_idx : neg_idx).push_back(static_cast<int>(i));
  }
  if (pos_idx.empty()) {
    return absl::FailedPreconditionError("no training frame has a visible head with enough foreground");
  }
  ClusteringOptions copt = options.clustering;
  copt.threads = threads;
  auto cluster_set = [&](const std::vector<int>& idx, bool negative) -> absl::StatusOr<ClusteringResult> {
    Eigen::MatrixXf x(idx.size(), dim);
    std::vector<BucketKey> keys(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) {
      const Sample& s = samples[idx[i]];
      feature(s, x.row(i));
      keys[i] = negative ? BucketKey{0, 0, 0}
                         : MakeBucketKey(s.signature.window.center_x(), s.signature.window.center_y(),
                                         s.bucket_depth_m, copt);
    }
    return ClusterByLocation(x, keys, copt);
  };
  if (progress) progress(0, 1, "clustering");
  HT_ASSIGN_OR_RETURN(ClusteringResult pos, cluster_set(pos_idx, false));
  ClusteringResult neg;
  if (options.learn_no_head && !neg_idx.empty()) {
    HT_ASSIGN_OR_RETURN(neg, cluster_set(neg_idx, true));
  }
  if (cancel && cancel->load()) return absl::CancelledError("training cancelled");
  if (progress) progress(1, 1, "clustering");

  std::vector<Representative> reps;
  auto emit = [&](const ClusteringResult& cr, const std::vector<int>& idx, bool negative) {
    for (const Cluster& c : cr.clusters) {
      const Sample& s = samples[idx[c.representative]];
      Representative r;
      r.signature = s.signature;
      r.negative = negative;
      r.patch = s.patch;
      r.head_du = s.head_du;
      r.head_dv = s.head_dv;
      r.head_dz_m = s.head_dz_m;
      r.surface_m = s.surface_m;
      r.has_orientation = s.has_orientation;
      r.orientation = s.orientation;
      r.source_sequence = s.sequence;
      r.source_frame = s.frame;
      r.bucket = negative ? -1 : c.bucket;
      reps.push_back(std::move(r));
    }
  };
  emit(pos, pos_idx, false);
  emit(neg, neg_idx, true);

  ModelConfig config;
  config.working_width = W;
  config.working_height = H;
  config.working_intrinsics = work_k;
  config.segmentation = options.segmentation;
  config.signature = options.signature;
  config.distance = options.distance;
  config.default_head_dz_m = options.default_head_dz_m;
  config.has_orientation = any_orientation;
  config.person_classifier = classifier;
  config.training_options_text = options.ToText();
  (void)any_head;

  TrainingSummary summary;
  summary.sequences = static_cast<int64_t>(sequences.size());
  summary.frames = static_cast<int64_t>(jobs.size());
  for (const auto& [si, f] : jobs) summary.visible_frames += sequences[si]->labels[f].visible;
  summary.location_buckets = static_cast<int64_t>(pos.buckets.size());
  summary.representatives = static_cast<int64_t>(reps.size());
  summary.negative_representatives = static_cast<int64_t>(neg.clusters.size());
  summary.subjects = absl::StrJoin(subjects, ",");
  summary.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return Model::Create(std::move(config), std::move(summary), std::move(reps));
}

}  // namespace headtrack
