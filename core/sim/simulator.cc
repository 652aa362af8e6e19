#include "core/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/sim/body.h"
#include "core/sim/camera.h"
#include "core/sim/head_model.h"
#include "core/sim/motion.h"
#include "core/sim/obj_loader.h"
#include "core/sim/random.h"
#include "core/sim/rasterizer.h"
#include "core/sim/scene.h"
#include "core/sim/subjects.h"
#include "core/status_macros.h"

namespace headtrack::sim {

absl::Status SequenceSpec::Validate() const {
  if (name.empty()) return absl::InvalidArgumentError("sequence name is empty");
  if (subject_index < 1) return absl::InvalidArgumentError(absl::StrCat("subject_index ", subject_index, " < 1"));
  if (num_frames < 1) return absl::InvalidArgumentError(absl::StrCat("num_frames ", num_frames, " < 1"));
  if (width < 4 || height < 4 || width > 8192 || height > 8192) {
    return absl::InvalidArgumentError(absl::StrCat("image size ", width, "x", height, " outside 4..8192"));
  }
  if (!(fps > 0)) return absl::InvalidArgumentError("fps must be positive");
  if (!(hfov_deg >= 10 && hfov_deg <= 170)) {
    return absl::InvalidArgumentError(absl::StrCat("hfov_deg ", hfov_deg, " outside 10..170"));
  }
  if (supersample < 1 || supersample > 8) {
    return absl::InvalidArgumentError(absl::StrCat("supersample ", supersample, " outside 1..8"));
  }
  return sensor.Validate();
}

namespace {

constexpr double kDepthUnitM = 0.001;

struct Context {
  const SequenceSpec* spec;
  CameraModel camera;
  HeadModel head;
  BodyTemplate body;
  SceneLayout scene;
  MotionScript motion;
};

struct FrameOut {
  DepthImage depth;
  DepthImage amplitude;
  PartImage parts;
  FrameLabel label;
  FrameStats stats;
};

void RenderFrame(const Context& ctx, int frame, Rasterizer* raster, FrameOut* out) {
  const SequenceSpec& spec = *ctx.spec;
  const BodyPose pose = ctx.motion.At(frame);
  const PosedPerson person = PosePerson(ctx.body, ctx.head, pose);
  const BodyShape& b = ctx.body.shape;
  raster->Clear();
  raster->Draw(ctx.scene.fixed, Part::kClutter, 0.5f);
  if (ctx.scene.has_chair) {
    raster->Draw(PoseChair(ctx.scene, pose.hip_m, pose.torso_yaw_deg), Part::kClutter, ctx.scene.chair_reflectivity);
  }
  const float cloth = static_cast<float>(b.clothing_reflectivity), skin = static_cast<float>(b.skin_reflectivity);
  raster->Draw(person.legs, Part::kLeg, cloth);
  raster->Draw(person.torso, Part::kTorso, cloth);
  raster->Draw(person.arms, Part::kArm, cloth);
  raster->Draw(person.neck, Part::kNeck, skin);
  raster->Draw(person.head, Part::kHead, skin);
  raster->Draw(person.hands, Part::kHand, skin);
  const SampleBuffer& s = raster->samples();

  SensorFrame measured = MeasureFrame(s, spec.sensor, MixSeed(spec.seed, 0x6E6F697365000000ull + frame));
  out->depth = std::move(measured.depth_m);
  for (int i = 0; i < out->depth.size(); ++i) {
    float& d = out->depth.data()[i];
    d = d > 0 ? static_cast<float>(std::round(d / kDepthUnitM) * kDepthUnitM) : 0.0f;
  }
  out->amplitude = std::move(measured.amplitude);

  // Window: bounding box of the projected head vertices.
  Window w{1e30, 1e30, -1e30, -1e30};
  const Intrinsics& in = ctx.camera.intrinsics;
  for (const auto& v : person.head.vertices) {
    if (v.z() < kNearPlaneM) continue;
    const double u = in.fx_px * v.x() / v.z() + in.cx_px, vv = in.fy_px * v.y() / v.z() + in.cy_px;
    w.x0 = std::min(w.x0, u);
    w.x1 = std::max(w.x1, u);
    w.y0 = std::min(w.y0, vv);
    w.y1 = std::max(w.y1, vv);
  }
  if (w.x0 > w.x1) w = Window();
  const int width = ctx.camera.width, height = ctx.camera.height;
  const Window clipped = w.ClippedTo(width, height);

  out->parts = PartImage(height, width);
  int head_px = 0, hand_over_head = 0;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const int k = s.RepresentativeIndex(c, r);
      const uint8_t p = s.part[k];
      out->parts(r, c) = p;
      if (p == static_cast<uint8_t>(Part::kHead)) ++head_px;
      if (p == static_cast<uint8_t>(Part::kHand) && s.head_cover[k]) ++hand_over_head;
    }
  }
  FrameStats& st = out->stats;
  st.head_pixels = head_px;
  st.unclipped_window = w;
  st.visible = head_px > 0 && !clipped.empty();
  st.yaw_deg = pose.head_yaw_deg;
  if (st.visible) {
    st.hand_cover_frac = hand_over_head / clipped.area();
    st.touches_border = w.x0 < 0 || w.y0 < 0 || w.x1 > width || w.y1 > height;
  }
  FrameLabel& label = out->label;
  label.frame = frame;
  label.visible = st.visible;
  label.window = st.visible ? clipped : Window();
  label.head = Point3{person.head_center_m.x(), person.head_center_m.y(), person.head_center_m.z()};
  label.orientation = Orientation{pose.head_yaw_deg, pose.head_pitch_deg, pose.head_roll_deg};
}

}  // namespace

absl::StatusOr<SimulatedSequence> Simulate(const SequenceSpec& spec, int num_threads) {
  HT_RETURN_IF_ERROR(spec.Validate());
  if (num_threads < 1 || num_threads > kMaxSimulationThreads) {
    return absl::InvalidArgumentError(
        absl::StrCat("simulation threads must be in 1..", kMaxSimulationThreads, ", got ", num_threads));
  }
  Context ctx;
  ctx.spec = &spec;
  ctx.camera = CameraModel::FromHorizontalFov(spec.width, spec.height, spec.hfov_deg);
  const SubjectProfile profile = SubjectProfileFor(spec.subject_index);
  if (spec.head_mesh_path.empty()) {
    ctx.head = BuildProceduralHead(profile.head);
  } else {
    HT_ASSIGN_OR_RETURN(Mesh scan, LoadObj(spec.head_mesh_path));
    HT_ASSIGN_OR_RETURN(ctx.head, HeadModelFromScan(scan, ScanCutOptions(), profile.head.scale,
                                                    profile.head.skin_reflectivity));
  }
  ctx.body = BuildBodyTemplate(profile.body);

  // Place the room around where the motion script seats the person.
  MotionSetup setup;
  setup.camera = ctx.camera;
  setup.fps = spec.fps;
  setup.head_above_hip_m = HeadAboveHipM(ctx.body, ctx.head);
  const MotionScript probe = MotionScript::Generate(setup, spec.seed, spec.num_frames);
  ScenePlacement place;
  place.hip_m = probe.At(-1).hip_m;
  place.torso_depth_m = profile.body.torso_depth_m;
  ctx.scene = BuildScene(spec.seed, place, spec.clutter);
  if (ctx.scene.has_desk) setup.min_hip_z_m = ctx.scene.desk_far_z_m + 0.25;
  ctx.motion = MotionScript::Generate(setup, spec.seed, spec.num_frames);

  std::vector<FrameOut> frames(spec.num_frames);
  const int threads = std::clamp(num_threads, 1, std::max(1, spec.num_frames));
  auto worker = [&](int t) {
    Rasterizer raster(ctx.camera, spec.supersample);
    for (int f = t; f < spec.num_frames; f += threads) RenderFrame(ctx, f, &raster, &frames[f]);
  };
  if (threads == 1) {
    worker(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
    for (auto& th : pool) th.join();
  }

  SimulatedSequence out;
  LabelledSequence& seq = out.seq;
  seq.name = spec.name;
  seq.info.width = spec.width;
  seq.info.height = spec.height;
  seq.info.fps = spec.fps;
  seq.info.depth_unit_m = kDepthUnitM;
  seq.info.intrinsics = ctx.camera.intrinsics;
  seq.info.subject = spec.subject;
  seq.info.sensor = absl::StrFormat("simulated-tof-%gmhz", spec.sensor.fmod_hz / 1e6);
  for (auto& f : frames) {
    seq.frames.push_back(std::move(f.depth));
    seq.labels.push_back(f.label);
    out.stats.push_back(f.stats);
    out.amplitude.push_back(std::move(f.amplitude));
    out.parts.push_back(std::move(f.parts));
  }
  out.plan = ctx.motion.plan();
  for (const auto& o : ctx.scene.objects) out.plan.push_back("room: " + o);
  return out;
}

}  // namespace headtrack::sim
