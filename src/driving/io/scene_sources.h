// Scene sources over files and stores: what `hindsight score` (and later the
// trainers) stream over.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "driving/log/scene_source.h"

namespace hindsight {

/// True when the file at `path` starts with the SQLite header.
bool IsSqliteFile(const std::string& path);

/// Opens inputs — deployment stores, or JSON / JSON Lines files of
/// hindsight.deployment/1 — as one source, scenes in the order given. Stores
/// are streamed scene by scene with one read-only connection per worker;
/// JSON files are parsed (and validated) up front and held in memory.
/// A file is a store when it has the SQLite header or ends in .db / .sqlite.
/// Throws IoError when an input cannot be opened, InvalidInput when one is
/// not a store nor a valid log.
/// `immutable` opens the stores DeploymentStore::Mode::kImmutable (many
/// processes on a shared file system; nothing may write them meanwhile).
std::unique_ptr<SceneSource> OpenSceneSource(const std::vector<std::string>& inputs,
                                             bool immutable = false);

}  // namespace hindsight
