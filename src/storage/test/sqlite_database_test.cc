#include "storage/sqlite_database.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"
#include "storage/test/raw_sql.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using ::hindsight::testing::ErrorOf;
using ::hindsight::testing::RawSql;
using ::testing::HasSubstr;

SqliteFileFormat TestFormat() {
  SqliteFileFormat f;
  f.kind = "hindsight test store";
  f.format = "hindsight.test-store/1";
  f.deployment_format = "hindsight.test/1";
  f.schema =
      "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
      "CREATE TABLE items (ordinal INTEGER PRIMARY KEY, id TEXT NOT NULL, x REAL, blob BLOB);";
  f.upgrades = {"CREATE TABLE IF NOT EXISTS later (a INTEGER)"};
  return f;
}

class SqliteDatabaseTest : public testing::TempDirTest {
 protected:
  SqliteDatabaseTest() : TempDirTest("hindsight-sqlite") {}
  fs::path Path(const std::string& name) const { return dir_ / name; }
  SqliteDatabase Open(const std::string& name, OpenMode mode) const {
    return SqliteDatabase::Open(Path(name), mode, TestFormat());
  }
  std::string ErrorOfOpen(const std::string& name, OpenMode mode) const {
    return ErrorOf([&] { Open(name, mode); });
  }
};

TEST_F(SqliteDatabaseTest, CreateWritesTheSchemaAndTheMetaRowsOnce) {
  {
    SqliteDatabase db = Open("a.db", OpenMode::kCreate);
    EXPECT_FALSE(db.read_only());
    EXPECT_EQ(db.Meta("format"), "hindsight.test-store/1");
    EXPECT_EQ(db.Meta("deployment_format"), "hindsight.test/1");
    EXPECT_EQ(db.Meta("nosuch"), std::nullopt);
    EXPECT_TRUE(db.HasTable("items"));
    EXPECT_TRUE(db.HasTable("later"));  // the upgrade ran
    SqliteQuery(db, "INSERT INTO items (id, x) VALUES ('a', 1.5)").Run();
  }
  SqliteDatabase again = Open("a.db", OpenMode::kCreate);  // an existing file is opened
  SqliteQuery q(again, "SELECT count(*) FROM items");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int(0), 1);
}

TEST_F(SqliteDatabaseTest, AReadOnlyOpenWritesNothingAndRunsNoUpgrade) {
  RawSql(Path("old.db"),
         "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
         "INSERT INTO meta VALUES ('format', 'hindsight.test-store/1');");
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kImmutable}) {
    SqliteDatabase db = Open("old.db", mode);
    EXPECT_TRUE(db.read_only());
    EXPECT_FALSE(db.HasTable("later"));
    EXPECT_THROW(db.Exec("CREATE TABLE x (a)", "writing"), IoError);
  }
  EXPECT_FALSE(fs::exists(Path("old.db-journal")));
  EXPECT_TRUE(Open("old.db", OpenMode::kReadWrite).HasTable("later"));
}

TEST_F(SqliteDatabaseTest, OpenErrorsNameTheFileAndTheRule) {
  EXPECT_THAT(ErrorOfOpen("none.db", OpenMode::kReadOnly),
              HasSubstr("none.db: no such store file"));
  EXPECT_THAT(ErrorOfOpen("none.db", OpenMode::kImmutable), HasSubstr("no such store file"));
  EXPECT_FALSE(fs::exists(Path("none.db")));
  EXPECT_THAT(ErrorOf([&] { SqliteDatabase::Open(dir_, OpenMode::kCreate, TestFormat()); }),
              HasSubstr("is a directory, not a store file"));
  EXPECT_THAT(ErrorOfOpen("no/folder.db", OpenMode::kCreate),
              HasSubstr("cannot create the store: there is no folder"));

  std::ofstream(Path("text.db")) << "a text file, long enough that SQLite reads it as a header...";
  EXPECT_THAT(ErrorOfOpen("text.db", OpenMode::kReadOnly),
              HasSubstr("text.db: not a hindsight test store ("));
  std::ofstream(Path("empty.db")).flush();
  EXPECT_THAT(ErrorOfOpen("empty.db", OpenMode::kReadOnly),
              HasSubstr("empty.db: not a hindsight test store (no meta table)"));
  RawSql(Path("norow.db"), "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT);");
  EXPECT_THAT(ErrorOfOpen("norow.db", OpenMode::kReadOnly),
              HasSubstr("not a hindsight test store (no 'format' row in meta)"));
  RawSql(Path("norow.db"), "INSERT INTO meta VALUES ('format', NULL)");
  EXPECT_THAT(ErrorOfOpen("norow.db", OpenMode::kReadOnly),
              HasSubstr("not a hindsight test store (meta 'format' is NULL)"));
  RawSql(Path("norow.db"), "UPDATE meta SET value = 'hindsight.store/1'");
  EXPECT_THAT(ErrorOfOpen("norow.db", OpenMode::kReadOnly),
              HasSubstr("not a hindsight test store (format = 'hindsight.store/1', expected "
                        "'hindsight.test-store/1')"));
}

TEST_F(SqliteDatabaseTest, AFileOfANewerVersionIsRefused) {
  Open("a.db", OpenMode::kCreate);
  RawSql(Path("a.db"),
         "UPDATE meta SET value = 'hindsight.test/2' WHERE key = 'deployment_format'");
  EXPECT_THAT(ErrorOfOpen("a.db", OpenMode::kReadOnly),
              HasSubstr("its scenes are 'hindsight.test/2', this hindsight reads and writes "
                        "'hindsight.test/1'"));
  RawSql(Path("a.db"),
         "UPDATE meta SET value = 'hindsight.test/1' WHERE key = 'deployment_format';"
         "PRAGMA user_version = 7");
  EXPECT_THAT(ErrorOfOpen("a.db", OpenMode::kReadWrite),
              HasSubstr("user_version = 7: this hindsight writes 0"));
}

TEST_F(SqliteDatabaseTest, ATruncatedFileIsACorruptStore) {
  {
    SqliteDatabase db = Open("a.db", OpenMode::kCreate);
    const std::string row(20000, 'x');
    for (int i = 0; i < 20; ++i)
      SqliteQuery(db, "INSERT INTO items (id) VALUES (?1)").Bind(1, row).Run();
  }
  // Its last page gone, then half of it: the header says more pages than
  // the file holds (SQLite, reading the header, finds it first, in its own
  // words; CheckFormat's page count catches the files it lets through).
  for (const auto bytes : {fs::file_size(Path("a.db")) - 4096, fs::file_size(Path("a.db")) / 2}) {
    fs::resize_file(Path("a.db"), bytes);
    EXPECT_THAT(ErrorOfOpen("a.db", OpenMode::kReadOnly), HasSubstr("a.db: corrupt store ("));
    EXPECT_THROW(Open("a.db", OpenMode::kReadOnly), InvalidInput);
  }
}

TEST_F(SqliteDatabaseTest, AFailedCreateLeavesNoFile) {
  SqliteFileFormat broken = TestFormat();
  broken.schema = "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT); THIS IS NOT SQL";
  EXPECT_THROW(SqliteDatabase::Open(Path("b.db"), OpenMode::kCreate, broken), Error);
  EXPECT_FALSE(fs::exists(Path("b.db")));
}

TEST_F(SqliteDatabaseTest, ATransactionLeftByAnExceptionRollsBack) {
  SqliteDatabase db = Open("a.db", OpenMode::kCreate);
  EXPECT_THROW(
      {
        SqliteTransaction write(db, "BEGIN IMMEDIATE");
        SqliteQuery(db, "INSERT INTO items (id) VALUES ('a')").Run();
        ThrowInvalid("stop");
      },
      InvalidInput);
  {
    SqliteTransaction write(db, "BEGIN IMMEDIATE");
    SqliteQuery(db, "INSERT INTO items (id) VALUES ('b')").Run();
    write.Commit();
  }
  SqliteQuery q(db, "SELECT group_concat(id) FROM items");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Text(0), "b");
}

TEST_F(SqliteDatabaseTest, ColumnReadersRefuseWhatAColumnMustNotHold) {
  SqliteDatabase db = Open("a.db", OpenMode::kCreate);
  const std::vector<double> values = {1.0, 2.0};
  SqliteQuery(db, "INSERT INTO items (id, x, blob) VALUES ('a', 'text', ?1)")
      .BindArray(1, values)
      .Run();
  SqliteQuery q(db, "SELECT id, x, blob, NULL AS absent FROM items");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Text(0), "a");
  EXPECT_THAT(ErrorOf([&] { q.Real(1); }),
              HasSubstr("corrupt store (x is TEXT 'text', not a number)"));
  EXPECT_THAT(ErrorOf([&] { q.Int(0); }),
              HasSubstr("corrupt store (id is TEXT 'a', not an integer)"));
  EXPECT_THAT(ErrorOf([&] { q.Text(3, "items"); }),
              HasSubstr("corrupt store (items: absent is NULL)"));
  std::vector<double> back;
  q.Array(2, 2, &back, "items blob");
  EXPECT_EQ(back, values);
  EXPECT_THAT(ErrorOf([&] { q.Array(2, 3, &back, "items blob"); }),
              HasSubstr("corrupt store (items blob: 16 bytes for 3 values of 8 bytes)"));
}

TEST_F(SqliteDatabaseTest, AQueryInsideAQueryOfTheSameSqlHasItsOwnStatement) {
  SqliteDatabase db = Open("a.db", OpenMode::kCreate);
  for (const char* id : {"a", "b"})
    SqliteQuery(db, "INSERT INTO items (id) VALUES (?1)").Bind(1, std::string(id)).Run();
  constexpr const char* kSql = "SELECT id FROM items ORDER BY ordinal";
  SqliteQuery outer(db, kSql);
  std::string seen;
  while (outer.Step()) {
    SqliteQuery inner(db, kSql);
    while (inner.Step()) seen += outer.Text(0) + inner.Text(0) + " ";
  }
  EXPECT_EQ(seen, "aa ab ba bb ");
}

TEST_F(SqliteDatabaseTest, SqliteFailuresAreOneLineNamingTheFileAndTheStep) {
  SqliteDatabase db = Open("a.db", OpenMode::kCreate);
  EXPECT_THAT(ErrorOf([&] { SqliteQuery(db, "SELECT * FROM nosuch", "listing things"); }),
              HasSubstr("a.db: SQLite error while listing things: no such table: nosuch"));
}

}  // namespace
}  // namespace hindsight
