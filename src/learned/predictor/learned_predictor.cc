// The "learned:" and "torchscript:" predictor specs (learned_predictor.h).
// Registering them loads nothing: the LibTorch plugin is loaded when a spec
// is first made into a factory (backend.cc).
#include "learned/predictor/learned_predictor.h"

#include <string>

#include "driving/prediction/registry.h"

namespace hindsight::learned {

void RegisterLearnedPredictors() {
  RegisterPredictor("learned",
                    [](const std::string& arg) { return MakeLearnedPredictorFactory(arg); });
  RegisterPredictor("torchscript",
                    [](const std::string& arg) { return MakeTorchScriptPredictorFactory(arg); });
}

}  // namespace hindsight::learned
