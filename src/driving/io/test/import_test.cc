#include "driving/io/import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"
#include "driving/io/deployment_json.h"
#include "driving/io/store.h"
#include "driving/log/test/small_deployment.h"
namespace hindsight {
namespace {

using ::testing::ElementsAre;
using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::SmallDeployment;
using Mode = DeploymentStore::Mode;

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ImportTest : public testing::TempDirTest {
 protected:
  ImportTest() : TempDirTest("hindsight-import") {}
  void SetUp() override {
    TempDirTest::SetUp();
    store_ = (dir_ / "scenes.db").string();
  }

  // Writes scenes to dir_/name (.json: one document, else JSON Lines).
  std::string Write(const std::string& name, const std::vector<Deployment>& scenes) const {
    const auto path = dir_ / name;
    WriteDeploymentFile(path, scenes);
    return path.string();
  }
  static std::vector<Deployment> Scenes(std::initializer_list<const char*> ids) {
    std::vector<Deployment> scenes;
    for (const char* id : ids) scenes.push_back(SmallDeployment(id));
    return scenes;
  }
  std::vector<std::string> StoredIds() const {
    return DeploymentStore::Open(store_, Mode::kReadOnly).Ids();
  }

  std::string store_;
};

TEST_F(ImportTest, AddsEverySceneInInputOrderAndChecksEachWithItsOrigin) {
  const std::string a = Write("a.jsonl", Scenes({"s1", "s2"}));
  // A pretty-printed document is named by its path, a compact one (one
  // line) like JSON Lines.
  const std::string b = (dir_ / "b.json").string();
  std::ofstream(b) << WriteDeploymentJson(SmallDeployment("s0"), 2);
  std::vector<std::string> origins;
  const ImportSummary s =
      ImportFiles({a, b}, store_, false, [&](const Deployment& d, const std::string& origin) {
        origins.push_back(origin + " " + d.scene);
      });
  EXPECT_EQ(s.added, 3u);
  EXPECT_EQ(s.skipped, 0u);
  EXPECT_EQ(s.replaced, 0u);
  EXPECT_THAT(origins, ElementsAre(a + ":1 s1", a + ":2 s2", b + " s0"));
  EXPECT_THAT(StoredIds(), ElementsAre("s1", "s2", "s0"));
  EXPECT_EQ(DeploymentStore::Open(store_, Mode::kReadOnly).Get("s2"), SmallDeployment("s2"));
}

TEST_F(ImportTest, PlanNamesTheLinesOfJsonLinesAfterBlankLines) {
  const auto path = dir_ / "blank.jsonl";
  std::ofstream(path) << "\n"
                      << WriteDeploymentJson(SmallDeployment("s1")) << "\n\n"
                      << WriteDeploymentJson(SmallDeployment("s2")) << "\n";
  const ImportPlan plan = CheckImportInputs({path.string()}, {});
  ASSERT_EQ(plan.scenes.size(), 2u);
  EXPECT_EQ(plan.scenes[0].origin, path.string() + ":2");
  EXPECT_EQ(plan.scenes[1].origin, path.string() + ":4");
  EXPECT_FALSE(std::filesystem::exists(store_));
}

TEST_F(ImportTest, DuplicateIdWithinAFileIsRejectedNamingBothLines) {
  const std::string a = Write("a.jsonl", Scenes({"s1", "s2", "s1"}));
  EXPECT_EQ(ErrorOf([&] { ImportFiles({a}, store_, false, {}); }),
            a + ":3: scene \"s1\": duplicate scene id (also at " + a + ":1)");
  EXPECT_FALSE(std::filesystem::exists(store_)) << "the store was created";
}

TEST_F(ImportTest, DuplicateIdAcrossFilesIsRejectedNamingBothPlaces) {
  const std::string a = Write("a.jsonl", Scenes({"s1", "x"}));
  const std::string b = Write("b.jsonl", Scenes({"s3", "s4", "x"}));
  const std::string c = Write("c.json", Scenes({"s1"}));
  EXPECT_EQ(ErrorOf([&] {
              ImportFiles({a, b}, store_, false, {});
            }),
            b + ":3: scene \"x\": duplicate scene id (also at " + a + ":2)");
  EXPECT_EQ(ErrorOf([&] {
              ImportFiles({a, c}, store_, true, {});
            }),
            c + ":1: scene \"s1\": duplicate scene id (also at " + a + ":1)");
  // The same file given twice is a duplicate too.
  EXPECT_THAT(ErrorOf([&] {
                ImportFiles({c, c}, store_, false, {});
              }),
              HasSubstr("duplicate scene id (also at " + c + ":1)"));
  EXPECT_FALSE(std::filesystem::exists(store_));
}

TEST_F(ImportTest, RerunSkipsAndReplaceOverwritesWithRightCounts) {
  ImportFiles({Write("first.jsonl", Scenes({"s1", "s2"}))}, store_, false, {});
  std::vector<Deployment> changed = Scenes({"s2", "s3", "s1"});
  for (Deployment& d : changed) d.seed = 99;
  const std::string again = Write("again.jsonl", changed);

  const ImportSummary skip = ImportFiles({again}, store_, false, {});
  EXPECT_EQ(skip.added, 1u);
  EXPECT_EQ(skip.skipped, 2u);
  EXPECT_EQ(skip.replaced, 0u);
  EXPECT_EQ(DeploymentStore::Open(store_, Mode::kReadOnly).Get("s2"), SmallDeployment("s2"));

  std::vector<Deployment> more = changed;
  more.push_back(SmallDeployment("s4"));
  const ImportSummary replace = ImportFiles({Write("more.jsonl", more)}, store_, true, {});
  EXPECT_EQ(replace.added, 1u);
  EXPECT_EQ(replace.skipped, 0u);
  EXPECT_EQ(replace.replaced, 3u);
  // Replaced scenes keep their place; every scene now holds the new content.
  EXPECT_THAT(StoredIds(), ElementsAre("s1", "s2", "s3", "s4"));
  const auto store = DeploymentStore::Open(store_, Mode::kReadOnly);
  for (const Deployment& d : more) EXPECT_EQ(store.Get(d.scene), d);
}

TEST_F(ImportTest, FailedCheckOrBadSceneLeavesTheStoreUntouched) {
  ImportFiles({Write("first.jsonl", Scenes({"s1"}))}, store_, false, {});
  const std::string before = ReadBytes(store_);
  const auto modified = std::filesystem::last_write_time(store_);
  const std::string good = Write("good.jsonl", Scenes({"s2", "s3"}));

  // A scene the caller's check rejects, in the second input.
  const std::string rejected = Write("rejected.json", Scenes({"nope"}));
  const SceneCheck check = [](const Deployment& d, const std::string& origin) {
    if (d.scene == "nope") ThrowInvalid("{}: scene \"{}\": rejected by the check", origin, d.scene);
  };
  EXPECT_EQ(ErrorOf([&] {
              ImportFiles({good, rejected}, store_, false, check);
            }),
            rejected + ":1: scene \"nope\": rejected by the check");

  // A scene that breaks a rule of the format, last in its file.
  const auto bad = dir_ / "bad.jsonl";
  std::string line = WriteDeploymentJson(SmallDeployment("s9"));
  const std::string key = "\"executed\":2";
  line.replace(line.find(key), key.size(), "\"executed\":7");
  std::ofstream(bad) << WriteDeploymentJson(SmallDeployment("s8")) << "\n" << line << "\n";
  EXPECT_THAT(ErrorOf([&] {
                ImportFiles({good, bad.string()}, store_, true, {});
              }),
              HasSubstr(bad.string() + ":2: scene \"s9\": replans[1].executed = 7"));

  EXPECT_EQ(ReadBytes(store_), before);
  EXPECT_EQ(std::filesystem::last_write_time(store_), modified);
  EXPECT_THAT(StoredIds(), ElementsAre("s1"));
}

TEST_F(ImportTest, MissingInputIsAnIoErrorAndCreatesNoStore) {
  EXPECT_THROW(ImportFiles({(dir_ / "missing.jsonl").string()}, store_, false, {}), IoError);
  EXPECT_FALSE(std::filesystem::exists(store_));
}

TEST_F(ImportTest, InputChangedBetweenThePassesIsAnIoError) {
  const std::string a = Write("a.jsonl", Scenes({"s1", "s2"}));
  const ImportPlan plan = CheckImportInputs({a}, {});
  Write("a.jsonl", Scenes({"s1", "other"}));
  EXPECT_THAT(ErrorOf([&] { WriteImport(plan, store_, false, nullptr); }),
              HasSubstr(a + ":2: scene \"other\": the file changed"));
  Write("a.jsonl", Scenes({"s1"}));
  EXPECT_THAT(ErrorOf([&] { WriteImport(plan, store_, false, nullptr); }),
              HasSubstr("2 scenes checked, 1 found"));
}

// Issue 14: two imports of the same files at once failed with exit 3 "is
// already stored" when one stored a scene between the other's check and
// its write.
TEST_F(ImportTest, TwoImportsOfTheSameFilesAtOnceBothSucceed) {
  const auto path = dir_ / "many.jsonl";
  {
    std::ofstream out(path);
    for (int i = 0; i < 40; ++i)
      WriteDeploymentJsonLine(SmallDeployment("s" + std::to_string(i)), out);
  }
  ImportSummary a, b;
  std::string other_error;
  std::thread other([&] {
    try {
      a = ImportFiles({path.string()}, store_, false, {});
    } catch (const Error& e) {
      other_error = e.what();
    }
  });
  EXPECT_NO_THROW(b = ImportFiles({path.string()}, store_, false, {}));
  other.join();
  EXPECT_EQ(other_error, "");
  EXPECT_EQ(a.added + b.added, 40u);
  EXPECT_EQ(a.added + a.skipped, 40u);
  EXPECT_EQ(b.added + b.skipped, 40u);
  EXPECT_EQ(StoredIds().size(), 40u);
}

TEST_F(ImportTest, AnEmptyInputIsRefusedAndAddsNothing) {
  const auto path = dir_ / "empty.jsonl";
  std::ofstream(path) << "\n";
  EXPECT_THROW(ImportFiles({path.string()}, store_, false, {}), InvalidInput);
  EXPECT_FALSE(std::filesystem::exists(store_)) << "no empty store is created";
}

}  // namespace
}  // namespace hindsight
