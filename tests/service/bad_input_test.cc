// Every bad input a client can send, through the real gRPC server on port 0. Each case must get a
// clear error with the right code, and the server must go on serving a bystander stream that is
// open the whole time. Each case prints one row "| case | outcome |" of the outcome table.
//
// Tracking (each sent as a stateless TrackFrame call, where the code is the call's status, and as
// a frame on a Track stream, where it is the frame's in-band error and the stream goes on):
//   zero width; zero height; negative width; declared size smaller than the bytes; byte length
//   shorter than the size; byte length longer than the size; no depth bytes; huge declared width;
//   largest allowed size with a tiny payload; NaN depths; infinite depths; negative depths; NaN
//   holes in a real frame; a frame with no foreground (all beyond the gate); a frame with no
//   measurement at all; truncated PNG; PNG bytes that are no PNG; PNG of another size than
//   declared; unknown encoding; unspecified encoding; missing intrinsics; zero focal length; NaN
//   principal point; negative depth unit; NaN depth unit; TOF phase without modulation frequency;
//   TOF amplitude of the wrong length; unknown model; unknown version; negative version; empty
//   model name; model name with "../"; model name with "/".
// Model calls (GetModel, LoadModel, UnloadModel): unknown model; model name with "../"; model name
//   with "/"; empty model name.
// Training (Train streams): empty training set; every sequence excluded; training labels outside
//   the image; mismatched frame sizes inside one training stream; a frame that is not a PNG;
//   malformed labels.csv; model name with "../"; model name with "/"; sequence name with "../";
//   file path with "../"; absolute file path; a file before the configuration; the configuration
//   twice; an empty request; data-root sequence with "..", absolute, or without a data root; a
//   label's head 1e300 m away; more threads than the server's --training-threads; negative threads.
// Starting the server: addresses without a host or with a port outside 0..65535; a negative poll
//   interval; a drain timeout that is negative, infinite, not a number or over a day; a data root
//   that is no directory; an unknown flag last on headtrackd's command line; a model repository
//   that is a file; a metrics or gRPC port already in use.
#include <grpcpp/grpcpp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "core/png_io.h"
#include "core/sequence.h"
#include "gtest/gtest.h"
#include "proto/headtrack.grpc.pb.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

constexpr auto kDeadline = std::chrono::seconds(60);

void PrintRow(const std::string& name, const std::string& outcome) {
  std::printf("| %s | %s |\n", name.c_str(), outcome.c_str());
}

std::string CodeName(int code) { return absl::StatusCodeToString(static_cast<absl::StatusCode>(code)); }

// A server with model "m", a raw stub, the client library, and a bystander stream that must keep
// answering between the cases.
class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options = TestServerOptions(dir_.Sub("repo"));
    options.data_root = dir_.Sub("data");
    ASSERT_TRUE(MakeDirs(options.data_root).ok());
    auto server = StartTestServer(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    ASSERT_TRUE(server_->repository().Publish("m", QuickModel()).ok());
    auto c = client::Client::Create(server_->grpc_address());
    ASSERT_TRUE(c.ok());
    client_ = *std::move(c);
    stub_ = v1::HeadTracker::NewStub(grpc::CreateChannel(server_->grpc_address(), grpc::InsecureChannelCredentials()));
    auto bystander = client_->OpenTrackStream(ConfigFor(seq(), "m"));
    ASSERT_TRUE(bystander.ok());
    bystander_ = *std::move(bystander);
  }

  void TearDown() override {
    if (bystander_ != nullptr) {
      EXPECT_TRUE(bystander_->Close().ok());
    }
  }

  const LabelledSequence& seq() const { return QuickSequences()[0]; }

  // One frame on the bystander stream, answered without error.
  void ExpectBystanderServed() {
    const int i = bystander_frames_++ % static_cast<int>(seq().frames.size());
    v1::Frame f = FrameOf(seq(), i);
    f.set_frame_id(bystander_frames_);
    ASSERT_TRUE(bystander_->Send(f).ok());
    auto r = bystander_->Receive();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_FALSE(r->has_error()) << r->error().message();
    EXPECT_EQ(r->frame_id(), bystander_frames_);
  }

  // Runs a Train stream of `requests` with the raw stub and returns its final status.
  grpc::Status RawTrain(const std::vector<v1::TrainRequest>& requests) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + kDeadline);
    auto stream = stub_->Train(&context);
    for (const v1::TrainRequest& r : requests) {
      if (!stream->Write(r)) break;
    }
    stream->WritesDone();
    v1::TrainResponse response;
    while (stream->Read(&response)) {
    }
    return stream->Finish();
  }

  ScratchDir dir_;
  std::unique_ptr<server::HeadtrackServer> server_;
  std::unique_ptr<client::Client> client_;
  std::unique_ptr<v1::HeadTracker::Stub> stub_;
  std::unique_ptr<client::TrackStream> bystander_;
  int bystander_frames_ = 0;
};

struct TrackCase {
  std::string name;
  std::function<void(v1::StreamConfig*, v1::Frame*)> mutate;
  absl::StatusCode want;
  // For cases that are not errors: the status the frame must get (UNSPECIFIED: any status).
  v1::TrackStatus want_status = v1::TRACK_STATUS_UNSPECIFIED;
};

std::string Floats(size_t n, float value) {
  std::string bytes(n * 4, '\0');
  for (size_t i = 0; i < n; ++i) std::memcpy(&bytes[i * 4], &value, 4);
  return bytes;
}

std::string Png(int width, int height, uint16_t value) {
  DepthImage16 image = DepthImage16::Constant(height, width, value);
  return *EncodePng16(image);
}

std::vector<TrackCase> TrackCases(const LabelledSequence& seq) {
  const size_t n = static_cast<size_t>(seq.info.width) * seq.info.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  using C = v1::StreamConfig;
  using F = v1::Frame;
  const auto IA = absl::StatusCode::kInvalidArgument;
  const auto NF = absl::StatusCode::kNotFound;
  const auto OK = absl::StatusCode::kOk;
  return {
      {"zero width", [](C* c, F*) { c->set_width_px(0); }, IA},
      {"zero height", [](C* c, F*) { c->set_height_px(0); }, IA},
      {"negative width", [](C* c, F*) { c->set_width_px(-64); }, IA},
      {"declared size smaller than the bytes", [](C* c, F*) { c->set_width_px(32); }, IA},
      {"byte length shorter than the size", [](C*, F* f) { f->mutable_depth()->resize(100); }, IA},
      {"byte length longer than the size", [](C*, F* f) { f->mutable_depth()->append("\0\0\0\0", 4); }, IA},
      {"no depth bytes", [](C*, F* f) { f->clear_depth(); }, IA},
      {"huge declared width", [](C* c, F*) { c->set_width_px(1 << 30); }, IA},
      {"largest allowed size with a tiny payload",
       [](C* c, F*) {
         c->set_width_px(32768);
         c->set_height_px(32768);
       },
       IA},
      {"NaN depths (no measurement)", [n, nan](C*, F* f) { f->set_depth(Floats(n, nan)); }, OK,
       v1::TRACK_STATUS_NO_PERSON},
      {"infinite depths (no measurement)", [n, inf](C*, F* f) { f->set_depth(Floats(n, inf)); }, OK,
       v1::TRACK_STATUS_NO_PERSON},
      {"negative depths (no measurement)", [n](C*, F* f) { f->set_depth(Floats(n, -1.f)); }, OK,
       v1::TRACK_STATUS_NO_PERSON},
      {"NaN holes in a real frame (masked)",
       [nan](C*, F* f) {
         std::string& d = *f->mutable_depth();
         for (size_t i = 0; i + 4 <= d.size(); i += 4 * 13) std::memcpy(&d[i], &nan, 4);
       },
       OK},
      {"no foreground (everything 9 m away)", [n](C*, F* f) { f->set_depth(Floats(n, 9.f)); }, OK,
       v1::TRACK_STATUS_NO_PERSON},
      {"no measurement at all (zeros)", [n](C*, F* f) { f->set_depth(Floats(n, 0.f)); }, OK,
       v1::TRACK_STATUS_NO_PERSON},
      {"truncated PNG",
       [&seq](C* c, F* f) {
         c->set_encoding(v1::DEPTH_ENCODING_PNG16);
         std::string png = Png(seq.info.width, seq.info.height, 1500);
         png.resize(png.size() / 2);
         f->set_depth(png);
       },
       IA},
      {"PNG bytes that are no PNG",
       [](C* c, F* f) {
         c->set_encoding(v1::DEPTH_ENCODING_PNG16);
         f->set_depth("\x89PNG\r\n\x1a\n not really");
       },
       IA},
      {"PNG of another size than declared",
       [](C* c, F* f) {
         c->set_encoding(v1::DEPTH_ENCODING_PNG16);
         f->set_depth(Png(32, 32, 1500));
       },
       IA},
      {"unknown encoding", [](C* c, F*) { c->set_encoding(static_cast<v1::DepthEncoding>(99)); }, IA},
      {"unspecified encoding", [](C* c, F*) { c->set_encoding(v1::DEPTH_ENCODING_UNSPECIFIED); }, IA},
      {"missing intrinsics", [](C* c, F*) { c->clear_intrinsics(); }, IA},
      {"zero focal length", [](C* c, F*) { c->mutable_intrinsics()->set_fx_px(0); }, IA},
      {"NaN principal point", [](C* c, F*) { c->mutable_intrinsics()->set_cx_px(std::nan("")); }, IA},
      {"negative depth unit", [](C* c, F*) { c->set_depth_unit_m(-0.001); }, IA},
      {"NaN depth unit", [](C* c, F*) { c->set_depth_unit_m(std::nan("")); }, IA},
      {"TOF phase without modulation frequency", [](C* c, F*) { c->set_encoding(v1::DEPTH_ENCODING_TOF_PHASE); },
       IA},
      {"TOF amplitude of the wrong length",
       [](C* c, F* f) {
         c->set_encoding(v1::DEPTH_ENCODING_TOF_PHASE);
         c->set_modulation_hz(20e6);
         f->set_amplitude("\0\0\0\0", 4);
       },
       IA},
      {"unknown model", [](C* c, F*) { c->set_model_name("nope"); }, NF},
      {"unknown version", [](C* c, F*) { c->set_model_version(42); }, NF},
      {"negative version", [](C* c, F*) { c->set_model_version(-1); }, IA},
      {"empty model name", [](C* c, F*) { c->set_model_name(""); }, IA},
      {"model name with ../", [](C* c, F*) { c->set_model_name("../m"); }, IA},
      {"model name with /", [](C* c, F*) { c->set_model_name("m/1"); }, IA},
  };
}

TEST_F(BadInputTest, EveryBadFrameGetsItsCodeAsACallAndInBandWhileOtherStreamsGoOn) {
  const std::vector<TrackCase> cases = TrackCases(seq());
  ASSERT_GE(cases.size(), 30u);
  // A frame whose clean version is tracked.
  int frame = 0;
  for (; frame < static_cast<int>(seq().frames.size()); ++frame) {
    v1::TrackFrameRequest clean;
    *clean.mutable_config() = ConfigFor(seq(), "m");
    *clean.mutable_frame() = FrameOf(seq(), frame);
    auto r = client_->TrackFrame(clean);
    ASSERT_TRUE(r.ok()) << r.status();
    if (r->status() == v1::TRACK_STATUS_TRACKING) break;
  }
  ASSERT_LT(frame, static_cast<int>(seq().frames.size()));
  for (const TrackCase& tc : cases) {
    SCOPED_TRACE(tc.name);
    v1::StreamConfig config = ConfigFor(seq(), "m");
    v1::Frame f = FrameOf(seq(), frame);
    tc.mutate(&config, &f);

    // As a stateless call.
    v1::TrackFrameRequest request;
    *request.mutable_config() = config;
    *request.mutable_frame() = f;
    auto unary = client_->TrackFrame(request);
    EXPECT_EQ(unary.status().code(), tc.want) << unary.status();
    if (tc.want != absl::StatusCode::kOk) {
      EXPECT_FALSE(unary.status().message().empty());
    } else if (unary.ok() && tc.want_status != v1::TRACK_STATUS_UNSPECIFIED) {
      EXPECT_EQ(unary->status(), tc.want_status);
    }

    // In-band on a stream, which then goes on with a good configuration.
    auto stream = client_->OpenTrackStream(config);
    ASSERT_TRUE(stream.ok());
    ASSERT_TRUE((*stream)->Send(f).ok());
    auto r = (*stream)->Receive();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->error().code(), static_cast<int>(tc.want)) << r->error().message();
    if (tc.want == absl::StatusCode::kOk && tc.want_status != v1::TRACK_STATUS_UNSPECIFIED) {
      EXPECT_EQ(r->status(), tc.want_status);
    }
    ASSERT_TRUE((*stream)->Reconfigure(ConfigFor(seq(), "m")).ok());
    ASSERT_TRUE((*stream)->Send(FrameOf(seq(), frame)).ok());
    auto good = (*stream)->Receive();
    ASSERT_TRUE(good.ok()) << good.status();
    EXPECT_FALSE(good->has_error()) << good->error().message();
    EXPECT_TRUE((*stream)->Close().ok());

    ExpectBystanderServed();
    PrintRow(tc.name, tc.want == absl::StatusCode::kOk
                          ? absl::StrCat("OK, ", v1::TrackStatus_Name(r->status()))
                          : absl::StrCat(CodeName(r->error().code()), ": ", r->error().message()));
  }
}

TEST_F(BadInputTest, ModelCallsRejectBadAndUnknownNamesWithoutTouchingTheFileSystem) {
  struct Case {
    std::string name;
    absl::StatusCode want;
  };
  const std::vector<Case> cases = {{"nope", absl::StatusCode::kNotFound},
                                   {"../m", absl::StatusCode::kInvalidArgument},
                                   {"../outside", absl::StatusCode::kInvalidArgument},
                                   {"../../etc", absl::StatusCode::kInvalidArgument},
                                   {"m/1", absl::StatusCode::kInvalidArgument},
                                   {"", absl::StatusCode::kInvalidArgument}};
  // A directory a traversal would reach: it must stay unloaded and unlisted.
  // (The repository is dir_/repo, so "../outside" from it names dir_/outside.)
  ASSERT_TRUE(MakeDirs(dir_.Sub("outside/1")).ok());
  ASSERT_TRUE(QuickModel()->Save(dir_.Sub("outside/1/model.htm")).ok());
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto get = client_->GetModel(c.name);
    EXPECT_EQ(get.status().code(), c.want) << get.status();
    auto load = client_->LoadModel(c.name);
    EXPECT_EQ(load.status().code(), c.want) << load.status();
    auto unload = client_->UnloadModel(c.name);
    EXPECT_EQ(unload.status().code(), c.want) << unload.status();
    ExpectBystanderServed();
    PrintRow(absl::StrCat("GetModel/LoadModel/UnloadModel \"", c.name, "\""),
             absl::StrCat(absl::StatusCodeToString(load.status().code()), ": ", load.status().message()));
  }
  auto list = client_->ListModels();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->models_size(), 1);
  EXPECT_EQ(list->models(0).name(), "m");
}

// The files of a small labelled sequence, as the client library would stream them.
std::map<std::string, std::string> SequenceFiles(const LabelledSequence& seq, const std::string& dir) {
  EXPECT_TRUE(SaveSequence(seq, dir).ok());
  std::map<std::string, std::string> files;
  files["sequence.json"] = *ReadFileToString(JoinPath(dir, "sequence.json"));
  files["labels.csv"] = *ReadFileToString(JoinPath(dir, "labels.csv"));
  absl::StatusOr<std::vector<std::string>> frames = ListDirectory(JoinPath(dir, "depth"));
  EXPECT_TRUE(frames.ok()) << frames.status();
  if (!frames.ok()) return files;
  for (const std::string& name : *frames) {
    files["depth/" + name] = *ReadFileToString(JoinPath(JoinPath(dir, "depth"), name));
  }
  return files;
}

v1::TrainRequest ConfigRequest(const std::string& model) {
  v1::TrainRequest r;
  r.mutable_config()->set_model_name(model);
  return r;
}

v1::TrainRequest FileRequest(const std::string& sequence, const std::string& path, const std::string& contents) {
  v1::TrainRequest r;
  r.mutable_file()->set_sequence_name(sequence);
  r.mutable_file()->set_path(path);
  r.mutable_file()->set_contents(contents);
  return r;
}

std::vector<v1::TrainRequest> Upload(const std::string& model, const std::map<std::string, std::string>& files) {
  std::vector<v1::TrainRequest> out = {ConfigRequest(model)};
  for (const auto& [path, contents] : files) out.push_back(FileRequest("seq", path, contents));
  return out;
}

TEST_F(BadInputTest, EveryBadTrainingRequestIsRefusedAndNothingIsPublished) {
  LabelledSequence small = seq();
  small.frames.resize(12);
  small.labels.resize(12);
  const std::map<std::string, std::string> good = SequenceFiles(small, dir_.Sub("seq"));

  std::map<std::string, std::string> outside = good;
  {
    std::vector<FrameLabel> labels = small.labels;
    labels[3].visible = true;
    labels[3].window = Window{500, 500, 540, 560};
    outside["labels.csv"] = FormatLabelsCsv(labels);
  }
  std::map<std::string, std::string> mismatched = good;
  mismatched["depth/000005.png"] = Png(small.info.width / 2, small.info.height / 2, 1500);
  std::map<std::string, std::string> not_png = good;
  not_png["depth/000002.png"] = "this is no PNG";
  std::map<std::string, std::string> bad_csv = good;
  bad_csv["labels.csv"] = "frame,visible\n0,maybe\n";
  std::map<std::string, std::string> far_head = good;
  {
    std::vector<FrameLabel> labels = small.labels;
    labels[4].head = Point3{1e300, 0, 1};
    far_head["labels.csv"] = FormatLabelsCsv(labels);
  }

  struct Case {
    std::string name;
    std::vector<v1::TrainRequest> requests;
    grpc::StatusCode want;
  };
  v1::TrainRequest excluded = ConfigRequest("t");
  excluded.mutable_config()->add_exclude_subjects(small.info.subject);
  v1::TrainRequest up = ConfigRequest("t");
  up.mutable_config()->add_data_root_sequences("../seq");
  v1::TrainRequest absolute = ConfigRequest("t");
  absolute.mutable_config()->add_data_root_sequences(dir_.Sub("seq"));
  std::vector<v1::TrainRequest> excluded_upload = Upload("t", good);
  excluded_upload[0] = excluded;
  // The test server has --training-threads 2: a request may not take more (100,000 threads
  // aborted the server once), nor a negative number.
  std::vector<v1::TrainRequest> greedy = Upload("t", good);
  greedy[0].mutable_config()->set_threads(100000);
  std::vector<v1::TrainRequest> negative_threads = Upload("t", good);
  negative_threads[0].mutable_config()->set_threads(-1);
  const std::string png0 = good.at("depth/000000.png");
  const auto IA = grpc::StatusCode::INVALID_ARGUMENT;
  const std::vector<Case> cases = {
      {"empty training set", {ConfigRequest("t")}, IA},
      {"every sequence excluded", excluded_upload, IA},
      {"training labels outside the image", Upload("t", outside), IA},
      {"mismatched frame sizes inside one training stream", Upload("t", mismatched), IA},
      {"a training frame that is not a PNG", Upload("t", not_png), IA},
      {"malformed labels.csv", Upload("t", bad_csv), IA},
      {"a label's head 1e300 m away", Upload("t", far_head), IA},
      {"more threads than the server's --training-threads", greedy, IA},
      {"negative threads", negative_threads, IA},
      {"model name with ../", Upload("../t", good), IA},
      {"model name with /", Upload("a/t", good), IA},
      {"sequence name with ../", {ConfigRequest("t"), FileRequest("../seq", "depth/000000.png", png0)}, IA},
      {"file path with ../", {ConfigRequest("t"), FileRequest("seq", "../../escape.png", png0)}, IA},
      {"absolute file path", {ConfigRequest("t"), FileRequest("seq", "/escape.png", png0)}, IA},
      {"a file before the configuration", {FileRequest("seq", "depth/000000.png", png0), ConfigRequest("t")}, IA},
      {"the configuration twice", {ConfigRequest("t"), ConfigRequest("t")}, IA},
      {"an empty request", {ConfigRequest("t"), v1::TrainRequest()}, IA},
      {"data-root sequence with ..", {up}, IA},
      {"data-root sequence given as an absolute path", {absolute}, IA},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const grpc::Status status = RawTrain(c.requests);
    EXPECT_EQ(status.error_code(), c.want) << status.error_message();
    EXPECT_FALSE(status.error_message().empty());
    ExpectBystanderServed();
    PrintRow(absl::StrCat("Train: ", c.name),
             absl::StrCat(CodeName(status.error_code()), ": ", status.error_message()));
  }
  // Nothing was published, and nothing escaped the scratch directory.
  EXPECT_EQ(server_->repository().GetStatus("t").status().code(), absl::StatusCode::kNotFound);
  // (Where "seq/../../escape.png" would land from the server's scratch directory, and "/escape.png".)
  EXPECT_FALSE(PathExists((std::filesystem::temp_directory_path() / "escape.png").string()));
  EXPECT_FALSE(PathExists("/escape.png"));
  // The same upload, repaired, trains: the refusals above were about the input.
  const grpc::Status ok = RawTrain(Upload("t", good));
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_TRUE(server_->repository().Resolve("t").ok());
}

TEST(BadInputWithoutDataRootTest, DataRootSequencesAreRefusedWhenTheServerHasNoDataRoot) {
  ScratchDir dir;
  auto server = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(server.ok());
  auto stub = v1::HeadTracker::NewStub(grpc::CreateChannel((*server)->grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + kDeadline);
  auto stream = stub->Train(&context);
  v1::TrainRequest r = ConfigRequest("t");
  r.mutable_config()->add_data_root_sequences("seq");
  stream->Write(r);
  stream->WritesDone();
  v1::TrainResponse response;
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << status.error_message();
  PrintRow("Train: data-root sequence on a server without --data-root",
           absl::StrCat(CodeName(status.error_code()), ": ", status.error_message()));
}

TEST(BadStartOptionsTest, AddressesWithoutAHostOrWithAPortOutside0To65535AreRefused) {
  for (const char* address : {"127.0.0.1:99999", "127.0.0.1:65536", "127.0.0.1:", "127.0.0.1:-1",
                                     "127.0.0.1:12a", ":50051", "127.0.0.1"}) {
    SCOPED_TRACE(address);
    server::ServerOptions options = TestServerOptions("");
    options.grpc_address = address;
    const absl::Status grpc = options.Validate();
    EXPECT_EQ(grpc.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(grpc.message().find("--grpc-address"), std::string::npos) << grpc;
    options = TestServerOptions("");
    options.metrics_address = address;
    EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
    options = TestServerOptions("");
    options.health_address = address;
    EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
  }
  for (const char* address : {"127.0.0.1:0", "127.0.0.1:65535", "localhost:50051", "[::1]:50051"}) {
    server::ServerOptions options = TestServerOptions("");
    options.grpc_address = address;
    EXPECT_TRUE(options.Validate().ok()) << address << ": " << options.Validate();
  }
  server::ServerOptions options = TestServerOptions("");
  options.training_threads = 100000;
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
}

TEST(BadStartOptionsTest, ANegativePollIntervalAndADataRootThatIsNoDirectoryAreRefused) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.poll_interval_ms = -1;
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
  options = TestServerOptions(dir.Sub("repo"));
  options.data_root = dir.Sub("no-such-dir");
  auto server = server::HeadtrackServer::Start(options);
  ASSERT_FALSE(server.ok());
  EXPECT_NE(server.status().message().find("--data-root"), std::string::npos) << server.status();
  ASSERT_TRUE(MakeDirs(options.data_root).ok());
  EXPECT_TRUE(server::HeadtrackServer::Start(options).ok());
}

TEST(BadStartOptionsTest, ADrainTimeoutThatIsNegativeInfiniteNotANumberOrOverADayIsRefusedNamingItsFlag) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {-1.0, inf, -inf, std::nan(""), 86400.5, 1e300}) {
    SCOPED_TRACE(bad);
    server::ServerOptions options = TestServerOptions("");
    options.drain_timeout_s = bad;
    const absl::Status status = options.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
    EXPECT_NE(status.message().find("--drain-timeout-s"), std::string::npos) << status;
  }
  for (const double good : {0.0, 0.5, 10.0, 86400.0}) {
    server::ServerOptions options = TestServerOptions("");
    options.drain_timeout_s = good;
    EXPECT_TRUE(options.Validate().ok()) << good << ": " << options.Validate();
  }
}

TEST(BadStartOptionsTest, HeadtrackdNamesAnUnknownFlagEvenAsTheLastArgument) {
  const std::string bin = HEADTRACK_BIN_DIR;
  for (const std::vector<std::string>& argv : {std::vector<std::string>{bin + "/headtrackd", "--bogus"},
                                               std::vector<std::string>{bin + "/headtrackd", "--bogus=1"}}) {
    auto run = RunCommand(argv, "");
    ASSERT_TRUE(run.ok()) << run.status();
    EXPECT_EQ(run->exit_code, 2);
    EXPECT_NE(run->output.find("unknown flag --bogus"), std::string::npos) << run->output;
  }
  auto run = RunCommand({bin + "/headtrackd", "--grpc-address"}, "");
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->exit_code, 2);
  EXPECT_NE(run->output.find("--grpc-address needs a value"), std::string::npos) << run->output;
}

TEST(BadStartOptionsTest, AStartThatFailsPartWayReturnsItsErrorInsteadOfCrashing) {
  ScratchDir dir;
  // A model repository that is a file: the metrics exist by then, the loader does not yet.
  const std::string file = dir.Sub("not-a-directory");
  ASSERT_TRUE(WriteFileAtomically(file, "x").ok());
  server::ServerOptions options = TestServerOptions(file);
  auto server = server::HeadtrackServer::Start(options);
  EXPECT_FALSE(server.ok());
  // A metrics port that is taken (by a running server's gRPC port).
  auto running = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(running.ok()) << running.status();
  options = TestServerOptions(dir.Sub("repo2"));
  options.metrics_address = (*running)->grpc_address();
  auto second = server::HeadtrackServer::Start(options);
  EXPECT_FALSE(second.ok());
  if (!second.ok()) {
    EXPECT_NE(second.status().message().find("metrics"), std::string::npos) << second.status();
  }
}

TEST(BadStartOptionsTest, ASecondServerOnAGrpcPortInUseFailsToStart) {
  ScratchDir dir;
  auto first = StartTestServer(TestServerOptions(dir.Sub("repo")));
  ASSERT_TRUE(first.ok()) << first.status();
  server::ServerOptions options = TestServerOptions(dir.Sub("repo2"));
  options.grpc_address = (*first)->grpc_address();
  auto second = server::HeadtrackServer::Start(options);
  EXPECT_FALSE(second.ok()) << "a second server listens on " << options.grpc_address;
  if (!second.ok()) {
    EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable) << second.status();
  }
}

}  // namespace
}  // namespace headtrack::testing
