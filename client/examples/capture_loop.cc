// A capture loop against headtrackd: a stand-in camera renders a simple moving figure at 30 fps
// (use your depth camera's frames instead), sends each frame on one Track stream, and prints the
// tracked head as the answers arrive on the stream's callback thread.
//
//   headtrack_capture_loop --server localhost:50051 [--frames 90] [--model default]
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "client/client.h"

namespace {

constexpr int kWidth = 64, kHeight = 64;

// A person-like depth frame in metres: a wall, a torso and a head that sways left and right.
std::string RenderFrame(int i) {
  std::vector<float> depth(kWidth * kHeight, 2.5f);
  const double head_x = 32 + 8 * std::sin(i * 0.1), head_y = 20;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      float& d = depth[y * kWidth + x];
      if (y > 30 && std::abs(x - head_x) < 14) d = 1.15f;  // torso
      const double dx = (x - head_x) / 7.0, dy = (y - head_y) / 9.0;
      if (dx * dx + dy * dy < 1) d = static_cast<float>(1.05 + 0.05 * (dx * dx + dy * dy));  // head
    }
  }
  std::string bytes(depth.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), depth.data(), bytes.size());  // little-endian hosts, as the proto asks
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  std::string server = "localhost:50051", model = "default";
  int frames = 90;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--server")
      server = value;
    else if (flag == "--model")
      model = value;
    else if (flag == "--frames" && absl::SimpleAtoi(value, &frames))
      continue;
    else {
      std::fprintf(stderr, "usage: %s --server HOST:PORT [--frames N] [--model NAME]\n", argv[0]);
      return 2;
    }
  }

  auto client = headtrack::client::Client::Create(server);
  if (!client.ok()) {
    std::fprintf(stderr, "%s\n", client.status().ToString().c_str());
    return 1;
  }
  headtrack::v1::StreamConfig config;
  config.set_model_name(model);
  config.set_encoding(headtrack::v1::DEPTH_ENCODING_FLOAT32_M);
  config.set_width_px(kWidth);
  config.set_height_px(kHeight);
  config.mutable_intrinsics()->set_fx_px(55.4);
  config.mutable_intrinsics()->set_fy_px(55.4);
  config.mutable_intrinsics()->set_cx_px(32);
  config.mutable_intrinsics()->set_cy_px(32);

  // Answers arrive in frame order on the stream's own thread while this thread keeps capturing.
  auto stream = (*client)->OpenTrackStream(config, [](const headtrack::v1::TrackResponse& r) {
    if (r.has_error()) {
      std::printf("frame %lld: error %d %s\n", static_cast<long long>(r.frame_id()), r.error().code(),
                  r.error().message().c_str());
    } else if (r.status() == headtrack::v1::TRACK_STATUS_TRACKING) {
      std::printf("frame %lld: head at (%.1f, %.1f) px, %.2f m, confidence %.2f, %lld us\n",
                  static_cast<long long>(r.frame_id()), 0.5 * (r.window().x0_px() + r.window().x1_px()),
                  0.5 * (r.window().y0_px() + r.window().y1_px()), r.head().z_m(), r.confidence(),
                  static_cast<long long>(r.server_latency_us()));
    } else {
      std::printf("frame %lld: %s\n", static_cast<long long>(r.frame_id()),
                  headtrack::v1::TrackStatus_Name(r.status()).c_str());
    }
  });
  if (!stream.ok()) {
    std::fprintf(stderr, "%s\n", stream.status().ToString().c_str());
    return 1;
  }
  for (int i = 0; i < frames; ++i) {
    headtrack::v1::Frame frame;
    frame.set_frame_id(i);
    frame.set_capture_time_us(static_cast<int64_t>(i) * 33333);
    frame.set_depth(RenderFrame(i));
    // Blocks only when too many frames are unanswered: the server sets the pace.
    if (absl::Status s = (*stream)->Send(std::move(frame)); !s.ok()) {
      std::fprintf(stderr, "send: %s\n", s.ToString().c_str());
      break;
    }
  }
  const absl::Status status = (*stream)->Close();
  std::printf("stream closed: %s (%d reconnects)\n", status.ToString().c_str(), (*stream)->reconnects());
  return status.ok() ? 0 : 1;
}
