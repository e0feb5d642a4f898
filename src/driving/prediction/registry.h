// Predictors by name ("spec"), so the CLI, the closed loop and the logs name
// a predictor with one string. Built in: "cv" (ConstantVelocityPredictor) and
// "idm" (IdmRolloutPredictor with default options). Other modules add
// families of specs "<prefix>:<argument>" with RegisterPredictor, e.g. the
// learned predictor registers "learned" so that "learned:base.pt" makes
// a predictor from the checkpoint base.pt.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "driving/prediction/predictor.h"

namespace hindsight {

/// Makes the factory of the predictor named by `spec`: "cv", "idm", or
/// "<prefix>:<argument>" for a registered prefix (split at the first ':';
/// the argument may be empty and may contain ':'). The factory may be called
/// from several threads, one predictor per call. Throws InvalidInput for an
/// unknown spec: `unknown predictor "x" (known: cv, idm, learned:<argument>)`,
/// and whatever the registered maker throws for its argument.
PredictorFactory MakePredictorFactory(const std::string& spec);

/// Makes a factory from the argument of a "<prefix>:<argument>" spec.
using PredictorMaker = std::function<PredictorFactory(const std::string& argument)>;

/// Registers the spec family "<prefix>:<argument>". `prefix` must be
/// non-empty, contain no ':' and not be a built-in name ("cv", "idm"); else
/// InvalidInput. Registering a prefix again replaces its maker (so a module's
/// registration function may run more than once). Thread-safe.
void RegisterPredictor(const std::string& prefix, PredictorMaker maker);

/// The known specs, sorted: the built-in names, then "<prefix>:" for each
/// registered prefix.
std::vector<std::string> RegisteredPredictors();

}  // namespace hindsight
