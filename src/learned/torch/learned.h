// The LibTorch implementations behind learned/predictor/backend.h (the plugin's table
// points at these): training, fine-tuning, the parameter groups
// (training.cc) and the learned and TorchScript predictors
// (learned_predictor.cc). Each does what its namesake in learned/predictor/training.h
// or learned/predictor/learned_predictor.h documents.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "driving/prediction/predictor.h"
#include "learned/predictor/training.h"

namespace hindsight::learned::torch_impl {

TrainReport TrainPredictor(const Dataset& train, const Dataset& val, const TrainOptions& options,
                           const std::string& out_path, const EpochCallback& on_epoch,
                           bool show_progress);
TrainReport FineTune(const std::string& base_path, const Dataset& data, const Dataset& val,
                     const FineTuneOptions& options, const std::string& out_path,
                     const EpochCallback& on_epoch, bool show_progress);
std::vector<ParameterGroup> ParameterGroups(const ModelConfig& config);
std::pair<std::int64_t, std::int64_t> CountParameters(const std::string& path,
                                                      const std::string& unfreeze);
PredictorFactory MakeLearnedPredictorFactory(const std::string& path);
PredictorFactory MakeTorchScriptPredictorFactory(const std::string& path);

}  // namespace hindsight::learned::torch_impl
