// Fuzz target: the tracking results CSV (core/sequence.h ParseResultsCsv), which `headtrack eval`
// reads back.
// Properties: any text is rejected with InvalidArgument or gives strictly increasing non-negative
// frames with confidences in [0, 1]; FormatResultsCsv of the result parses again to the same frames
// and statuses.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sequence.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using headtrack::TrackResult;
  const std::string text = headtrack::fuzz::AsString(data, size);
  const absl::StatusOr<std::vector<TrackResult>> results = headtrack::ParseResultsCsv(text, "results.csv");
  if (!results.ok()) {
    HT_FUZZ_CHECK(absl::IsInvalidArgument(results.status()), results.status().ToString());
    return 0;
  }
  for (size_t i = 0; i < results->size(); ++i) {
    const TrackResult& r = (*results)[i];
    HT_FUZZ_CHECK(r.frame >= 0 && (i == 0 || r.frame > (*results)[i - 1].frame), "frames not increasing");
    HT_FUZZ_CHECK(r.confidence >= 0 && r.confidence <= 1, "confidence outside [0, 1]");
  }
  const std::string formatted = headtrack::FormatResultsCsv(*results);
  const absl::StatusOr<std::vector<TrackResult>> again = headtrack::ParseResultsCsv(formatted, "formatted");
  HT_FUZZ_CHECK(again.ok(), again.status().ToString());
  HT_FUZZ_CHECK(again->size() == results->size(), "row count changed");
  for (size_t i = 0; i < results->size(); ++i) {
    HT_FUZZ_CHECK((*again)[i].frame == (*results)[i].frame && (*again)[i].status == (*results)[i].status,
                  "format and parse changed row " + std::to_string(i));
  }
  return 0;
}
