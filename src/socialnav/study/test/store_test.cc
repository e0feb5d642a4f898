#include "socialnav/study/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/test/error_of.h"
#include "driving/io/store.h"
#include "socialnav/study/deployments.h"
#include "socialnav/study/test/temp_dir.h"
#include "socialnav/world/rule_based.h"
#include "storage/test/raw_sql.h"

namespace hindsight::socialnav::study {
namespace {

namespace fs = std::filesystem;
using ::hindsight::testing::ErrorOf;
using ::hindsight::testing::RawSql;
using ::hindsight::testing::WithoutConstraints;
using ::testing::HasSubstr;
using Mode = SocialNavStore::Mode;

class StoreTest : public testing::TempDirTest {
 protected:
  // The three cases and two random deployments of the rule planner.
  static const std::vector<SocialNavDeployment>& Deployments() {
    static const std::vector<SocialNavDeployment> all = [] {
      const socialnav::SocialNavRuleSampler planner;
      std::vector<DeploymentSetup> setups = CaseSetups(1);
      for (DeploymentSetup& s : RandomSetups(2, 1)) setups.push_back(std::move(s));
      return DeployAll(planner, "socialnav-rules", setups, 30, 1, nullptr);
    }();
    return all;
  }
};

TEST_F(StoreTest, DeploymentsRoundTripInInsertionOrder) {
  {
    SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
    EXPECT_EQ(store.Count(), 0u);
    EXPECT_EQ(store.Planner(), std::nullopt);
    store.Put(Deployments());
  }
  const SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
  EXPECT_EQ(store.Count(), 5u);
  EXPECT_EQ(store.Ids(),
            (std::vector<std::string>{"case-nominal", "case-harmless-misprediction",
                                      "case-close-proximity", "random-0000", "random-0001"}));
  EXPECT_EQ(store.Planner(), "socialnav-rules");
  EXPECT_TRUE(store.Has("random-0001"));
  EXPECT_FALSE(store.Has("random-0002"));
  const std::vector<SocialNavDeployment> all = store.GetAll();
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(DeploymentToJson(all[i]), DeploymentToJson(Deployments()[i]));
  EXPECT_EQ(store.GetJson("case-nominal"), DeploymentToJson(Deployments()[0]));
  EXPECT_THAT(ErrorOf([&] { store.Get("nosuch"); }),
              HasSubstr("sn.db: no deployment \"nosuch\" in the store"));
}

TEST_F(StoreTest, ADuplicateIdIsRefusedUnlessReplacedWhichKeepsItsPosition) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put(Deployments());
  EXPECT_THAT(ErrorOf([&] {
                store.Put({&Deployments()[1], 1});
              }),
              HasSubstr("deployment \"case-harmless-misprediction\" is already stored"));
  const std::vector<SocialNavDeployment> twice{Deployments()[0], Deployments()[0]};
  SocialNavStore other = SocialNavStore::Open(Path("other.db"), Mode::kCreate);
  EXPECT_THAT(ErrorOf([&] { other.Put(twice); }), HasSubstr("is given twice"));
  EXPECT_EQ(other.Count(), 0u);  // nothing landed

  SocialNavDeployment changed = Deployments()[1];
  changed.seed += 1;  // not a derived field: still valid
  store.Put({&changed, 1}, /*replace=*/true);
  EXPECT_EQ(store.Ids()[1], "case-harmless-misprediction");
  EXPECT_EQ(store.Get("case-harmless-misprediction").seed, changed.seed);
  EXPECT_EQ(store.Count(), 5u);
}

TEST_F(StoreTest, AStoreHoldsOnePlannersDeployments) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put({&Deployments()[0], 1});
  SocialNavDeployment other = Deployments()[1];
  other.planner_spec = "vqvae:model.pt";
  EXPECT_THAT(ErrorOf([&] {
                store.Put({&other, 1});
              }),
              HasSubstr("is of planner \"vqvae:model.pt\", the store's deployments of planner "
                        "\"socialnav-rules\""));
}

TEST_F(StoreTest, AnInvalidDeploymentIsRefusedBeforeAnythingIsWritten) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  std::vector<SocialNavDeployment> batch = Deployments();
  batch[3].context.behaviour_cue = 2.0;
  EXPECT_THAT(ErrorOf([&] { store.Put(batch); }),
              HasSubstr("deployment \"random-0000\": context.behaviour_cue = 2"));
  EXPECT_EQ(store.Count(), 0u);
}

TEST_F(StoreTest, OpenErrorsSayWhatIsWrong) {
  EXPECT_THROW(SocialNavStore::Open(Path("missing.db"), Mode::kReadOnly), IoError);
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("missing.db"), Mode::kReadWrite); }),
              HasSubstr("missing.db: no such store file"));
  EXPECT_FALSE(fs::exists(Path("missing.db")));  // a read open creates nothing
  std::ofstream(Path("garbage.db")) << "this is not a database, it is a text file of some length "
                                       "that SQLite will not take for a header";
  const std::string garbage =
      ErrorOf([&] { SocialNavStore::Open(Path("garbage.db"), Mode::kReadOnly); });
  EXPECT_THAT(garbage, HasSubstr("garbage.db: not a hindsight socialnav store ("));
  EXPECT_THROW(SocialNavStore::Open(Path("garbage.db"), Mode::kReadOnly), InvalidInput);
  DeploymentStore::Open(Path("driving.db"), DeploymentStore::Mode::kCreate);
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("driving.db"), Mode::kReadOnly); }),
              HasSubstr("driving.db: not a hindsight socialnav store (format = "
                        "'hindsight.store/1', expected 'hindsight.socialnav-store/1')"));
  std::ofstream(Path("empty.db")).flush();
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("empty.db"), Mode::kReadOnly); }),
              HasSubstr("not a hindsight socialnav store (no meta table)"));
  EXPECT_EQ(SocialNavStore::Open(Path("empty.db"), Mode::kCreate).Count(), 0u);  // created in it
  EXPECT_THROW(SocialNavStore::Open(dir_, Mode::kCreate), IoError);
}

TEST_F(StoreTest, AReadOnlyStoreRefusesWrites) {
  SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
  EXPECT_THROW(store.Put({&Deployments()[0], 1}), IoError);
}

// ---- the file's checks, as the driving store's (storage/sqlite_database.h) --

TEST_F(StoreTest, ATruncatedStoreIsACorruptStore) {
  { SocialNavStore::Open(Path("sn.db"), Mode::kCreate).Put(Deployments()); }
  fs::resize_file(Path("sn.db"), fs::file_size(Path("sn.db")) / 2);
  for (Mode mode : {Mode::kReadOnly, Mode::kReadWrite, Mode::kImmutable}) {
    const std::string what = ErrorOf([&] {
      const SocialNavStore store = SocialNavStore::Open(Path("sn.db"), mode);
      store.GetAll();
    });
    EXPECT_THAT(what, HasSubstr(Path("sn.db") + ": corrupt store ("));
  }
  EXPECT_THROW(SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly).GetAll(), InvalidInput);
}

TEST_F(StoreTest, ANullMetaFormatIsNotAStore) {
  RawSql(Path("sn.db"),
         "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT); "
         "INSERT INTO meta VALUES ('format', NULL);");
  for (Mode mode : {Mode::kReadOnly, Mode::kReadWrite, Mode::kCreate, Mode::kImmutable})
    EXPECT_EQ(ErrorOf([&] { SocialNavStore::Open(Path("sn.db"), mode); }),
              Path("sn.db") + ": not a hindsight socialnav store (meta 'format' is NULL)");
}

TEST_F(StoreTest, AStoreOfANewerVersionIsRefused) {
  SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  RawSql(Path("sn.db"),
         "UPDATE meta SET value = 'hindsight.socialnav/2' WHERE key = 'deployment_format'");
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("sn.db"), Mode::kReadWrite); }),
              HasSubstr("its scenes are 'hindsight.socialnav/2', this hindsight reads and "
                        "writes 'hindsight.socialnav/1'"));
  RawSql(Path("sn.db"),
         "UPDATE meta SET value = 'hindsight.socialnav/1' WHERE key = 'deployment_format';"
         "PRAGMA user_version = 3");
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly); }),
              HasSubstr("user_version = 3: this hindsight writes 0"));
}

TEST_F(StoreTest, ANullInATextColumnIsACorruptStore) {
  { SocialNavStore::Open(Path("sn.db"), Mode::kCreate).Put(Deployments()); }
  RawSql(Path("sn.db"), WithoutConstraints("deployments") +
                            "UPDATE deployments SET json = NULL WHERE id = 'random-0000'");
  {
    const SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
    EXPECT_EQ(ErrorOf([&] { store.Get("random-0000"); }),
              Path("sn.db") + ": corrupt store (json is NULL)");
    EXPECT_THROW(store.GetAll(), InvalidInput);
  }
  RawSql(Path("sn.db"), "UPDATE deployments SET id = NULL WHERE id = 'random-0001'");
  const SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
  EXPECT_EQ(ErrorOf([&] { store.Ids(); }), Path("sn.db") + ": corrupt store (id is NULL)");
  RawSql(Path("sn.db"),
         WithoutConstraints("meta") + "UPDATE meta SET value = NULL WHERE key = 'planner'");
  EXPECT_THAT(ErrorOf([&] { store.Planner(); }), HasSubstr("corrupt store (meta: value is NULL)"));
}

TEST_F(StoreTest, ImmutableOpenReadsAndNeverWrites) {
  { SocialNavStore::Open(Path("sn.db"), Mode::kCreate).Put(Deployments()); }
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kImmutable);
  EXPECT_EQ(store.Count(), 5u);
  EXPECT_EQ(store.Get("case-nominal").id, "case-nominal");
  EXPECT_THROW(store.Put({&Deployments()[0], 1}, /*replace=*/true), IoError);
  EXPECT_FALSE(fs::exists(Path("sn.db") + "-journal"));
}

TEST_F(StoreTest, CreatingWhereThereIsNoFolderNamesItAndLeavesNothing) {
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("no/sn.db"), Mode::kCreate); }),
              HasSubstr("cannot create the store: there is no folder"));
  EXPECT_FALSE(fs::exists(Path("no")));
}

// A store as the code before storage/ wrote it, byte for byte the same
// schema and meta rows, built with raw SQL: it opens, reads and takes more.
TEST_F(StoreTest, AStoreWrittenBeforeTheStorageLayerStillOpens) {
  const std::string document = DeploymentToJson(Deployments()[0]);
  std::string escaped;
  for (char c : document) escaped += c == '\'' ? std::string("''") : std::string(1, c);
  RawSql(Path("old.db"),
         "PRAGMA journal_mode = DELETE;"
         "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
         "CREATE TABLE deployments (ordinal INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE,"
         "                          kind TEXT NOT NULL, json TEXT NOT NULL);"
         "INSERT INTO meta VALUES ('format', 'hindsight.socialnav-store/1'),"
         "                        ('deployment_format', 'hindsight.socialnav/1'),"
         "                        ('planner', 'socialnav-rules');"
         "INSERT INTO deployments (id, kind, json) VALUES ('case-nominal', 'case', '" +
             escaped + "');");
  {
    const SocialNavStore store = SocialNavStore::Open(Path("old.db"), Mode::kReadOnly);
    EXPECT_EQ(store.Ids(), std::vector<std::string>{"case-nominal"});
    EXPECT_EQ(store.Planner(), "socialnav-rules");
    EXPECT_EQ(DeploymentToJson(store.Get("case-nominal")), document);
  }
  SocialNavStore store = SocialNavStore::Open(Path("old.db"), Mode::kReadWrite);
  store.Put({&Deployments()[1], 1});
  EXPECT_EQ(store.Count(), 2u);
  EXPECT_EQ(store.GetAt(1).id, Deployments()[1].id);
}

// ---- the rules the CLI checks before it deploys (hindsight socialnav) -------

TEST_F(StoreTest, CheckPlannerRefusesAnotherPlannersStore) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.CheckPlanner("anything");  // an empty store takes any planner
  store.Put({&Deployments()[0], 1});
  store.CheckPlanner("socialnav-rules");
  EXPECT_EQ(ErrorOf([&] { store.CheckPlanner("vqvae:m.pt"); }),
            Path("sn.db") +
                ": holds deployments of planner \"socialnav-rules\", not \"vqvae:m.pt\": a store "
                "holds one planner's deployments (write to another --out)");
}

TEST_F(StoreTest, FindStoredSetupsKeepsTheSameSetupsAndRefusesOthers) {
  const socialnav::SocialNavRuleSampler planner;
  std::vector<DeploymentSetup> setups = CaseSetups(1);
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put(DeployAll(planner, "socialnav-rules", {setups.data(), 2}, 30, 1, nullptr));

  StoredSetups found = FindStoredSetups(store, setups, 30, /*replace=*/false);
  EXPECT_EQ(found.todo, std::vector<std::size_t>{2});
  ASSERT_EQ(found.kept.size(), 3u);
  EXPECT_EQ(found.kept[0].id, "case-nominal");
  EXPECT_EQ(found.kept[1].id, "case-harmless-misprediction");
  EXPECT_EQ(FindStoredSetups(store, setups, 31, /*replace=*/true).todo,
            (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(ErrorOf([&] { FindStoredSetups(store, setups, 31, /*replace=*/false); }),
            Path("sn.db") +
                ": already holds deployment \"case-nominal\" (and 1 more of this run) simulated "
                "with other options (seed, samples or setup): pass --replace to overwrite, or "
                "write to another --out");
}

TEST_F(StoreTest, GetSomeTakesCasesByNameAndNamesSomeKnownIds) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put(Deployments());
  EXPECT_EQ(store.GetSome({}).size(), 5u);
  const std::vector<SocialNavDeployment> two = store.GetSome({"random-0001", "nominal"});
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].id, "random-0001");
  EXPECT_EQ(two[1].id, "case-nominal");
  EXPECT_EQ(ErrorOf([&] { store.GetSome({"x"}); }),
            Path("sn.db") +
                ": no deployment \"x\" (known: \"case-nominal\", \"case-harmless-misprediction\", "
                "\"case-close-proximity\", \"random-0000\", ... (5 deployments))");
  EXPECT_THAT(ErrorOf([&] { store.GetAt(5); }),
              HasSubstr("no deployment at ordinal 5 (the store holds 5)"));
}

}  // namespace
}  // namespace hindsight::socialnav::study
