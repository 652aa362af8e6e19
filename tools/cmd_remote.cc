// The --server forms of `headtrack track`, `train` and `models`: they go through the client
// library. Built only with the client (remote_fallback.cc covers builds without it).
#ifdef HEADTRACK_HAVE_CLIENT
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "client/client.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "core/types.h"
#include "tools/cli_util.h"
#include "tools/cmd_remote.h"
#include "tools/flags.h"
#include "tools/progress.h"

namespace headtrack::tools {
namespace {

absl::StatusOr<TrackResult> ToTrackResult(const v1::TrackResponse& r) {
  if (r.has_error()) {
    return absl::Status(static_cast<absl::StatusCode>(r.error().code()),
                        absl::StrCat("frame ", r.frame_id(), ": ", r.error().message()));
  }
  TrackResult out;
  out.frame = static_cast<int>(r.frame_id());
  out.confidence = r.confidence();
  switch (r.status()) {
    case v1::TRACK_STATUS_TRACKING:
      out.status = TrackStatus::kTracking;
      break;
    case v1::TRACK_STATUS_LOST:
      out.status = TrackStatus::kLost;
      break;
    default:
      out.status = TrackStatus::kNoPerson;
      break;
  }
  if (out.status == TrackStatus::kTracking) {
    out.window = Window{r.window().x0_px(), r.window().y0_px(), r.window().x1_px(), r.window().y1_px()};
    if (r.has_head()) out.head = Point3{r.head().x_m(), r.head().y_m(), r.head().z_m()};
    if (r.has_orientation()) {
      out.orientation = Orientation{r.orientation().yaw_deg(), r.orientation().pitch_deg(), r.orientation().roll_deg()};
    }
  }
  return out;
}

const char* StateName(v1::ModelState s) {
  switch (s) {
    case v1::MODEL_STATE_LOADING:
      return "LOADING";
    case v1::MODEL_STATE_AVAILABLE:
      return "AVAILABLE";
    case v1::MODEL_STATE_FAILED:
      return "FAILED";
    case v1::MODEL_STATE_UNLOADING:
      return "UNLOADING";
    default:
      return "UNKNOWN";
  }
}

void PrintStatus(const v1::ModelStatus& m) {
  std::printf("%s (latest available: %lld)\n", m.name().c_str(), static_cast<long long>(m.latest_available_version()));
  for (const v1::ModelVersionStatus& v : m.versions()) {
    std::printf("  version %lld  %s%s%s\n", static_cast<long long>(v.version()), StateName(v.state()),
                v.error().empty() ? "" : "  ", v.error().c_str());
  }
}

// A client for --server with the security flags.
absl::StatusOr<std::unique_ptr<client::Client>> Connect(const FlagParser& flags) {
  absl::StatusOr<client::ClientOptions> options = ClientOptionsFromFlags(flags);
  if (!options.ok()) return options.status();
  return client::Client::Create(flags.Get("server"), *options);
}

}  // namespace

absl::StatusOr<client::ClientOptions> ClientOptionsFromFlags(const FlagParser& flags, client::ClientOptions options) {
  if (flags.Has("tls-cert") != flags.Has("tls-key")) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
  }
  options.tls.enabled = flags.GetBool("tls");
  options.tls.root_ca_file = flags.Get("tls-ca");
  options.tls.cert_file = flags.Get("tls-cert");
  options.tls.key_file = flags.Get("tls-key");
  options.tls.server_name_override = flags.Get("tls-server-name");
  options.bearer_token_file = flags.Get("token-file");
  return options;
}

int RunRemoteTrack(const FlagParser& flags) {
  if (flags.Has("mode") && flags.Get("mode") != "full") {
    return Fail("track",
                absl::InvalidArgumentError("--mode is not available with --server (the server tracks in full mode)"));
  }
  for (const char* f : {"candidates", "drop-ratio"}) {
    if (flags.Has(f)) {
      return Fail("track", absl::InvalidArgumentError(absl::StrCat(
                               "--", f, " is not available with --server (the server uses its default)")));
    }
  }
  for (const char* f : {"no-static-scene", "no-proposal", "no-border-edges"}) {
    if (flags.GetBool(f)) {
      return Fail("track", absl::InvalidArgumentError(absl::StrCat(
                               "--", f, " is not available with --server (the server uses its default)")));
    }
  }
  auto reader = SequenceReader::Open(flags.positionals()[0]);
  if (!reader.ok()) return Fail("track", reader.status());
  const SequenceInfo& info = reader->info();
  auto client = Connect(flags);
  if (!client.ok()) return Fail("track", client.status());

  v1::StreamConfig config;
  config.set_model_name(flags.Get("model-name", "default"));
  config.set_encoding(v1::DEPTH_ENCODING_PNG16);  // the sequence's own PNG bytes, decoded as core does
  config.set_depth_unit_m(info.depth_unit_m);
  config.set_width_px(info.width);
  config.set_height_px(info.height);
  config.set_smoothing(flags.GetBool("smoothing"));
  v1::Intrinsics* k = config.mutable_intrinsics();
  k->set_fx_px(info.intrinsics.fx_px);
  k->set_fy_px(info.intrinsics.fy_px);
  k->set_cx_px(info.intrinsics.cx_px);
  k->set_cy_px(info.intrinsics.cy_px);

  const int total = reader->num_frames();
  Progress progress("track");
  absl::Mutex mu;
  std::vector<v1::TrackResponse> responses;
  auto stream = (*client)->OpenTrackStream(config, [&](const v1::TrackResponse& r) {
    absl::MutexLock lock(&mu);
    responses.push_back(r);
    progress.Update(static_cast<int64_t>(responses.size()), total);
  });
  if (!stream.ok()) return Fail("track", stream.status());
  const double frame_us = info.fps > 0 ? 1e6 / info.fps : 33333.0;
  for (int i = 0; i < total; ++i) {
    auto bytes = ReadFileToString(reader->FramePath(i));
    if (!bytes.ok()) return Fail("track", bytes.status());
    v1::Frame frame;
    frame.set_frame_id(i);
    frame.set_capture_time_us(static_cast<int64_t>(i * frame_us));
    frame.set_depth(*std::move(bytes));
    if (absl::Status s = (*stream)->Send(std::move(frame)); !s.ok()) return Fail("track", s);
  }
  const absl::Status closed = (*stream)->Close();
  progress.Finish();
  if (!closed.ok()) return Fail("track", closed);
  std::vector<TrackResult> results;
  int tracking = 0;
  for (const v1::TrackResponse& r : responses) {
    absl::StatusOr<TrackResult> result = ToTrackResult(r);
    if (!result.ok()) return Fail("track", result.status());
    tracking += result->status == TrackStatus::kTracking;
    results.push_back(*result);
  }
  if (auto s = WriteFileAtomically(flags.Get("out"), FormatResultsCsv(results)); !s.ok()) return Fail("track", s);
  std::printf("tracked %d frames on %s: %d tracking, %d lost or no person -> %s\n", total, flags.Get("server").c_str(),
              tracking, total - tracking, flags.Get("out").c_str());
  return 0;
}

int RunRemoteTrain(const FlagParser& flags) {
  if (flags.positionals().empty()) {
    return Fail("train", absl::InvalidArgumentError("give at least one SEQ_DIR"));
  }
  // The name is required: training publishes a new version that the server swaps in for every
  // client of that model, so retraining "default" by leaving the flag out would be a surprise.
  if (!flags.Has("model-name")) {
    return Fail("train", absl::InvalidArgumentError(
                             "--model-name NAME is required with --server: the new version of NAME is published "
                             "and served at once (give --model-name default to retrain the default model)"));
  }
  if (flags.Has("out")) {
    return Fail("train", absl::InvalidArgumentError(
                             "--out has no effect with --server: the model is published on the server; download "
                             "it from its repository"));
  }
  v1::TrainConfig config;
  config.set_model_name(flags.Get("model-name"));
  auto size = flags.GetSize("working-size", {0, 0});
  auto grid = flags.GetDouble("grid-px", 0);
  auto bin = flags.GetDouble("depth-bin-m", 0);
  auto minm = flags.GetInt("min-members", 0);
  auto threads = flags.GetInt("threads", 0);
  auto seed = flags.GetInt("seed", 0);
  auto margin = flags.GetDouble("patch-margin", 0);
  for (const absl::Status& s : {size.status(), grid.status(), bin.status(), minm.status(), threads.status(),
                                seed.status(), margin.status()}) {
    if (!s.ok()) return Fail("train", s);
  }
  if (flags.Has("patch-margin")) config.set_patch_margin_fraction(*margin);
  config.set_working_width_px(size->first);
  config.set_working_height_px(size->second);
  config.set_grid_px(*grid);
  config.set_depth_bin_m(*bin);
  config.set_min_members(*minm);
  config.set_threads(*threads);
  config.set_seed(static_cast<uint64_t>(*seed));
  config.set_no_mirror(flags.GetBool("no-mirror"));
  config.set_no_scale_augment(flags.GetBool("no-scale-augment"));
  for (const std::string& s : flags.GetAll("exclude-subject")) config.add_exclude_subjects(s);
  auto client = Connect(flags);
  if (!client.ok()) return Fail("train", client.status());
  Progress progress("train");
  auto summary = (*client)->Train(config, flags.positionals(), [&](const v1::TrainProgress& p) {
    progress.Update(p.done(), p.total(), p.stage());
    return true;
  });
  progress.Finish();
  if (!summary.ok()) return Fail("train", summary.status());
  std::printf(
      "trained %s version %lld on %s\n  frames %lld (head visible %lld) from %lld sequences [%s]\n"
      "  location buckets %lld\n  representatives %lld (of which no-head %lld)\n  time %.2f s\n",
      summary->model_name().c_str(), static_cast<long long>(summary->model_version()), flags.Get("server").c_str(),
      static_cast<long long>(summary->frames()), static_cast<long long>(summary->visible_frames()),
      static_cast<long long>(summary->sequences()), summary->subjects().c_str(),
      static_cast<long long>(summary->location_buckets()), static_cast<long long>(summary->representatives()),
      static_cast<long long>(summary->negative_representatives()), summary->train_seconds());
  return 0;
}

int RunRemoteModels(const FlagParser& flags) {
  const std::vector<std::string>& args = flags.positionals();
  const std::string action = args.empty() ? "list" : args[0];
  auto version = flags.GetInt("version", 0);
  if (!version.ok()) return Fail("models", version.status());
  auto client = Connect(flags);
  if (!client.ok()) return Fail("models", client.status());
  if (action == "list") {
    auto list = (*client)->ListModels();
    if (!list.ok()) return Fail("models", list.status());
    if (list->models().empty()) std::printf("no models\n");
    for (const v1::ModelStatus& m : list->models()) PrintStatus(m);
    return 0;
  }
  if (args.size() != 2) return Fail("models", absl::InvalidArgumentError(absl::StrCat(action, " needs a model NAME")));
  const std::string& name = args[1];
  if (action == "get") {
    auto m = (*client)->GetModel(name, *version);
    if (!m.ok()) return Fail("models", m.status());
    std::printf(
        "%s version %lld: %s\n  working %dx%d, %lld representatives (%lld no-head), orientation %s, %lld bytes\n"
        "  trained on %lld frames of %lld sequences [%s] in %.2f s\n%s\n",
        m->name().c_str(), static_cast<long long>(m->version()), StateName(m->state()), m->working_width_px(),
        m->working_height_px(), static_cast<long long>(m->representatives()),
        static_cast<long long>(m->negative_representatives()), m->has_orientation() ? "yes" : "no",
        static_cast<long long>(m->memory_bytes()), static_cast<long long>(m->training().frames()),
        static_cast<long long>(m->training().sequences()), m->training().subjects().c_str(),
        m->training().train_seconds(), m->description().c_str());
    return 0;
  }
  if (action == "load" || action == "unload") {
    auto s = action == "load" ? (*client)->LoadModel(name) : (*client)->UnloadModel(name, *version);
    if (!s.ok()) return Fail("models", s.status());
    PrintStatus(*s);
    return 0;
  }
  return Fail("models", absl::InvalidArgumentError(absl::StrCat("unknown action \"", action, "\"")));
}

}  // namespace headtrack::tools
#endif  // HEADTRACK_HAVE_CLIENT
