#include "core/sequence.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "core/file_util.h"
#include "core/json.h"
#include "core/png_io.h"
#include "core/status_macros.h"

namespace headtrack {
namespace {

constexpr char kFormatName[] = "headtrack-sequence";
constexpr int kFormatVersion = 1;
constexpr int kMaxSidePx = 32768;
constexpr int kMaxFrames = 1000000;  // six-digit file names
constexpr char kLabelsHeader[] =
    "frame,visible,x0,y0,x1,y1,head_x_m,head_y_m,head_z_m,yaw_deg,pitch_deg,roll_deg";
constexpr char kResultsHeader[] =
    "frame,status,x0,y0,x1,y1,head_x_m,head_y_m,head_z_m,yaw_deg,pitch_deg,roll_deg,confidence";
// How far (pixels) a stored window may poke outside the picture: covers the rounding of %.4f.
constexpr double kWindowSlackPx = 1e-3;
// Bounds on head positions and angles, in labels and results. Finite is not enough: a coordinate of
// 1e300 m turns into inf in a model's float offsets and in results. No depth camera sees a head
// 1 km away, and no angle needs more than a turn.
constexpr double kMaxHeadM = 1000, kMaxAngleDeg = 360;

// ---------------------------------------------------------------------------------------------------
// CSV

// Splits on '\n', dropping a '\r' before it and the empty piece after a final newline. A UTF-8 byte
// order mark at the start is skipped.
std::vector<absl::string_view> SplitLines(absl::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  for (absl::string_view& line : lines) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  }
  return lines;
}

// One CSV data row being parsed; errors name the file, the line and the column.
class CsvRow {
 public:
  CsvRow(const std::string& path, int line, const std::vector<absl::string_view>& header,
         absl::string_view text)
      : path_(path), line_(line), header_(header) {
    for (absl::string_view f : absl::StrSplit(text, ',')) fields_.push_back(absl::StripAsciiWhitespace(f));
  }

  absl::Status Error(const std::string& what) const {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": line ", line_, ": ", what));
  }

  absl::Status CheckColumnCount() const {
    if (fields_.size() != header_.size()) {
      return Error(absl::StrCat("expected ", header_.size(), " columns, found ", fields_.size()));
    }
    return absl::OkStatus();
  }

  absl::string_view field(int i) const { return fields_[static_cast<size_t>(i)]; }
  bool empty(int i) const { return field(i).empty(); }

  absl::StatusOr<int> Int(int i) const {
    int v = 0;
    if (!absl::SimpleAtoi(field(i), &v)) {
      return Error(absl::StrCat(header_[static_cast<size_t>(i)], " must be an integer, got '", field(i), "'"));
    }
    return v;
  }

  absl::StatusOr<double> Number(int i) const {
    double v = 0;
    if (field(i).empty()) return Error(absl::StrCat(header_[static_cast<size_t>(i)], " is empty"));
    if (!absl::SimpleAtod(field(i), &v) || !std::isfinite(v)) {
      return Error(absl::StrCat(header_[static_cast<size_t>(i)], " must be a finite number, got '", field(i), "'"));
    }
    return v;
  }

  // True when columns [first, first+count) are all empty; an error when only some are.
  absl::StatusOr<bool> GroupEmpty(int first, int count) const {
    int empties = 0;
    for (int i = first; i < first + count; ++i) empties += empty(i) ? 1 : 0;
    if (empties != 0 && empties != count) {
      return Error(absl::StrCat("columns ", header_[static_cast<size_t>(first)], "..",
                                header_[static_cast<size_t>(first + count - 1)],
                                " must be all given or all empty"));
    }
    return empties == count;
  }

  absl::Status RequireEmpty(int first, int count, const std::string& why) const {
    for (int i = first; i < first + count; ++i) {
      if (!empty(i)) return Error(absl::StrCat(header_[static_cast<size_t>(i)], " must be empty ", why));
    }
    return absl::OkStatus();
  }

  absl::StatusOr<Window> ReadWindow(int first) const {
    Window w;
    HT_ASSIGN_OR_RETURN(w.x0, Number(first));
    HT_ASSIGN_OR_RETURN(w.y0, Number(first + 1));
    HT_ASSIGN_OR_RETURN(w.x1, Number(first + 2));
    HT_ASSIGN_OR_RETURN(w.y1, Number(first + 3));
    if (w.x1 < w.x0) return Error(absl::StrCat("x1 (", w.x1, ") is less than x0 (", w.x0, ")"));
    if (w.y1 < w.y0) return Error(absl::StrCat("y1 (", w.y1, ") is less than y0 (", w.y0, ")"));
    return w;
  }

  absl::StatusOr<std::optional<Point3>> ReadOptionalPoint(int first) const {
    HT_ASSIGN_OR_RETURN(const bool none, GroupEmpty(first, 3));
    if (none) return std::optional<Point3>();
    Point3 p;
    HT_ASSIGN_OR_RETURN(p.x_m, Bounded(first, kMaxHeadM, "m"));
    HT_ASSIGN_OR_RETURN(p.y_m, Bounded(first + 1, kMaxHeadM, "m"));
    HT_ASSIGN_OR_RETURN(p.z_m, Bounded(first + 2, kMaxHeadM, "m"));
    return std::optional<Point3>(p);
  }

  absl::StatusOr<std::optional<Orientation>> ReadOptionalOrientation(int first) const {
    HT_ASSIGN_OR_RETURN(const bool none, GroupEmpty(first, 3));
    if (none) return std::optional<Orientation>();
    Orientation o;
    HT_ASSIGN_OR_RETURN(o.yaw_deg, Bounded(first, kMaxAngleDeg, "degrees"));
    HT_ASSIGN_OR_RETURN(o.pitch_deg, Bounded(first + 1, kMaxAngleDeg, "degrees"));
    HT_ASSIGN_OR_RETURN(o.roll_deg, Bounded(first + 2, kMaxAngleDeg, "degrees"));
    return std::optional<Orientation>(o);
  }

  // A number whose magnitude is at most `limit`.
  absl::StatusOr<double> Bounded(int i, double limit, absl::string_view unit) const {
    HT_ASSIGN_OR_RETURN(const double v, Number(i));
    if (!(std::abs(v) <= limit)) {
      return Error(absl::StrCat(header_[static_cast<size_t>(i)], " must be within ", limit, " ", unit, " of 0, got ",
                                field(i)));
    }
    return v;
  }

 private:
  const std::string& path_;
  int line_;
  const std::vector<absl::string_view>& header_;
  std::vector<absl::string_view> fields_;
};

// Checks the header line and returns the data lines; line numbers of data rows start at 2.
absl::StatusOr<std::vector<absl::string_view>> CsvDataLines(absl::string_view text, const std::string& path,
                                                           absl::string_view header) {
  std::vector<absl::string_view> lines = SplitLines(text);
  if (lines.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": empty file, expected a header row"));
  if (lines[0] != header) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": line 1: header must be exactly '", header, "', got '", lines[0], "'"));
  }
  lines.erase(lines.begin());
  return lines;
}

// Fixed-point with `digits` decimals; never prints "-0.000".
std::string Fixed(double v, int digits) {
  std::string s = absl::StrFormat("%.*f", digits, v);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

void AppendWindow(const Window& w, std::string* out) {
  absl::StrAppend(out, ",", Fixed(w.x0, 4), ",", Fixed(w.y0, 4), ",", Fixed(w.x1, 4), ",", Fixed(w.y1, 4));
}

void AppendPoint(const std::optional<Point3>& p, std::string* out) {
  if (!p) {
    out->append(",,,");
    return;
  }
  absl::StrAppend(out, ",", Fixed(p->x_m, 5), ",", Fixed(p->y_m, 5), ",", Fixed(p->z_m, 5));
}

void AppendOrientation(const std::optional<Orientation>& o, std::string* out) {
  if (!o) {
    out->append(",,,");
    return;
  }
  absl::StrAppend(out, ",", Fixed(o->yaw_deg, 3), ",", Fixed(o->pitch_deg, 3), ",", Fixed(o->roll_deg, 3));
}

// ---------------------------------------------------------------------------------------------------
// sequence.json

class JsonFields {
 public:
  JsonFields(const JsonValue& object, const std::string& path, std::string where)
      : object_(object), path_(path), where_(std::move(where)) {}

  absl::Status Error(absl::string_view key, const std::string& what) const {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": \"", where_, key, "\" ", what));
  }

  absl::StatusOr<const JsonValue*> Required(absl::string_view key) const {
    const JsonValue* v = object_.Find(key);
    if (v == nullptr) return Error(key, "is missing");
    return v;
  }

  absl::StatusOr<double> Number(absl::string_view key) const {
    HT_ASSIGN_OR_RETURN(const JsonValue* v, Required(key));
    if (!v->is_number()) return Error(key, absl::StrCat("must be a number, got ", v->raw()));
    return v->number_value();
  }

  absl::StatusOr<double> PositiveNumber(absl::string_view key) const {
    HT_ASSIGN_OR_RETURN(const double v, Number(key));
    if (!(v > 0)) return Error(key, absl::StrCat("must be positive, got ", FormatJsonNumber(v)));
    return v;
  }

  absl::StatusOr<int> IntInRange(absl::string_view key, int lo, int hi) const {
    HT_ASSIGN_OR_RETURN(const double v, Number(key));
    if (v != std::floor(v) || v < lo || v > hi) {
      return Error(key, absl::StrCat("must be an integer in ", lo, "..", hi, ", got ", FormatJsonNumber(v)));
    }
    return static_cast<int>(v);
  }

  // Empty when absent.
  absl::StatusOr<std::string> OptionalString(absl::string_view key) const {
    const JsonValue* v = object_.Find(key);
    if (v == nullptr) return std::string();
    if (!v->is_string()) return Error(key, absl::StrCat("must be a string, got ", v->raw()));
    return v->string_value();
  }

 private:
  const JsonValue& object_;
  const std::string& path_;
  std::string where_;
};

const std::set<std::string>& KnownSequenceKeys() {
  static const auto* keys = new std::set<std::string>{
      "format", "version", "width", "height", "fps", "depth_unit_m", "intrinsics", "subject", "sensor"};
  return *keys;
}

bool IsFinite(const Window& w) {
  return std::isfinite(w.x0) && std::isfinite(w.y0) && std::isfinite(w.x1) && std::isfinite(w.y1);
}

absl::Status ValidateLabelValues(const FrameLabel& label, int width, int height) {
  const std::string what = absl::StrCat("label of frame ", label.frame, ": ");
  if (label.visible) {
    const Window& w = label.window;
    if (!IsFinite(w)) return absl::InvalidArgumentError(what + "window has a non-finite coordinate");
    if (w.x1 < w.x0 || w.y1 < w.y0) {
      return absl::InvalidArgumentError(absl::StrCat(what, "window has x1 < x0 or y1 < y0"));
    }
    if (w.ClippedTo(width, height).empty()) {
      return absl::InvalidArgumentError(absl::StrCat(what, "visible, but its window (", w.x0, ",", w.y0, ")-(", w.x1,
                                                     ",", w.y1, ") has no area inside the ", width, "x",
                                                     height, " picture"));
    }
  }
  if (label.head && !(std::abs(label.head->x_m) <= kMaxHeadM && std::abs(label.head->y_m) <= kMaxHeadM &&
                      std::abs(label.head->z_m) <= kMaxHeadM)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, "head position (", label.head->x_m, ", ", label.head->y_m, ", ", label.head->z_m,
                     ") m has a coordinate that is not a finite number within ", kMaxHeadM, " m"));
  }
  if (label.orientation && !(std::abs(label.orientation->yaw_deg) <= kMaxAngleDeg &&
                             std::abs(label.orientation->pitch_deg) <= kMaxAngleDeg &&
                             std::abs(label.orientation->roll_deg) <= kMaxAngleDeg)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, "orientation has an angle that is not a finite number within ", kMaxAngleDeg, " degrees"));
  }
  return absl::OkStatus();
}

}  // namespace

// -----------------------------------------------------------------------------------------------------
// labels.csv and results CSV

absl::StatusOr<std::vector<FrameLabel>> ParseLabelsCsv(const std::string& text, const std::string& path) {
  const std::vector<absl::string_view> header = absl::StrSplit(kLabelsHeader, ',');
  HT_ASSIGN_OR_RETURN(const std::vector<absl::string_view> lines, CsvDataLines(text, path, kLabelsHeader));
  std::vector<FrameLabel> labels;
  labels.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    const CsvRow row(path, static_cast<int>(i) + 2, header, lines[i]);
    HT_RETURN_IF_ERROR(row.CheckColumnCount());
    FrameLabel label;
    HT_ASSIGN_OR_RETURN(label.frame, row.Int(0));
    if (label.frame != static_cast<int>(i)) {
      return row.Error(absl::StrCat("frame is ", label.frame, " but rows must number the frames 0, 1, 2, ... in order;"
                                    " expected ", i));
    }
    if (row.field(1) == "1") {
      label.visible = true;
      HT_ASSIGN_OR_RETURN(label.window, row.ReadWindow(2));
    } else if (row.field(1) == "0") {
      HT_RETURN_IF_ERROR(row.RequireEmpty(2, 4, "when visible is 0"));
    } else {
      return row.Error(absl::StrCat("visible must be 0 or 1, got '", row.field(1), "'"));
    }
    HT_ASSIGN_OR_RETURN(label.head, row.ReadOptionalPoint(6));
    HT_ASSIGN_OR_RETURN(label.orientation, row.ReadOptionalOrientation(9));
    labels.push_back(label);
  }
  return labels;
}

std::string FormatLabelsCsv(const std::vector<FrameLabel>& labels) {
  std::string out = absl::StrCat(kLabelsHeader, "\n");
  for (const FrameLabel& label : labels) {
    absl::StrAppend(&out, label.frame, ",", label.visible ? "1" : "0");
    if (label.visible) {
      AppendWindow(label.window, &out);
    } else {
      out.append(",,,,");
    }
    AppendPoint(label.head, &out);
    AppendOrientation(label.orientation, &out);
    out.push_back('\n');
  }
  return out;
}

absl::StatusOr<std::vector<TrackResult>> ParseResultsCsv(const std::string& text, const std::string& path) {
  const std::vector<absl::string_view> header = absl::StrSplit(kResultsHeader, ',');
  HT_ASSIGN_OR_RETURN(const std::vector<absl::string_view> lines, CsvDataLines(text, path, kResultsHeader));
  std::vector<TrackResult> results;
  results.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    const CsvRow row(path, static_cast<int>(i) + 2, header, lines[i]);
    HT_RETURN_IF_ERROR(row.CheckColumnCount());
    TrackResult r;
    HT_ASSIGN_OR_RETURN(r.frame, row.Int(0));
    if (r.frame < 0) return row.Error(absl::StrCat("frame must not be negative, got ", r.frame));
    if (!results.empty() && r.frame <= results.back().frame) {
      return row.Error(absl::StrCat("frame ", r.frame, " does not follow frame ", results.back().frame,
                                    "; frames must increase"));
    }
    const absl::string_view status = row.field(1);
    if (status == "tracking") {
      r.status = TrackStatus::kTracking;
      HT_ASSIGN_OR_RETURN(r.window, row.ReadWindow(2));
      HT_ASSIGN_OR_RETURN(r.head, row.ReadOptionalPoint(6));
    } else if (status == "lost" || status == "no_person") {
      r.status = status == "lost" ? TrackStatus::kLost : TrackStatus::kNoPerson;
      HT_RETURN_IF_ERROR(row.RequireEmpty(2, 7, absl::StrCat("when status is ", status)));
    } else {
      return row.Error(absl::StrCat("status must be tracking, lost or no_person, got '", status, "'"));
    }
    HT_ASSIGN_OR_RETURN(r.orientation, row.ReadOptionalOrientation(9));
    HT_ASSIGN_OR_RETURN(r.confidence, row.Number(12));
    if (r.confidence < 0 || r.confidence > 1) {
      return row.Error(absl::StrCat("confidence must be in [0, 1], got ", row.field(12)));
    }
    results.push_back(r);
  }
  return results;
}

std::string FormatResultsCsv(const std::vector<TrackResult>& results) {
  std::string out = absl::StrCat(kResultsHeader, "\n");
  for (const TrackResult& r : results) {
    absl::StrAppend(&out, r.frame, ",", TrackStatusName(r.status));
    if (r.status == TrackStatus::kTracking) {
      AppendWindow(r.window, &out);
      AppendPoint(r.head, &out);
    } else {
      out.append(",,,,,,,");
    }
    AppendOrientation(r.orientation, &out);
    // NaN is written as 0; anything else is clamped into [0, 1].
    const double confidence = std::isnan(r.confidence) ? 0.0 : std::min(1.0, std::max(0.0, r.confidence));
    absl::StrAppend(&out, ",", Fixed(confidence, 4), "\n");
  }
  return out;
}

// -----------------------------------------------------------------------------------------------------
// sequence.json

absl::Status ValidateSequenceInfo(const SequenceInfo& info) {
  auto bad = [](const std::string& what) { return absl::InvalidArgumentError("sequence info: " + what); };
  if (info.width < 1 || info.width > kMaxSidePx || info.height < 1 || info.height > kMaxSidePx) {
    return bad(absl::StrCat("size ", info.width, "x", info.height, " is outside 1..", kMaxSidePx));
  }
  if (!(info.fps > 0) || !std::isfinite(info.fps)) return bad(absl::StrCat("fps must be positive, got ", info.fps));
  if (!(info.depth_unit_m > 0) || !std::isfinite(info.depth_unit_m)) {
    return bad(absl::StrCat("depth_unit_m must be positive, got ", info.depth_unit_m));
  }
  const Intrinsics& k = info.intrinsics;
  if (!(k.fx_px > 0) || !(k.fy_px > 0) || !std::isfinite(k.fx_px) || !std::isfinite(k.fy_px) ||
      !std::isfinite(k.cx_px) || !std::isfinite(k.cy_px)) {
    return bad("intrinsics need positive finite fx_px, fy_px and finite cx_px, cy_px");
  }
  for (const auto& [key, value] : info.extra_json) {
    if (KnownSequenceKeys().count(key)) return bad(absl::StrCat("extra key \"", key, "\" shadows a standard key"));
    HT_RETURN_IF_ERROR(ParseJson(value, absl::StrCat("sequence info: extra key \"", key, "\"")).status());
  }
  return absl::OkStatus();
}

absl::StatusOr<SequenceInfo> ParseSequenceJson(const std::string& text, const std::string& path) {
  HT_ASSIGN_OR_RETURN(const JsonValue root, ParseJson(text, path));
  if (!root.is_object()) return absl::InvalidArgumentError(absl::StrCat(path, ": must hold a JSON object"));
  const JsonFields fields(root, path, "");

  HT_ASSIGN_OR_RETURN(const JsonValue* format, fields.Required("format"));
  if (!format->is_string() || format->string_value() != kFormatName) {
    return fields.Error("format", absl::StrCat("must be \"", kFormatName, "\", got ", format->raw()));
  }
  HT_ASSIGN_OR_RETURN(const JsonValue* version, fields.Required("version"));
  if (!version->is_number() || version->number_value() != kFormatVersion) {
    return fields.Error("version", absl::StrCat("is ", version->raw(), "; this reader knows version ", kFormatVersion));
  }

  SequenceInfo info;
  HT_ASSIGN_OR_RETURN(info.width, fields.IntInRange("width", 1, kMaxSidePx));
  HT_ASSIGN_OR_RETURN(info.height, fields.IntInRange("height", 1, kMaxSidePx));
  HT_ASSIGN_OR_RETURN(info.fps, fields.PositiveNumber("fps"));
  HT_ASSIGN_OR_RETURN(info.depth_unit_m, fields.PositiveNumber("depth_unit_m"));
  HT_ASSIGN_OR_RETURN(const JsonValue* intrinsics, fields.Required("intrinsics"));
  if (!intrinsics->is_object()) return fields.Error("intrinsics", "must be an object");
  const JsonFields k(*intrinsics, path, "intrinsics.");
  HT_ASSIGN_OR_RETURN(info.intrinsics.fx_px, k.PositiveNumber("fx_px"));
  HT_ASSIGN_OR_RETURN(info.intrinsics.fy_px, k.PositiveNumber("fy_px"));
  HT_ASSIGN_OR_RETURN(info.intrinsics.cx_px, k.Number("cx_px"));
  HT_ASSIGN_OR_RETURN(info.intrinsics.cy_px, k.Number("cy_px"));
  HT_ASSIGN_OR_RETURN(info.subject, fields.OptionalString("subject"));
  HT_ASSIGN_OR_RETURN(info.sensor, fields.OptionalString("sensor"));

  for (const JsonValue::Member& m : root.members()) {
    if (!KnownSequenceKeys().count(m.first)) info.extra_json[m.first] = m.second.raw();
  }
  return info;
}

std::string FormatSequenceJson(const SequenceInfo& info) {
  const Intrinsics& k = info.intrinsics;
  std::vector<std::string> lines = {
      absl::StrCat("\"format\": ", FormatJsonString(kFormatName)),
      absl::StrCat("\"version\": ", kFormatVersion),
      absl::StrCat("\"width\": ", info.width),
      absl::StrCat("\"height\": ", info.height),
      absl::StrCat("\"fps\": ", FormatJsonNumber(info.fps)),
      absl::StrCat("\"depth_unit_m\": ", FormatJsonNumber(info.depth_unit_m)),
      absl::StrCat("\"intrinsics\": {\"fx_px\": ", FormatJsonNumber(k.fx_px), ", \"fy_px\": ",
                   FormatJsonNumber(k.fy_px), ", \"cx_px\": ", FormatJsonNumber(k.cx_px),
                   ", \"cy_px\": ", FormatJsonNumber(k.cy_px), "}"),
  };
  if (!info.subject.empty()) lines.push_back(absl::StrCat("\"subject\": ", FormatJsonString(info.subject)));
  if (!info.sensor.empty()) lines.push_back(absl::StrCat("\"sensor\": ", FormatJsonString(info.sensor)));
  for (const auto& [key, value] : info.extra_json) {
    if (KnownSequenceKeys().count(key)) continue;
    lines.push_back(absl::StrCat(FormatJsonString(key), ": ", value));
  }
  return absl::StrCat("{\n  ", absl::StrJoin(lines, ",\n  "), "\n}\n");
}

// -----------------------------------------------------------------------------------------------------
// SequenceReader

absl::StatusOr<SequenceReader> SequenceReader::Open(const std::string& dir) {
  if (!IsDirectory(dir)) return absl::NotFoundError(absl::StrCat(dir, ": no such sequence directory"));
  SequenceReader reader;
  reader.dir_ = dir;
  const std::string json_path = JoinPath(dir, "sequence.json");
  HT_ASSIGN_OR_RETURN(const std::string json_text, ReadFileToString(json_path));
  HT_ASSIGN_OR_RETURN(reader.info_, ParseSequenceJson(json_text, json_path));

  const std::string depth_dir = JoinPath(dir, "depth");
  HT_ASSIGN_OR_RETURN(const std::vector<std::string> names, ListDirectory(depth_dir));
  std::vector<int> numbers;
  for (const std::string& name : names) {
    const absl::string_view n(name);
    if (n.size() < 4 || n.substr(n.size() - 4) != ".png") continue;  // e.g. notes, leftovers
    int number = -1;
    const bool six_digits =
        n.size() == 10 && n.substr(0, 6).find_first_not_of("0123456789") == absl::string_view::npos;
    if (!six_digits || !absl::SimpleAtoi(n.substr(0, 6), &number)) {
      return absl::InvalidArgumentError(
          absl::StrCat(JoinPath(depth_dir, name), ": frame files must be named NNNNNN.png (six digits)"));
    }
    numbers.push_back(number);
  }
  if (numbers.empty()) return absl::InvalidArgumentError(absl::StrCat(depth_dir, ": holds no NNNNNN.png frames"));
  // `names` is sorted and all names have the same length, so `numbers` is ascending.
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] != static_cast<int>(i)) {
      return absl::NotFoundError(absl::StrCat(reader.FramePath(static_cast<int>(i)),
                                              ": missing; frames must be numbered from 000000 with no gaps (found ",
                                              numbers.size(), " frames, the last ",
                                              absl::StrFormat("%06d", numbers.back()), ")"));
    }
  }
  reader.num_frames_ = static_cast<int>(numbers.size());

  const std::string labels_path = JoinPath(dir, "labels.csv");
  if (PathExists(labels_path)) {
    HT_ASSIGN_OR_RETURN(const std::string labels_text, ReadFileToString(labels_path));
    HT_ASSIGN_OR_RETURN(reader.labels_, ParseLabelsCsv(labels_text, labels_path));
    if (static_cast<int>(reader.labels_.size()) != reader.num_frames_) {
      return absl::InvalidArgumentError(absl::StrCat(labels_path, ": has ", reader.labels_.size(),
                                                     " label rows but the sequence has ", reader.num_frames_,
                                                     " frames; there must be one row per frame"));
    }
    const double w = reader.info_.width, h = reader.info_.height;
    for (const FrameLabel& label : reader.labels_) {
      if (!label.visible) continue;
      const Window& win = label.window;
      if (win.x0 < -kWindowSlackPx || win.y0 < -kWindowSlackPx || win.x1 > w + kWindowSlackPx ||
          win.y1 > h + kWindowSlackPx) {
        return absl::InvalidArgumentError(absl::StrCat(labels_path, ": line ", label.frame + 2, ": window (", win.x0,
                                                       ",", win.y0, ")-(", win.x1, ",", win.y1,
                                                       ") is not clipped to the ", reader.info_.width, "x",
                                                       reader.info_.height, " picture"));
      }
    }
  }
  return reader;
}

std::string SequenceReader::FramePath(int index) const {
  return JoinPath(dir_, absl::StrFormat("depth/%06d.png", index));
}

absl::StatusOr<DepthImage16> SequenceReader::ReadFrameRaw(int index) const {
  if (index < 0 || index >= num_frames_) {
    return absl::OutOfRangeError(
        absl::StrCat(dir_, ": frame ", index, " does not exist; the sequence has ", num_frames_, " frames"));
  }
  const std::string path = FramePath(index);
  HT_ASSIGN_OR_RETURN(DepthImage16 raw, ReadPng16(path));
  if (raw.cols() != info_.width || raw.rows() != info_.height) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": is ", raw.cols(), "x", raw.rows(),
                                                   " but sequence.json says ", info_.width, "x", info_.height));
  }
  return raw;
}

absl::StatusOr<DepthImage> SequenceReader::ReadFrame(int index) const {
  HT_ASSIGN_OR_RETURN(const DepthImage16 raw, ReadFrameRaw(index));
  return DepthImage(raw.cast<float>() * static_cast<float>(info_.depth_unit_m));
}

// -----------------------------------------------------------------------------------------------------
// SequenceWriter

absl::StatusOr<std::unique_ptr<SequenceWriter>> SequenceWriter::Create(const std::string& dir,
                                                                       const SequenceInfo& info) {
  HT_RETURN_IF_ERROR(ValidateSequenceInfo(info));
  if (PathExists(dir)) {
    if (!IsDirectory(dir)) return absl::AlreadyExistsError(absl::StrCat(dir, ": exists and is not a directory"));
    HT_ASSIGN_OR_RETURN(const std::vector<std::string> entries, ListDirectory(dir));
    if (!entries.empty()) return absl::AlreadyExistsError(absl::StrCat(dir, ": exists and is not empty"));
  }
  HT_RETURN_IF_ERROR(MakeDirs(JoinPath(dir, "depth")));
  return std::unique_ptr<SequenceWriter>(new SequenceWriter(dir, info));
}

absl::Status SequenceWriter::WriteFrame(const DepthImage& depth_m) {
  DepthImage16 raw(depth_m.rows(), depth_m.cols());
  const double unit = info_.depth_unit_m;
  for (Eigen::Index i = 0; i < depth_m.size(); ++i) {
    const float d = depth_m.data()[i];
    // Invalid (<= 0, NaN, infinite) is stored as 0 ("no measurement").
    const double q = (d > 0 && std::isfinite(d)) ? std::round(d / unit) : 0.0;
    raw.data()[i] = static_cast<uint16_t>(std::min(q, 65535.0));
  }
  return WriteFrameRaw(raw);
}

absl::Status SequenceWriter::WriteFrameRaw(const DepthImage16& raw) {
  if (finished_) return absl::FailedPreconditionError(absl::StrCat(dir_, ": WriteFrame after Finish"));
  if (raw.cols() != info_.width || raw.rows() != info_.height) {
    return absl::InvalidArgumentError(absl::StrCat(dir_, ": frame ", frames_written_, " is ", raw.cols(), "x",
                                                   raw.rows(), " but the sequence is ", info_.width, "x",
                                                   info_.height));
  }
  if (frames_written_ >= kMaxFrames) {
    return absl::ResourceExhaustedError(absl::StrCat(dir_, ": a sequence holds at most ", kMaxFrames, " frames"));
  }
  HT_RETURN_IF_ERROR(WritePng16(JoinPath(dir_, absl::StrFormat("depth/%06d.png", frames_written_)), raw));
  ++frames_written_;
  return absl::OkStatus();
}

absl::Status SequenceWriter::SetLabel(const FrameLabel& label) {
  if (finished_) return absl::FailedPreconditionError(absl::StrCat(dir_, ": SetLabel after Finish"));
  if (frames_written_ == 0) {
    return absl::FailedPreconditionError(absl::StrCat(dir_, ": SetLabel before any frame was written"));
  }
  FrameLabel stored = label;
  stored.frame = frames_written_ - 1;
  HT_RETURN_IF_ERROR(ValidateLabelValues(stored, info_.width, info_.height));
  if (stored.visible) stored.window = stored.window.ClippedTo(info_.width, info_.height);
  if (labels_.size() < static_cast<size_t>(frames_written_)) labels_.resize(static_cast<size_t>(frames_written_));
  labels_.back() = stored;
  return absl::OkStatus();
}

absl::Status SequenceWriter::Finish() {
  if (finished_) return absl::FailedPreconditionError(absl::StrCat(dir_, ": Finish called twice"));
  if (frames_written_ == 0) {
    return absl::FailedPreconditionError(absl::StrCat(dir_, ": Finish before any frame was written"));
  }
  finished_ = true;
  if (!labels_.empty()) {
    // Frames that were never labelled are written as not visible.
    labels_.resize(static_cast<size_t>(frames_written_));
    for (size_t i = 0; i < labels_.size(); ++i) labels_[i].frame = static_cast<int>(i);
    HT_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir_, "labels.csv"), FormatLabelsCsv(labels_)));
  }
  // sequence.json goes last: its presence marks a complete sequence.
  return WriteFileAtomically(JoinPath(dir_, "sequence.json"), FormatSequenceJson(info_));
}

}  // namespace headtrack
