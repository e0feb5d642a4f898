// The learned predictor and users' TorchScript predictors behind the
// Predictor interface (torch-free header). Both featurise the snapshot
// (features.h), run one forward pass for all B candidate plans under
// c10::InferenceMode on one torch thread, and turn the K joint modes back
// into world positions.
//
// TorchScript signature (docs/learned.md):
//   forward(agents: Tensor[N, A, 97], poses: Tensor[N, A, 4], mask: Tensor[N, A] (bool),
//           ego_plan: Tensor[N, H, 5], ego_history: Tensor[N, 66])
//       -> Tuple[Tensor[N, K] (mode logits), Tensor[N, A, K, H, 2] (metres, agent frames)]
// with N = B candidate plans, A humans, H = the plans' horizon.
#pragma once

#include <string>

#include "driving/prediction/predictor.h"

namespace hindsight::learned {

/// A factory of predictors from the checkpoint at `path` (TrainPredictor /
/// FineTune output); the file is read and checked once, here. Predict throws
/// InvalidInput when the scene's dt_s or the plans' horizon differ from the
/// model's. Throws IoError (missing file) / InvalidInput (not a checkpoint).
PredictorFactory MakeLearnedPredictorFactory(const std::string& path);

/// A factory of predictors from a TorchScript module at `path` with the
/// signature above, checked here (loads, has a 5-argument forward). Predict
/// throws InvalidInput when the outputs have the wrong type or shape or hold
/// NaN. Throws IoError (missing file) / InvalidInput (not TorchScript).
PredictorFactory MakeTorchScriptPredictorFactory(const std::string& path);

/// Registers the spec families "learned:<checkpoint>" and
/// "torchscript:<module>" with the predictor registry (idempotent).
void RegisterLearnedPredictors();

}  // namespace hindsight::learned
