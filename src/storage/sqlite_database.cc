#include "storage/sqlite_database.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <limits>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "storage/sqlite_error.h"

namespace hindsight {
namespace {

// A writer killed inside a transaction leaves a hot journal, which only a
// connection that may write rolls back: a read-only one fails with
// SQLITE_READONLY_ROLLBACK. So a reader first lets a short-lived read-write
// connection roll it back (its first read does), where the file is
// writable; where it is not, the read-only open reports it (Fail).
void RollBackHotJournal(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::file_size(path + "-journal", ec) == 0 || ec) return;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) ==
      SQLITE_OK) {
    sqlite3_busy_timeout(db, 10000);
    sqlite3_exec(db, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
  }
  sqlite3_close(db);
}

// The URI that opens `path` immutable: no locks, no journal, every odd byte
// escaped.
std::string ImmutableUri(const std::string& path) {
  std::string name = "file:";
  for (const unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_')
      name += static_cast<char>(c);
    else
      name += fmt::format("%{:02X}", c);
  }
  return name + "?immutable=1";
}

// The single integer a PRAGMA returns, 0 when it returns none.
std::int64_t PragmaValue(sqlite3* db, const char* pragma) {
  sqlite3_stmt* s = nullptr;
  std::int64_t value = 0;
  if (sqlite3_prepare_v2(db, pragma, -1, &s, nullptr) == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW)
    value = sqlite3_column_int64(s, 0);
  sqlite3_finalize(s);
  return value;
}

}  // namespace

SqliteDatabase SqliteDatabase::Open(const std::filesystem::path& path, OpenMode mode,
                                    const SqliteFileFormat& format) {
  SqliteDatabase db;
  db.path_ = path.string();
  db.kind_ = format.kind;
  db.read_only_ = mode == OpenMode::kReadOnly || mode == OpenMode::kImmutable;
  std::error_code ec;
  if (mode != OpenMode::kCreate && !std::filesystem::exists(path, ec))
    ThrowIo("{}: no such store file", db.path_);
  if (std::filesystem::is_directory(path, ec))
    ThrowIo("{}: is a directory, not a store file", db.path_);
  if (mode == OpenMode::kCreate && !std::filesystem::exists(path, ec)) {
    const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
    if (!std::filesystem::is_directory(folder, ec))
      ThrowIo("{}: cannot create the store: there is no folder {}", db.path_, folder.string());
    if (::access(folder.c_str(), W_OK) != 0)
      ThrowIo("{}: cannot create the store in {} ({})", db.path_, folder.string(),
              std::strerror(errno));
  }
  if (db.read_only_) RollBackHotJournal(db.path_);
  const bool creating = mode == OpenMode::kCreate && !std::filesystem::exists(path, ec);
  try {
    db.OpenFile(mode, format);
  } catch (const Error&) {
    // A file this call was to create and could not (a full disk): no empty
    // file is left behind to be taken for a store.
    db = SqliteDatabase();  // closed first
    std::error_code ignored;
    if (creating && std::filesystem::file_size(path, ignored) == 0) {
      std::filesystem::remove(path, ignored);
      std::filesystem::remove(path.string() + "-journal", ignored);
    }
    throw;
  }
  return db;
}

void SqliteDatabase::OpenFile(OpenMode mode, const SqliteFileFormat& format) {
  int flags = SQLITE_OPEN_NOMUTEX;
  flags |= read_only_ ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (mode == OpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  std::string name = path_;
  if (mode == OpenMode::kImmutable) {
    flags |= SQLITE_OPEN_URI;
    name = ImmutableUri(path_);
  }
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) Fail(rc, "opening");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, 10000);  // wait for another connection's write

  if (mode == OpenMode::kCreate) {
    // page_size must be set before the first table exists (no effect on a
    // file that has tables). The count and the schema share one write
    // transaction: two processes creating one file at once (two imports)
    // create it once.
    if (format.page_size_bytes > 0)
      Exec(fmt::format("PRAGMA page_size = {}", format.page_size_bytes), "creating");
    Exec("PRAGMA journal_mode = DELETE", "creating");
    SqliteTransaction create(*this, "BEGIN IMMEDIATE");
    bool empty = false;
    {
      SqliteQuery q(*this, "SELECT count(*) FROM sqlite_master", "opening");
      empty = q.Step() && q.Int(0) == 0;
    }
    if (empty) {
      Exec(format.schema, "creating the schema");
      SqliteQuery q(*this, "INSERT INTO meta VALUES ('format', ?1), ('deployment_format', ?2)",
                    "creating the schema");
      q.Bind(1, format.format).Bind(2, format.deployment_format).Run();
    }
    create.Commit();
  }
  CheckFormat(format);
  if (!read_only_) {
    Exec(format.synchronous_normal ? "PRAGMA synchronous = NORMAL" : "PRAGMA synchronous = FULL",
         "opening");
    for (const std::string& sql : format.upgrades) Exec(sql, "opening");
  }
}

void SqliteDatabase::CheckFormat(const SqliteFileFormat& format) const {
  {  // The meta table, before any of its rows: a file without it is no store.
    sqlite3_stmt* probe = nullptr;
    const int rc =
        sqlite3_prepare_v2(db_, "SELECT value FROM meta WHERE key = 'format'", -1, &probe, nullptr);
    sqlite3_finalize(probe);
    if ((rc & 0xff) == SQLITE_ERROR)
      ThrowInvalid("{}: not a {} (no meta table)", path_, format.kind);
    if (rc != SQLITE_OK) Fail(rc, "reading the meta table");
  }
  bool is_null = false;
  const std::optional<std::string> found = Meta("format", &is_null);
  if (!found) ThrowInvalid("{}: not a {} (no 'format' row in meta)", path_, format.kind);
  if (is_null) ThrowInvalid("{}: not a {} (meta 'format' is NULL)", path_, format.kind);
  if (*found != format.format)
    ThrowInvalid("{}: not a {} (format = '{}', expected '{}')", path_, format.kind, *found,
                 format.format);

  // A file written by a newer hindsight: its documents are in a format this
  // build does not know, and appending to it would mix two versions.
  if (const auto documents = Meta("deployment_format", &is_null);
      documents && (is_null || *documents != format.deployment_format))
    ThrowInvalid(
        "{}: its scenes are '{}', this hindsight reads and writes '{}' (a newer version wrote "
        "the store?)",
        path_, is_null ? "NULL" : *documents, format.deployment_format);
  if (const std::int64_t user_version = PragmaValue(db_, "PRAGMA user_version"); user_version != 0)
    ThrowInvalid(
        "{}: user_version = {}: this hindsight writes 0 (a newer version, or another program, "
        "wrote the store)",
        path_, user_version);

  // A truncated file: the header promises more pages than the file holds.
  const std::int64_t page_count = PragmaValue(db_, "PRAGMA page_count");
  const std::int64_t page_size = PragmaValue(db_, "PRAGMA page_size");
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path_, ec);
  if (!ec && static_cast<std::int64_t>(file_bytes) < page_count * page_size)
    ThrowInvalid("{}: corrupt store (truncated: {} bytes, the header says {} pages of {} bytes)",
                 path_, file_bytes, page_count, page_size);
}

SqliteDatabase::SqliteDatabase(SqliteDatabase&& other) noexcept
    : path_(std::move(other.path_)),
      kind_(std::move(other.kind_)),
      read_only_(other.read_only_),
      db_(std::exchange(other.db_, nullptr)),
      statements_(std::move(other.statements_)) {
  other.statements_.clear();
}

SqliteDatabase& SqliteDatabase::operator=(SqliteDatabase&& other) noexcept {
  // What this held goes with `other`, closed when it is destroyed.
  std::swap(path_, other.path_);
  std::swap(kind_, other.kind_);
  std::swap(read_only_, other.read_only_);
  std::swap(db_, other.db_);
  std::swap(statements_, other.statements_);
  return *this;
}

SqliteDatabase::~SqliteDatabase() {
  for (auto& [sql, cached] : statements_) sqlite3_finalize(cached.statement);
  statements_.clear();
  sqlite3_close_v2(db_);
  db_ = nullptr;
}

void SqliteDatabase::Fail(int rc, std::string_view what) const {
  if (rc == SQLITE_READONLY_ROLLBACK)
    ThrowIo(
        "{}: a write was interrupted (a killed import or simulate) and its journal ({}-journal) "
        "must be rolled back, which needs write access to the store's file and folder",
        path_, path_);
  ThrowSqliteError(db_, rc, path_, what, kind_);
}

void SqliteDatabase::Exec(const std::string& sql, std::string_view what) const {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) Fail(rc, what);
}

bool SqliteDatabase::HasTable(const std::string& name) const {
  SqliteQuery q(*this, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1",
                "reading the schema");
  return q.Bind(1, name).Step();
}

std::optional<std::string> SqliteDatabase::Meta(const std::string& key, bool* is_null) const {
  SqliteQuery q(*this, "SELECT value FROM meta WHERE key = ?1", "reading the meta table");
  if (is_null != nullptr) *is_null = false;
  if (!q.Bind(1, key).Step()) return std::nullopt;
  if (is_null != nullptr && q.IsNull(0)) {
    *is_null = true;
    return std::string();
  }
  return q.Text(0, "meta");  // NULL without is_null: a corrupt store
}

// ---- SqliteTransaction -------------------------------------------------------

SqliteTransaction::SqliteTransaction(const SqliteDatabase& db, const char* begin) : db_(db) {
  db.Exec(begin, "beginning a transaction");
}

SqliteTransaction::~SqliteTransaction() {
  if (!done_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteTransaction::Commit() {
  db_.Exec("COMMIT", "committing");
  done_ = true;
}

// ---- SqliteQuery -------------------------------------------------------------

SqliteQuery::SqliteQuery(const SqliteDatabase& db, std::string_view sql, std::string_view what)
    : db_(db), what_(what) {
  auto it = db.statements_.find(sql);
  if (it == db.statements_.end()) {
    sqlite3_stmt* s = nullptr;
    const int rc = sqlite3_prepare_v3(db.db_, sql.data(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &s, nullptr);
    if (rc != SQLITE_OK) db.Fail(rc, what);
    it = db.statements_.emplace(std::string(sql), SqliteDatabase::Cached{s, false}).first;
  }
  if (!it->second.in_use) {
    stmt_ = it->second.statement;
    cached_in_use_ = &it->second.in_use;
    *cached_in_use_ = true;
  } else {  // the cached one is busy (a query inside a query of the same SQL)
    const int rc =
        sqlite3_prepare_v2(db.db_, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
    if (rc != SQLITE_OK) db.Fail(rc, what);
  }
}

SqliteQuery::~SqliteQuery() {
  if (cached_in_use_ == nullptr) {
    sqlite3_finalize(stmt_);
    return;
  }
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  *cached_in_use_ = false;
}

void SqliteQuery::Check(int rc) const {
  if (rc != SQLITE_OK) db_.Fail(rc, what_);
}

SqliteQuery& SqliteQuery::Bind(int i, std::int64_t v) {
  Check(sqlite3_bind_int64(stmt_, i, v));
  return *this;
}

SqliteQuery& SqliteQuery::Bind(int i, double v) {
  Check(sqlite3_bind_double(stmt_, i, v));
  return *this;
}

SqliteQuery& SqliteQuery::Bind(int i, const std::string& v) {
  Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_STATIC));
  return *this;
}

SqliteQuery& SqliteQuery::BindNull(int i) {
  Check(sqlite3_bind_null(stmt_, i));
  return *this;
}

SqliteQuery& SqliteQuery::BindBlob(int i, const void* data, std::size_t bytes) {
  if (bytes == 0)
    Check(sqlite3_bind_zeroblob(stmt_, i, 0));
  else
    Check(sqlite3_bind_blob64(stmt_, i, data, bytes, SQLITE_STATIC));
  return *this;
}

bool SqliteQuery::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) db_.Fail(rc, what_);
  return false;
}

void SqliteQuery::Run() {
  if (Step()) db_.Fail(SQLITE_MISUSE, "running a statement that returned rows");
}

// Numeric columns must hold numbers: SQLite converts a TEXT value silently
// (a text dt_s read as 0), so a file edited by hand says so.
std::int64_t SqliteQuery::Int(int col) const {
  if (sqlite3_column_type(stmt_, col) != SQLITE_INTEGER) NotANumber(col, "an integer");
  return sqlite3_column_int64(stmt_, col);
}

int SqliteQuery::Int32(int col, const std::string& what) const {
  const std::int64_t v = Int(col);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    ThrowInvalid("{}: corrupt store ({}: {} = {} is out of range)", db_.path(), what,
                 sqlite3_column_name(stmt_, col), v);
  return static_cast<int>(v);
}

double SqliteQuery::Real(int col) const {
  const int type = sqlite3_column_type(stmt_, col);
  if (type != SQLITE_FLOAT && type != SQLITE_INTEGER) NotANumber(col, "a number");
  return sqlite3_column_double(stmt_, col);
}

bool SqliteQuery::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

std::string SqliteQuery::Text(int col, std::string_view what) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  if (p == nullptr)
    ThrowInvalid("{}: corrupt store ({}{}{} is NULL)", db_.path(), what, what.empty() ? "" : ": ",
                 sqlite3_column_name(stmt_, col));
  return std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
}

void SqliteQuery::NotANumber(int col, std::string_view what) const {
  const int type = sqlite3_column_type(stmt_, col);
  const char* kinds[] = {"", "INTEGER", "REAL", "TEXT", "BLOB", "NULL"};
  ThrowInvalid(
      "{}: corrupt store ({} is {}{}, not {})", db_.path(), sqlite3_column_name(stmt_, col),
      type >= 1 && type <= 5 ? kinds[type] : "?",
      type == SQLITE_TEXT
          ? fmt::format(" '{}'", reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col)))
          : std::string(),
      what);
}

void SqliteQuery::BlobSizeMismatch(const std::string& what, std::int64_t bytes, std::int64_t count,
                                   std::size_t value_bytes) const {
  ThrowInvalid("{}: corrupt store ({}: {} bytes for {} values of {} bytes)", db_.path(), what,
               bytes, count, value_bytes);
}

}  // namespace hindsight
