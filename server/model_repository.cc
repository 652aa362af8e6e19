#include "server/model_repository.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/file_util.h"
#include "core/status_macros.h"
#include "server/metrics.h"

namespace headtrack::server {
namespace {

bool IsVersionName(const std::string& s) {
  if (s.empty() || s.size() > 18 || s[0] == '0') return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return absl::ascii_isdigit(static_cast<unsigned char>(c)); });
}

// Size and modification time: a changed stamp means the file was replaced.
std::string FileStamp(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return "";
  return absl::StrCat(st.st_size, ":", st.st_mtim.tv_sec, ".", st.st_mtim.tv_nsec, ":", st.st_ino);
}

absl::Status FsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return absl::InternalError(absl::StrCat(dir, ": cannot open: ", std::strerror(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return absl::InternalError(absl::StrCat(dir, ": fsync failed: ", std::strerror(err)));
  return absl::OkStatus();
}

absl::Status SaveAndSync(const Model& model, const std::string& dir) {
  HT_RETURN_IF_ERROR(model.Save(JoinPath(dir, kModelFileName)));
  return FsyncDir(dir);
}

// A publisher's temporary directory (".tmp-<version>-<random>") older than this belongs to a process
// that died mid-publish; a live publish takes milliseconds. Other replicas may share the
// repository, so a younger one is left alone.
constexpr auto kStaleTemporaryAge = std::chrono::hours(1);

void RemoveStaleTemporaries(const std::string& model_dir, const std::vector<std::string>& entries) {
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const std::string& e : entries) {
    if (!absl::StartsWith(e, ".tmp-")) continue;
    std::error_code ec;
    const std::string path = JoinPath(model_dir, e);
    const auto modified = std::filesystem::last_write_time(path, ec);
    if (ec || now - modified < kStaleTemporaryAge) continue;
    std::filesystem::remove_all(path, ec);
  }
}

}  // namespace

const char* ModelStateName(ModelState state) {
  switch (state) {
    case ModelState::kLoading:
      return "LOADING";
    case ModelState::kAvailable:
      return "AVAILABLE";
    case ModelState::kFailed:
      return "FAILED";
    case ModelState::kUnloading:
      return "UNLOADING";
  }
  return "UNKNOWN";
}

absl::StatusOr<std::unique_ptr<ModelRepository>> ModelRepository::Create(RepositoryOptions options, Metrics* metrics) {
  if (options.max_versions < 0) return absl::InvalidArgumentError("max_versions must be >= 0");
  if (!options.root.empty()) HT_RETURN_IF_ERROR(MakeDirs(options.root));
  return std::unique_ptr<ModelRepository>(new ModelRepository(std::move(options), metrics));
}

bool ModelRepository::IsValidModelName(const std::string& name) {
  if (name.empty() || name.size() > 128 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

absl::StatusOr<ServedModel> ModelRepository::Resolve(const std::string& name, int64_t version) const {
  if (!IsValidModelName(name)) return absl::InvalidArgumentError(absl::StrCat("bad model name \"", name, "\""));
  if (version < 0) return absl::InvalidArgumentError(absl::StrCat("bad version ", version, " (0 means the latest)"));
  absl::ReaderMutexLock lock(&mu_);
  auto it = models_.find(name);
  if (it == models_.end()) return absl::NotFoundError(absl::StrCat("unknown model \"", name, "\""));
  const auto& versions = it->second.versions;
  if (version == 0) {
    for (auto v = versions.rbegin(); v != versions.rend(); ++v) {
      if (v->second.state == ModelState::kAvailable) return ServedModel{name, v->first, v->second.model};
    }
    return absl::NotFoundError(absl::StrCat("model \"", name, "\" has no available version"));
  }
  auto v = versions.find(version);
  if (v == versions.end() || v->second.state != ModelState::kAvailable) {
    return absl::NotFoundError(absl::StrCat("model \"", name, "\" version ", version, " is not available"));
  }
  return ServedModel{name, version, v->second.model};
}

ModelStatus ModelRepository::StatusOf(const std::string& name, const Entry& entry) {
  ModelStatus status;
  status.name = name;
  for (const auto& [version, v] : entry.versions) {
    if (v.state == ModelState::kUnloading && v.retiring.expired()) continue;
    status.versions.push_back(VersionStatus{version, v.state, v.error});
    if (v.state == ModelState::kAvailable) status.latest_available = version;
  }
  return status;
}

std::vector<ModelStatus> ModelRepository::List() const {
  absl::ReaderMutexLock lock(&mu_);
  std::vector<ModelStatus> out;
  for (const auto& [name, entry] : models_) {
    ModelStatus s = StatusOf(name, entry);
    if (!s.versions.empty() || !entry.unloaded_by_request) out.push_back(std::move(s));
  }
  return out;
}

absl::StatusOr<ModelStatus> ModelRepository::GetStatus(const std::string& name) const {
  if (!IsValidModelName(name)) return absl::InvalidArgumentError(absl::StrCat("bad model name \"", name, "\""));
  absl::ReaderMutexLock lock(&mu_);
  auto it = models_.find(name);
  if (it == models_.end()) return absl::NotFoundError(absl::StrCat("unknown model \"", name, "\""));
  return StatusOf(name, it->second);
}

bool ModelRepository::AnyAvailable() const { return !AvailableVersions().empty(); }

std::vector<std::pair<std::string, int64_t>> ModelRepository::AvailableVersions() const {
  absl::ReaderMutexLock lock(&mu_);
  std::vector<std::pair<std::string, int64_t>> out;
  for (const auto& [name, entry] : models_) {
    for (const auto& [version, v] : entry.versions) {
      if (v.state == ModelState::kAvailable) out.emplace_back(name, version);
    }
  }
  return out;
}

void ModelRepository::SetOnChange(std::function<void()> on_change) {
  absl::MutexLock lock(&mu_);
  on_change_ = std::move(on_change);
}

void ModelRepository::NotifyChange() {
  std::function<void()> fn;
  {
    absl::MutexLock lock(&mu_);
    fn = on_change_;
  }
  if (fn) fn();
}

bool ModelRepository::RetireBeyondMaxVersions(std::map<int64_t, Version>* versions, int max_versions) {
  if (max_versions <= 0) return false;
  std::vector<int64_t> drop;
  int kept = 0;
  for (auto it = versions->rbegin(); it != versions->rend(); ++it) {
    if (it->second.state != ModelState::kAvailable) continue;
    if (kept < max_versions) {
      ++kept;
    } else {
      drop.push_back(it->first);
    }
  }
  for (int64_t version : drop) Retire(versions, version);
  return !drop.empty();
}

void ModelRepository::Retire(std::map<int64_t, Version>* versions, int64_t version) {
  auto it = versions->find(version);
  if (it == versions->end()) return;
  Version& v = it->second;
  // Our own reference is one; more means a stream or frame still holds the model.
  if (v.model != nullptr && v.model.use_count() > 1) {
    v.retiring = v.model;
    v.model.reset();
    v.state = ModelState::kUnloading;
  } else {
    versions->erase(it);
  }
}

absl::Status ModelRepository::Poll() {
  if (options_.root.empty()) return absl::OkStatus();
  absl::MutexLock io(&io_mu_);
  HT_ASSIGN_OR_RETURN(const std::vector<std::string> entries, ListDirectory(options_.root));
  std::set<std::string> names;
  for (const std::string& e : entries) {
    if (IsValidModelName(e) && IsDirectory(JoinPath(options_.root, e))) names.insert(e);
  }
  {
    absl::ReaderMutexLock lock(&mu_);
    for (const auto& [name, entry] : models_) names.insert(name);
  }
  for (const std::string& name : names) {
    {
      absl::ReaderMutexLock lock(&mu_);
      auto it = models_.find(name);
      if (it != models_.end() && it->second.unloaded_by_request) continue;
    }
    PollModel(name).IgnoreError();  // a model directory that cannot be listed keeps what it has
  }
  // Forget versions that finished unloading.
  {
    absl::MutexLock lock(&mu_);
    for (auto& [name, entry] : models_) {
      for (auto it = entry.versions.begin(); it != entry.versions.end();) {
        if (it->second.state == ModelState::kUnloading && it->second.retiring.expired()) {
          it = entry.versions.erase(it);
        } else {
          ++it;
        }
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ModelRepository::PollModel(const std::string& name) {
  const std::string model_dir = JoinPath(options_.root, name);
  std::vector<int64_t> on_disk;
  if (IsDirectory(model_dir)) {
    HT_ASSIGN_OR_RETURN(const std::vector<std::string> entries, ListDirectory(model_dir));
    RemoveStaleTemporaries(model_dir, entries);
    for (const std::string& e : entries) {
      int64_t v = 0;
      if (IsVersionName(e) && absl::SimpleAtoi(e, &v) && IsDirectory(JoinPath(model_dir, e))) on_disk.push_back(v);
    }
  }
  std::sort(on_disk.begin(), on_disk.end());
  std::vector<int64_t> wanted = on_disk;
  if (options_.max_versions > 0 && static_cast<int>(wanted.size()) > options_.max_versions) {
    wanted.erase(wanted.begin(), wanted.end() - options_.max_versions);
  }
  bool changed = false;
  // Load the new versions first, then retire: a newest version that fails to load (corrupt, or
  // still being copied in) must not have pushed an older one out of max_versions.
  for (int64_t version : wanted) {
    const std::string path = JoinPath(JoinPath(model_dir, absl::StrCat(version)), kModelFileName);
    const std::string stamp = FileStamp(path);
    {
      absl::MutexLock lock(&mu_);
      Entry& entry = models_[name];
      if (entry.unloaded_versions.count(version) > 0) continue;
      auto it = entry.versions.find(version);
      if (it != entry.versions.end() && it->second.file_stamp == stamp &&
          (it->second.state == ModelState::kAvailable || it->second.state == ModelState::kFailed)) {
        continue;
      }
      Version& v = entry.versions[version];
      if (v.state != ModelState::kAvailable) v.state = ModelState::kLoading;
      v.from_disk = true;
      entry.next_version = std::max(entry.next_version, version + 1);
    }
    absl::StatusOr<std::shared_ptr<const Model>> loaded = Model::Load(path);
    if (metrics_ != nullptr) metrics_->CountModelLoad(loaded.ok());
    absl::MutexLock lock(&mu_);
    Version& v = models_[name].versions[version];
    v.file_stamp = stamp;
    if (loaded.ok()) {
      v.state = ModelState::kAvailable;
      v.model = *std::move(loaded);
      v.error.clear();
    } else {
      v.state = ModelState::kFailed;
      v.model.reset();
      v.error = std::string(loaded.status().message());
    }
    changed = true;
  }
  // Retire the disk versions that are gone, failed ones that fell out of the newest max_versions,
  // and available ones beyond the newest max_versions that are available.
  {
    absl::MutexLock lock(&mu_);
    auto it = models_.find(name);
    if (it != models_.end()) {
      std::vector<int64_t> drop;
      for (const auto& [version, v] : it->second.versions) {
        if (!v.from_disk || v.state == ModelState::kUnloading) continue;
        if (!std::binary_search(on_disk.begin(), on_disk.end(), version) ||
            (v.state != ModelState::kAvailable && !std::binary_search(wanted.begin(), wanted.end(), version))) {
          drop.push_back(version);
        }
      }
      for (int64_t version : drop) Retire(&it->second.versions, version);
      if (!drop.empty()) changed = true;
      if (RetireBeyondMaxVersions(&it->second.versions, options_.max_versions)) changed = true;
    }
  }
  if (changed) NotifyChange();
  return absl::OkStatus();
}

absl::Status ModelRepository::LoadModel(const std::string& name) {
  if (!IsValidModelName(name)) return absl::InvalidArgumentError(absl::StrCat("bad model name \"", name, "\""));
  if (options_.root.empty()) {
    absl::ReaderMutexLock lock(&mu_);
    if (models_.count(name) > 0 && !models_.at(name).unloaded_by_request) return absl::OkStatus();
    return absl::FailedPreconditionError("the server has no model repository to load from");
  }
  absl::MutexLock io(&io_mu_);
  if (!IsDirectory(JoinPath(options_.root, name))) {
    return absl::NotFoundError(absl::StrCat("the repository has no model \"", name, "\""));
  }
  {
    absl::MutexLock lock(&mu_);
    Entry& entry = models_[name];
    entry.unloaded_by_request = false;
    entry.unloaded_versions.clear();
  }
  return PollModel(name);
}

absl::Status ModelRepository::UnloadModel(const std::string& name, int64_t version) {
  if (!IsValidModelName(name)) return absl::InvalidArgumentError(absl::StrCat("bad model name \"", name, "\""));
  if (version < 0) return absl::InvalidArgumentError(absl::StrCat("bad version ", version, " (0 means every version)"));
  {
    absl::MutexLock io(&io_mu_);
    absl::MutexLock lock(&mu_);
    auto it = models_.find(name);
    if (it == models_.end()) return absl::NotFoundError(absl::StrCat("unknown model \"", name, "\""));
    Entry& entry = it->second;
    std::vector<int64_t> drop;
    for (const auto& [v, state] : entry.versions) {
      if ((version == 0 || v == version) && state.state != ModelState::kUnloading) drop.push_back(v);
    }
    if (drop.empty()) {
      return absl::NotFoundError(absl::StrCat("model \"", name, "\" has no loaded version ", version));
    }
    for (int64_t v : drop) {
      Retire(&entry.versions, v);
      entry.unloaded_versions.insert(v);
    }
    if (version == 0) entry.unloaded_by_request = true;
  }
  NotifyChange();
  return absl::OkStatus();
}

absl::StatusOr<int64_t> ModelRepository::Publish(const std::string& name, std::shared_ptr<const Model> model) {
  if (!IsValidModelName(name)) return absl::InvalidArgumentError(absl::StrCat("bad model name \"", name, "\""));
  if (model == nullptr) return absl::InvalidArgumentError("no model to publish");
  absl::MutexLock io(&io_mu_);
  int64_t version = 1;
  {
    absl::ReaderMutexLock lock(&mu_);
    auto it = models_.find(name);
    if (it != models_.end()) version = it->second.next_version;
  }
  std::string stamp;
  if (!options_.root.empty()) {
    const std::string model_dir = JoinPath(options_.root, name);
    HT_RETURN_IF_ERROR(MakeDirs(model_dir));
    HT_ASSIGN_OR_RETURN(const std::vector<std::string> entries, ListDirectory(model_dir));
    for (const std::string& e : entries) {
      int64_t v = 0;
      if (IsVersionName(e) && absl::SimpleAtoi(e, &v)) version = std::max(version, v + 1);
    }
    // mkdtemp() makes a directory no other publisher (another replica, whatever its pid) can share.
    std::string pattern = JoinPath(model_dir, absl::StrCat(".tmp-", version, "-XXXXXX"));
    if (::mkdtemp(pattern.data()) == nullptr) {
      return absl::InternalError(absl::StrCat("cannot create a directory in ", model_dir, ": ", std::strerror(errno)));
    }
    const std::string tmp = pattern;
    // A failed publish leaves no half-written directory behind (a crash leaves one that no scan
    // takes for a version, removed once stale: see RemoveStaleTemporaries).
    auto discard = [&tmp](absl::Status s) {
      std::error_code ignored;
      std::filesystem::remove_all(tmp, ignored);
      return s;
    };
    if (absl::Status s = SaveAndSync(*model, tmp); !s.ok()) return discard(s);
    // rename() refuses to replace a non-empty directory, so a version published concurrently by
    // another process is never overwritten: move on to the next number.
    std::string final_dir;
    for (int attempt = 0;; ++attempt, ++version) {
      final_dir = JoinPath(model_dir, absl::StrCat(version));
      if (::rename(tmp.c_str(), final_dir.c_str()) == 0) break;
      if ((errno != ENOTEMPTY && errno != EEXIST) || attempt >= 100) {
        return discard(absl::InternalError(
            absl::StrCat("cannot rename ", tmp, " to ", final_dir, ": ", std::strerror(errno))));
      }
    }
    // The version is in place and the next scan serves it, so a failed directory sync (durability
    // across a power cut only) does not fail the publish.
    FsyncDir(model_dir).IgnoreError();
    stamp = FileStamp(JoinPath(final_dir, kModelFileName));
  }
  {
    absl::MutexLock lock(&mu_);
    Entry& entry = models_[name];
    entry.unloaded_by_request = false;
    entry.next_version = std::max(entry.next_version, version + 1);
    Version& v = entry.versions[version];
    v.state = ModelState::kAvailable;
    v.model = std::move(model);
    v.from_disk = !options_.root.empty();
    v.file_stamp = stamp;
    if (options_.root.empty()) RetireBeyondMaxVersions(&entry.versions, options_.max_versions);
  }
  if (!options_.root.empty()) HT_RETURN_IF_ERROR(PollModel(name));  // applies max_versions
  NotifyChange();
  return version;
}

}  // namespace headtrack::server
