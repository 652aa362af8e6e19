// Fuzz target: labels.csv (core/sequence.h ParseLabelsCsv), the per-frame labels of every training
// sequence, from disk or streamed.
// Properties: any text is rejected with InvalidArgument or gives rows numbered 0, 1, 2, ... with
// ordered windows; FormatLabelsCsv of the result parses again to as many rows with the same
// visibility and the same presence of head positions and orientations.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sequence.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using headtrack::FrameLabel;
  const std::string text = headtrack::fuzz::AsString(data, size);
  const absl::StatusOr<std::vector<FrameLabel>> labels = headtrack::ParseLabelsCsv(text, "labels.csv");
  if (!labels.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(labels.status()), labels.status().ToString());
    return 0;
  }
  for (size_t i = 0; i < labels->size(); ++i) {
    const FrameLabel& l = (*labels)[i];
    HT_FUZZ_CHECK(l.frame == static_cast<int>(i), "rows out of order");
    if (l.visible) HT_FUZZ_CHECK(l.window.x0 <= l.window.x1 && l.window.y0 <= l.window.y1, "window not ordered");
  }
  const std::string formatted = headtrack::FormatLabelsCsv(*labels);
  const absl::StatusOr<std::vector<FrameLabel>> again = headtrack::ParseLabelsCsv(formatted, "formatted");
  HT_FUZZ_CHECK(again.ok(), again.status().ToString());
  HT_FUZZ_CHECK(again->size() == labels->size(), "row count changed");
  for (size_t i = 0; i < labels->size(); ++i) {
    const FrameLabel& a = (*labels)[i];
    const FrameLabel& b = (*again)[i];
    HT_FUZZ_CHECK(a.visible == b.visible && a.head.has_value() == b.head.has_value() &&
                      a.orientation.has_value() == b.orientation.has_value(),
                  "format and parse changed row " + std::to_string(i));
  }
  return 0;
}
