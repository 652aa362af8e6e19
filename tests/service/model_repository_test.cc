// The model repository on its own: which versions a poll keeps serving when a new one fails to
// load, max_versions retention, and version numbers, with and without a root on disk.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/file_util.h"
#include "core/model.h"
#include "gtest/gtest.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

using server::ModelRepository;
using server::ModelState;
using server::RepositoryOptions;

// QuickModel() as a model of its own, loaded from a file: the repository then holds the only
// reference, so a retired version is really gone (QuickModel() itself is held for good).
std::shared_ptr<const Model> FreshModel(const ScratchDir& dir) {
  const std::string path = dir.Sub("fresh.htm");
  if (!PathExists(path) && !QuickModel()->Save(path).ok()) return nullptr;
  auto model = Model::Load(path);
  return model.ok() ? *std::move(model) : nullptr;
}

std::vector<std::pair<std::string, int64_t>> Served(const ModelRepository& repo) { return repo.AvailableVersions(); }

std::unique_ptr<ModelRepository> MakeRepository(const std::string& root, int max_versions) {
  RepositoryOptions options;
  options.root = root;
  options.max_versions = max_versions;
  auto repo = ModelRepository::Create(options, nullptr);
  return repo.ok() ? *std::move(repo) : nullptr;
}

TEST(ModelRepositoryTest, AFailedLoadOfANewVersionKeepsTheOlderOnesServing) {
  for (int max_versions : {1, 2}) {
    SCOPED_TRACE(absl::StrCat("max_versions ", max_versions));
    ScratchDir dir;
    auto repo = MakeRepository(dir.Sub("repo"), max_versions);
    ASSERT_NE(repo, nullptr);
    std::vector<std::pair<std::string, int64_t>> older;
    for (int v = 1; v <= max_versions; ++v) {
      ASSERT_TRUE(MakeDirs(dir.Sub(absl::StrCat("repo/m/", v))).ok());
      ASSERT_TRUE(QuickModel()->Save(dir.Sub(absl::StrCat("repo/m/", v, "/model.htm"))).ok());
      older.emplace_back("m", v);
    }
    ASSERT_TRUE(repo->Poll().ok());
    ASSERT_EQ(Served(*repo), older);

    // The newest version is corrupt, or still being copied in.
    const int64_t newest = max_versions + 1;
    const std::string newest_file = dir.Sub(absl::StrCat("repo/m/", newest, "/model.htm"));
    ASSERT_TRUE(MakeDirs(dir.Sub(absl::StrCat("repo/m/", newest))).ok());
    ASSERT_TRUE(WriteFileAtomically(newest_file, "not a model").ok());
    ASSERT_TRUE(repo->Poll().ok());
    EXPECT_EQ(Served(*repo), older);
    {
      auto served = repo->Resolve("m");
      ASSERT_TRUE(served.ok()) << served.status();
      EXPECT_EQ(served->version, max_versions);
    }
    auto status = repo->GetStatus("m");
    ASSERT_TRUE(status.ok());
    ASSERT_FALSE(status->versions.empty());
    EXPECT_EQ(status->versions.back().version, newest);
    EXPECT_EQ(status->versions.back().state, ModelState::kFailed);
    // A later poll does not retire the older versions either.
    ASSERT_TRUE(repo->Poll().ok());
    EXPECT_EQ(Served(*repo), older);

    // Once the newest version loads, the oldest falls out of max_versions.
    ASSERT_TRUE(QuickModel()->Save(newest_file).ok());
    ASSERT_TRUE(repo->Poll().ok());
    std::vector<std::pair<std::string, int64_t>> newer(older.begin() + 1, older.end());
    newer.emplace_back("m", newest);
    EXPECT_EQ(Served(*repo), newer);
  }
}

TEST(ModelRepositoryTest, WithoutARootOnlyTheNewestMaxVersionsServeAndNoVersionNumberIsReused) {
  ScratchDir dir;
  auto repo = MakeRepository("", 2);
  ASSERT_NE(repo, nullptr);
  for (int64_t want = 1; want <= 3; ++want) {
    auto version = repo->Publish("m", FreshModel(dir));
    ASSERT_TRUE(version.ok()) << version.status();
    EXPECT_EQ(*version, want);
  }
  using Versions = std::vector<std::pair<std::string, int64_t>>;
  EXPECT_EQ(Served(*repo), (Versions{{"m", 2}, {"m", 3}}));
  EXPECT_EQ(repo->Resolve("m", 1).status().code(), absl::StatusCode::kNotFound);

  // A client may still be pinned to an unloaded number: the next publish never takes it again.
  ASSERT_TRUE(repo->UnloadModel("m", 3).ok());
  auto version = repo->Publish("m", FreshModel(dir));
  ASSERT_TRUE(version.ok()) << version.status();
  EXPECT_EQ(*version, 4);
  ASSERT_TRUE(repo->UnloadModel("m", 0).ok());
  EXPECT_TRUE(Served(*repo).empty());
  version = repo->Publish("m", FreshModel(dir));
  ASSERT_TRUE(version.ok()) << version.status();
  EXPECT_EQ(*version, 5);
  EXPECT_EQ(Served(*repo), (Versions{{"m", 5}}));
}

}  // namespace
}  // namespace headtrack::testing
