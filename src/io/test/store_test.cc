#include "io/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.h"
#include "io/deployment_json.h"
#include "log/test/small_deployment.h"

#include "core/test/error_of.h"

namespace hindsight {
namespace {

using testing::ErrorOf;

using ::testing::HasSubstr;
using testing::SmallDeployment;
using Mode = DeploymentStore::Mode;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hindsight-store-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = dir_ / "scenes.db";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_, path_;
};

TEST_F(StoreTest, PutThenGetReturnsAnEqualScene) {
  const Deployment d = SmallDeployment("s1");
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    store.PutScene(d);
  }
  const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
  EXPECT_EQ(store.NumScenes(), 1u);
  EXPECT_TRUE(store.HasScene("s1"));
  EXPECT_FALSE(store.HasScene("s2"));
  EXPECT_EQ(store.GetScene("s1"), d);
  EXPECT_EQ(store.GetSceneAt(0), d);
  EXPECT_THROW(store.GetSceneAt(1), InvalidInput);
  EXPECT_THROW(store.GetScene("nope"), InvalidInput);
}

TEST_F(StoreTest, JsonToStoreToJsonIsByteIdentical) {
  const std::string text = WriteDeploymentJson(SmallDeployment());
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.PutScene(ParseDeploymentJson(text, "mem"));
  EXPECT_EQ(WriteDeploymentJson(store.GetScene("small-0001")), text);
}

TEST_F(StoreTest, KeepsDegenerateScenes) {
  Deployment d = SmallDeployment("degenerate");
  d.map.lanes.clear();
  d.agents[2].rows.clear();
  d.agents[2].observed.clear();
  d.replans[0].predictions.clear();
  d.replans[0].predicted_rewards = std::vector<double>{};  // present but empty
  d.replans[1].predicted_rewards.reset();
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.PutScene(d);
  EXPECT_EQ(store.GetScene("degenerate"), d);
}

TEST_F(StoreTest, SceneIdsAreInInsertionOrderAndReplaceKeepsThePosition) {
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  for (const char* id : {"zeta", "alpha", "mid"}) store.PutScene(SmallDeployment(id));
  EXPECT_THAT(store.SceneIds(), ::testing::ElementsAre("zeta", "alpha", "mid"));
  Deployment changed = SmallDeployment("alpha");
  changed.seed = 99;
  changed.replans.pop_back();
  EXPECT_THAT(ErrorOf([&] { store.PutScene(changed); }),
              HasSubstr("scene \"alpha\" is already stored"));
  store.PutScene(changed, /*replace=*/true);
  EXPECT_THAT(store.SceneIds(), ::testing::ElementsAre("zeta", "alpha", "mid"));
  EXPECT_EQ(store.GetScene("alpha"), changed);
  EXPECT_EQ(store.GetSceneAt(1), changed);
}

TEST_F(StoreTest, FailedPutLeavesTheStoreUntouched) {
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.PutScene(SmallDeployment("s1"));
  Deployment bad = SmallDeployment("s2");
  bad.replans[1].executed = 120;
  EXPECT_THAT(ErrorOf([&] { store.PutScene(bad); }),
              HasSubstr("scene \"s2\": replans[1].executed = 120"));
  EXPECT_EQ(store.NumScenes(), 1u);
  EXPECT_FALSE(store.HasScene("s2"));
  // A replace that fails keeps the old scene whole.
  Deployment bad_replace = SmallDeployment("s1");
  bad_replace.dt_s = -1;
  EXPECT_THROW(store.PutScene(bad_replace, true), InvalidInput);
  EXPECT_EQ(store.GetScene("s1"), SmallDeployment("s1"));
}

TEST_F(StoreTest, ReadOnlyStoreRefusesWritesAndNeverCreatesFiles) {
  { DeploymentStore::Open(path_, Mode::kCreate).PutScene(SmallDeployment()); }
  const auto before = std::filesystem::last_write_time(path_);
  {
    auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
    EXPECT_THROW(store.PutScene(SmallDeployment("other")), IoError);
    store.GetSceneAt(0);
  }
  EXPECT_EQ(std::filesystem::last_write_time(path_), before);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files.push_back(e.path().filename());
  EXPECT_THAT(files, ::testing::ElementsAre("scenes.db"));
}

TEST_F(StoreTest, MissingFileIsAnIoErrorNamingIt) {
  const auto missing = dir_ / "missing.db";
  for (Mode mode : {Mode::kReadOnly, Mode::kReadWrite}) {
    try {
      DeploymentStore::Open(missing, mode);
      FAIL() << "opened";
    } catch (const IoError& e) {
      EXPECT_THAT(e.what(), HasSubstr(missing.string() + ": no such store file"));
    }
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
}

TEST_F(StoreTest, NonSqliteFileIsNotAStore) {
  std::ofstream(path_) << "scene,grm_avg\nfoo,0.5\n" << std::string(5000, 'x');
  EXPECT_THAT(ErrorOf([&] { DeploymentStore::Open(path_, Mode::kReadOnly); }),
              HasSubstr(path_.string() + ": not a hindsight store (file is not a database)"));
}

TEST_F(StoreTest, SqliteFileWithoutMetaIsNotAStore) {
  {  // an empty file: SQLite calls it an empty database
    std::ofstream(path_).flush();
  }
  EXPECT_THAT(ErrorOf([&] { DeploymentStore::Open(path_, Mode::kReadOnly); }),
              HasSubstr(": not a hindsight store (no meta table)"));
}

TEST_F(StoreTest, TruncatedStoreIsACorruptStore) {
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    for (int i = 0; i < 4; ++i) store.PutScene(SmallDeployment("s" + std::to_string(i)));
  }
  std::filesystem::resize_file(path_, std::filesystem::file_size(path_) / 2);
  EXPECT_THAT(ErrorOf([&] {
                auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
                for (std::size_t i = 0; i < store.NumScenes(); ++i) store.GetSceneAt(i);
              }),
              HasSubstr(path_.string() + ": corrupt store ("));
}

TEST_F(StoreTest, ConcurrentReadersEachWithTheirOwnConnection) {
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    for (int i = 0; i < 8; ++i) store.PutScene(SmallDeployment("s" + std::to_string(i)));
  }
  std::vector<int> mismatches(2, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
      for (int round = 0; round < 20; ++round)
        for (int i = t; i < 8; i += 2) {
          const std::string id = "s" + std::to_string(i);
          if (store.GetScene(id) != SmallDeployment(id)) ++mismatches[t];
        }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_THAT(mismatches, ::testing::Each(0));
}

// Not a benchmark, a smoke check of the read path's speed: one scene of the
// benchmark's size (40 replans x 100 candidates x 30 steps, ~3.8 MB of blobs).
TEST_F(StoreTest, ReadsALargeSceneQuickly) {
  Deployment d = SmallDeployment("large");
  const Replan proto = d.replans[0];
  d.agents[0].rows.resize(400);
  d.agents[0].observed.assign(400, 1);
  d.replans.clear();
  for (int r = 0; r < 40; ++r) {
    Replan rp;
    rp.step = r * 10;
    rp.num_candidates = 100;
    rp.horizon = 30;
    rp.candidates.resize(100 * 30);
    for (std::size_t i = 0; i < rp.candidates.size(); ++i) rp.candidates[i] = {0.1 * i, 0.2, 0.3, 10};
    rp.executed = r;
    d.replans.push_back(rp);
  }
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.PutScene(d);
  const auto reader = DeploymentStore::Open(path_, Mode::kReadOnly);
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kReads = 10;
  for (int i = 0; i < kReads; ++i) EXPECT_EQ(reader.GetScene("large").replans.size(), 40u);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / kReads;
  RecordProperty("read_ms", std::to_string(ms));
  std::printf("large scene (3.84 MB of candidates): %.2f ms per GetScene\n", ms);
  EXPECT_EQ(reader.GetScene("large"), d);
}

}  // namespace
}  // namespace hindsight
