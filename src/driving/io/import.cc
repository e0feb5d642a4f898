#include "driving/io/import.h"

#include <unordered_map>

#include "core/error.h"
#include "driving/io/deployment_json.h"
#include "driving/io/store.h"

namespace hindsight {

ImportPlan CheckImportInputs(const std::vector<std::string>& inputs, const SceneCheck& check) {
  ImportPlan plan;
  plan.inputs = inputs;
  std::unordered_map<std::string, std::size_t> first_seen;  // id -> index in plan.scenes
  for (const std::string& path : inputs) {
    DeploymentFileReader reader(path);
    Deployment d;
    while (reader.Next(&d)) {
      if (const auto it = first_seen.find(d.scene); it != first_seen.end())
        ThrowInvalid("{}: scene \"{}\": duplicate scene id (also at {})", reader.origin(), d.scene,
                     plan.scenes[it->second].origin);
      if (check) check(d, reader.origin());
      first_seen.emplace(d.scene, plan.scenes.size());
      plan.scenes.push_back({d.scene, reader.origin()});
    }
  }
  return plan;
}

ImportSummary WriteImport(const ImportPlan& plan, const std::string& store_path, bool replace,
                          Progress* progress) {
  auto store = DeploymentStore::Open(store_path, DeploymentStore::Mode::kCreate);
  ImportSummary summary;
  std::size_t next = 0;  // index in plan.scenes of the scene expected next
  for (const std::string& path : plan.inputs) {
    DeploymentFileReader reader(path);
    Deployment d;
    while (reader.Next(&d)) {
      if (next >= plan.scenes.size() || plan.scenes[next].id != d.scene)
        ThrowIo("{}: scene \"{}\": the file changed while it was imported (expected {})",
                reader.origin(), d.scene,
                next < plan.scenes.size() ? "scene \"" + plan.scenes[next].id + "\""
                                          : "no more scenes");
      ++next;
      if (replace) {
        (store.Has(d.scene) ? summary.replaced : summary.added) += 1;
        store.Put(d, /*replace=*/true);
      } else if (store.PutIfAbsent(d)) {  // race-free next to another import
        ++summary.added;
      } else {
        ++summary.skipped;
      }
      if (progress != nullptr) progress->Advance();
    }
  }
  if (next != plan.scenes.size())
    ThrowIo("{}: the inputs changed while they were imported: {} scenes checked, {} found",
            store_path, plan.scenes.size(), next);
  return summary;
}

ImportSummary ImportFiles(const std::vector<std::string>& inputs, const std::string& store_path,
                          bool replace, const SceneCheck& check) {
  return WriteImport(CheckImportInputs(inputs, check), store_path, replace, nullptr);
}

}  // namespace hindsight
