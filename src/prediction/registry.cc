#include "prediction/registry.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "prediction/constant_velocity.h"
#include "prediction/idm_rollout.h"

namespace hindsight {
namespace {

struct Builtin {
  const char* name;
  PredictorFactory (*make)();
};

PredictorFactory MakeCv() {
  return [] { return std::make_unique<ConstantVelocityPredictor>(); };
}

PredictorFactory MakeIdm() {
  return [] { return std::make_unique<IdmRolloutPredictor>(); };
}

constexpr Builtin kBuiltins[] = {{"cv", &MakeCv}, {"idm", &MakeIdm}};

// The registered prefixes, behind one mutex (registration may race with
// lookups from worker threads).
struct Registry {
  std::mutex mutex;
  std::map<std::string, PredictorMaker> makers;
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

const Builtin* FindBuiltin(const std::string& name) {
  for (const Builtin& b : kBuiltins) {
    if (name == b.name) return &b;
  }
  return nullptr;
}

}  // namespace

std::vector<std::string> RegisteredPredictors() {
  std::vector<std::string> names;
  for (const Builtin& b : kBuiltins) names.emplace_back(b.name);
  std::sort(names.begin(), names.end());
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [prefix, maker] : r.makers) names.push_back(prefix + ":");
  return names;
}

void RegisterPredictor(const std::string& prefix, PredictorMaker maker) {
  if (prefix.empty()) ThrowInvalid("predictor prefix \"\": must not be empty");
  if (prefix.find(':') != std::string::npos)
    ThrowInvalid("predictor prefix \"{}\": must not contain ':'", prefix);
  if (FindBuiltin(prefix) != nullptr)
    ThrowInvalid("predictor prefix \"{}\": is a built-in predictor name", prefix);
  if (!maker) ThrowInvalid("predictor prefix \"{}\": maker is empty", prefix);
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.makers[prefix] = std::move(maker);
}

PredictorFactory MakePredictorFactory(const std::string& spec) {
  if (const Builtin* b = FindBuiltin(spec)) return b->make();
  const std::size_t colon = spec.find(':');
  if (colon != std::string::npos) {
    PredictorMaker maker;
    {
      Registry& r = TheRegistry();
      std::lock_guard<std::mutex> lock(r.mutex);
      const auto it = r.makers.find(spec.substr(0, colon));
      if (it != r.makers.end()) maker = it->second;
    }
    // Called outside the lock: a maker may load a model or register others.
    if (maker) {
      PredictorFactory factory = maker(spec.substr(colon + 1));
      HINDSIGHT_CHECK(static_cast<bool>(factory));
      return factory;
    }
  }
  std::vector<std::string> known = RegisteredPredictors();
  for (std::string& k : known) {
    if (k.back() == ':') k += "<argument>";
  }
  ThrowInvalid("unknown predictor \"{}\" (known: {})", spec, fmt::join(known, ", "));
}

}  // namespace hindsight
