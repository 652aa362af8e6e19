// The headtrack client library: a connection to one or more headtrackd servers, with Track
// streams, stateless TrackFrame, Train from local sequence directories, and the model calls; over
// plaintext or TLS / mutual TLS, with an optional bearer token on every call (ClientOptions).
// Depends only on the generated proto, gRPC and Abseil.
// Thread safety: a Client is thread-safe; every call may come from any thread. A TrackStream has
// its own rules (track_stream.h) and may outlive the Client that opened it: it shares the
// Client's channels.
// Errors: absl statuses with the server's canonical codes (NOT_FOUND unknown model, INVALID_ARGUMENT
// bad input, RESOURCE_EXHAUSTED a size limit, UNAVAILABLE no server or a failed TLS handshake,
// DEADLINE_EXCEEDED a deadline, UNAUTHENTICATED a missing or wrong bearer token).
#ifndef HEADTRACK_CLIENT_CLIENT_H_
#define HEADTRACK_CLIENT_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/client_options.h"
#include "client/track_stream.h"
#include "proto/headtrack.grpc.pb.h"

namespace headtrack::client {

// Called as training advances (stage "upload" while the client streams files). Return false to
// cancel the training.
using TrainProgressFn = std::function<bool(const v1::TrainProgress&)>;

class Client {
 public:
  // `target`: "host:port", a gRPC name such as "dns:///headtrack.svc:50051" (balanced with
  // options.load_balancing_policy over the addresses it resolves to), or several targets joined by
  // commas, over which streams and calls are spread in turn. Does not wait for a connection.
  // InvalidArgument for an empty target, bad options, or a TLS or token file that cannot be read
  // (the error names it).
  static absl::StatusOr<std::unique_ptr<Client>> Create(const std::string& target, const ClientOptions& options = {});

  // Opens a Track stream with `config` as its first message (see TrackStream).
  absl::StatusOr<std::unique_ptr<TrackStream>> OpenTrackStream(const v1::StreamConfig& config);
  // The same, delivering every response to `on_response` on the stream's reader thread.
  absl::StatusOr<std::unique_ptr<TrackStream>> OpenTrackStream(const v1::StreamConfig& config,
                                                               TrackStream::ResponseCallback on_response);

  // Tracks one frame without stream state.
  absl::StatusOr<v1::TrackResponse> TrackFrame(const v1::TrackFrameRequest& request);

  // Trains on the server: `local_sequence_dirs` are headtrack-sequence directories on this machine,
  // streamed file by file (sequence.json, labels.csv, depth/*.png) for the server to parse;
  // config.data_root_sequences name directories under the server's --data-root. Returns the summary
  // of the published version; Cancelled when `on_progress` returned false.
  absl::StatusOr<v1::TrainSummary> Train(const v1::TrainConfig& config,
                                         const std::vector<std::string>& local_sequence_dirs,
                                         const TrainProgressFn& on_progress = nullptr);

  absl::StatusOr<v1::ListModelsResponse> ListModels();
  // `version` 0: the latest available.
  absl::StatusOr<v1::GetModelResponse> GetModel(const std::string& name, int64_t version = 0);
  absl::StatusOr<v1::ModelStatus> LoadModel(const std::string& name);
  // `version` 0: every version.
  absl::StatusOr<v1::ModelStatus> UnloadModel(const std::string& name, int64_t version = 0);

  // The channel the next call would use, for stubs this library does not wrap (e.g. Bench); it
  // carries the TLS credentials and the bearer token too.
  std::shared_ptr<grpc::Channel> NextChannel();
  const ClientOptions& options() const { return options_; }

 private:
  // The channels, taken in turn; shared with the streams, which pick one again on reconnecting.
  struct ChannelRing {
    explicit ChannelRing(std::vector<std::shared_ptr<grpc::Channel>> c) : channels(std::move(c)) {}
    std::shared_ptr<grpc::Channel> Next() {
      return channels[next.fetch_add(1, std::memory_order_relaxed) % channels.size()];
    }
    const std::vector<std::shared_ptr<grpc::Channel>> channels;
    std::atomic<size_t> next{0};
  };

  Client(std::vector<std::shared_ptr<grpc::Channel>> channels, ClientOptions options)
      : ring_(std::make_shared<ChannelRing>(std::move(channels))), options_(std::move(options)) {}
  void SetDeadline(grpc::ClientContext* context) const;

  const std::shared_ptr<ChannelRing> ring_;
  const ClientOptions options_;
};

}  // namespace headtrack::client

#endif  // HEADTRACK_CLIENT_CLIENT_H_
