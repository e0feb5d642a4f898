// One SQLite file of a hindsight format, as the stores of every domain open
// it: the open modes, the checks that the file is of the expected format and
// whole (format and version rows, user_version, truncation), transactions and
// prepared statements whose failures are one line naming the file. The
// stores (driving/io/store.h, socialnav/study/store.h) keep their schemas and
// rows; everything about the file itself lives here.
//
// Every file has a table meta(key TEXT PRIMARY KEY, value TEXT) with the rows
// format = SqliteFileFormat::format and deployment_format =
// SqliteFileFormat::deployment_format. Files use a rollback journal (not
// WAL), so opening read-only never creates or modifies a file.
#pragma once

#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hindsight {

/// How SqliteDatabase::Open opens a file.
enum class OpenMode {
  kReadOnly,   ///< the file must exist and be of the format; nothing is ever written
  kReadWrite,  ///< the file must exist and be of the format
  kCreate,     ///< create the file when missing (or empty), else open it read-write
  /// kReadOnly, and the file is promised not to change while open: SQLite
  /// takes no locks and reads no journal (SQLite's `immutable`), which is how
  /// many processes on a shared file system (NFS, Lustre) read one file
  /// safely. Never open a file this way while something writes it.
  kImmutable,
};

/// What a kind of file is: its names in meta and in messages, and its schema.
struct SqliteFileFormat {
  /// What the file is, in messages: "<path>: not a <kind> (<why>)".
  std::string kind = "hindsight store";
  /// The meta 'format' row of every file of this kind.
  std::string format;
  /// The meta 'deployment_format' row: the format of the documents the file
  /// holds. A file with another value (a newer hindsight's) is refused.
  std::string deployment_format;
  /// The SQL that creates the tables of a new file, meta included (the two
  /// meta rows are inserted after it).
  std::string schema;
  /// Statements run on every writable open, in order: CREATE TABLE IF NOT
  /// EXISTS of the tables added after the first files were written.
  std::vector<std::string> upgrades;
  /// The page size of a new file; 0 keeps SQLite's default.
  int page_size_bytes = 0;
  /// PRAGMA synchronous = NORMAL on writable opens (fewer fsyncs; a power
  /// cut may lose the last transaction, never corrupt the file); else FULL.
  bool synchronous_normal = false;
};

/// A connection to one SQLite file of a SqliteFileFormat. Not thread-safe:
/// one per thread (many read-only connections may read a file at once).
/// Move-only; prepared statements are cached per connection.
class SqliteDatabase {
 public:
  /// Opens the file at `path`. Throws IoError "<path>: no such store file"
  /// when it is missing (every mode but kCreate), "<path>: is a directory,
  /// not a store file", and for kCreate without a folder to create it in, or
  /// in a folder it may not write, an IoError naming the folder; InvalidInput
  /// "<path>: not a <kind> (<why>)" when it is not SQLite, lacks the meta
  /// table or its 'format' row, the row is NULL or another format;
  /// InvalidInput when its documents are of another deployment_format or its
  /// user_version is not 0 (a newer hindsight wrote it), and
  /// "<path>: corrupt store (truncated: ...)" when the file is shorter than
  /// its header says. A file it was to create and could not (a full disk)
  /// leaves nothing behind. A read-only open of a file whose writer was
  /// killed mid-transaction first rolls the journal back where the file is
  /// writable, and says what is needed where it is not.
  static SqliteDatabase Open(const std::filesystem::path& path, OpenMode mode,
                             const SqliteFileFormat& format);

  SqliteDatabase(SqliteDatabase&& other) noexcept;
  SqliteDatabase& operator=(SqliteDatabase&& other) noexcept;
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;
  ~SqliteDatabase();

  /// The path as given to Open, used in messages.
  const std::string& path() const { return path_; }
  /// True when opened kReadOnly or kImmutable.
  bool read_only() const { return read_only_; }
  /// The SQLite handle, for calls this class does not wrap.
  sqlite3* handle() const { return db_; }

  /// Throws the failure `rc` of the last SQLite call while doing `what`
  /// (ThrowSqliteError, sqlite_error.h): InvalidInput for a file that is not
  /// SQLite or is corrupt, IoError otherwise.
  [[noreturn]] void Fail(int rc, std::string_view what) const;
  /// Runs `sql` (any number of statements without results); Fail on error.
  void Exec(const std::string& sql, std::string_view what) const;
  /// True when the file has a table of this name.
  bool HasTable(const std::string& name) const;
  /// The meta row `key`: nullopt when absent. A NULL value is "" with
  /// *is_null set when `is_null` is given, else a corrupt store.
  std::optional<std::string> Meta(const std::string& key, bool* is_null = nullptr) const;
  /// The rowid of the last row inserted through this connection.
  std::int64_t LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }

 private:
  friend class SqliteQuery;
  SqliteDatabase() = default;
  void OpenFile(OpenMode mode, const SqliteFileFormat& format);
  void CheckFormat(const SqliteFileFormat& format) const;

  struct Cached {
    sqlite3_stmt* statement = nullptr;
    bool in_use = false;
  };
  std::string path_;
  std::string kind_;  ///< SqliteFileFormat::kind, for messages
  bool read_only_ = false;
  sqlite3* db_ = nullptr;
  mutable std::map<std::string, Cached, std::less<>> statements_;
};

/// BEGIN ... COMMIT, rolled back when left without Commit (an exception).
class SqliteTransaction {
 public:
  /// `begin` is "BEGIN" (a consistent read) or "BEGIN IMMEDIATE" (a write:
  /// takes the write lock now, so that a check inside sees what it writes
  /// over).
  SqliteTransaction(const SqliteDatabase& db, const char* begin);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void Commit();

 private:
  const SqliteDatabase& db_;
  bool done_ = false;
};

/// One use of a prepared statement: bind, step, read columns. The statement
/// is prepared once per connection and SQL text and reused (a second use of
/// the same SQL while the first is alive prepares its own); it is reset when
/// the use ends, so that no statement keeps the file locked. Column readers
/// check what the column holds: a file edited by hand or written by another
/// program is a corrupt store, InvalidInput "<path>: corrupt store (...)".
class SqliteQuery {
 public:
  /// Prepares `sql`; failures (and those of Bind and Step) say "while <what>".
  SqliteQuery(const SqliteDatabase& db, std::string_view sql,
              std::string_view what = "reading or writing the store");
  ~SqliteQuery();
  SqliteQuery(const SqliteQuery&) = delete;
  SqliteQuery& operator=(const SqliteQuery&) = delete;

  SqliteQuery& Bind(int i, std::int64_t v);
  SqliteQuery& Bind(int i, double v);
  /// Text bound by reference: `v` must outlive the use.
  SqliteQuery& Bind(int i, const std::string& v);
  SqliteQuery& BindNull(int i);
  /// The bytes of `v` as a BLOB (an empty vector is an empty BLOB, not NULL);
  /// `v` must outlive the use.
  template <typename T>
  SqliteQuery& BindArray(int i, const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    return BindBlob(i, v.data(), v.size() * sizeof(T));
  }

  /// Steps once; true when a row is ready.
  bool Step();
  /// Steps a statement that returns no rows.
  void Run();

  /// An INTEGER column (a TEXT or REAL there is a corrupt store).
  std::int64_t Int(int col) const;
  /// An INTEGER column that must fit an int (a count, an index); `what`
  /// names the rows in the message.
  int Int32(int col, const std::string& what) const;
  /// A number (INTEGER or REAL).
  double Real(int col) const;
  bool IsNull(int col) const;
  /// A TEXT column; NULL is a corrupt store ("(<what>: <column> is NULL)").
  /// Test IsNull first where NULL is allowed.
  std::string Text(int col, std::string_view what = {}) const;
  /// Copies a BLOB of `count` values of T into *out (resized); a negative
  /// count or a BLOB of another size is a corrupt store. Compared by
  /// division, so no count can overflow the byte size.
  template <typename T>
  void Array(int col, std::int64_t count, std::vector<T>* out, const std::string& what) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const void* data = sqlite3_column_blob(stmt_, col);  // before column_bytes
    const std::int64_t bytes = sqlite3_column_bytes(stmt_, col);
    constexpr auto kSize = static_cast<std::int64_t>(sizeof(T));
    if (count < 0 || bytes % kSize != 0 || bytes / kSize != count)
      BlobSizeMismatch(what, bytes, count, sizeof(T));
    out->resize(static_cast<std::size_t>(count));
    if (bytes > 0) std::memcpy(out->data(), data, static_cast<std::size_t>(bytes));
  }

 private:
  SqliteQuery& BindBlob(int i, const void* data, std::size_t bytes);
  void Check(int rc) const;
  [[noreturn]] void NotANumber(int col, std::string_view what) const;
  [[noreturn]] void BlobSizeMismatch(const std::string& what, std::int64_t bytes,
                                     std::int64_t count, std::size_t value_bytes) const;

  const SqliteDatabase& db_;
  std::string_view what_;
  sqlite3_stmt* stmt_ = nullptr;
  bool* cached_in_use_ = nullptr;  ///< the cache entry's flag; null for an own statement
};

}  // namespace hindsight
