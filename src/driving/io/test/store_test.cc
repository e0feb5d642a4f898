#include "driving/io/store.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <utility>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"
#include "driving/io/deployment_json.h"
#include "driving/log/test/small_deployment.h"
#include "storage/test/raw_sql.h"

namespace hindsight {
namespace {

using testing::ErrorOf;
using testing::RawSql;
using testing::WithoutConstraints;

using ::testing::HasSubstr;
using testing::SmallDeployment;
using Mode = DeploymentStore::Mode;

class StoreTest : public testing::TempDirTest {
 protected:
  StoreTest() : TempDirTest("hindsight-store") {}
  void SetUp() override {
    TempDirTest::SetUp();
    path_ = dir_ / "scenes.db";
  }

  std::filesystem::path path_;
};

TEST_F(StoreTest, PutThenGetReturnsAnEqualScene) {
  const Deployment d = SmallDeployment("s1");
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    store.Put(d);
  }
  const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
  EXPECT_EQ(store.Count(), 1u);
  EXPECT_TRUE(store.Has("s1"));
  EXPECT_FALSE(store.Has("s2"));
  EXPECT_EQ(store.Get("s1"), d);
  EXPECT_EQ(store.GetAt(0), d);
  EXPECT_THROW(store.GetAt(1), InvalidInput);
  EXPECT_THROW(store.Get("nope"), InvalidInput);
}

TEST_F(StoreTest, KeepsClosedLoopMeasuresAndProvenanceInOrder) {
  Deployment d = SmallDeployment();
  d.closed_loop = {{"frames_in_collision", 3}, {"total_collision_cost", 2.25}, {"a", -1.5}};
  d.provenance = {{"simulator", "test"}, {"behavior", "deployment"}};
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    store.Put(d);
  }
  const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
  EXPECT_EQ(store.Get(d.scene), d);
  EXPECT_EQ(WriteDeploymentJson(store.Get(d.scene)), WriteDeploymentJson(d));
}

TEST_F(StoreTest, ReadsAStoreWrittenBeforeSceneInfoExisted) {
  const Deployment d = SmallDeployment();
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    store.Put(d);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "DROP TABLE scene_info", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(DeploymentStore::Open(path_, Mode::kReadOnly).Get(d.scene), d);
  // A writable open adds the table, and the scene can then carry measures.
  auto store = DeploymentStore::Open(path_, Mode::kReadWrite);
  Deployment with = d;
  with.closed_loop = {{"progress_m", 12.5}};
  store.Put(with, /*replace=*/true);
  EXPECT_EQ(store.Get(d.scene), with);
}

// Issue 14: after a writer was killed inside a transaction, readers said
// "attempt to write a readonly database" until a writer opened the store.
TEST_F(StoreTest, AReaderRollsBackTheJournalOfAKilledWriter) {
  const Deployment d = SmallDeployment("kept");
  DeploymentStore::Open(path_, Mode::kCreate).Put(d);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a writer that dies with its transaction half on disk
    sqlite3* db = nullptr;
    if (sqlite3_open(path_.c_str(), &db) != SQLITE_OK) _exit(2);
    sqlite3_exec(db, "PRAGMA cache_size = 1; BEGIN IMMEDIATE; CREATE TABLE filler(x BLOB)", nullptr,
                 nullptr, nullptr);
    for (int i = 0; i < 200; ++i)  // more pages than the cache: they spill into the file
      sqlite3_exec(db, "INSERT INTO filler VALUES (zeroblob(4000))", nullptr, nullptr, nullptr);
    _exit(0);  // no commit, no rollback, no close
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_GT(std::filesystem::file_size(path_.string() + "-journal"), 0u) << "no hot journal";
  const DeploymentStore store = DeploymentStore::Open(path_, Mode::kReadOnly);
  EXPECT_EQ(store.Ids(), std::vector<std::string>{"kept"});
  EXPECT_EQ(store.Get("kept"), d);
  EXPECT_FALSE(std::filesystem::exists(path_.string() + "-journal"));
}

// Issue 14: a store of a newer format version was opened and appended to.
TEST_F(StoreTest, AStoreOfANewerVersionIsRefused) {
  DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment());
  auto run_sql = [&](const char* sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  };
  run_sql("UPDATE meta SET value = 'hindsight.deployment/2' WHERE key = 'deployment_format'");
  for (const Mode mode : {Mode::kReadOnly, Mode::kReadWrite, Mode::kCreate})
    EXPECT_EQ(ErrorOf([&] { DeploymentStore::Open(path_, mode); }),
              path_.string() +
                  ": its scenes are 'hindsight.deployment/2', this hindsight reads and writes "
                  "'hindsight.deployment/1' (a newer version wrote the store?)");
  run_sql("UPDATE meta SET value = 'hindsight.deployment/1' WHERE key = 'deployment_format'");
  run_sql("PRAGMA user_version = 99");
  EXPECT_THAT(ErrorOf([&] { DeploymentStore::Open(path_, Mode::kReadWrite); }),
              HasSubstr("user_version = 99: this hindsight writes 0"));
}

// Issue 14: a deleted prediction or reward_params row read back as a valid
// scene (defaults in place of the parameters); Check finds it by the digest.
TEST_F(StoreTest, CheckFindsRowsDeletedOrChangedBehindItsBack) {
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    for (const char* id : {"a", "b", "c"}) store.Put(SmallDeployment(id));
    const StoreCheck c = store.Check();
    EXPECT_EQ(c.scenes, 3u);
    EXPECT_EQ(c.verified, 3u);
    EXPECT_TRUE(c.problems.empty());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  auto run_sql = [&](const char* sql) {
    ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  };
  // scene "b": one prediction row less (still a valid scene); "c": a reward
  // parameter less; an orphan lane row; "a" untouched.
  run_sql(
      "DELETE FROM predictions WHERE rowid = (SELECT min(p.rowid) FROM predictions p JOIN scenes "
      "s ON p.scene = s.scene WHERE s.id = 'b')");
  run_sql(
      "DELETE FROM reward_params WHERE rowid = (SELECT min(r.rowid) FROM reward_params r JOIN "
      "scenes s ON r.scene = s.scene WHERE s.id = 'c')");
  run_sql(
      "INSERT INTO lanes SELECT 999, idx, id, width_m, left, right, successors, "
      "speed_limit_mps, num_points, centerline FROM lanes LIMIT 1");
  sqlite3_close(db);
  const StoreCheck c = DeploymentStore::Open(path_, Mode::kReadOnly).Check();
  EXPECT_EQ(c.scenes, 3u);
  EXPECT_EQ(c.verified, 1u);
  ASSERT_EQ(c.problems.size(), 3u);
  EXPECT_EQ(c.problems[0], "1 rows of table lanes belong to no scene");
  EXPECT_THAT(c.problems[1], HasSubstr("scene \"b\": its content is not what was stored"));
  EXPECT_THAT(c.problems[2], HasSubstr("scene \"c\": its content is not what was stored"));
}

// Fuzz finding (issue 14): SQLite's integrity_check reports several lines in
// one row; `hindsight check` prints one line per problem. The file is the
// fuzzer's (fuzz/corpus/store): a seed store with 728 bytes changed.
TEST(StoreCheckTest, EveryProblemOfABrokenFileIsOneLine) {
  const std::string path = std::string(HINDSIGHT_SOURCE_DIR) +
                           "/fuzz/corpus/store/finding-integrity-rows-of-several-lines.db";
  const StoreCheck c = DeploymentStore::Open(path, Mode::kReadOnly).Check();
  ASSERT_FALSE(c.problems.empty());
  EXPECT_THAT(c.problems[0], HasSubstr("SQLite integrity: *** in database main ***; On tree page"));
  for (const std::string& p : c.problems) EXPECT_EQ(p.find('\n'), std::string::npos) << p;
}

// Fuzz finding (issue 14): SQLite's message for a malformed schema quotes
// the schema's SQL, line breaks included.
TEST(StoreCheckTest, AMalformedSchemaIsOneLine) {
  const std::string path = std::string(HINDSIGHT_SOURCE_DIR) +
                           "/fuzz/corpus/store/finding-schema-error-of-several-lines.db";
  const std::string error = ErrorOf([&] { DeploymentStore::Open(path, Mode::kReadOnly); });
  EXPECT_THAT(error, HasSubstr("corrupt store (malformed database schema (agents)"));
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

// Issue 14: a text dt_s in a store edited by hand read as "dt_s = 0".
TEST_F(StoreTest, ATextWhereANumberBelongsIsACorruptStore) {
  DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment("s"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE scenes SET dt_s = 'fast'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(ErrorOf([&] { DeploymentStore::Open(path_, Mode::kReadOnly).Get("s"); }),
            path_.string() + ": corrupt store (dt_s is TEXT 'fast', not a number)");
}

TEST_F(StoreTest, JsonToStoreToJsonIsByteIdentical) {
  const std::string text = WriteDeploymentJson(SmallDeployment());
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.Put(ParseDeploymentJson(text, "mem"));
  EXPECT_EQ(WriteDeploymentJson(store.Get("small-0001")), text);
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
  store.Put(d);
  EXPECT_EQ(store.Get("degenerate"), d);
}

TEST_F(StoreTest, SceneIdsAreInInsertionOrderAndReplaceKeepsThePosition) {
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  for (const char* id : {"zeta", "alpha", "mid"}) store.Put(SmallDeployment(id));
  EXPECT_THAT(store.Ids(), ::testing::ElementsAre("zeta", "alpha", "mid"));
  Deployment changed = SmallDeployment("alpha");
  changed.seed = 99;
  changed.replans.pop_back();
  EXPECT_THAT(ErrorOf([&] { store.Put(changed); }), HasSubstr("scene \"alpha\" is already stored"));
  store.Put(changed, /*replace=*/true);
  EXPECT_THAT(store.Ids(), ::testing::ElementsAre("zeta", "alpha", "mid"));
  EXPECT_EQ(store.Get("alpha"), changed);
  EXPECT_EQ(store.GetAt(1), changed);
}

TEST_F(StoreTest, FailedPutLeavesTheStoreUntouched) {
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.Put(SmallDeployment("s1"));
  Deployment bad = SmallDeployment("s2");
  bad.replans[1].executed = 120;
  EXPECT_THAT(ErrorOf([&] { store.Put(bad); }),
              HasSubstr("scene \"s2\": replans[1].executed = 120"));
  EXPECT_EQ(store.Count(), 1u);
  EXPECT_FALSE(store.Has("s2"));
  // A replace that fails keeps the old scene whole.
  Deployment bad_replace = SmallDeployment("s1");
  bad_replace.dt_s = -1;
  EXPECT_THROW(store.Put(bad_replace, true), InvalidInput);
  EXPECT_EQ(store.Get("s1"), SmallDeployment("s1"));
}

TEST_F(StoreTest, ReadOnlyStoreRefusesWritesAndNeverCreatesFiles) {
  { DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment()); }
  const auto before = std::filesystem::last_write_time(path_);
  {
    auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
    EXPECT_THROW(store.Put(SmallDeployment("other")), IoError);
    store.GetAt(0);
  }
  EXPECT_EQ(std::filesystem::last_write_time(path_), before);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir_))
    files.push_back(e.path().filename());
  EXPECT_THAT(files, ::testing::ElementsAre("scenes.db"));
}

TEST_F(StoreTest, ImmutableOpenReadsAnyPathAndNeverWrites) {
  // Bytes that mean something in a URI ('%', '?', '#', a space) must not.
  const auto odd = dir_ / "a %41 b?c#d.db";
  { DeploymentStore::Open(odd, Mode::kCreate).Put(SmallDeployment("s1")); }
  const auto before = std::filesystem::last_write_time(odd);
  {
    auto store = DeploymentStore::Open(odd, Mode::kImmutable);
    EXPECT_EQ(store.Ids(), std::vector<std::string>{"s1"});
    EXPECT_EQ(store.Get("s1"), SmallDeployment("s1"));
    EXPECT_THROW(store.Put(SmallDeployment("s2")), IoError);
  }
  EXPECT_EQ(std::filesystem::last_write_time(odd), before);
  EXPECT_THAT(ErrorOf([&] { DeploymentStore::Open(dir_ / "none.db", Mode::kImmutable); }),
              HasSubstr("no such store file"));
}

TEST_F(StoreTest, SceneCostsCountCandidateStepsTimesHumans) {
  Deployment a = SmallDeployment("a");
  Deployment b = SmallDeployment("b");
  b.replans.push_back(b.replans.front());
  auto expected = [](const Deployment& d) {
    double cells = 0;
    for (const Replan& r : d.replans) cells += r.num_candidates * r.horizon;
    return cells * static_cast<double>(d.agents.size() - 1);
  };
  auto store = DeploymentStore::Open(path_, Mode::kCreate);
  store.Put(b);
  store.Put(a);
  const std::vector<double> costs = store.Costs();
  ASSERT_EQ(costs.size(), 2u);
  EXPECT_EQ(costs[0], expected(b));  // in Ids order: b, a
  EXPECT_EQ(costs[1], expected(a));
  // By hand: K = 3 x H = 5 per replan, two humans; b has 3 replans, a 2.
  EXPECT_EQ(costs[0], 90);
  EXPECT_EQ(costs[1], 60);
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
    for (int i = 0; i < 4; ++i) store.Put(SmallDeployment("s" + std::to_string(i)));
  }
  std::filesystem::resize_file(path_, std::filesystem::file_size(path_) / 2);
  EXPECT_THAT(ErrorOf([&] {
                auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
                for (std::size_t i = 0; i < store.Count(); ++i) store.GetAt(i);
              }),
              HasSubstr(path_.string() + ": corrupt store ("));
}

TEST_F(StoreTest, ConcurrentReadersEachWithTheirOwnConnection) {
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    for (int i = 0; i < 8; ++i) store.Put(SmallDeployment("s" + std::to_string(i)));
  }
  std::vector<int> mismatches(2, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
      for (int round = 0; round < 20; ++round)
        for (int i = t; i < 8; i += 2) {
          const std::string id = "s" + std::to_string(i);
          if (store.Get(id) != SmallDeployment(id)) ++mismatches[t];
        }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_THAT(mismatches, ::testing::Each(0));
}

// One scene of the benchmark's size (40 replans x 100 candidates x 30 steps,
// ~3.8 MB of blobs) comes back equal.
TEST_F(StoreTest, ReadsABenchmarkSizedSceneBack) {
  Deployment d = SmallDeployment("large");
  d.agents[0].rows.resize(400, {1.5, -2.25, 0.125, 10});
  d.agents[0].observed.assign(400, 1);
  d.replans.clear();
  for (int r = 0; r < 40; ++r) {
    Replan rp;
    rp.step = r * 10;
    rp.num_candidates = 100;
    rp.horizon = 30;
    rp.candidates.resize(100 * 30);
    for (std::size_t i = 0; i < rp.candidates.size(); ++i)
      rp.candidates[i] = {0.1 * i, 0.2 * r, 0.3, 10 + 1e-3 * i};
    rp.executed = r;
    rp.predicted_rewards = std::vector<double>(16, -0.5 * r);
    d.replans.push_back(rp);
  }
  {
    auto store = DeploymentStore::Open(path_, Mode::kCreate);
    store.Put(d);
  }
  const auto reader = DeploymentStore::Open(path_, Mode::kReadOnly);
  const Deployment back = reader.Get("large");
  ASSERT_EQ(back.replans.size(), 40u);
  EXPECT_EQ(back.replans[39].candidates.size(), 3000u);
  EXPECT_TRUE(back == d) << "the round trip changed the scene";
  EXPECT_TRUE(reader.GetAt(0) == d);
}

// ---------------------------------------------------------------------------
// Stores written by something else (or damaged): InvalidInput, never a crash.

// The InvalidInput message of f(); "" when f does not throw. Any other
// exception escapes and fails the test.
std::string InvalidInputOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST_F(StoreTest, NullMetaFormatIsNotAStore) {
  RawSql(path_,
         "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT); "
         "INSERT INTO meta VALUES ('format', NULL);");
  for (Mode mode : {Mode::kReadOnly, Mode::kReadWrite, Mode::kCreate}) {
    EXPECT_EQ(InvalidInputOf([&] { DeploymentStore::Open(path_, mode); }),
              path_.string() + ": not a hindsight store (meta 'format' is NULL)");
  }
}

TEST_F(StoreTest, NullInATextColumnIsACorruptStore) {
  struct Case {
    const char* table;
    const char* sql;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"agents", "UPDATE agents SET type = NULL WHERE idx = 1",
       "corrupt store (scene \"s1\" agent \"a1\": type is NULL)"},
      {"agents", "UPDATE agents SET id = NULL WHERE idx = 0",
       "corrupt store (scene \"s1\" agents: id is NULL)"},
      {"lanes", "UPDATE lanes SET successors = NULL WHERE idx = 0",
       "corrupt store (scene \"s1\" lane \"l0\": successors is NULL)"},
      {"reward_params", "UPDATE reward_params SET name = NULL",
       "corrupt store (scene \"s1\" reward params: name is NULL)"},
      {"scenes", "UPDATE scenes SET reward_name = NULL",
       "corrupt store (scene \"s1\": reward_name is NULL)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.sql);
    std::filesystem::remove(path_);
    { DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment("s1")); }
    RawSql(path_, WithoutConstraints(c.table) + c.sql);
    const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
    EXPECT_EQ(InvalidInputOf([&] { store.Get("s1"); }), path_.string() + ": " + c.expected);
  }
  // A NULL scene id breaks the listing.
  std::filesystem::remove(path_);
  { DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment("s1")); }
  RawSql(path_, WithoutConstraints("scenes") + "UPDATE scenes SET id = NULL");
  const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
  EXPECT_EQ(InvalidInputOf([&] { store.Ids(); }),
            path_.string() + ": corrupt store (scenes: id is NULL)");
  EXPECT_THAT(InvalidInputOf([&] { store.GetAt(0); }), HasSubstr("corrupt store"));
}

TEST_F(StoreTest, SuccessorsThatAreNotAnArrayOfLaneIdsAreACorruptStore) {
  for (const auto& [json, expected] : std::vector<std::pair<std::string, std::string>>{
           {"[1]", "successors holds 1, not a lane id"},
           {"[\"l1\", null]", "successors holds null, not a lane id"},
           {"[[\"l1\"]]", "successors holds [\"l1\"], not a lane id"},
           {"{\"a\": 1}", "successors is not a JSON array"},
           {"not json", "successors is not a JSON array"}}) {
    SCOPED_TRACE(json);
    std::filesystem::remove(path_);
    { DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment("s1")); }
    RawSql(path_, fmt::format("UPDATE lanes SET successors = '{}' WHERE idx = 0", json));
    const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
    EXPECT_EQ(InvalidInputOf([&] { store.Get("s1"); }),
              path_.string() + ": corrupt store (scene \"s1\" lane \"l0\": " + expected + ")");
  }
}

TEST_F(StoreTest, CountsThatDoNotMatchTheirBlobAreACorruptStore) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      // 2^62 rows of 32 bytes: the byte count overflows int64 to 0, the blob is empty.
      {"UPDATE agents SET num_rows = 4611686018427387904, rows = x'', observed = x'' "
       "WHERE idx = 0",
       "agent rows: 0 bytes for 4611686018427387904 values of 32 bytes"},
      {"UPDATE agents SET num_rows = -1 WHERE idx = 0", "for -1 values"},
      {"UPDATE agents SET rows = substr(rows, 1, 31) WHERE idx = 0", "agent rows: 31 bytes"},
      {"UPDATE lanes SET num_points = 576460752303423488, centerline = x'' WHERE idx = 0",
       "lane centerline: 0 bytes for 576460752303423488 values"},
      {"UPDATE replans SET num_candidates = 4294967299 WHERE idx = 0",
       "replans: num_candidates = 4294967299 is out of range"},
      {"UPDATE replans SET num_candidates = -3, horizon = -5 WHERE idx = 0",
       "replans[0].candidates = -3 candidates"},
      {"UPDATE replans SET num_predicted_rewards = -2 WHERE idx = 0", "for -2 values"},
      {"UPDATE predictions SET num_modes = -1 WHERE idx = 0", "probs: 16 bytes for -1 values"},
      {"UPDATE predictions SET agent = 99 WHERE idx = 0", "agent index 99"},
  };
  for (const auto& [sql, expected] : cases) {
    SCOPED_TRACE(sql);
    std::filesystem::remove(path_);
    { DeploymentStore::Open(path_, Mode::kCreate).Put(SmallDeployment("s1")); }
    RawSql(path_, sql);
    const auto store = DeploymentStore::Open(path_, Mode::kReadOnly);
    const std::string message = InvalidInputOf([&] { store.Get("s1"); });
    EXPECT_THAT(message, HasSubstr(path_.string() + ": "));
    EXPECT_THAT(message, HasSubstr(expected));
  }
}

}  // namespace
}  // namespace hindsight
