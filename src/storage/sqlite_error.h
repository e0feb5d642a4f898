// SQLite failures as the library's one-line errors, shared by the stores
// (driving/io/store.h, socialnav/study/store.h).
#pragma once

#include <string>
#include <string_view>

struct sqlite3;

namespace hindsight {

/// SQLite's message for the last call on `db` (for `rc` when `db` is null),
/// on one line: a line break (a malformed schema quotes its SQL text) becomes
/// a space.
std::string SqliteMessage(sqlite3* db, int rc);

/// Throws the failure `rc` of the last SQLite call on `db` while doing
/// `what`: InvalidInput "<path>: not a <kind> (<message>)" for a file that is
/// not SQLite, InvalidInput "<path>: corrupt store (<message>) while <what>"
/// for a corrupt one (the content is bad), IoError
/// "<path>: SQLite error while <what>: <message>" otherwise.
[[noreturn]] void ThrowSqliteError(sqlite3* db, int rc, const std::string& path,
                                   std::string_view what, std::string_view kind);

}  // namespace hindsight
