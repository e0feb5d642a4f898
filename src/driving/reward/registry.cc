#include <algorithm>
#include <map>
#include <mutex>

#include "core/error.h"
#include "driving/reward/reward.h"
#include "driving/reward/tpp.h"

namespace hindsight {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, RewardFactory> factories;
};

Registry& GetRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    r->factories["tpp"] = [](const std::vector<std::pair<std::string, double>>& params,
                             const std::string& source) -> std::unique_ptr<Reward> {
      return std::make_unique<TppReward>(TppParams::FromList(params, source));
    };
    return r;
  }();
  return *registry;
}

}  // namespace

const char* RewardPrecisionName(RewardPrecision p) {
  switch (p) {
    case RewardPrecision::kFloat32:
      return "float32";
    case RewardPrecision::kFloat64:
      return "float64";
    case RewardPrecision::kReference:
      return "reference";
  }
  return "?";
}

void Reward::EvaluateAt(RewardPrecision precision, const RewardContext& ctx,
                        std::span<const State> candidates, std::span<double> rewards) const {
  switch (precision) {
    case RewardPrecision::kFloat32:
      return EvaluateFloat32(ctx, candidates, rewards);
    case RewardPrecision::kFloat64:
      return Evaluate(ctx, candidates, rewards);
    case RewardPrecision::kReference:
      return EvaluateExact(ctx, candidates, rewards);
  }
}

void RegisterReward(const std::string& name, RewardFactory factory) {
  auto& r = GetRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> RegisteredRewards() {
  auto& r = GetRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Reward> CreateReward(const std::string& name,
                                     const std::vector<std::pair<std::string, double>>& params,
                                     const std::string& source) {
  RewardFactory factory;
  {
    auto& r = GetRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.factories.find(name);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const auto& n : RegisteredRewards()) known += (known.empty() ? "" : ", ") + n;
    ThrowInvalid("{}: reward.name = \"{}\": not a registered reward (registered: {})", source, name,
                 known);
  }
  return factory(params, source);
}

}  // namespace hindsight
