#include "core/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/correlation.h"
#include "core/head_position.h"
#include "core/matcher.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

using Clock = std::chrono::steady_clock;

double Us(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

constexpr double kDegToRad = M_PI / 180.0;

Window Shifted(const Window& w, double dx, double dy) { return Window{w.x0 + dx, w.y0 + dy, w.x1 + dx, w.y1 + dy}; }

// `moved` with each edge that `trained` had on the picture's border (within half a pixel) put back
// on that border: the representative's head was cut there, so wherever the alignment moves it, the
// visible head still ends at the border. The left and right edges only when `sides`.
Window KeepBorderEdges(const Window& trained, Window moved, int cols, int rows, bool sides) {
  constexpr double kBorderPx = 0.5;
  if (trained.y0 <= kBorderPx) moved.y0 = 0;
  if (trained.y1 >= rows - kBorderPx) moved.y1 = rows;
  if (sides && trained.x0 <= kBorderPx) moved.x0 = 0;
  if (sides && trained.x1 >= cols - kBorderPx) moved.x1 = cols;
  return moved;
}

}  // namespace

absl::Status TrackerOptions::Validate() const {
  if (align_radius_px < 0 || align_radius_px > 16) {
    return absl::InvalidArgumentError("align_radius_px must be in 0..16");
  }
  if (max_candidates < 1 || max_candidates > 256) {
    return absl::InvalidArgumentError("max_candidates must be in 1..256");
  }
  if (!(candidate_ratio >= 1)) return absl::InvalidArgumentError("candidate_ratio must be >= 1");
  if (!(k6 >= 0 && k7 >= 0)) return absl::InvalidArgumentError("k6 and k7 must be >= 0");
  if (!(weight_epsilon > 0)) return absl::InvalidArgumentError("weight_epsilon must be positive");
  if (!(drop_correlation_ratio == 0 || drop_correlation_ratio >= 1)) {
    return absl::InvalidArgumentError("drop_correlation_ratio must be 0 (off) or >= 1");
  }
  if (!(min_foreground_fraction >= 0 && min_foreground_fraction < 1)) {
    return absl::InvalidArgumentError("min_foreground_fraction must be in [0, 1)");
  }
  if (!(min_tracked_foreground_window_fraction >= 0 && min_tracked_foreground_window_fraction <= 1)) {
    return absl::InvalidArgumentError("min_tracked_foreground_window_fraction must be in [0, 1]");
  }
  if (!(lost_correlation > 0)) return absl::InvalidArgumentError("lost_correlation must be positive");
  if (!(acquire_correlation > 0 && acquire_correlation <= lost_correlation)) {
    return absl::InvalidArgumentError("acquire_correlation must be in (0, lost_correlation]");
  }
  if (!(no_head_margin >= 0 && no_head_margin <= no_head_doubt_margin)) {
    return absl::InvalidArgumentError("no_head_margin must be in [0, no_head_doubt_margin]");
  }
  if (!(acquire_proposal_head_width_m >= 0 && acquire_proposal_head_width_m <= 1)) {
    return absl::InvalidArgumentError("acquire_proposal_head_width_m must be in [0, 1] (metres)");
  }
  if (!(acquire_body_below_heights >= 0 && acquire_body_below_heights <= 16)) {
    return absl::InvalidArgumentError("acquire_body_below_heights must be in [0, 16]");
  }
  if (!(max_above_heights >= 0)) return absl::InvalidArgumentError("max_above_heights must be >= 0");
  if (!(acquire_edge_correlation > 0)) return absl::InvalidArgumentError("acquire_edge_correlation must be positive");
  if (!(acquire_max_wider_fraction >= 0 && acquire_max_wider_fraction <= 1)) {
    return absl::InvalidArgumentError("acquire_max_wider_fraction must be in [0, 1]");
  }
  return static_scene.Validate();
}

Tracker::Tracker(std::shared_ptr<const Model> model, TrackerOptions options)
    : model_(std::move(model)),
      index_(MatchIndex::Shared(model_)),
      options_(options),
      segmenter_(model_->config().segmentation, model_->config().working_intrinsics.fx_px,
                 model_->config().working_intrinsics.fy_px),
      filter_(options.smoothing_options),
      static_scene_(options.static_scene) {}

void Tracker::Reset() {
  has_previous_ = false;
  was_tracking_ = false;
  filter_.Reset();
  static_scene_.Reset();
}

absl::Status Tracker::PrepareMapping(int width, int height, const Intrinsics& k) {
  if (mapping_ && mapping_->input_width() == width && mapping_->input_height() == height &&
      mapping_->input_intrinsics().fx_px == k.fx_px && mapping_->input_intrinsics().fy_px == k.fy_px &&
      mapping_->input_intrinsics().cx_px == k.cx_px && mapping_->input_intrinsics().cy_px == k.cy_px) {
    return absl::OkStatus();
  }
  const ModelConfig& c = model_->config();
  HT_ASSIGN_OR_RETURN(CameraMapping m, CameraMapping::Create(width, height, k, c.working_width, c.working_height,
                                                             c.working_intrinsics));
  mapping_ = std::move(m);
  return absl::OkStatus();
}

void Tracker::SetPreviousWindow(const Window& input_window, const Intrinsics& intrinsics, int width, int height) {
  if (!PrepareMapping(width, height, intrinsics).ok() || input_window.empty()) return;
  // The window may come from a caller: ignore one that is not finite and limit the rest to the
  // picture widened by its own size on every side (a head partly outside stays as it is), so that
  // the window term of D stays finite.
  const Window& w = input_window;
  if (!std::isfinite(w.x0) || !std::isfinite(w.y0) || !std::isfinite(w.x1) || !std::isfinite(w.y1)) return;
  const Window limited{std::clamp(w.x0, -1.0 * width, 2.0 * width), std::clamp(w.y0, -1.0 * height, 2.0 * height),
                       std::clamp(w.x1, -1.0 * width, 2.0 * width), std::clamp(w.y1, -1.0 * height, 2.0 * height)};
  if (limited.empty()) return;
  previous_work_ = mapping_->InputToWork(limited);
  has_previous_ = true;
  was_tracking_ = true;
}

absl::StatusOr<TrackResult> Tracker::Track(const DepthImage& frame, const Intrinsics& intrinsics, double dt_s,
                                           TrackDetail* detail) {
  absl::StatusOr<TrackResult> result = TrackFrame(frame, intrinsics, dt_s, detail);
  if (options_.release_buffers) {
    work_.resize(0, 0);
    frame_.Release();
    segmenter_.ReleaseBuffers();
  }
  return result;
}

absl::StatusOr<TrackResult> Tracker::TrackFrame(const DepthImage& frame, const Intrinsics& intrinsics, double dt_s,
                                                TrackDetail* detail) {
  const Clock::time_point t0 = Clock::now();
  if (frame.size() == 0) return absl::InvalidArgumentError("empty depth frame");
  HT_RETURN_IF_ERROR(PrepareMapping(static_cast<int>(frame.cols()), static_cast<int>(frame.rows()), intrinsics));
  const ModelConfig& cfg = model_->config();
  const int W = cfg.working_width, H = cfg.working_height;
  if (dt_s <= 0) dt_s = 1.0 / 30.0;

  mapping_->Reduce(frame, &work_);
  const Clock::time_point t1 = Clock::now();
  const bool guided = options_.guided_segmentation && has_previous_ && was_tracking_;
  // The still scene learns from the whole picture, before segmentation drops the clutter; with
  // no track running, the clutter it knows is taken out of the picture first.
  if (has_previous_ && was_tracking_) static_scene_.Update(work_, previous_work_);
  if (!was_tracking_ && options_.static_scene.subtract_while_acquiring) static_scene_.Subtract(&work_);
  const SegmentationResult seg = segmenter_.Segment(
      &work_, nullptr, cfg.person_classifier ? &*cfg.person_classifier : nullptr, guided ? &previous_work_ : nullptr);
  const Clock::time_point t2 = Clock::now();

  TrackResult result;
  result.status = TrackStatus::kNoPerson;
  auto finish_lost = [&](TrackStatus status, double confidence) {
    result.status = status;
    result.confidence = std::clamp(confidence, 0.0, 1.0);
    has_previous_ = false;
    was_tracking_ = false;
  };
  if (detail) {
    detail->candidates.clear();
    detail->foreground_pixels = seg.foreground_pixels;
    detail->no_head_vote = false;
    detail->best_head_distance = detail->best_no_head_distance = 0;
    detail->best_correlation = kNoCorrelation;
  }
  auto stamp = [&](Clock::time_point a, Clock::time_point b, Clock::time_point c, Clock::time_point d) {
    if (!detail) return;
    detail->times.reduce_us = Us(t0, t1);
    detail->times.segment_us = Us(t1, t2);
    detail->times.match_us = Us(a, b);
    detail->times.correlate_us = Us(c, d);
    detail->times.total_us = Us(t0, Clock::now());
  };

  double min_foreground = options_.min_foreground_fraction * W * H;
  if (guided && options_.min_tracked_foreground_window_fraction > 0) {
    min_foreground = std::min(min_foreground, options_.min_tracked_foreground_window_fraction *
                                                  previous_work_.width() * previous_work_.height());
  }
  if (seg.foreground_pixels < min_foreground) {
    finish_lost(TrackStatus::kNoPerson, 1.0 - seg.foreground_pixels / (min_foreground + 1));
    result.confidence = 0.0;
    stamp(t2, t2, t2, t2);
    return result;
  }

  const bool tracked_window = options_.use_previous_window && has_previous_ && was_tracking_;
  const std::optional<Window> proposal =
      options_.use_previous_window && !tracked_window
          ? ProposeHeadWindow(work_, cfg.working_intrinsics.fx_px, options_.acquire_proposal_head_width_m)
          : std::nullopt;
  const bool use_window = tracked_window || proposal.has_value();
  ComputeSignature(work_, tracked_window ? previous_work_ : proposal.value_or(Window{}), cfg.signature, &signature_);
  MatchResult match;
  const int n = options_.mode == InterpolationMode::kNearestOnly ? 1 : options_.max_candidates;
  index_->Match(signature_, use_window, n, &match);
  const Clock::time_point t3 = Clock::now();

  const bool no_head = match.best_no_head < options_.no_head_margin * match.best_head_no_window;
  const bool doubt = !no_head && match.best_no_head < options_.no_head_doubt_margin * match.best_head_no_window;
  if (detail) {
    detail->no_head_vote = no_head;
    detail->best_head_distance = match.best_head_no_window;
    detail->best_no_head_distance = match.best_no_head;
  }
  if (no_head || match.best.empty()) {
    finish_lost(TrackStatus::kLost, 0.0);
    stamp(t2, t3, t3, t3);
    return result;
  }

  // Starting a track, or keeping one that a near no-head representative doubts, passes the
  // acquisition rules.
  const bool acquiring = !was_tracking_ || doubt;

  // Candidates: the n best, without those far worse than the best, and without those that cannot
  // correlate within drop_correlation_ratio of the best C before them.
  const float best_d = match.best.front().distance;
  const auto& reps = model_->representatives();
  struct Scored {
    int rep;
    double d, c, w;
    int dx, dy;
    Window window;  // the candidate's proposal in working pixels
    Window free_window;  // the same before KeepBorderEdges
  };
  Scored scored[256];
  int count = 0;
  struct Dropped {
    int rep;
    double d;
    float bound;
  };
  Dropped dropped[256];
  int dropped_count = 0;
  frame_.Reset(work_);
  double best_c = kNoCorrelation;
  const bool may_drop = options_.mode == InterpolationMode::kFull && options_.drop_correlation_ratio > 0;
  bool aligned_one = false;  // the first candidate is aligned without a bound
  for (const Match& m : match.best) {
    if (m.distance > options_.candidate_ratio * best_d + 1e-6) break;
    const float give_up_at =
        may_drop && aligned_one ? static_cast<float>(options_.drop_correlation_ratio * best_c) : kNoBound;
    const Patch& patch = reps[m.representative].patch;
    const PatchStats* stats = &reps[m.representative].patch_stats;
    const Alignment a = options_.coarse_to_fine
                            ? AlignPatchCoarseToFine(frame_, patch, options_.align_radius_px, give_up_at, stats)
                            : AlignPatch(frame_, patch, options_.align_radius_px, give_up_at, stats);
    if (a.gave_up) {
      dropped[dropped_count++] = Dropped{m.representative, m.distance, give_up_at};
      continue;
    }
    const Representative& rep = reps[m.representative];
    Window proposal = Shifted(rep.signature.window, a.dx + (options_.subpixel ? a.sub_dx : 0.f),
                              a.dy + (options_.subpixel ? a.sub_dy : 0.f));
    // A candidate whose window lies on still clutter neither weighs nor counts toward the best C.
    if (static_scene_.IsStatic(work_, proposal)) {
      dropped[dropped_count++] = Dropped{m.representative, m.distance, a.correlation};
      continue;
    }
    aligned_one = true;
    best_c = std::min<double>(best_c, a.correlation);
    if (options_.depth_scaling && rep.surface_m > 0) {
      if (const std::optional<float> z = SurfaceDepth(work_, proposal); z && *z > 0) {
        const double s = std::clamp(static_cast<double>(rep.surface_m) / *z, 0.6, 1.6);
        const double cx = proposal.center_x(), cy = proposal.center_y();
        const double hw = 0.5 * s * proposal.width(), hh = 0.5 * s * proposal.height();
        proposal = Window{cx - hw, cy - hh, cx + hw, cy + hh};
      }
    }
    const Window free_proposal = proposal;
    if (options_.keep_border_edges) proposal = KeepBorderEdges(rep.signature.window, proposal, W, H, !acquiring);
    scored[count++] = Scored{m.representative, m.distance, a.correlation, 0.0, a.dx, a.dy, proposal, free_proposal};
  }
  const Clock::time_point t4 = Clock::now();
  if (detail) detail->best_correlation = best_c;

  const double eps = options_.weight_epsilon;
  double total = 0;
  for (int i = 0; i < count; ++i) {
    double w;
    switch (options_.mode) {
      case InterpolationMode::kWithoutCorrelation:
        w = 1.0 / std::pow(std::max(scored[i].d, eps), options_.k6);
        break;
      case InterpolationMode::kNearestOnly:
        w = i == 0 ? 1.0 : 0.0;
        break;
      case InterpolationMode::kFull:
      default:
        w = 1.0 / (std::pow(std::max(scored[i].d, eps), options_.k6) * std::pow(std::max(scored[i].c, eps), options_.k7));
    }
    scored[i].w = w;
    total += w;
  }
  Window win, free_win;
  double du = 0, dv = 0, dz = 0, ys = 0, yc = 0, pitch = 0, roll = 0;
  for (int i = 0; i < count; ++i) {
    const double w = scored[i].w / total;
    scored[i].w = w;
    const Representative& r = reps[scored[i].rep];
    win.x0 += w * scored[i].window.x0;
    win.y0 += w * scored[i].window.y0;
    win.x1 += w * scored[i].window.x1;
    win.y1 += w * scored[i].window.y1;
    free_win.x0 += w * scored[i].free_window.x0;
    free_win.y0 += w * scored[i].free_window.y0;
    free_win.x1 += w * scored[i].free_window.x1;
    free_win.y1 += w * scored[i].free_window.y1;
    du += w * r.head_du;
    dv += w * r.head_dv;
    dz += w * r.head_dz_m;
    ys += w * std::sin(r.orientation.yaw_deg * kDegToRad);
    yc += w * std::cos(r.orientation.yaw_deg * kDegToRad);
    pitch += w * r.orientation.pitch_deg;
    roll += w * r.orientation.roll_deg;
  }

  // Every frame that got this far reports its weighted candidates, lost or not.
  auto report_candidates = [&] {
    if (!detail) return;
    for (int i = 0; i < count; ++i) {
      detail->candidates.push_back(Candidate{scored[i].rep, scored[i].d, scored[i].c, scored[i].w,
                                             mapping_->WorkToInput(scored[i].window)});
    }
    for (int i = 0; i < dropped_count; ++i) {
      detail->candidates.push_back(Candidate{dropped[i].rep, dropped[i].d, dropped[i].bound, 0.0,
                                             mapping_->WorkToInput(reps[dropped[i].rep].signature.window), true});
    }
  };
  const double limit = acquiring ? options_.acquire_correlation : options_.lost_correlation;
  if (best_c > limit) {
    finish_lost(TrackStatus::kLost, 0.5 * limit / best_c);
    stamp(t2, t3, t3, t4);
    report_candidates();
    return result;
  }

  const bool check_body = acquiring && options_.acquire_body_below_heights > 0;
  const bool check_rows = acquiring && options_.acquire_max_wider_fraction < 1;
  const bool check_edge = acquiring && options_.acquire_edge_correlation < options_.acquire_correlation;
  if (options_.require_head_silhouette || check_body || check_rows || check_edge) {
    const SilhouetteRows sil = CountSilhouetteRows(work_, win, options_.refinement);
    const bool no_head_here =
        options_.require_head_silhouette &&
        ((sil.head_wide == 0 && sil.wider > 0) || (sil.centre_in_picture && sil.foreground_rows == 0) ||
         sil.rows_above > options_.max_above_heights * win.height());
    const bool mostly_too_wide =
        check_rows && sil.wider > options_.acquire_max_wider_fraction * (sil.head_wide + sil.wider);
    const bool nothing_below =
        check_body && !sil.reaches_bottom && sil.rows_below < options_.acquire_body_below_heights * win.height();
    const bool cut_by_edge = check_edge && sil.at_side_edge > 0 && best_c > options_.acquire_edge_correlation;
    if (no_head_here || mostly_too_wide || nothing_below || cut_by_edge) {
      finish_lost(TrackStatus::kLost, 0.0);
      stamp(t2, t3, t3, t4);
      report_candidates();
      return result;
    }
  }
  const bool moved_to_border =
      free_win.x0 != win.x0 || free_win.y0 != win.y0 || free_win.x1 != win.x1 || free_win.y1 != win.y1;
  win = RefineWindow(work_, win, options_.refinement);
  // The learned offsets are relative to the candidates' own windows, so the 3D centre is taken
  // from the window they interpolate to before any edge was kept on the border.
  const Window centre_win = moved_to_border ? RefineWindow(work_, free_win, options_.refinement) : win;

  // 3D centre: surface depth in the window plus the learned offset, back-projected.
  const double u = centre_win.center_x() + du * centre_win.width(), v = centre_win.center_y() + dv * centre_win.height();
  const std::optional<float> surface = SurfaceDepth(work_, win);
  const double z = (surface ? *surface : signature_.mean_cm / 100.0) + dz;
  Point3 head = BackProject(u, v, z, cfg.working_intrinsics);

  const bool reacquired = !was_tracking_;
  if (options_.smoothing) {
    if (reacquired) filter_.Reset();
    // The 3D centre is filtered in centimetres, close to the scale of working pixels, so that one
    // set of filter constants suits both.
    const auto s = filter_.Filter(
        {win.x0, win.y0, win.x1, win.y1, 100 * head.x_m, 100 * head.y_m, 100 * head.z_m}, dt_s);
    win = Window{s[0], s[1], s[2], s[3]};
    head = Point3{s[4] / 100, s[5] / 100, s[6] / 100};
  }

  previous_work_ = win;
  has_previous_ = true;
  was_tracking_ = true;

  result.status = TrackStatus::kTracking;
  const Window input_win = mapping_->WorkToInput(win);
  result.window = input_win.ClippedTo(frame.cols(), frame.rows());
  if (result.window.empty()) result.window = input_win;
  result.head = head;
  if (cfg.has_orientation) {
    result.orientation = Orientation{std::atan2(ys, yc) / kDegToRad, pitch, roll};
  }
  result.confidence = std::clamp(1.0 - 0.5 * best_c / options_.lost_correlation, 0.0, 1.0);
  stamp(t2, t3, t3, t4);
  report_candidates();
  return result;
}

}  // namespace headtrack
