// Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/seed_*) from the
// project's own code: a short simulated depth movie at 16x12 pixels, its PNG frames, labels and
// sequence.json, a model trained on it, the results of tracking it, the same frames as Biwi files and
// as Track and Train requests. Deterministic: the same build writes the same bytes.
//
// Usage: fuzz_make_seeds CORPUS_DIR   (overwrites the seed_* files; crash regression inputs, named
// otherwise, are left alone). Exit status 0 on success, 1 with a message on any failure.
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/biwi.h"
#include "core/model.h"
#include "core/png_io.h"
#include "core/sequence.h"
#include "core/sim/simulator.h"
#include "core/status_macros.h"
#include "core/tof.h"
#include "core/tracker.h"
#include "core/trainer.h"
#include "proto/headtrack.pb.h"

namespace headtrack {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 16;
constexpr int kHeight = 12;
constexpr int kFrames = 6;

absl::Status Write(const fs::path& path, const std::string& bytes) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path.string()));
  std::printf("%8zu bytes  %s\n", bytes.size(), path.string().c_str());
  return absl::OkStatus();
}

void AppendLe(std::string* out, const void* value, size_t n) {
  const auto* p = static_cast<const unsigned char*>(value);
  for (size_t i = 0; i < n; ++i) out->push_back(static_cast<char>(p[i]));  // little-endian hosts
}

// Quantizes metres to the sequence's depth unit, as SequenceWriter does.
DepthImage16 Quantize(const DepthImage& depth_m, double unit_m) {
  DepthImage16 raw(depth_m.rows(), depth_m.cols());
  for (Eigen::Index i = 0; i < depth_m.size(); ++i) {
    const float d = depth_m.data()[i];
    const double q = (d > 0 && std::isfinite(d)) ? std::round(d / unit_m) : 0.0;
    raw.data()[i] = static_cast<uint16_t>(std::min(q, 65535.0));
  }
  return raw;
}

// The Biwi depth.bin run-length encoding (formats.md section 3): width, height, then runs of
// (empty count, full count, full count int16 millimetres).
std::string EncodeBiwiDepth(const DepthImage16& mm) {
  std::string out;
  const int32_t w = static_cast<int32_t>(mm.cols()), h = static_cast<int32_t>(mm.rows());
  AppendLe(&out, &w, 4);
  AppendLe(&out, &h, 4);
  const Eigen::Index n = mm.size();
  Eigen::Index i = 0;
  while (i < n) {
    int32_t empty = 0, full = 0;
    while (i + empty < n && mm.data()[i + empty] == 0) ++empty;
    while (i + empty + full < n && mm.data()[i + empty + full] != 0) ++full;
    AppendLe(&out, &empty, 4);
    AppendLe(&out, &full, 4);
    for (int32_t k = 0; k < full; ++k) {
      const int16_t v = static_cast<int16_t>(std::min<int>(mm.data()[i + empty + k], 32767));
      AppendLe(&out, &v, 2);
    }
    i += empty + full;
  }
  return out;
}

std::string BiwiCalibrationText(const Intrinsics& k, int width, int height) {
  return absl::StrFormat(
      "%.6f 0 %.6f \n0 %.6f %.6f \n0 0 1 \n\n0 0 0 0 \n\n1 0 0 \n0 1 0 \n0 0 1 \n\n0 0 0 \n\n%d %d\n", k.fx_px, k.cx_px,
      k.fy_px, k.cy_px, width, height);
}

std::string BiwiPoseText(const FrameLabel& label) {
  const Eigen::Matrix3d r = RotationFromOrientation(label.orientation.value_or(Orientation{}));
  const Point3 c = label.head.value_or(Point3{0, 0, 1});
  return absl::StrFormat("%.6f %.6f %.6f \n%.6f %.6f %.6f \n%.6f %.6f %.6f \n\n%.6f %.6f %.6f \n", r(0, 0), r(0, 1),
                         r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2), c.x_m * 1000, c.y_m * 1000,
                         c.z_m * 1000);
}

std::string BiwiPoseBin(const FrameLabel& label) {
  const Orientation o = label.orientation.value_or(Orientation{});
  const Point3 c = label.head.value_or(Point3{0, 0, 1});
  std::string out;
  for (double v : {c.x_m * 1000, c.y_m * 1000, c.z_m * 1000, o.pitch_deg, o.yaw_deg, o.roll_deg}) {
    const float f = static_cast<float>(v);
    AppendLe(&out, &f, 4);
  }
  return out;
}

v1::StreamConfig StreamConfigFor(const SequenceInfo& info, v1::DepthEncoding encoding) {
  v1::StreamConfig c;
  c.set_model_name("default");
  c.mutable_intrinsics()->set_fx_px(info.intrinsics.fx_px);
  c.mutable_intrinsics()->set_fy_px(info.intrinsics.fy_px);
  c.mutable_intrinsics()->set_cx_px(info.intrinsics.cx_px);
  c.mutable_intrinsics()->set_cy_px(info.intrinsics.cy_px);
  c.set_encoding(encoding);
  c.set_depth_unit_m(info.depth_unit_m);
  c.set_width_px(info.width);
  c.set_height_px(info.height);
  return c;
}

// Appends `message` preceded by its varint length.
void AppendDelimited(const google::protobuf::MessageLite& message, std::string* out) {
  google::protobuf::io::StringOutputStream stream(out);
  google::protobuf::util::SerializeDelimitedToZeroCopyStream(message, &stream);
}

std::string Floats(const DepthImage& image) {
  std::string out;
  for (Eigen::Index i = 0; i < image.size(); ++i) AppendLe(&out, &image.data()[i], 4);
  return out;
}

absl::Status Run(const fs::path& root) {
  sim::SequenceSpec spec;
  spec.name = "seed";
  spec.subject = "s01";
  spec.num_frames = kFrames;
  spec.width = kWidth;
  spec.height = kHeight;
  spec.supersample = 1;
  HT_ASSIGN_OR_RETURN(sim::SimulatedSequence simulated, sim::Simulate(spec, 1));
  const LabelledSequence& seq = simulated.seq;
  const SequenceInfo& info = seq.info;
  std::vector<DepthImage16> raw;
  std::vector<std::string> pngs;
  for (const DepthImage& f : seq.frames) {
    raw.push_back(Quantize(f, info.depth_unit_m));
    HT_ASSIGN_OR_RETURN(std::string png, EncodePng16(raw.back()));
    pngs.push_back(std::move(png));
  }

  // PNG decoder: two frames of the movie and a 1x1 picture.
  HT_RETURN_IF_ERROR(Write(root / "png_decoder/seed_frame0.png", pngs[0]));
  HT_RETURN_IF_ERROR(Write(root / "png_decoder/seed_frame3.png", pngs[3]));
  HT_ASSIGN_OR_RETURN(const std::string one, EncodePng16(DepthImage16::Constant(1, 1, 1234)));
  HT_RETURN_IF_ERROR(Write(root / "png_decoder/seed_1x1.png", one));

  // sequence.json: as written for the movie, and with the extra key a Biwi conversion adds.
  HT_RETURN_IF_ERROR(Write(root / "sequence_json/seed_sequence.json", FormatSequenceJson(info)));
  SequenceInfo biwi_info = info;
  biwi_info.sensor = "biwi-kinect";
  biwi_info.extra_json["biwi_frame_numbers"] = "[3,4,5,7,8,9]";
  HT_RETURN_IF_ERROR(Write(root / "sequence_json/seed_biwi_sequence.json", FormatSequenceJson(biwi_info)));

  // labels.csv: the movie's labels, and one frame marked invisible without a position.
  HT_RETURN_IF_ERROR(Write(root / "labels_csv/seed_labels.csv", FormatLabelsCsv(seq.labels)));
  std::vector<FrameLabel> partial(seq.labels.begin(), seq.labels.begin() + 2);
  partial[1].visible = false;
  partial[1].head.reset();
  HT_RETURN_IF_ERROR(Write(root / "labels_csv/seed_partial_labels.csv", FormatLabelsCsv(partial)));

  // Model: trained on the movie at a 16x16 working size; results: tracking the movie with it.
  TrainerOptions options;
  options.working_width = 16;
  options.working_height = 16;
  options.threads = 1;
  options.clustering.threads = 1;
  HT_ASSIGN_OR_RETURN(std::shared_ptr<const Model> trained, TrainModel({&seq}, options));
  // The training time is the one value that differs between runs; record 0 s.
  TrainingSummary summary = trained->summary();
  summary.train_seconds = 0;
  HT_ASSIGN_OR_RETURN(std::shared_ptr<const Model> model,
                      Model::Create(trained->config(), summary, trained->representatives()));
  HT_RETURN_IF_ERROR(Write(root / "model/seed_model.htm", model->Serialize()));
  Tracker tracker(model);
  std::vector<TrackResult> results;
  for (int i = 0; i < kFrames; ++i) {
    HT_ASSIGN_OR_RETURN(TrackResult r, tracker.Track(seq.frames[static_cast<size_t>(i)], info.intrinsics));
    r.frame = i;
    results.push_back(r);
  }
  HT_RETURN_IF_ERROR(Write(root / "results_csv/seed_results.csv", FormatResultsCsv(results)));

  // Biwi: depth.cal, a depth.bin and both pose files of frame 0.
  HT_RETURN_IF_ERROR(Write(root / "biwi/seed_depth.cal", BiwiCalibrationText(info.intrinsics, kWidth, kHeight)));
  HT_RETURN_IF_ERROR(Write(root / "biwi/seed_frame_00000_depth.bin", EncodeBiwiDepth(raw[0])));
  HT_RETURN_IF_ERROR(Write(root / "biwi/seed_frame_00000_pose.txt", BiwiPoseText(seq.labels[0])));
  HT_RETURN_IF_ERROR(Write(root / "biwi/seed_frame_00000_pose.bin", BiwiPoseBin(seq.labels[0])));

  // Frame decoder: frame 0 in each encoding.
  {
    v1::TrackFrameRequest r;
    *r.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_RAW_UINT16);
    r.mutable_frame()->set_frame_id(0);
    std::string bytes;
    for (Eigen::Index i = 0; i < raw[0].size(); ++i) AppendLe(&bytes, &raw[0].data()[i], 2);
    r.mutable_frame()->set_depth(bytes);
    HT_RETURN_IF_ERROR(Write(root / "frame_decoder/seed_raw_uint16.pb", r.SerializeAsString()));

    *r.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_FLOAT32_M);
    r.mutable_frame()->set_depth(Floats(seq.frames[0]));
    HT_RETURN_IF_ERROR(Write(root / "frame_decoder/seed_float32_m.pb", r.SerializeAsString()));

    *r.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_PNG16);
    r.mutable_frame()->set_depth(pngs[0]);
    r.mutable_previous_window()->set_x1_px(4);
    r.mutable_previous_window()->set_y1_px(4);
    HT_RETURN_IF_ERROR(Write(root / "frame_decoder/seed_png16.pb", r.SerializeAsString()));
    r.clear_previous_window();

    *r.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_TOF_PHASE);
    r.mutable_config()->set_modulation_hz(20e6);
    r.mutable_config()->set_min_amplitude(0.01);
    r.mutable_frame()->set_depth(Floats(DepthToPhase(seq.frames[0], 20e6)));
    r.mutable_frame()->set_amplitude(Floats(simulated.amplitude[0]));
    HT_RETURN_IF_ERROR(Write(root / "frame_decoder/seed_tof_phase.pb", r.SerializeAsString()));
  }

  // Track session: a stream of frames 0 to 2 as raw uint16 (frame 1 with a previous window), then a
  // new configuration for PNG16 frames and frame 3 in it.
  {
    std::string stream;
    v1::TrackFrameRequest m;
    for (int i = 0; i < 3; ++i) {
      m.Clear();
      if (i == 0) *m.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_RAW_UINT16);
      m.mutable_frame()->set_frame_id(i);
      m.mutable_frame()->set_capture_time_us(33333 * i);
      std::string bytes;
      const DepthImage16& f = raw[static_cast<size_t>(i)];
      for (Eigen::Index k = 0; k < f.size(); ++k) AppendLe(&bytes, &f.data()[k], 2);
      m.mutable_frame()->set_depth(bytes);
      if (i == 1) {
        const Window& w = seq.labels[0].window;
        m.mutable_previous_window()->set_x0_px(w.x0);
        m.mutable_previous_window()->set_y0_px(w.y0);
        m.mutable_previous_window()->set_x1_px(w.x1);
        m.mutable_previous_window()->set_y1_px(w.y1);
      }
      AppendDelimited(m, &stream);
    }
    m.Clear();
    *m.mutable_config() = StreamConfigFor(info, v1::DEPTH_ENCODING_PNG16);
    m.mutable_config()->set_smoothing(true);
    m.mutable_frame()->set_frame_id(3);
    m.mutable_frame()->set_capture_time_us(100000);
    m.mutable_frame()->set_depth(pngs[3]);
    AppendDelimited(m, &stream);
    HT_RETURN_IF_ERROR(Write(root / "track_session/seed_stream.bin", stream));
  }

  // Train upload: a config, then the movie's first three frames as a streamed sequence directory.
  {
    std::string stream;
    v1::TrainRequest config;
    config.mutable_config()->set_model_name("seeded");
    config.mutable_config()->set_working_width_px(16);
    config.mutable_config()->set_working_height_px(16);
    AppendDelimited(config, &stream);
    auto add_file = [&stream](const std::string& path, const std::string& contents) {
      v1::TrainRequest file;
      file.mutable_file()->set_sequence_name("seq00_s01");
      file.mutable_file()->set_path(path);
      file.mutable_file()->set_contents(contents);
      AppendDelimited(file, &stream);
    };
    add_file("sequence.json", FormatSequenceJson(info));
    add_file("labels.csv", FormatLabelsCsv({seq.labels.begin(), seq.labels.begin() + 3}));
    for (int i = 0; i < 3; ++i) add_file(absl::StrFormat("depth/%06d.png", i), pngs[static_cast<size_t>(i)]);
    HT_RETURN_IF_ERROR(Write(root / "train_upload/seed_one_sequence.bin", stream));
  }
  return absl::OkStatus();
}

}  // namespace
}  // namespace headtrack

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 1;
  }
  const absl::Status status = headtrack::Run(argv[1]);
  if (!status.ok()) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
