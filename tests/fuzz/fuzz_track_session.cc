// Fuzz target: a tracking stream end to end below gRPC (server/track_session.h), as the Track and
// TrackFrame calls drive it. The input is a sequence of TrackFrameRequest messages, each preceded by
// its length as a varint (google/protobuf/util/delimited_message_util.h): a message with a config
// reconfigures the session, a message with a frame is answered by TrackSession::Process, with the
// message's previous_window when it has one. The session tracks with a model trained once, at the
// first input, on a short simulated movie and published in an in-memory ModelRepository as "default".
// Properties: every frame gets a response; a failed frame carries INVALID_ARGUMENT, NOT_FOUND or
// FAILED_PRECONDITION; a tracked frame has a finite window and a confidence in [0, 1].
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/sim/simulator.h"
#include "core/trainer.h"
#include "google/protobuf/stubs/logging.h"
#include "proto/headtrack.pb.h"
#include "server/model_repository.h"
#include "server/track_session.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

using headtrack::server::ModelRepository;

// The movie of tests/fuzz/make_seeds.cc: 16x12 pixels, six frames, a 16x16 working size.
const ModelRepository& Repository() {
  static const ModelRepository* repository = [] {
    headtrack::sim::SequenceSpec spec;
    spec.name = "seed";
    spec.num_frames = 6;
    spec.width = 16;
    spec.height = 12;
    spec.supersample = 1;
    auto simulated = headtrack::sim::Simulate(spec, 1);
    HT_FUZZ_CHECK(simulated.ok(), simulated.status().ToString());
    headtrack::TrainerOptions options;
    options.working_width = 16;
    options.working_height = 16;
    options.threads = 1;
    options.clustering.threads = 1;
    auto model = headtrack::TrainModel({&simulated->seq}, options);
    HT_FUZZ_CHECK(model.ok(), model.status().ToString());
    auto created = ModelRepository::Create(headtrack::server::RepositoryOptions{}, nullptr);
    HT_FUZZ_CHECK(created.ok(), created.status().ToString());
    auto published = (*created)->Publish("default", *model);
    HT_FUZZ_CHECK(published.ok(), published.status().ToString());
    return created->release();
  }();
  return *repository;
}

bool Finite(const headtrack::v1::Window& w) {
  return std::isfinite(w.x0_px()) && std::isfinite(w.y0_px()) && std::isfinite(w.x1_px()) && std::isfinite(w.y1_px());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Protobuf logs every string field that is not UTF-8; that is expected here and only slows the run.
  static const bool quiet = (google::protobuf::SetLogHandler(nullptr), true);
  (void)quiet;
  headtrack::server::TrackSession session(&Repository(), nullptr);
  google::protobuf::io::ArrayInputStream stream(data, static_cast<int>(size));
  for (;;) {
    headtrack::v1::TrackFrameRequest request;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&request, &stream, &clean_eof)) break;
    if (request.has_config()) {
      const absl::Status s = session.Configure(request.config());
      HT_FUZZ_CHECK(s.ok() || absl::IsInvalidArgument(s), s.ToString());
    }
    if (!request.has_frame()) continue;
    const headtrack::v1::TrackResponse response =
        session.Process(request.frame(), request.has_previous_window() ? &request.previous_window() : nullptr);
    HT_FUZZ_CHECK(response.frame_id() == request.frame().frame_id(), "the response does not echo the frame id");
    if (response.has_error()) {
      const int code = response.error().code();
      HT_FUZZ_CHECK(code == 3 || code == 5 || code == 9, response.error().DebugString());
      continue;
    }
    HT_FUZZ_CHECK(response.confidence() >= 0 && response.confidence() <= 1, response.DebugString());
    if (response.status() == headtrack::v1::TRACK_STATUS_TRACKING) {
      HT_FUZZ_CHECK(Finite(response.window()), response.DebugString());
    }
  }
  return 0;
}
