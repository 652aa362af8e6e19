#include "core/dataset.h"

#include "absl/strings/str_cat.h"
#include "core/file_util.h"
#include "core/status_macros.h"

namespace headtrack {

absl::StatusOr<LabelledSequence> LoadSequence(const std::string& dir) {
  HT_ASSIGN_OR_RETURN(const SequenceReader reader, SequenceReader::Open(dir));
  LabelledSequence seq;
  seq.name = PathBasename(dir);
  seq.info = reader.info();
  seq.labels = reader.labels();
  seq.frames.reserve(static_cast<size_t>(reader.num_frames()));
  for (int i = 0; i < reader.num_frames(); ++i) {
    HT_ASSIGN_OR_RETURN(DepthImage frame, reader.ReadFrame(i));
    seq.frames.push_back(std::move(frame));
  }
  return seq;
}

absl::Status SaveSequence(const LabelledSequence& seq, const std::string& dir) {
  if (!seq.labels.empty() && seq.labels.size() != seq.frames.size()) {
    return absl::InvalidArgumentError(absl::StrCat(dir, ": sequence '", seq.name, "' has ", seq.frames.size(),
                                                   " frames but ", seq.labels.size(), " labels"));
  }
  HT_ASSIGN_OR_RETURN(std::unique_ptr<SequenceWriter> writer, SequenceWriter::Create(dir, seq.info));
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    HT_RETURN_IF_ERROR(writer->WriteFrame(seq.frames[i]));
    if (!seq.labels.empty()) HT_RETURN_IF_ERROR(writer->SetLabel(seq.labels[i]));
  }
  return writer->Finish();
}

}  // namespace headtrack
