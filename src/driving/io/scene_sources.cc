#include "driving/io/scene_sources.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>

#include "core/error.h"
#include "driving/io/deployment_json.h"
#include "driving/io/store.h"

namespace hindsight {
namespace {

// Scenes of several inputs: stores stream one scene at a time (a connection
// per worker), JSON files are held in memory.
class MultiSource : public SceneSource {
 public:
  struct Entry {
    int store = -1;          // index into store_paths_, or -1 for an in-memory scene
    std::string id;          // scene id within the store
    std::size_t memory = 0;  // index into memory_
  };

  std::size_t size() const override { return entries_.size(); }
  std::string name() const override { return name_; }
  std::string Origin(std::size_t index) const override {
    const Entry& e = entries_[index];
    return e.store >= 0 ? store_paths_[e.store] : memory_origin_[e.memory];
  }
  std::vector<double> Costs() const override { return costs_; }
  void SetWorkers(int workers) override {
    connections_.clear();
    connections_.resize(static_cast<std::size_t>(workers));
  }
  Deployment Load(std::size_t index, int worker) override {
    const Entry& e = entries_[index];
    if (e.store < 0) return memory_[e.memory];
    auto& slots = connections_[static_cast<std::size_t>(worker)];
    if (slots.size() < store_paths_.size()) slots.resize(store_paths_.size());
    auto& conn = slots[static_cast<std::size_t>(e.store)];
    if (!conn) {
      conn = std::make_unique<DeploymentStore>(DeploymentStore::Open(store_paths_[e.store], mode_));
    }
    return conn->Get(e.id);
  }

  explicit MultiSource(DeploymentStore::Mode mode) : mode_(mode) {}

  void AddStore(const std::string& path) {
    const auto store = DeploymentStore::Open(path, mode_);
    const int s = static_cast<int>(store_paths_.size());
    store_paths_.push_back(path);
    for (auto& id : store.Ids()) {
      NoteId(id, path);
      entries_.push_back({s, id, 0});
    }
    const std::vector<double> costs = store.Costs();
    costs_.insert(costs_.end(), costs.begin(), costs.end());
    AddName(path);
  }
  void AddFile(const std::string& path) {
    DeploymentFileReader reader(path);
    Deployment d;
    while (reader.Next(&d)) {
      NoteId(d.scene, path);
      entries_.push_back({-1, d.scene, memory_.size()});
      memory_origin_.push_back(path);
      double cost = 0.0;
      for (const Replan& r : d.replans) cost += static_cast<double>(r.num_candidates) * r.horizon;
      costs_.push_back(cost * static_cast<double>(std::max<std::size_t>(d.agents.size(), 1) - 1));
      memory_.push_back(std::move(d));
    }
    AddName(path);
  }

 private:
  void AddName(const std::string& path) { name_ += (name_.empty() ? "" : " ") + path; }
  // Scene ids key the score table: each may appear once over all inputs.
  void NoteId(const std::string& id, const std::string& path) {
    const auto [it, inserted] = seen_.emplace(id, path);
    if (!inserted) {
      ThrowInvalid("{}: scene \"{}\" is already in {}: scene ids must be unique across inputs",
                   path, id, it->second);
    }
  }

  DeploymentStore::Mode mode_;
  std::map<std::string, std::string> seen_;  // scene id -> input it came from
  std::vector<double> costs_;                // Costs(), one per entry
  std::string name_;
  std::vector<Entry> entries_;
  std::vector<std::string> store_paths_;
  std::vector<Deployment> memory_;
  std::vector<std::string> memory_origin_;  // file of each in-memory scene
  std::vector<std::vector<std::unique_ptr<DeploymentStore>>> connections_;  // [worker][store]
};

}  // namespace

bool IsSqliteFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, sizeof header);
  return in.gcount() == 16 && std::memcmp(header, "SQLite format 3", 16) == 0;
}

std::unique_ptr<SceneSource> OpenSceneSource(const std::vector<std::string>& inputs,
                                             bool immutable) {
  auto source = std::make_unique<MultiSource>(immutable ? DeploymentStore::Mode::kImmutable
                                                        : DeploymentStore::Mode::kReadOnly);
  for (const auto& path : inputs) {
    std::ifstream probe(path);
    if (!probe) ThrowIo("{}: cannot open: {}", path, std::strerror(errno));
    const bool by_name = path.ends_with(".db") || path.ends_with(".sqlite");
    if (IsSqliteFile(path) || by_name) {
      source->AddStore(path);
    } else {
      source->AddFile(path);
    }
  }
  return source;
}

}  // namespace hindsight
