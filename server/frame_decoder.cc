#include "server/frame_decoder.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/png_io.h"
#include "core/status_macros.h"
#include "core/tof.h"
#include "server/model_repository.h"

namespace headtrack::server {
namespace {

constexpr int kMaxSidePx = 32768;
constexpr double kDefaultDepthUnitM = 0.001;

double DepthUnit(const v1::StreamConfig& config) {
  return config.depth_unit_m() > 0 ? config.depth_unit_m() : kDefaultDepthUnitM;
}

absl::Status CheckSize(const std::string& what, size_t got, size_t want) {
  if (got == want) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(what, " has ", got, " bytes, expected ", want));
}

// Little-endian float32s, as the proto specifies, whatever the host order.
DepthImage ReadFloats(const std::string& bytes, int width, int height) {
  DepthImage out(height, width);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  float* dst = out.data();
  const size_t n = static_cast<size_t>(width) * height;
  for (size_t i = 0; i < n; ++i, p += 4) {
    const uint32_t u = static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                       static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
    std::memcpy(&dst[i], &u, sizeof(float));
  }
  return out;
}

// The same conversion as SequenceReader::ReadFrame, so remote and local tracking see equal metres.
DepthImage ToMetres(const DepthImage16& raw, double unit_m) {
  return DepthImage(raw.cast<float>() * static_cast<float>(unit_m));
}

}  // namespace

Intrinsics IntrinsicsFromProto(const v1::Intrinsics& in) {
  return Intrinsics{in.fx_px(), in.fy_px(), in.cx_px(), in.cy_px()};
}

absl::Status ValidateStreamConfig(const v1::StreamConfig& config) {
  if (!ModelRepository::IsValidModelName(config.model_name())) {
    return absl::InvalidArgumentError(absl::StrCat("bad model_name \"", config.model_name(), "\""));
  }
  if (config.model_version() < 0) return absl::InvalidArgumentError("model_version must be >= 0");
  const v1::Intrinsics& k = config.intrinsics();
  if (!(k.fx_px() > 0) || !(k.fy_px() > 0) || !std::isfinite(k.fx_px()) || !std::isfinite(k.fy_px()) ||
      !std::isfinite(k.cx_px()) || !std::isfinite(k.cy_px())) {
    return absl::InvalidArgumentError("intrinsics need finite positive fx_px and fy_px and finite cx_px, cy_px");
  }
  if (config.width_px() < 1 || config.height_px() < 1 || config.width_px() > kMaxSidePx ||
      config.height_px() > kMaxSidePx) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame size ", config.width_px(), "x", config.height_px(), " is outside 1..", kMaxSidePx));
  }
  if (!(config.depth_unit_m() >= 0) || !std::isfinite(config.depth_unit_m())) {
    return absl::InvalidArgumentError("depth_unit_m must be finite and >= 0");
  }
  switch (config.encoding()) {
    case v1::DEPTH_ENCODING_RAW_UINT16:
    case v1::DEPTH_ENCODING_FLOAT32_M:
    case v1::DEPTH_ENCODING_PNG16:
      return absl::OkStatus();
    case v1::DEPTH_ENCODING_TOF_PHASE:
      if (!(config.modulation_hz() > 0) || !std::isfinite(config.modulation_hz())) {
        return absl::InvalidArgumentError("TOF_PHASE needs a positive modulation_hz");
      }
      if (!(config.min_amplitude() >= 0)) return absl::InvalidArgumentError("min_amplitude must be >= 0");
      return absl::OkStatus();
    default:
      return absl::InvalidArgumentError("encoding is unspecified or unknown");
  }
}

absl::StatusOr<DepthImage> DecodeFrame(const v1::StreamConfig& config, const v1::Frame& frame) {
  const int w = config.width_px(), h = config.height_px();
  const size_t pixels = static_cast<size_t>(w) * h;
  const std::string name = absl::StrCat("frame ", frame.frame_id());
  switch (config.encoding()) {
    case v1::DEPTH_ENCODING_RAW_UINT16: {
      HT_RETURN_IF_ERROR(CheckSize(name, frame.depth().size(), pixels * 2));
      DepthImage16 raw(h, w);
      const auto* p = reinterpret_cast<const unsigned char*>(frame.depth().data());
      uint16_t* dst = raw.data();
      for (size_t i = 0; i < pixels; ++i) dst[i] = static_cast<uint16_t>(p[2 * i] | p[2 * i + 1] << 8);
      return ToMetres(raw, DepthUnit(config));
    }
    case v1::DEPTH_ENCODING_FLOAT32_M:
      HT_RETURN_IF_ERROR(CheckSize(name, frame.depth().size(), pixels * 4));
      return ReadFloats(frame.depth(), w, h);
    case v1::DEPTH_ENCODING_PNG16: {
      HT_ASSIGN_OR_RETURN(const DepthImage16 raw, DecodePng16(frame.depth(), name));
      if (raw.cols() != w || raw.rows() != h) {
        return absl::InvalidArgumentError(
            absl::StrCat(name, ": PNG is ", raw.cols(), "x", raw.rows(), ", the stream says ", w, "x", h));
      }
      return ToMetres(raw, DepthUnit(config));
    }
    case v1::DEPTH_ENCODING_TOF_PHASE: {
      HT_RETURN_IF_ERROR(CheckSize(absl::StrCat(name, " phase"), frame.depth().size(), pixels * 4));
      const DepthImage phase = ReadFloats(frame.depth(), w, h);
      DepthImage amplitude;
      if (!frame.amplitude().empty()) {
        HT_RETURN_IF_ERROR(CheckSize(absl::StrCat(name, " amplitude"), frame.amplitude().size(), pixels * 4));
        amplitude = ReadFloats(frame.amplitude(), w, h);
      }
      TofOptions tof;
      tof.modulation_hz = config.modulation_hz();
      tof.min_amplitude = config.min_amplitude();
      return PhaseToDepth(phase, amplitude, tof);
    }
    default:
      return absl::InvalidArgumentError("encoding is unspecified or unknown");
  }
}

}  // namespace headtrack::server
