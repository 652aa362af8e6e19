#include "core/model.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/match.h"

namespace headtrack {
namespace {

Representative MakeRep(float mean_cm, const Window& w, bool negative) {
  Representative r;
  r.signature.mean_cm = mean_cm;
  r.signature.stddev_cm = 3.5f;
  r.signature.window = w;
  r.signature.row_bits.pos[0] = 0x00ff00ff00ff00ffull;
  r.signature.row_bits.neg[0] = 0xff00ff00ff00ff00ull;
  r.signature.col_bits.pos[0] = 0x0f0f0f0f0f0f0f0full;
  r.signature.col_bits.neg[0] = 0x00000000f0f0f0f0ull;
  r.signature.rows = {1.f, 2.f, 3.f};
  r.signature.cols = {4.f, 5.f};
  r.negative = negative;
  r.patch.x0 = 3;
  r.patch.y0 = 4;
  r.patch.width = 2;
  r.patch.height = 3;
  r.patch.depth_m = {1.0f, 1.1f, 0.f, 1.2f, 1.3f, 1.25f};
  r.head_du = 0.05f;
  r.head_dv = -0.1f;
  r.head_dz_m = 0.09f;
  r.surface_m = 1.02f;
  r.has_orientation = !negative;
  r.orientation = Orientation{12.5, -3.0, 1.5};
  r.source_sequence = 2;
  r.source_frame = 17;
  r.bucket = 5;
  return r;
}

ModelConfig MakeConfig() {
  ModelConfig c;
  c.working_width = 32;
  c.working_height = 24;
  c.working_intrinsics = Intrinsics{27.7, 27.7, 16.0, 12.0};
  c.segmentation.near_m = 0.4;
  c.segmentation.far_m = 2.0;
  c.segmentation.connect_step_vertical_m = 0.05;
  c.segmentation.keep_depth_band_m = 0.3;
  c.signature.k_depth_m = 3.5;
  c.distance.k1_mean = 0.25;
  c.distance.k3_window = 0.75;
  c.default_head_dz_m = 0.08;
  c.has_orientation = true;
  std::vector<float> mean(ComponentFeatures::kCount), scale(ComponentFeatures::kCount),
      weights(PersonClassifier::kDims);
  for (size_t i = 0; i < mean.size(); ++i) {
    mean[i] = 0.1f * i;
    scale[i] = 1.0f + i;
  }
  for (size_t i = 0; i < weights.size(); ++i) weights[i] = 0.01f * i - 0.1f;
  c.person_classifier = *PersonClassifier::FromParameters(mean, scale, weights);
  c.training_options_text = "k1=0.25\nmirror=true\n";
  return c;
}

TrainingSummary MakeSummary() {
  TrainingSummary t;
  t.sequences = 3;
  t.frames = 180;
  t.visible_frames = 170;
  t.location_buckets = 42;
  t.representatives = 2;
  t.negative_representatives = 1;
  t.train_seconds = 1.25;
  t.subjects = "s01,s02";
  return t;
}

std::shared_ptr<const Model> MakeModel() {
  auto m = Model::Create(MakeConfig(), MakeSummary(),
                         {MakeRep(101.5f, Window{2, 3, 12, 15}, false), MakeRep(180.f, Window{}, true)});
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

void ExpectSameWindow(const Window& a, const Window& b) {
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.y0, b.y0);
  EXPECT_EQ(a.x1, b.x1);
  EXPECT_EQ(a.y1, b.y1);
}

void ExpectSameModel(const Model& a, const Model& b) {
  const ModelConfig &x = a.config(), &y = b.config();
  EXPECT_EQ(x.working_width, y.working_width);
  EXPECT_EQ(x.working_height, y.working_height);
  EXPECT_EQ(x.working_intrinsics.fx_px, y.working_intrinsics.fx_px);
  EXPECT_EQ(x.working_intrinsics.fy_px, y.working_intrinsics.fy_px);
  EXPECT_EQ(x.working_intrinsics.cx_px, y.working_intrinsics.cx_px);
  EXPECT_EQ(x.working_intrinsics.cy_px, y.working_intrinsics.cy_px);
  EXPECT_EQ(x.segmentation.near_m, y.segmentation.near_m);
  EXPECT_EQ(x.segmentation.far_m, y.segmentation.far_m);
  EXPECT_EQ(x.segmentation.background_margin_m, y.segmentation.background_margin_m);
  EXPECT_EQ(x.segmentation.connect_step_m, y.segmentation.connect_step_m);
  EXPECT_EQ(x.segmentation.connect_step_vertical_m, y.segmentation.connect_step_vertical_m);
  EXPECT_EQ(x.segmentation.min_component_fraction, y.segmentation.min_component_fraction);
  EXPECT_EQ(x.segmentation.keep_depth_band_m, y.segmentation.keep_depth_band_m);
  EXPECT_EQ(x.segmentation.person_probability, y.segmentation.person_probability);
  EXPECT_EQ(x.segmentation.fallback_probability, y.segmentation.fallback_probability);
  EXPECT_EQ(x.signature.k_depth_m, y.signature.k_depth_m);
  EXPECT_EQ(x.distance.k1_mean, y.distance.k1_mean);
  EXPECT_EQ(x.distance.k2_stddev, y.distance.k2_stddev);
  EXPECT_EQ(x.distance.k3_window, y.distance.k3_window);
  EXPECT_EQ(x.distance.k4_rows, y.distance.k4_rows);
  EXPECT_EQ(x.distance.k5_cols, y.distance.k5_cols);
  EXPECT_EQ(x.default_head_dz_m, y.default_head_dz_m);
  EXPECT_EQ(x.has_orientation, y.has_orientation);
  ASSERT_EQ(x.person_classifier.has_value(), y.person_classifier.has_value());
  if (x.person_classifier) {
    EXPECT_EQ(x.person_classifier->mean(), y.person_classifier->mean());
    EXPECT_EQ(x.person_classifier->scale(), y.person_classifier->scale());
    EXPECT_EQ(x.person_classifier->weights(), y.person_classifier->weights());
  }
  EXPECT_EQ(x.training_options_text, y.training_options_text);

  const TrainingSummary &s = a.summary(), &t = b.summary();
  EXPECT_EQ(s.sequences, t.sequences);
  EXPECT_EQ(s.frames, t.frames);
  EXPECT_EQ(s.visible_frames, t.visible_frames);
  EXPECT_EQ(s.location_buckets, t.location_buckets);
  EXPECT_EQ(s.representatives, t.representatives);
  EXPECT_EQ(s.negative_representatives, t.negative_representatives);
  EXPECT_EQ(s.train_seconds, t.train_seconds);
  EXPECT_EQ(s.subjects, t.subjects);
  EXPECT_EQ(s.created_by, t.created_by);

  ASSERT_EQ(a.representatives().size(), b.representatives().size());
  for (size_t i = 0; i < a.representatives().size(); ++i) {
    SCOPED_TRACE(i);
    const Representative &p = a.representatives()[i], &q = b.representatives()[i];
    EXPECT_EQ(p.signature.mean_cm, q.signature.mean_cm);
    EXPECT_EQ(p.signature.stddev_cm, q.signature.stddev_cm);
    ExpectSameWindow(p.signature.window, q.signature.window);
    EXPECT_EQ(p.signature.row_bits.pos, q.signature.row_bits.pos);
    EXPECT_EQ(p.signature.row_bits.neg, q.signature.row_bits.neg);
    EXPECT_EQ(p.signature.col_bits.pos, q.signature.col_bits.pos);
    EXPECT_EQ(p.signature.col_bits.neg, q.signature.col_bits.neg);
    EXPECT_EQ(p.negative, q.negative);
    EXPECT_EQ(p.patch.x0, q.patch.x0);
    EXPECT_EQ(p.patch.y0, q.patch.y0);
    EXPECT_EQ(p.patch.width, q.patch.width);
    EXPECT_EQ(p.patch.height, q.patch.height);
    EXPECT_EQ(p.patch.depth_m, q.patch.depth_m);
    EXPECT_EQ(p.head_du, q.head_du);
    EXPECT_EQ(p.head_dv, q.head_dv);
    EXPECT_EQ(p.head_dz_m, q.head_dz_m);
    EXPECT_EQ(p.surface_m, q.surface_m);
    EXPECT_EQ(p.has_orientation, q.has_orientation);
    EXPECT_EQ(p.orientation.yaw_deg, q.orientation.yaw_deg);
    EXPECT_EQ(p.orientation.pitch_deg, q.orientation.pitch_deg);
    EXPECT_EQ(p.orientation.roll_deg, q.orientation.roll_deg);
    EXPECT_EQ(p.source_sequence, q.source_sequence);
    EXPECT_EQ(p.source_frame, q.source_frame);
    EXPECT_EQ(p.bucket, q.bucket);
  }
}

absl::Status ParseStatus(const std::string& bytes) { return Model::Parse(bytes, "models/test.htm").status(); }

TEST(Model, SerializeThenParseGivesIdenticalRepresentativesAndConfig) {
  const auto model = MakeModel();
  const std::string bytes = model->Serialize();
  auto parsed = Model::Parse(bytes, "memory");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ExpectSameModel(*model, **parsed);
  EXPECT_EQ((*parsed)->Serialize(), bytes);
  // The parsed values are the ones that went in, not just self-consistent.
  const Representative& r = (*parsed)->representatives()[0];
  EXPECT_EQ(r.signature.mean_cm, 101.5f);
  EXPECT_EQ(r.signature.window.y1, 15);
  EXPECT_EQ(r.patch.depth_m[3], 1.2f);
  // Each representative's patch statistics are its patch's, computed when the model is built.
  for (const Representative& rep : (*parsed)->representatives()) {
    const PatchStats want = ComputePatchStats(rep.patch);
    EXPECT_EQ(rep.patch_stats.sum, want.sum);
    EXPECT_EQ(rep.patch_stats.inside_tail, want.inside_tail);
  }
  EXPECT_GT(r.patch_stats.sum, 1.2);
  EXPECT_EQ(r.source_frame, 17);
  EXPECT_TRUE((*parsed)->representatives()[1].negative);
  EXPECT_EQ((*parsed)->config().working_height, 24);
  EXPECT_EQ((*parsed)->config().segmentation.connect_step_vertical_m, 0.05);
  EXPECT_EQ((*parsed)->config().training_options_text, "k1=0.25\nmirror=true\n");
  EXPECT_EQ((*parsed)->summary().subjects, "s01,s02");
}

TEST(Model, RoundTripsWithoutAPersonClassifierAndWithLongProfiles) {
  ModelConfig c = MakeConfig();
  c.person_classifier.reset();
  c.working_width = 200;  // 4 profile words
  c.working_height = 130;
  Representative r = MakeRep(90.f, Window{10, 20, 60, 90}, false);
  r.signature.row_bits.pos[3] = 0x5ull;
  r.signature.col_bits.neg[2] = 0x9ull;
  auto m = Model::Create(c, MakeSummary(), {r});
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ((*m)->profile_words(), 4);
  auto parsed = Model::Parse((*m)->Serialize(), "memory");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ExpectSameModel(**m, **parsed);
  EXPECT_FALSE((*parsed)->config().person_classifier.has_value());
  EXPECT_EQ((*parsed)->representatives()[0].signature.row_bits.pos[3], 0x5ull);
  EXPECT_EQ((*parsed)->representatives()[0].signature.col_bits.neg[2], 0x9ull);
}

TEST(Model, SaveThenLoadRoundTripsThroughAFile) {
  const auto model = MakeModel();
  const std::string path = testing::TempDir() + "/model_test_roundtrip.htm";
  ASSERT_TRUE(model->Save(path).ok());
  auto loaded = Model::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ExpectSameModel(*model, **loaded);
  std::remove(path.c_str());
}

TEST(Model, LoadOfAMissingFileIsNotFound) {
  EXPECT_EQ(Model::Load(testing::TempDir() + "/no_such_model_file.htm").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(Model, FlippedPayloadByteFailsTheChecksum) {
  std::string bytes = MakeModel()->Serialize();
  bytes[bytes.size() / 2] ^= 0x10;
  const absl::Status s = ParseStatus(bytes);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(s.message(), "models/test.htm")) << s;
  EXPECT_TRUE(absl::StrContains(s.message(), "checksum")) << s;
}

TEST(Model, FlippedChecksumByteIsRejected) {
  std::string bytes = MakeModel()->Serialize();
  bytes.back() ^= 0x01;
  const absl::Status s = ParseStatus(bytes);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(s.message(), "checksum")) << s;
}

TEST(Model, TruncatedFileIsRejected) {
  const std::string bytes = MakeModel()->Serialize();
  for (size_t keep : {bytes.size() - 1, bytes.size() - 40, size_t{30}, size_t{14}, size_t{4}, size_t{0}}) {
    const absl::Status s = ParseStatus(bytes.substr(0, keep));
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << "kept " << keep << " bytes";
    EXPECT_TRUE(absl::StrContains(s.message(), "models/test.htm")) << s;
  }
}

TEST(Model, PaddedFileIsRejected) {
  const absl::Status s = ParseStatus(MakeModel()->Serialize() + "x");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(s.message(), "models/test.htm")) << s;
}

TEST(Model, WrongMagicIsRejected) {
  std::string bytes = MakeModel()->Serialize();
  bytes[0] = 'X';
  const absl::Status s = ParseStatus(bytes);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(s.message(), "models/test.htm")) << s;
  EXPECT_TRUE(absl::StrContains(s.message(), "magic")) << s;
  EXPECT_EQ(ParseStatus("PK\x03\x04 not a model at all").code(), absl::StatusCode::kInvalidArgument);
}

TEST(Model, WrongVersionIsRejected) {
  std::string bytes = MakeModel()->Serialize();
  ASSERT_EQ(static_cast<uint8_t>(bytes[8]), Model::kFormatVersion);  // little-endian u32 after the magic
  bytes[8] = static_cast<char>(Model::kFormatVersion + 1);
  const absl::Status s = ParseStatus(bytes);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(s.message(), "models/test.htm")) << s;
  EXPECT_TRUE(absl::StrContains(s.message(), "version 2")) << s;
}

TEST(Model, CreateRejectsAModelWithoutHeadRepresentatives) {
  EXPECT_EQ(Model::Create(MakeConfig(), {}, {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Model::Create(MakeConfig(), {}, {MakeRep(100.f, Window{}, true)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Model, CreateRejectsPatchesOutsideTheWorkingImage) {
  Representative r = MakeRep(100.f, Window{0, 0, 5, 5}, false);
  r.patch.x0 = 31;  // 31 + 2 > 32
  EXPECT_EQ(Model::Create(MakeConfig(), {}, {r}).status().code(), absl::StatusCode::kInvalidArgument);
  r = MakeRep(100.f, Window{0, 0, 5, 5}, false);
  r.patch.depth_m.pop_back();  // 5 values for a 2x3 patch
  EXPECT_EQ(Model::Create(MakeConfig(), {}, {r}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Model, CreateRejectsNonFiniteSignaturesAndBadSizes) {
  Representative r = MakeRep(100.f, Window{0, 0, 5, 5}, false);
  r.signature.window.x1 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Model::Create(MakeConfig(), {}, {r}).status().code(), absl::StatusCode::kInvalidArgument);
  ModelConfig big = MakeConfig();
  big.working_width = kMaxWorkingSize + 1;
  EXPECT_EQ(Model::Create(big, {}, {MakeRep(100.f, Window{0, 0, 5, 5}, false)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Model, CreateRejectsHeadOffsetsOrientationsAndPatchDepthsBeyondAnyTrainedValue) {
  ASSERT_TRUE(Model::Create(MakeConfig(), {}, {MakeRep(100.f, Window{0, 0, 5, 5}, false)}).ok());
  const std::vector<std::function<void(Representative*)>> breaks = {
      [](Representative* r) { r->head_du = std::numeric_limits<float>::quiet_NaN(); },
      [](Representative* r) { r->head_dv = std::numeric_limits<float>::infinity(); },
      [](Representative* r) { r->head_dz_m = 1e6f; },
      [](Representative* r) {
        r->has_orientation = true;
        r->orientation.yaw_deg = 1e300;
      },
      [](Representative* r) { r->patch.depth_m[0] = std::numeric_limits<float>::quiet_NaN(); },
      [](Representative* r) { r->patch.depth_m[0] = -1.f; },
  };
  for (size_t i = 0; i < breaks.size(); ++i) {
    Representative r = MakeRep(100.f, Window{0, 0, 5, 5}, false);
    breaks[i](&r);
    EXPECT_EQ(Model::Create(MakeConfig(), {}, {r}).status().code(), absl::StatusCode::kInvalidArgument) << "case " << i;
  }
  ModelConfig c = MakeConfig();
  c.default_head_dz_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Model::Create(c, {}, {MakeRep(100.f, Window{0, 0, 5, 5}, false)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Model, ScanTableMirrorsTheRepresentatives) {
  const auto model = MakeModel();
  const Model::ScanTable& t = model->scan();
  EXPECT_EQ(model->profile_words(), 1);
  ASSERT_EQ(t.mean_cm.size(), 2u);
  EXPECT_EQ(t.mean_cm[0], 101.5f);
  EXPECT_EQ(t.mean_cm[1], 180.f);
  EXPECT_EQ(t.window[0], 2.f);
  EXPECT_EQ(t.window[3], 15.f);
  EXPECT_EQ(t.bits[0], 0x00ff00ff00ff00ffull);  // row pos
  EXPECT_EQ(t.bits[3], 0x00000000f0f0f0f0ull);  // col neg
  EXPECT_EQ(t.negative[0], 0);
  EXPECT_EQ(t.negative[1], 1);
  // Full profiles are not kept once the bits are.
  EXPECT_TRUE(model->representatives()[0].signature.rows.empty());
  EXPECT_TRUE(model->representatives()[0].signature.cols.empty());
}

}  // namespace
}  // namespace headtrack
