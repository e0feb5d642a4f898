#include "storage/sqlite_error.h"

#include <sqlite3.h>

#include <algorithm>

#include "core/error.h"

namespace hindsight {

std::string SqliteMessage(sqlite3* db, int rc) {
  std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::replace_if(
      message.begin(), message.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return message;
}

void ThrowSqliteError(sqlite3* db, int rc, const std::string& path, std::string_view what,
                      std::string_view kind) {
  const std::string message = SqliteMessage(db, rc);
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
      ThrowInvalid("{}: not a {} ({})", path, kind, message);
    case SQLITE_CORRUPT:
      ThrowInvalid("{}: corrupt store ({}) while {}", path, message, what);
    default:
      ThrowIo("{}: SQLite error while {}: {}", path, what, message);
  }
}

}  // namespace hindsight
