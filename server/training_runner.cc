#include "server/training_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "core/status_macros.h"
#include "core/trainer.h"

namespace headtrack::server {
namespace {

// A relative path that stays inside its root: no "..", no absolute path, no empty components.
bool IsContainedRelativePath(const std::string& path) {
  if (path.empty() || path[0] == '/') return false;
  for (absl::string_view part : absl::StrSplit(path, '/', absl::SkipEmpty())) {
    if (part == ".." || part == ".") return false;
  }
  return true;
}

// Whether `path` is `root` or below it; both already canonical.
bool IsWithin(const std::filesystem::path& root, const std::filesystem::path& path) {
  auto r = root.begin();
  for (auto p = path.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

// `dir` is `root`/`rel` with `rel` already free of ".." and absolute parts. Symbolic links may
// still lead out of the root: the directory itself, or anything inside it, resolved through every
// link, must stay below the resolved root.
absl::Status CheckResolvesInsideRoot(const std::string& root, const std::string& dir, const std::string& rel) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) {
    return absl::FailedPreconditionError(absl::StrCat("the data root ", root, " cannot be resolved: ", ec.message()));
  }
  const absl::Status escapes = absl::PermissionDeniedError(
      absl::StrCat("sequence \"", rel, "\" leads outside the data root through a symbolic link"));
  const fs::path real_dir = fs::canonical(dir, ec);
  if (ec || !IsWithin(real_root, real_dir)) return escapes;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_symlink(ec)) continue;
    const fs::path target = fs::canonical(it->path(), ec);
    // A dangling link is left to the sequence reader, which reports the missing file.
    if (ec) {
      ec.clear();
      continue;
    }
    if (!IsWithin(real_root, target)) return escapes;
  }
  if (ec) return absl::InternalError(absl::StrCat("cannot list sequence \"", rel, "\": ", ec.message()));
  return absl::OkStatus();
}

// A scratch directory removed when the job ends.
class ScratchDir {
 public:
  static absl::StatusOr<ScratchDir> Create() {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string templ = (base / "headtrackd-train-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      return absl::InternalError(absl::StrCat("cannot create a scratch directory under ", base.string()));
    }
    return ScratchDir(templ);
  }
  ScratchDir(ScratchDir&& o) noexcept : path_(std::move(o.path_)) { o.path_.clear(); }
  ScratchDir(const ScratchDir&) = delete;
  ~ScratchDir() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  explicit ScratchDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// Scratch directories of uploads older than this belong to a server that was killed mid-training
// (its ScratchDir destructor never ran); a live training keeps its own far shorter than this.
constexpr auto kStaleScratchAge = std::chrono::hours(6);

void RemoveStaleScratchDirs() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path base = fs::temp_directory_path(ec);
  if (ec) return;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
    if (!absl::StartsWith(it->path().filename().string(), "headtrackd-train-")) continue;
    std::error_code e;
    const auto modified = fs::last_write_time(it->path(), e);
    if (!e && now - modified > kStaleScratchAge) fs::remove_all(it->path(), e);
  }
}

int OrDefault(int v, int fallback) { return v > 0 ? v : fallback; }
double OrDefault(double v, double fallback) { return v > 0 ? v : fallback; }

// The trainer options `config` asks for on a server with `server_threads` training threads, after
// every check that needs no sequence.
absl::StatusOr<TrainerOptions> CheckedTrainerOptions(const v1::TrainConfig& config, int server_threads) {
  if (!ModelRepository::IsValidModelName(config.model_name())) {
    return absl::InvalidArgumentError(absl::StrCat("bad model_name \"", config.model_name(), "\""));
  }
  TrainerOptions opt;
  opt.working_width = OrDefault(config.working_width_px(), opt.working_width);
  opt.working_height = OrDefault(config.working_height_px(), opt.working_height);
  opt.clustering.grid_px = OrDefault(config.grid_px(), opt.clustering.grid_px);
  opt.clustering.depth_bin_m = OrDefault(config.depth_bin_m(), opt.clustering.depth_bin_m);
  opt.clustering.min_members = OrDefault(config.min_members(), opt.clustering.min_members);
  opt.clustering.seed = config.seed() > 0 ? config.seed() : 1;
  opt.mirror = !config.no_mirror();
  if (config.no_scale_augment()) opt.scale_augment.clear();
  if (config.has_patch_margin_fraction()) opt.patch_margin_fraction = config.patch_margin_fraction();
  // A request may use the threads the server was given, not more: the client does not own the
  // server's cores.
  if (config.threads() < 0 || config.threads() > server_threads) {
    return absl::InvalidArgumentError(absl::StrCat("threads must be in 0..", server_threads,
                                                   " (this server's --training-threads; 0: all of them), got ",
                                                   config.threads()));
  }
  opt.threads = OrDefault(config.threads(), server_threads);
  opt.clustering.threads = opt.threads;
  HT_RETURN_IF_ERROR(opt.Validate());
  return opt;
}

}  // namespace

bool IsSequenceFilePath(const std::string& path) {
  if (path == "sequence.json" || path == "labels.csv") return true;
  if (!absl::StartsWith(path, "depth/") || !absl::EndsWith(path, ".png")) return false;
  const std::string digits = path.substr(6, path.size() - 10);
  return !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                        [](char c) { return absl::ascii_isdigit(static_cast<unsigned char>(c)); });
}

TrainingRunner::TrainingRunner(TrainingRunnerOptions options, ModelRepository* repository, Metrics* metrics)
    : options_(std::move(options)), repository_(repository), metrics_(metrics) {
  RemoveStaleScratchDirs();
  thread_ = std::thread([this] { Loop(); });
}

TrainingRunner::~TrainingRunner() { Stop(); }

absl::Status TrainingRunner::CheckQueueLocked() const {
  if (stopping_) return absl::UnavailableError("the server is shutting down");
  if (queue_.size() >= options_.max_queued) {
    return absl::ResourceExhaustedError(absl::StrCat(queue_.size(), " training runs are already waiting"));
  }
  return absl::OkStatus();
}

absl::Status TrainingRunner::Submit(std::shared_ptr<TrainJob> job) {
  absl::MutexLock lock(&mu_);
  HT_RETURN_IF_ERROR(CheckQueueLocked());
  queue_.push_back(std::move(job));
  return absl::OkStatus();
}

absl::Status TrainingRunner::CheckQueue() {
  absl::MutexLock lock(&mu_);
  return CheckQueueLocked();
}

absl::Status TrainingRunner::CheckConfig(const v1::TrainConfig& config) const {
  return CheckedTrainerOptions(config, options_.default_threads).status();
}

void TrainingRunner::CancelAll() {
  absl::MutexLock lock(&mu_);
  for (auto& job : queue_) job->cancel = true;
  if (running_ != nullptr) running_->cancel = true;
}

void TrainingRunner::Stop() {
  {
    absl::MutexLock lock(&mu_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  CancelAll();
  if (thread_.joinable()) thread_.join();
}

void TrainingRunner::Loop() {
  for (;;) {
    std::shared_ptr<TrainJob> job;
    {
      absl::MutexLock lock(&mu_);
      mu_.Await(absl::Condition(
          +[](TrainingRunner* r) ABSL_NO_THREAD_SAFETY_ANALYSIS { return r->stopping_ || !r->queue_.empty(); }, this));
      if (queue_.empty()) return;  // stopping, nothing left
      job = queue_.front();
      queue_.pop_front();
      running_ = job;
    }
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<v1::TrainSummary> result = job->cancel ? absl::CancelledError("training was cancelled") : Run(*job);
    if (!result.ok() && job->cancel) result = absl::CancelledError("training was cancelled");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (metrics_ != nullptr) {
      metrics_->ObserveTrainingRun(result.ok()                          ? "ok"
                                   : absl::IsCancelled(result.status()) ? "cancelled"
                                                                        : "failed",
                                   seconds);
    }
    {
      absl::MutexLock lock(&mu_);
      running_.reset();
    }
    if (job->on_done) job->on_done(result);
  }
}

absl::StatusOr<v1::TrainSummary> TrainingRunner::Run(TrainJob& job) {
  const v1::TrainConfig& config = job.config;
  HT_ASSIGN_OR_RETURN(const TrainerOptions opt, CheckedTrainerOptions(config, options_.default_threads));
  auto report = [&job](const std::string& stage, int64_t done, int64_t total) {
    if (!job.on_progress) return;
    v1::TrainProgress p;
    p.set_stage(stage);
    p.set_done(done);
    p.set_total(total);
    job.on_progress(p);
  };

  // Gather every sequence: directories under the data root, then streamed ones.
  std::vector<std::string> dirs;
  if (config.data_root_sequences_size() > 0 && options_.data_root.empty()) {
    return absl::FailedPreconditionError("the server was started without --data-root");
  }
  for (const std::string& rel : config.data_root_sequences()) {
    if (!IsContainedRelativePath(rel)) {
      return absl::InvalidArgumentError(
          absl::StrCat("sequence \"", rel, "\" must be a relative path inside the data root"));
    }
    const std::string dir = JoinPath(options_.data_root, rel);
    if (!IsDirectory(dir)) return absl::NotFoundError(absl::StrCat("the data root has no sequence \"", rel, "\""));
    HT_RETURN_IF_ERROR(CheckResolvesInsideRoot(options_.data_root, dir, rel));
    dirs.push_back(dir);
  }
  std::optional<ScratchDir> scratch;
  if (!job.files.empty()) {
    HT_ASSIGN_OR_RETURN(ScratchDir created, ScratchDir::Create());
    scratch.emplace(std::move(created));
    for (const auto& [name, files] : job.files) {
      const std::string dir = JoinPath(scratch->path(), name);
      HT_RETURN_IF_ERROR(MakeDirs(JoinPath(dir, "depth")));
      for (const auto& [path, bytes] : files) {
        HT_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir, path), bytes));
      }
      dirs.push_back(dir);
    }
    job.files.clear();  // the bytes now live on disk
  }
  if (dirs.empty()) return absl::InvalidArgumentError("the training request names no sequence");

  std::vector<LabelledSequence> sequences;
  sequences.reserve(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    if (job.cancel) return absl::CancelledError("training was cancelled");
    report("load", static_cast<int64_t>(i), static_cast<int64_t>(dirs.size()));
    absl::StatusOr<LabelledSequence> seq = LoadSequence(dirs[i]);
    if (!seq.ok()) {
      // Name files as the client knows them (sequence/labels.csv), not by the server's directories.
      std::vector<std::pair<std::string, std::string>> prefixes;
      if (!options_.data_root.empty()) prefixes.emplace_back(options_.data_root + "/", "");
      if (scratch) prefixes.emplace_back(scratch->path() + "/", "");
      return absl::Status(seq.status().code(), absl::StrReplaceAll(seq.status().message(), prefixes));
    }
    sequences.push_back(*std::move(seq));
  }
  report("load", static_cast<int64_t>(dirs.size()), static_cast<int64_t>(dirs.size()));
  std::vector<const LabelledSequence*> use;
  for (const LabelledSequence& s : sequences) {
    const auto& ex = config.exclude_subjects();
    if (std::find(ex.begin(), ex.end(), s.info.subject) == ex.end()) use.push_back(&s);
  }
  if (use.empty()) return absl::InvalidArgumentError("every sequence was excluded");

  // Progress comes from worker threads; forward a stage change at once, the rest at most every 100 ms.
  absl::Mutex progress_mu;
  std::string last_stage;
  auto last_sent = std::chrono::steady_clock::time_point{};
  auto progress = [&](int64_t done, int64_t total, const std::string& stage) {
    absl::MutexLock lock(&progress_mu);
    const auto now = std::chrono::steady_clock::now();
    if (stage == last_stage && done != total && now - last_sent < std::chrono::milliseconds(100)) return;
    last_stage = stage;
    last_sent = now;
    report(stage, done, total);
  };
  HT_ASSIGN_OR_RETURN(std::shared_ptr<const Model> model, TrainModel(use, opt, progress, &job.cancel));
  if (job.cancel) return absl::CancelledError("training was cancelled");

  report("publish", 0, 1);
  HT_ASSIGN_OR_RETURN(const int64_t version, repository_->Publish(config.model_name(), model));
  report("publish", 1, 1);

  const TrainingSummary& t = model->summary();
  v1::TrainSummary summary;
  summary.set_model_name(config.model_name());
  summary.set_model_version(version);
  summary.set_sequences(t.sequences);
  summary.set_frames(t.frames);
  summary.set_visible_frames(t.visible_frames);
  summary.set_location_buckets(t.location_buckets);
  summary.set_representatives(t.representatives);
  summary.set_negative_representatives(t.negative_representatives);
  summary.set_train_seconds(t.train_seconds);
  summary.set_subjects(t.subjects);
  return summary;
}

}  // namespace headtrack::server
