#include "driving/prediction/registry.h"

#include <memory>

#include "core/spec_registry.h"
#include "driving/prediction/constant_velocity.h"
#include "driving/prediction/idm_rollout.h"

namespace hindsight {
namespace {

SpecRegistry<PredictorFactory>& TheRegistry() {
  static SpecRegistry<PredictorFactory> registry(
      "predictor", {{"cv",
                     [](const std::string&) -> PredictorFactory {
                       return [] { return std::make_unique<ConstantVelocityPredictor>(); };
                     }},
                    {"idm", [](const std::string&) -> PredictorFactory {
                       return [] { return std::make_unique<IdmRolloutPredictor>(); };
                     }}});
  return registry;
}

}  // namespace

std::vector<std::string> RegisteredPredictors() { return TheRegistry().Names(); }

void RegisterPredictor(const std::string& prefix, PredictorMaker maker) {
  TheRegistry().Register(prefix, std::move(maker));
}

PredictorFactory MakePredictorFactory(const std::string& spec) {
  PredictorFactory factory = TheRegistry().Make(spec);
  HINDSIGHT_CHECK(static_cast<bool>(factory));
  return factory;
}

}  // namespace hindsight
