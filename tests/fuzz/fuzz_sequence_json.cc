// Fuzz target: sequence.json (core/sequence.h ParseSequenceJson) and, beneath it, the JSON reader
// (core/json.h ParseJson), as SequenceReader::Open and a streamed training upload use them.
// Properties: any text is rejected with InvalidArgument or gives an info that passes
// ValidateSequenceInfo; FormatSequenceJson of that info parses back to the same info; a JSON value
// that parses serializes (ToJson) to text that parses to the same serialization.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/json.h"
#include "core/sequence.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

bool SameInfo(const headtrack::SequenceInfo& a, const headtrack::SequenceInfo& b) {
  return a.width == b.width && a.height == b.height && a.fps == b.fps && a.depth_unit_m == b.depth_unit_m &&
         a.intrinsics.fx_px == b.intrinsics.fx_px && a.intrinsics.fy_px == b.intrinsics.fy_px &&
         a.intrinsics.cx_px == b.intrinsics.cx_px && a.intrinsics.cy_px == b.intrinsics.cy_px &&
         a.subject == b.subject && a.sensor == b.sensor && a.extra_json == b.extra_json;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = headtrack::fuzz::AsString(data, size);

  const absl::StatusOr<headtrack::JsonValue> json = headtrack::ParseJson(text, "input");
  if (json.ok()) {
    const std::string compact = json->ToJson();
    const absl::StatusOr<headtrack::JsonValue> again = headtrack::ParseJson(compact, "compact");
    HT_FUZZ_CHECK(again.ok(), again.status().ToString());
    HT_FUZZ_CHECK(again->ToJson() == compact, "ToJson is not stable: " + compact);
  } else {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(json.status()), json.status().ToString());
  }

  const absl::StatusOr<headtrack::SequenceInfo> info = headtrack::ParseSequenceJson(text, "sequence.json");
  if (!info.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(info.status()), info.status().ToString());
    return 0;
  }
  const absl::Status valid = headtrack::ValidateSequenceInfo(*info);
  HT_FUZZ_CHECK(valid.ok(), valid.ToString());
  const std::string formatted = headtrack::FormatSequenceJson(*info);
  const absl::StatusOr<headtrack::SequenceInfo> reparsed = headtrack::ParseSequenceJson(formatted, "formatted");
  HT_FUZZ_CHECK(reparsed.ok(), reparsed.status().ToString() + "\n" + formatted);
  HT_FUZZ_CHECK(SameInfo(*info, *reparsed), "format and parse changed the info:\n" + formatted);
  return 0;
}
