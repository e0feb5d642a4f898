// The failure-list file: the ids of a failure set, one per line in rank
// order, as `hindsight mine --out` writes it and `hindsight finetune
// --scenes` (and eval-predictor) read it. Readers also take hand-written
// lists: blank lines and lines starting with '#' are skipped, and trailing
// spaces and '\r' (a list saved on Windows) are dropped.
#pragma once

#include <string>
#include <vector>

namespace hindsight {

/// Writes `ids`, one per line, to `path` atomically (storage/atomic_file.h).
/// Throws InvalidInput "<path>: id "<id>": <rule>" for an id that would not
/// read back as itself (empty, starting with '#', ending in a space, holding
/// a line break), before anything is written, and IoError naming `path` when
/// it cannot be written.
void WriteFailureList(const std::string& path, const std::vector<std::string>& ids);

/// The ids of the failure-list file at `path`, in file order (possibly none:
/// the caller says whether that is an error). Throws IoError
/// "<path>: cannot read" when it cannot be read.
std::vector<std::string> ReadFailureList(const std::string& path);

}  // namespace hindsight
