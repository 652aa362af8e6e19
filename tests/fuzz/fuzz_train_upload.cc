// Fuzz target: the request-to-core conversion of training. The input is a Train call's request
// stream: TrainRequest messages, each preceded by its length as a varint (the framing of
// google/protobuf/util/delimited_message_util.h). The target applies the rules the Train reactor
// applies while reading (one TrainConfig first, sequence names passing
// ModelRepository::IsValidModelName, file paths passing IsSequenceFilePath), lays each streamed
// sequence out as a directory the way TrainingRunner does, and loads it with core's LoadSequence,
// which parses sequence.json and labels.csv, decodes every PNG frame and cross-checks them.
// Properties: a sequence is rejected with InvalidArgument or NotFound, or it loads with frames of the
// size sequence.json gives and either no labels or one label per frame.
// Files go to a scratch directory under the system temporary directory, removed at exit.
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <system_error>

#include "core/dataset.h"
#include "google/protobuf/stubs/logging.h"
#include "proto/headtrack.pb.h"
#include "server/model_repository.h"
#include "server/training_runner.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

namespace fs = std::filesystem;

// Created on first use, removed when the process exits normally.
class Scratch {
 public:
  Scratch() {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = ".";
    std::string templ = (base / "headtrack-fuzz-train-XXXXXX").string();
    HT_FUZZ_CHECK(::mkdtemp(templ.data()) != nullptr, "cannot create a scratch directory under " + base.string());
    path_ = templ;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const fs::path& ScratchPath() {
  static Scratch scratch;
  return scratch.path();
}

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  HT_FUZZ_CHECK(out.good(), "cannot write " + path.string());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Protobuf logs every string field that is not UTF-8; that is expected here and only slows the run.
  static const bool quiet = (google::protobuf::SetLogHandler(nullptr), true);
  (void)quiet;
  using headtrack::server::IsSequenceFilePath;
  using headtrack::server::ModelRepository;
  google::protobuf::io::ArrayInputStream stream(data, static_cast<int>(size));
  bool have_config = false;
  std::map<std::string, std::map<std::string, std::string>> files;
  for (;;) {
    headtrack::v1::TrainRequest request;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&request, &stream, &clean_eof)) {
      if (!clean_eof) return 0;  // not a request stream
      break;
    }
    switch (request.kind_case()) {
      case headtrack::v1::TrainRequest::kConfig:
        if (have_config) return 0;
        have_config = true;
        break;
      case headtrack::v1::TrainRequest::kFile: {
        if (!have_config) return 0;
        const headtrack::v1::SequenceFile& f = request.file();
        if (!ModelRepository::IsValidModelName(f.sequence_name()) || !IsSequenceFilePath(f.path())) return 0;
        files[f.sequence_name()][f.path()] = f.contents();
        break;
      }
      default:
        return 0;
    }
  }
  if (!have_config) return 0;

  const fs::path& scratch = ScratchPath();
  for (const auto& [name, sequence_files] : files) {
    const fs::path dir = scratch / name;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir / "depth", ec);
    HT_FUZZ_CHECK(!ec, "cannot create " + (dir / "depth").string());
    for (const auto& [path, bytes] : sequence_files) WriteFile(dir / path, bytes);

    const absl::StatusOr<headtrack::LabelledSequence> seq = headtrack::LoadSequence(dir.string());
    fs::remove_all(dir, ec);
    if (!seq.ok()) {
      HT_FUZZ_CHECK(absl::IsInvalidArgument(seq.status()) || absl::IsNotFound(seq.status()), seq.status().ToString());
      continue;
    }
    HT_FUZZ_CHECK(!seq->frames.empty(), "a loaded sequence has no frames");
    for (const headtrack::DepthImage& frame : seq->frames) {
      HT_FUZZ_CHECK(frame.cols() == seq->info.width && frame.rows() == seq->info.height,
                    "a frame does not have the size sequence.json gives");
    }
    HT_FUZZ_CHECK(seq->labels.empty() || seq->labels.size() == seq->frames.size(), "labels do not match the frames");
  }
  return 0;
}
