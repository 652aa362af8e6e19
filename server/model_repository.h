// The model repository: every served model version, as immutable std::shared_ptr<const Model>,
// loaded from `<root>/<model_name>/<version>/model.htm` (version: a positive integer directory name)
// and, for published or built-in models, added in memory.
// Thread safety: all methods are thread-safe. Resolve() and List() only take a short reader lock, so
// they never wait for a load; Poll(), LoadModel() and Publish() do file I/O and must run off the
// serving threads.
// Errors: NotFound for an unknown model or version, InvalidArgument for a bad model name (checked
// before any lookup or file access) or a negative version,
// FailedPrecondition for a repository operation without a root, and the file errors of core.
#ifndef HEADTRACK_SERVER_MODEL_REPOSITORY_H_
#define HEADTRACK_SERVER_MODEL_REPOSITORY_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/model.h"

namespace headtrack::server {

class Metrics;

// The file inside a version directory.
inline constexpr char kModelFileName[] = "model.htm";

enum class ModelState { kLoading, kAvailable, kFailed, kUnloading };
const char* ModelStateName(ModelState state);

struct VersionStatus {
  int64_t version = 0;
  ModelState state = ModelState::kLoading;
  std::string error;  // kFailed only
};

struct ModelStatus {
  std::string name;
  std::vector<VersionStatus> versions;  // ascending
  int64_t latest_available = 0;         // 0 when none
};

// A handle for one request: hold it for one frame, not longer, so an unload is never delayed.
struct ServedModel {
  std::string name;
  int64_t version = 0;
  std::shared_ptr<const Model> model;
};

struct RepositoryOptions {
  // Directory of the repository; empty keeps models in memory only (Poll() does nothing).
  std::string root;
  // Only the highest this many available versions of a model are kept (loaded from disk or
  // published in memory); 0 keeps every version. A poll loads only the highest this many on disk,
  // and a version that fails to load does not count, so it never retires an older available one.
  int max_versions = 3;
};

class ModelRepository {
 public:
  // Creates the root directory when missing. `metrics` may be null; it must outlive the repository.
  static absl::StatusOr<std::unique_ptr<ModelRepository>> Create(RepositoryOptions options, Metrics* metrics);

  // True for [A-Za-z0-9_.-]+ not starting with '.'.
  static bool IsValidModelName(const std::string& name);

  // The pinned `version`, or the latest available one when `version` is 0. NotFound when the model
  // or that version is not available.
  absl::StatusOr<ServedModel> Resolve(const std::string& name, int64_t version = 0) const;

  std::vector<ModelStatus> List() const;  // sorted by name
  absl::StatusOr<ModelStatus> GetStatus(const std::string& name) const;
  bool AnyAvailable() const;
  // Every available (model, version).
  std::vector<std::pair<std::string, int64_t>> AvailableVersions() const;

  // Scans the root once: loads new versions (and failed ones whose file changed), then unloads
  // versions whose directory vanished or that fell out of max_versions. A failed load leaves the
  // other versions serving (an older one keeps its place in max_versions) and marks that version
  // kFailed. Only numbered directories are versions: a publisher's ".tmp-*" directory is never
  // loaded, and is removed once an hour old (its publisher died). Returns OK unless the root cannot
  // be listed.
  absl::Status Poll();
  // Loads `name` from the root now and lets Poll() manage it again after UnloadModel().
  // NotFound when the root has no such model directory.
  absl::Status LoadModel(const std::string& name);
  // Stops serving `version` of `name` (0: every version) until the next LoadModel(). NotFound when
  // nothing matching is loaded.
  absl::Status UnloadModel(const std::string& name, int64_t version);

  // Makes `model` the next version of `name` and returns that version, then applies max_versions.
  // Version numbers only increase, also past unloaded versions, so a number a client pinned never
  // names another model. With a root, the model is written to a hidden temporary directory, fsynced
  // and renamed into place, so a poll never sees a partial version; without one it lives in memory
  // only.
  absl::StatusOr<int64_t> Publish(const std::string& name, std::shared_ptr<const Model> model);

  // Called (without locks held) after the set of available versions changes.
  void SetOnChange(std::function<void()> on_change);

  const RepositoryOptions& options() const { return options_; }

 private:
  struct Version {
    ModelState state = ModelState::kLoading;
    std::shared_ptr<const Model> model;   // kAvailable
    std::weak_ptr<const Model> retiring;  // kUnloading: still used by frames in flight
    std::string error;                    // kFailed
    std::string file_stamp;               // size and mtime of the file last loaded
    bool from_disk = false;
  };
  struct Entry {
    std::map<int64_t, Version> versions;
    // Set by UnloadModel(), cleared by LoadModel() and Publish(): Poll() leaves these alone.
    bool unloaded_by_request = false;
    std::set<int64_t> unloaded_versions;
    // Above every version this entry ever held; never decreases, so no number is given twice.
    int64_t next_version = 1;
  };

  ModelRepository(RepositoryOptions options, Metrics* metrics) : options_(std::move(options)), metrics_(metrics) {}

  absl::Status PollModel(const std::string& name) ABSL_EXCLUSIVE_LOCKS_REQUIRED(io_mu_);
  // Moves a version out of service: kUnloading while frames still hold it, else erased.
  static void Retire(std::map<int64_t, Version>* versions, int64_t version);
  // Retires the available versions below the newest `max_versions` available ones (none when 0).
  // Returns whether any was retired.
  static bool RetireBeyondMaxVersions(std::map<int64_t, Version>* versions, int max_versions);
  static ModelStatus StatusOf(const std::string& name, const Entry& entry);
  void NotifyChange();

  const RepositoryOptions options_;
  Metrics* const metrics_;

  // Serializes the operations that touch the disk; never held by Resolve().
  absl::Mutex io_mu_;
  mutable absl::Mutex mu_;
  std::map<std::string, Entry> models_ ABSL_GUARDED_BY(mu_);
  std::function<void()> on_change_ ABSL_GUARDED_BY(mu_);
};

}  // namespace headtrack::server

#endif  // HEADTRACK_SERVER_MODEL_REPOSITORY_H_
