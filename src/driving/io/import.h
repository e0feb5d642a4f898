// Import of `hindsight.deployment/1` files into a deployment store, in two
// passes so that a bad input never leaves a half-imported store:
//   1. CheckImportInputs reads and validates every scene of every input
//      (format, ValidateScene, the caller's extra check, scene ids unique
//      across all inputs) without opening the store;
//   2. WriteImport writes the scenes, one transaction each, skipping ids the
//      store already holds unless `replace`.
// Memory holds one scene at a time (plus the ids): inputs are read twice.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "driving/log/deployment.h"

namespace hindsight {

/// Extra validation of one scene that the caller supplies (e.g. that its
/// reward is registered, which io cannot know); throws InvalidInput to reject
/// the scene. `origin` is where the scene came from, as messages name it
/// ("demo.jsonl:4", or the path of a single-document file).
using SceneCheck = std::function<void(const Deployment& d, const std::string& origin)>;

/// What pass 1 found: every scene of the inputs, valid, ids unique.
struct ImportPlan {
  struct Scene {
    std::string id;
    std::string origin;  ///< "demo.jsonl:4" or "one.json"
  };
  std::vector<std::string> inputs;  ///< the files, in the order given
  std::vector<Scene> scenes;        ///< in input order
};

/// What WriteImport did; added + skipped + replaced = the plan's scenes.
struct ImportSummary {
  std::size_t added = 0;     ///< new ids, written
  std::size_t skipped = 0;   ///< ids already stored, left alone (replace = false)
  std::size_t replaced = 0;  ///< ids already stored, overwritten (replace = true)
};

/// Pass 1: reads every scene of `inputs` (files of one JSON document or JSON
/// Lines) and validates it completely, then calls `check` (may be empty).
/// Touches no store. Throws InvalidInput for a bad scene, for a check that
/// fails, and for a scene id seen twice, within or across inputs:
///   `b.jsonl:3: scene "x": duplicate scene id (also at a.jsonl:1)`;
/// IoError when an input cannot be read.
ImportPlan CheckImportInputs(const std::vector<std::string>& inputs, const SceneCheck& check);

/// Pass 2: opens (creating when missing) the store at `store_path` and writes
/// the plan's scenes in order, one transaction each: an id already stored is
/// skipped, or with `replace` overwritten in place. `progress` (may be null)
/// advances once per scene. Throws like DeploymentStore::Open / Put, and
/// IoError when an input no longer holds the scenes the plan found in it
/// (it changed between the passes); scenes written before a failure stay.
ImportSummary WriteImport(const ImportPlan& plan, const std::string& store_path, bool replace,
                          Progress* progress);

/// Both passes: CheckImportInputs, then WriteImport without progress.
ImportSummary ImportFiles(const std::vector<std::string>& inputs, const std::string& store_path,
                          bool replace, const SceneCheck& check);

}  // namespace hindsight
