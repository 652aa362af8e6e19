#include "core/sequence.h"

#include <cmath>
#include <string>

#include "core/dataset.h"
#include "core/png_io.h"
#include "gtest/gtest.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::ReadFileBytes;
using io_test::ScopedTempDir;
using io_test::StatusIs;
using io_test::WriteFileBytes;

constexpr char kLabelsHeader[] = "frame,visible,x0,y0,x1,y1,head_x_m,head_y_m,head_z_m,yaw_deg,pitch_deg,roll_deg\n";
constexpr char kResultsHeader[] =
    "frame,status,x0,y0,x1,y1,head_x_m,head_y_m,head_z_m,yaw_deg,pitch_deg,roll_deg,confidence\n";

// The example of formats.md section 1, verbatim.
constexpr char kExampleJson[] = R"({
  "format": "headtrack-sequence",
  "version": 1,
  "width": 64,
  "height": 64,
  "fps": 30,
  "depth_unit_m": 0.001,
  "intrinsics": {"fx_px": 55.4, "fy_px": 55.4, "cx_px": 32.0, "cy_px": 32.0},
  "subject": "s03",
  "sensor": "free text, e.g. simulated-tof-20mhz or biwi-kinect"
})";

SequenceInfo SmallInfo() {
  SequenceInfo info;
  info.width = 8;
  info.height = 6;
  info.fps = 25;
  info.depth_unit_m = 0.001;
  info.intrinsics = Intrinsics{7.0, 7.5, 4.0, 3.0};
  info.subject = "s01";
  info.sensor = "test";
  return info;
}

DepthImage16 Ramp(int width, int height, int offset) {
  DepthImage16 raw(height, width);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) raw(y, x) = static_cast<uint16_t>(offset + 100 * y + x);
  }
  return raw;
}

FrameLabel VisibleLabel(double x0) {
  FrameLabel l;
  l.visible = true;
  l.window = Window{x0, 1.0, x0 + 3.25, 5.5};
  l.head = Point3{0.01, -0.02, 0.9};
  l.orientation = Orientation{12.5, -3.0, 1.25};
  return l;
}

// Writes a complete 3-frame labelled sequence into `dir`.
void WriteSmallSequence(const std::string& dir) {
  auto writer = SequenceWriter::Create(dir, SmallInfo());
  ASSERT_TRUE(writer.ok()) << writer.status();
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*writer)->WriteFrameRaw(Ramp(8, 6, 1000 * i)).ok());
    FrameLabel label = VisibleLabel(i);
    if (i == 1) label = FrameLabel{};
    ASSERT_TRUE((*writer)->SetLabel(label).ok());
  }
  ASSERT_TRUE((*writer)->Finish().ok());
}

// ---------------------------------------------------------------------------------------------------
// sequence.json

TEST(SequenceJson, ReadsTheFormatsExample) {
  absl::StatusOr<SequenceInfo> info = ParseSequenceJson(kExampleJson, "sequence.json");
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->width, 64);
  EXPECT_EQ(info->height, 64);
  EXPECT_DOUBLE_EQ(info->fps, 30);
  EXPECT_DOUBLE_EQ(info->depth_unit_m, 0.001);
  EXPECT_DOUBLE_EQ(info->intrinsics.fx_px, 55.4);
  EXPECT_DOUBLE_EQ(info->intrinsics.fy_px, 55.4);
  EXPECT_DOUBLE_EQ(info->intrinsics.cx_px, 32.0);
  EXPECT_DOUBLE_EQ(info->intrinsics.cy_px, 32.0);
  EXPECT_EQ(info->subject, "s03");
  EXPECT_EQ(info->sensor, "free text, e.g. simulated-tof-20mhz or biwi-kinect");
  EXPECT_TRUE(info->extra_json.empty());
}

TEST(SequenceJson, KeepsUnknownKeysVerbatimAndWritesThemBack) {
  std::string text = kExampleJson;
  text.insert(text.rfind('}'), ",\n  \"rig\": {\"id\": [1, 2.50], \"note\": \"a\\nb\"},\n  \"take\": 7");
  absl::StatusOr<SequenceInfo> info = ParseSequenceJson(text, "sequence.json");
  ASSERT_TRUE(info.ok()) << info.status();
  ASSERT_EQ(info->extra_json.size(), 2u);
  EXPECT_EQ(info->extra_json.at("rig"), "{\"id\": [1, 2.50], \"note\": \"a\\nb\"}");
  EXPECT_EQ(info->extra_json.at("take"), "7");

  const std::string written = FormatSequenceJson(*info);
  EXPECT_NE(written.find("\"rig\": {\"id\": [1, 2.50], \"note\": \"a\\nb\"}"), std::string::npos) << written;
  absl::StatusOr<SequenceInfo> again = ParseSequenceJson(written, "copy.json");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->extra_json, info->extra_json);
  EXPECT_EQ(again->subject, "s03");
  EXPECT_DOUBLE_EQ(again->intrinsics.fy_px, 55.4);
}

TEST(SequenceJson, OmitsAbsentSubjectAndSensor) {
  SequenceInfo info = SmallInfo();
  info.subject.clear();
  info.sensor.clear();
  const std::string written = FormatSequenceJson(info);
  EXPECT_EQ(written.find("subject"), std::string::npos);
  EXPECT_EQ(written.find("sensor"), std::string::npos);
  EXPECT_NE(written.find("\"fps\": 25,"), std::string::npos) << written;
  EXPECT_NE(written.find("\"cx_px\": 4,"), std::string::npos) << written;
  EXPECT_EQ(written.substr(0, 34), "{\n  \"format\": \"headtrack-sequence\"");
  absl::StatusOr<SequenceInfo> back = ParseSequenceJson(written, "s.json");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->width, 8);
  EXPECT_DOUBLE_EQ(back->intrinsics.fy_px, 7.5);
  EXPECT_TRUE(back->subject.empty());
}

// Replaces the first occurrence of `from` in the formats.md example.
std::string ExampleWith(const std::string& from, const std::string& to) {
  std::string text = kExampleJson;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(SequenceJson, RejectsBadValuesNamingTheFileAndTheKey) {
  const struct {
    std::string text;
    std::string expected;
  } cases[] = {
      {ExampleWith("\"headtrack-sequence\"", "\"other-format\""), "\"format\""},
      {ExampleWith("\"format\": \"headtrack-sequence\",", ""), "\"format\" is missing"},
      {ExampleWith("\"version\": 1", "\"version\": 2"), "\"version\" is 2"},
      {ExampleWith("\"version\": 1", "\"version\": \"1\""), "\"version\""},
      {ExampleWith("\"width\": 64", "\"width\": 0"), "\"width\""},
      {ExampleWith("\"width\": 64", "\"width\": -64"), "\"width\""},
      {ExampleWith("\"width\": 64", "\"width\": 64.5"), "\"width\""},
      {ExampleWith("\"height\": 64,", ""), "\"height\" is missing"},
      {ExampleWith("\"fps\": 30", "\"fps\": 0"), "\"fps\" must be positive"},
      {ExampleWith("\"depth_unit_m\": 0.001", "\"depth_unit_m\": -0.001"), "\"depth_unit_m\""},
      {ExampleWith("\"fx_px\": 55.4", "\"fx_px\": \"55.4\""), "\"intrinsics.fx_px\" must be a number"},
      {ExampleWith("\"cy_px\": 32.0", "\"cz_px\": 32.0"), "\"intrinsics.cy_px\" is missing"},
      {ExampleWith("\"subject\": \"s03\"", "\"subject\": 3"), "\"subject\" must be a string"},
      {ExampleWith("\"width\": 64,", "\"width\": 64,,"), "line 4"},
      {"[1, 2]", "must hold a JSON object"},
  };
  for (const auto& c : cases) {
    EXPECT_TRUE(StatusIs(ParseSequenceJson(c.text, "dir/sequence.json").status(), absl::StatusCode::kInvalidArgument,
                         {"dir/sequence.json", c.expected}))
        << c.text;
  }
}

// ---------------------------------------------------------------------------------------------------
// labels.csv

TEST(LabelsCsv, RoundTripsVisibleAndInvisibleRows) {
  std::vector<FrameLabel> labels(3);
  labels[0] = VisibleLabel(2.0);
  labels[1].frame = 1;  // invisible, nothing known
  labels[2] = VisibleLabel(0.5);
  labels[2].frame = 2;
  labels[2].head.reset();
  labels[2].orientation.reset();
  const std::string csv = FormatLabelsCsv(labels);
  EXPECT_EQ(csv.substr(0, csv.find('\n') + 1), kLabelsHeader);
  EXPECT_NE(csv.find("\n1,0,,,,,,,,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n0,1,2.0000,1.0000,5.2500,5.5000,0.01000,-0.02000,0.90000,12.500,-3.000,1.250\n"),
            std::string::npos)
      << csv;

  absl::StatusOr<std::vector<FrameLabel>> back = ParseLabelsCsv(csv, "labels.csv");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 3u);
  EXPECT_TRUE((*back)[0].visible);
  EXPECT_DOUBLE_EQ((*back)[0].window.x1, 5.25);
  ASSERT_TRUE((*back)[0].head.has_value());
  EXPECT_DOUBLE_EQ((*back)[0].head->z_m, 0.9);
  ASSERT_TRUE((*back)[0].orientation.has_value());
  EXPECT_DOUBLE_EQ((*back)[0].orientation->roll_deg, 1.25);
  EXPECT_FALSE((*back)[1].visible);
  EXPECT_FALSE((*back)[1].head.has_value());
  EXPECT_EQ((*back)[2].frame, 2);
  EXPECT_DOUBLE_EQ((*back)[2].window.x0, 0.5);
  EXPECT_FALSE((*back)[2].orientation.has_value());
}

TEST(LabelsCsv, AcceptsCrlfLineEndingsAndNoFinalNewline) {
  const std::string csv =
      "frame,visible,x0,y0,x1,y1,head_x_m,head_y_m,head_z_m,yaw_deg,pitch_deg,roll_deg\r\n"
      "0,1,1,2,3,4,,,,,,\r\n"
      "1,0,,,,,0.1,0.2,0.3,,,";
  absl::StatusOr<std::vector<FrameLabel>> labels = ParseLabelsCsv(csv, "labels.csv");
  ASSERT_TRUE(labels.ok()) << labels.status();
  ASSERT_EQ(labels->size(), 2u);
  EXPECT_DOUBLE_EQ((*labels)[0].window.y1, 4.0);
  ASSERT_TRUE((*labels)[1].head.has_value());
  EXPECT_DOUBLE_EQ((*labels)[1].head->z_m, 0.3);
}

TEST(LabelsCsv, RejectsBadRowsNamingTheFileAndTheLine) {
  const struct {
    std::string row;
    std::string expected;
  } cases[] = {
      {"1,1,1,2,3,4,,,,,,", "frame is 1"},  // out of order: first row must be frame 0
      {"0,1,1,2,3,4,,,,,", "expected 12 columns, found 11"},
      {"0,1,1,2,3,4,,,,,,,", "expected 12 columns, found 13"},
      {"0,1,1,two,3,4,,,,,,", "y0 must be a finite number"},
      {"0,1,1,2,3,nan,,,,,,", "y1 must be a finite number"},
      {"x,1,1,2,3,4,,,,,,", "frame must be an integer"},
      {"0,2,1,2,3,4,,,,,,", "visible must be 0 or 1"},
      {"0,yes,1,2,3,4,,,,,,", "visible must be 0 or 1"},
      {"0,1,5,2,3,4,,,,,,", "x1 (3) is less than x0 (5)"},
      {"0,1,1,6,3,4,,,,,,", "y1 (4) is less than y0 (6)"},
      {"0,1,1,2,,4,,,,,,", "x1 is empty"},
      {"0,0,1,2,3,4,,,,,,", "x0 must be empty when visible is 0"},
      {"0,0,,,,,0.1,,0.3,,,", "must be all given or all empty"},
      {"0,0,,,,,,,,10,20,", "must be all given or all empty"},
      {"0,0,,,,,1e300,0,1,,,", "head_x_m must be within 1000 m of 0"},
      {"0,0,,,,,0,0,-1001,,,", "head_z_m must be within 1000 m of 0"},
      {"0,0,,,,,,,,0,361,0", "pitch_deg must be within 360 degrees of 0"},
  };
  for (const auto& c : cases) {
    const std::string csv = std::string(kLabelsHeader) + c.row + "\n";
    EXPECT_TRUE(StatusIs(ParseLabelsCsv(csv, "seq/labels.csv").status(), absl::StatusCode::kInvalidArgument,
                         {"seq/labels.csv", "line 2", c.expected}))
        << c.row;
  }
}

TEST(LabelsCsv, ReportsTheLineOfALaterBadRow) {
  const std::string csv = std::string(kLabelsHeader) + "0,0,,,,,,,,,,\n1,0,,,,,,,,,,\n3,0,,,,,,,,,,\n";
  EXPECT_TRUE(StatusIs(ParseLabelsCsv(csv, "labels.csv").status(), absl::StatusCode::kInvalidArgument,
                       {"labels.csv", "line 4", "frame is 3", "expected 2"}));
}

TEST(LabelsCsv, RejectsAWrongHeader) {
  const std::string csv = "frame,visible,x0,y0,x1,y1\n0,0,,,,\n";
  EXPECT_TRUE(StatusIs(ParseLabelsCsv(csv, "labels.csv").status(), absl::StatusCode::kInvalidArgument,
                       {"labels.csv", "line 1", "header"}));
  EXPECT_TRUE(StatusIs(ParseLabelsCsv("", "labels.csv").status(), absl::StatusCode::kInvalidArgument,
                       {"labels.csv", "header"}));
}

// ---------------------------------------------------------------------------------------------------
// results CSV

TEST(ResultsCsv, RoundTripsEveryStatus) {
  std::vector<TrackResult> results(3);
  results[0].frame = 0;
  results[0].status = TrackStatus::kTracking;
  results[0].window = Window{10.123456, 11, 20, 21.5};
  results[0].head = Point3{0.1, 0.2, 0.75};
  results[0].orientation = Orientation{-5, 6, 7};
  results[0].confidence = 0.875;
  results[1].frame = 1;
  results[1].status = TrackStatus::kLost;
  results[1].window = Window{1, 2, 3, 4};  // not written: only tracking frames carry a window
  results[1].confidence = 0.25;
  results[2].frame = 5;
  results[2].status = TrackStatus::kNoPerson;
  const std::string csv = FormatResultsCsv(results);
  EXPECT_EQ(csv.substr(0, csv.find('\n') + 1), kResultsHeader);
  EXPECT_NE(csv.find("\n0,tracking,10.1235,11.0000,20.0000,21.5000,0.10000,0.20000,0.75000,-5.000,6.000,7.000,"
                     "0.8750\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\n1,lost,,,,,,,,,,,0.2500\n"), std::string::npos) << csv;

  absl::StatusOr<std::vector<TrackResult>> back = ParseResultsCsv(csv, "results.csv");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 3u);
  EXPECT_EQ((*back)[0].status, TrackStatus::kTracking);
  EXPECT_NEAR((*back)[0].window.x0, 10.123456, 1e-4);
  EXPECT_DOUBLE_EQ((*back)[0].head->z_m, 0.75);
  EXPECT_DOUBLE_EQ((*back)[0].orientation->yaw_deg, -5);
  EXPECT_DOUBLE_EQ((*back)[0].confidence, 0.875);
  EXPECT_EQ((*back)[1].status, TrackStatus::kLost);
  EXPECT_TRUE((*back)[1].window.empty());
  EXPECT_EQ((*back)[2].status, TrackStatus::kNoPerson);
  EXPECT_EQ((*back)[2].frame, 5);
}

TEST(ResultsCsv, ClampsConfidenceIntoTheUnitInterval) {
  std::vector<TrackResult> results(2);
  results[0].confidence = 1.7;
  results[1].frame = 1;
  results[1].confidence = -0.2;
  absl::StatusOr<std::vector<TrackResult>> back = ParseResultsCsv(FormatResultsCsv(results), "r.csv");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ((*back)[0].confidence, 1.0);
  EXPECT_DOUBLE_EQ((*back)[1].confidence, 0.0);
}

TEST(ResultsCsv, RejectsBadRowsNamingTheFileAndTheLine) {
  const struct {
    std::string row;
    std::string expected;
  } cases[] = {
      {"0,found,1,2,3,4,,,,,,,0.5", "status must be tracking, lost or no_person"},
      {"0,lost,1,2,3,4,,,,,,,0.5", "x0 must be empty when status is lost"},
      {"0,no_person,,,,,0.1,0.2,0.3,,,,0.5", "head_x_m must be empty"},
      {"0,tracking,,,,,,,,,,,0.5", "x0 is empty"},
      {"0,tracking,4,2,3,4,,,,,,,0.5", "x1 (3) is less than x0 (4)"},
      {"0,tracking,1,2,3,4,,,,,,,1.5", "confidence must be in [0, 1]"},
      {"0,tracking,1,2,3,4,,,,,,,", "confidence is empty"},
      {"0,tracking,1,2,3,4,,,,,,", "expected 13 columns, found 12"},
      {"-1,lost,,,,,,,,,,,0.5", "must not be negative"},
  };
  for (const auto& c : cases) {
    const std::string csv = std::string(kResultsHeader) + c.row + "\n";
    EXPECT_TRUE(StatusIs(ParseResultsCsv(csv, "out/results.csv").status(), absl::StatusCode::kInvalidArgument,
                         {"out/results.csv", "line 2", c.expected}))
        << c.row;
  }
}

TEST(ResultsCsv, RejectsFramesThatDoNotIncrease) {
  const std::string csv = std::string(kResultsHeader) + "3,lost,,,,,,,,,,,0.5\n3,lost,,,,,,,,,,,0.5\n";
  EXPECT_TRUE(StatusIs(ParseResultsCsv(csv, "results.csv").status(), absl::StatusCode::kInvalidArgument,
                       {"results.csv", "line 3", "frames must increase"}));
}

// ---------------------------------------------------------------------------------------------------
// SequenceWriter and SequenceReader

TEST(SequenceWriter, WritesASequenceThatReadsBackExactly) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(dir);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ(reader->num_frames(), 3);
  EXPECT_EQ(reader->info().width, 8);
  EXPECT_EQ(reader->info().subject, "s01");
  EXPECT_DOUBLE_EQ(reader->info().intrinsics.fy_px, 7.5);
  EXPECT_EQ(reader->FramePath(2), dir + "/depth/000002.png");
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<DepthImage16> raw = reader->ReadFrameRaw(i);
    ASSERT_TRUE(raw.ok()) << raw.status();
    EXPECT_EQ(*raw, Ramp(8, 6, 1000 * i));
  }
  absl::StatusOr<DepthImage> metres = reader->ReadFrame(2);
  ASSERT_TRUE(metres.ok());
  EXPECT_FLOAT_EQ((*metres)(1, 3), 2.103f);

  ASSERT_TRUE(reader->has_labels());
  ASSERT_EQ(reader->labels().size(), 3u);
  EXPECT_TRUE(reader->labels()[0].visible);
  EXPECT_FALSE(reader->labels()[1].visible);
  EXPECT_EQ(reader->labels()[2].frame, 2);
  EXPECT_DOUBLE_EQ(reader->labels()[2].window.x0, 2.0);
  EXPECT_DOUBLE_EQ(reader->labels()[2].orientation->yaw_deg, 12.5);
}

TEST(SequenceWriter, QuantizesMetresAndStoresInvalidDepthAsZero) {
  ScopedTempDir tmp;
  SequenceInfo info = SmallInfo();
  info.width = 5;
  info.height = 1;
  auto writer = SequenceWriter::Create(tmp.Sub("q"), info);
  ASSERT_TRUE(writer.ok()) << writer.status();
  DepthImage depth(1, 5);
  depth << 1.2344f, -1.0f, std::nanf(""), 70.0f, 0.0f;
  ASSERT_TRUE((*writer)->WriteFrame(depth).ok());
  ASSERT_TRUE((*writer)->Finish().ok());
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(tmp.Sub("q"));
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_FALSE(reader->has_labels());
  EXPECT_FALSE(io_test::ReadFileBytes(tmp.Sub("q/sequence.json")).empty());
  absl::StatusOr<DepthImage16> raw = reader->ReadFrameRaw(0);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ((*raw)(0, 0), 1234);
  EXPECT_EQ((*raw)(0, 1), 0);
  EXPECT_EQ((*raw)(0, 2), 0);
  EXPECT_EQ((*raw)(0, 3), 65535);
  EXPECT_EQ((*raw)(0, 4), 0);
}

TEST(SequenceWriter, ClipsWindowsAndLabelsSkippedFramesAsInvisible) {
  ScopedTempDir tmp;
  auto writer = SequenceWriter::Create(tmp.Sub("c"), SmallInfo());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WriteFrameRaw(Ramp(8, 6, 0)).ok());  // never labelled
  ASSERT_TRUE((*writer)->WriteFrameRaw(Ramp(8, 6, 0)).ok());
  FrameLabel label;
  label.frame = 99;  // overwritten with the frame index
  label.visible = true;
  label.window = Window{-2, 4, 5, 9};
  ASSERT_TRUE((*writer)->SetLabel(label).ok());
  ASSERT_TRUE((*writer)->Finish().ok());
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(tmp.Sub("c"));
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_EQ(reader->labels().size(), 2u);
  EXPECT_FALSE(reader->labels()[0].visible);
  EXPECT_EQ(reader->labels()[1].frame, 1);
  EXPECT_DOUBLE_EQ(reader->labels()[1].window.x0, 0.0);
  EXPECT_DOUBLE_EQ(reader->labels()[1].window.y1, 6.0);
}

TEST(SequenceWriter, RejectsMisuseAndBadInput) {
  ScopedTempDir tmp;
  auto writer = SequenceWriter::Create(tmp.Sub("m"), SmallInfo());
  ASSERT_TRUE(writer.ok());
  EXPECT_EQ((*writer)->SetLabel(FrameLabel{}).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*writer)->Finish().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*writer)->WriteFrameRaw(Ramp(6, 8, 0)).code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE((*writer)->WriteFrameRaw(Ramp(8, 6, 0)).ok());
  FrameLabel backwards;
  backwards.visible = true;
  backwards.window = Window{5, 1, 2, 3};
  EXPECT_EQ((*writer)->SetLabel(backwards).code(), absl::StatusCode::kInvalidArgument);
  FrameLabel outside;
  outside.visible = true;
  outside.window = Window{20, 1, 30, 3};
  EXPECT_EQ((*writer)->SetLabel(outside).code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE((*writer)->Finish().ok());
  EXPECT_EQ((*writer)->Finish().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*writer)->WriteFrameRaw(Ramp(8, 6, 0)).code(), absl::StatusCode::kFailedPrecondition);
}

TEST(SequenceWriter, RefusesANonEmptyDirectoryAndBadInfo) {
  ScopedTempDir tmp;
  WriteFileBytes(tmp.Sub("full/keep.txt"), "x");
  EXPECT_TRUE(StatusIs(SequenceWriter::Create(tmp.Sub("full"), SmallInfo()).status(),
                       absl::StatusCode::kAlreadyExists, {"full", "not empty"}));
  SequenceInfo bad = SmallInfo();
  bad.width = 0;
  EXPECT_EQ(SequenceWriter::Create(tmp.Sub("new"), bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = SmallInfo();
  bad.extra_json["x"] = "{not json";
  EXPECT_EQ(SequenceWriter::Create(tmp.Sub("new"), bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SequenceReader, KeepsUnknownSequenceJsonKeysWhenCopied) {
  ScopedTempDir tmp;
  SequenceInfo info = SmallInfo();
  info.extra_json["calibration"] = "{\"when\": \"2024-01-02\", \"ok\": true}";
  auto writer = SequenceWriter::Create(tmp.Sub("a"), info);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WriteFrameRaw(Ramp(8, 6, 0)).ok());
  ASSERT_TRUE((*writer)->Finish().ok());

  absl::StatusOr<LabelledSequence> loaded = LoadSequence(tmp.Sub("a"));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->name, "a");
  ASSERT_TRUE(SaveSequence(*loaded, tmp.Sub("b")).ok());
  EXPECT_NE(ReadFileBytes(tmp.Sub("b/sequence.json")).find("\"calibration\": {\"when\": \"2024-01-02\", \"ok\": true}"),
            std::string::npos);
  absl::StatusOr<SequenceReader> copy = SequenceReader::Open(tmp.Sub("b"));
  ASSERT_TRUE(copy.ok()) << copy.status();
  EXPECT_EQ(copy->info().extra_json, info.extra_json);
}

TEST(SequenceReader, ReportsAMissingDirectoryOrSequenceJsonAsNotFound) {
  ScopedTempDir tmp;
  EXPECT_TRUE(StatusIs(SequenceReader::Open(tmp.Sub("nothing")).status(), absl::StatusCode::kNotFound, {"nothing"}));
  WriteFileBytes(tmp.Sub("s/depth/000000.png"), *EncodePng16(Ramp(8, 6, 0)));
  EXPECT_TRUE(StatusIs(SequenceReader::Open(tmp.Sub("s")).status(), absl::StatusCode::kNotFound,
                       {"s/sequence.json"}));
}

TEST(SequenceReader, RejectsAGapInTheFrameNumbering) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  ASSERT_EQ(std::remove((dir + "/depth/000001.png").c_str()), 0);
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kNotFound,
                       {"depth/000001.png", "no gaps"}));
}

TEST(SequenceReader, RejectsAMisnamedFrameFile) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/depth/3.png", ReadFileBytes(dir + "/depth/000000.png"));
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kInvalidArgument,
                       {"depth/3.png", "NNNNNN.png"}));
}

TEST(SequenceReader, RejectsASequenceWithoutFrames) {
  ScopedTempDir tmp;
  WriteFileBytes(tmp.Sub("e/sequence.json"), kExampleJson);
  WriteFileBytes(tmp.Sub("e/depth/readme.txt"), "no frames here");
  EXPECT_TRUE(StatusIs(SequenceReader::Open(tmp.Sub("e")).status(), absl::StatusCode::kInvalidArgument,
                       {"e/depth", "no NNNNNN.png"}));
}

TEST(SequenceReader, RejectsAWrongFormatVersionNamingSequenceJson) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  std::string json = ReadFileBytes(dir + "/sequence.json");
  json.replace(json.find("\"version\": 1"), 12, "\"version\": 3");
  WriteFileBytes(dir + "/sequence.json", json);
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kInvalidArgument,
                       {"seq/sequence.json", "version"}));
}

TEST(SequenceReader, RejectsAFrameWhoseSizeDisagreesWithSequenceJson) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/depth/000001.png", *EncodePng16(Ramp(6, 8, 0)));
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(dir);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_TRUE(reader->ReadFrame(0).ok());
  EXPECT_TRUE(StatusIs(reader->ReadFrame(1).status(), absl::StatusCode::kInvalidArgument,
                       {"depth/000001.png", "6x8", "8x6"}));
}

TEST(SequenceReader, RejectsAnEightBitOrTruncatedFrameNamingIt) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/depth/000000.png", io_test::BuildPng(8, 6, 8, 0, std::string(48, '\x05')));
  const std::string good = ReadFileBytes(dir + "/depth/000002.png");
  WriteFileBytes(dir + "/depth/000002.png", good.substr(0, good.size() / 2));
  absl::StatusOr<SequenceReader> reader = SequenceReader::Open(dir);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_TRUE(StatusIs(reader->ReadFrame(0).status(), absl::StatusCode::kInvalidArgument,
                       {"depth/000000.png", "8-bit"}));
  EXPECT_TRUE(StatusIs(reader->ReadFrame(2).status(), absl::StatusCode::kInvalidArgument, {"depth/000002.png"}));
  EXPECT_EQ(reader->ReadFrame(3).status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(reader->ReadFrame(-1).status().code(), absl::StatusCode::kOutOfRange);
}

TEST(SequenceReader, RejectsLabelsThatDoNotCoverEveryFrame) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/labels.csv", std::string(kLabelsHeader) + "0,0,,,,,,,,,,\n1,0,,,,,,,,,,\n");
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kInvalidArgument,
                       {"seq/labels.csv", "2 label rows", "3 frames"}));
}

TEST(SequenceReader, RejectsABadLabelRowNamingTheLine) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/labels.csv",
                 std::string(kLabelsHeader) + "0,0,,,,,,,,,,\n1,1,1,1,2,2,,,,,,\n2,1,abc,1,2,2,,,,,,\n");
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kInvalidArgument,
                       {"seq/labels.csv", "line 4", "x0"}));
}

TEST(SequenceReader, RejectsAWindowThatIsNotClippedToThePicture) {
  ScopedTempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteSmallSequence(dir);
  WriteFileBytes(dir + "/labels.csv",
                 std::string(kLabelsHeader) + "0,0,,,,,,,,,,\n1,1,1,1,9.5,2,,,,,,\n2,0,,,,,,,,,,\n");
  EXPECT_TRUE(StatusIs(SequenceReader::Open(dir).status(), absl::StatusCode::kInvalidArgument,
                       {"seq/labels.csv", "line 3", "not clipped"}));
}

TEST(Dataset, SaveRejectsLabelsThatDoNotMatchTheFrames) {
  ScopedTempDir tmp;
  LabelledSequence seq;
  seq.info = SmallInfo();
  seq.frames.push_back(DepthImage::Constant(6, 8, 1.0f));
  seq.labels.resize(2);
  EXPECT_EQ(SaveSequence(seq, tmp.Sub("x")).code(), absl::StatusCode::kInvalidArgument);
  seq.labels.resize(1);
  ASSERT_TRUE(SaveSequence(seq, tmp.Sub("x")).ok());
  absl::StatusOr<LabelledSequence> back = LoadSequence(tmp.Sub("x"));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->frames.size(), 1u);
  EXPECT_FLOAT_EQ(back->frames[0](3, 4), 1.0f);
  ASSERT_EQ(back->labels.size(), 1u);
  EXPECT_FALSE(back->labels[0].visible);
}

}  // namespace
}  // namespace headtrack
