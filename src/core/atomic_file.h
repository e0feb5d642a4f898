// Whole-file writes that a kill cannot leave half done: the text goes to a
// temporary file in the same folder ("<path>.tmp.<pid>"), is flushed and
// fsync'ed, then renamed over `path` (atomic on POSIX file systems).
#pragma once

#include <string>
#include <string_view>

namespace hindsight {

/// Writes `text` to `path` atomically. Throws IoError naming the path (and
/// removes the temporary file) when it cannot be written or renamed.
void WriteFileAtomically(const std::string& path, std::string_view text);

/// The whole content of `path`. Throws IoError naming the path when it
/// cannot be read.
std::string ReadWholeFile(const std::string& path);

}  // namespace hindsight
