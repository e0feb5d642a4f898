// Test helpers shared by the stores' tests: edit a SQLite file behind the
// store's back, as a user with the sqlite3 shell or another program would.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>

namespace hindsight::testing {

/// Runs `sql` (any number of statements) on the file with a plain SQLite
/// connection; a failure fails the test.
inline void RawSql(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
      << sql << ": " << (error != nullptr ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

/// SQL that recreates `table` without its NOT NULL constraints (CREATE
/// TABLE AS copies the columns only), so that NULLs can be written into it.
inline std::string WithoutConstraints(const std::string& table) {
  return fmt::format(
      "CREATE TABLE t AS SELECT * FROM {0}; DROP TABLE {0}; "
      "ALTER TABLE t RENAME TO {0};",
      table);
}

}  // namespace hindsight::testing
