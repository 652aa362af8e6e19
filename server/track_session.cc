#include "server/track_session.h"

#include <chrono>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/frame_decoder.h"
#include "server/status_util.h"

namespace headtrack::server {
namespace {

double MicrosSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
}

v1::TrackStatus ToProto(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTracking:
      return v1::TRACK_STATUS_TRACKING;
    case TrackStatus::kLost:
      return v1::TRACK_STATUS_LOST;
    case TrackStatus::kNoPerson:
      return v1::TRACK_STATUS_NO_PERSON;
  }
  return v1::TRACK_STATUS_UNSPECIFIED;
}

}  // namespace

TrackSession::TrackSession(const ModelRepository* repository, Metrics* metrics, int max_candidates)
    : repository_(repository), metrics_(metrics), max_candidates_(max_candidates) {}

absl::Status TrackSession::Configure(const v1::StreamConfig& config) {
  tracker_.reset();
  last_window_.reset();
  last_capture_us_.reset();
  if (absl::Status s = ValidateStreamConfig(config); !s.ok()) {
    config_.reset();
    config_error_ = absl::InvalidArgumentError(absl::StrCat("stream configuration rejected: ", s.message()));
    return config_error_;
  }
  config_ = config;
  intrinsics_ = IntrinsicsFromProto(config.intrinsics());
  config_error_ = absl::OkStatus();
  return absl::OkStatus();
}

v1::TrackResponse TrackSession::Fail(v1::TrackResponse response, const absl::Status& status, double elapsed_us,
                                     std::optional<double> decode_us) {
  v1::FrameError* error = response.mutable_error();
  error->set_code(static_cast<int>(ToGrpcCode(status.code())));
  error->set_message(std::string(status.message()));
  response.set_server_latency_us(static_cast<int64_t>(std::lround(elapsed_us)));
  if (metrics_ != nullptr) metrics_->ObserveFrame(true, TrackStatus::kNoPerson, decode_us, StageTimes{}, elapsed_us);
  return response;
}

v1::TrackResponse TrackSession::Process(const v1::Frame& frame, const v1::Window* previous_window) {
  const auto start = std::chrono::steady_clock::now();
  v1::TrackResponse response;
  response.set_frame_id(frame.frame_id());
  response.set_capture_time_us(frame.capture_time_us());
  if (!config_.has_value()) return Fail(std::move(response), config_error_, MicrosSince(start));

  // One model handle per frame: held only until this frame is answered (and by the tracker).
  absl::StatusOr<ServedModel> served = repository_->Resolve(config_->model_name(), config_->model_version());
  if (!served.ok()) {
    // The tracker must not keep an unloaded version in memory until the stream closes; the last
    // window still seeds the tracker of whichever version serves next.
    tracker_.reset();
    return Fail(std::move(response), served.status(), MicrosSince(start));
  }

  const auto decode_start = std::chrono::steady_clock::now();
  absl::StatusOr<DepthImage> depth = DecodeFrame(*config_, frame);
  const double decode_us = MicrosSince(decode_start);
  if (!depth.ok()) return Fail(std::move(response), depth.status(), MicrosSince(start), decode_us);

  if (tracker_ == nullptr || tracker_->model_ptr() != served->model) {
    TrackerOptions options;
    options.smoothing = config_->smoothing();
    options.max_candidates = max_candidates_;
    // An open stream between frames keeps only its temporal state (see the memory bound in
    // BENCHMARKS.md); the buffers of a frame are reused from the allocator by the next one.
    options.release_buffers = true;
    tracker_ = std::make_unique<Tracker>(served->model, options);
    tracker_version_ = served->version;
    // A swapped-in version continues from where the old one was looking.
    if (last_window_.has_value()) {
      tracker_->SetPreviousWindow(*last_window_, intrinsics_, config_->width_px(), config_->height_px());
    }
  }
  if (previous_window != nullptr) {
    const Window w{previous_window->x0_px(), previous_window->y0_px(), previous_window->x1_px(),
                   previous_window->y1_px()};
    if (!w.empty()) tracker_->SetPreviousWindow(w, intrinsics_, config_->width_px(), config_->height_px());
  }
  double dt_s = 0;
  if (last_capture_us_.has_value() && frame.capture_time_us() > *last_capture_us_) {
    dt_s = static_cast<double>(frame.capture_time_us() - *last_capture_us_) * 1e-6;
  }
  last_capture_us_ = frame.capture_time_us();

  TrackDetail detail;
  absl::StatusOr<TrackResult> result = tracker_->Track(*depth, intrinsics_, dt_s, &detail);
  if (!result.ok()) return Fail(std::move(response), result.status(), MicrosSince(start), decode_us);

  response.set_status(ToProto(result->status));
  response.set_confidence(result->confidence);
  response.set_model_name(served->name);
  response.set_model_version(served->version);
  if (result->status == TrackStatus::kTracking) {
    last_window_ = result->window;
    v1::Window* w = response.mutable_window();
    w->set_x0_px(result->window.x0);
    w->set_y0_px(result->window.y0);
    w->set_x1_px(result->window.x1);
    w->set_y1_px(result->window.y1);
    if (result->head.has_value()) {
      v1::Point3* p = response.mutable_head();
      p->set_x_m(result->head->x_m);
      p->set_y_m(result->head->y_m);
      p->set_z_m(result->head->z_m);
    }
    if (result->orientation.has_value()) {
      v1::Orientation* o = response.mutable_orientation();
      o->set_yaw_deg(result->orientation->yaw_deg);
      o->set_pitch_deg(result->orientation->pitch_deg);
      o->set_roll_deg(result->orientation->roll_deg);
    }
  } else {
    last_window_.reset();
  }
  v1::StageLatency* stages = response.mutable_stages();
  stages->set_decode_us(std::lround(decode_us));
  stages->set_reduce_us(std::lround(detail.times.reduce_us));
  stages->set_segment_us(std::lround(detail.times.segment_us));
  stages->set_match_us(std::lround(detail.times.match_us));
  stages->set_correlate_us(std::lround(detail.times.correlate_us));
  const double total_us = MicrosSince(start);
  response.set_server_latency_us(std::lround(total_us));
  if (metrics_ != nullptr) metrics_->ObserveFrame(false, result->status, decode_us, detail.times, total_us);
  return response;
}

}  // namespace headtrack::server
