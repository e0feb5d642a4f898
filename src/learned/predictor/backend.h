// What the LibTorch plugin (core/plugin.h, src/learned/torch/) implements for
// this module: a table of plain function pointers, one per torch-backed
// function of training.h and learned_predictor.h, which call it. The plugin
// returns the table from its entry point kBackendEntry; the table's shape is
// part of the plugin ABI (core/plugin.h: bump its number when this changes).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "driving/prediction/predictor.h"
#include "learned/predictor/dataset.h"
#include "learned/predictor/model_config.h"
#include "learned/predictor/training.h"

namespace hindsight::learned {

struct Backend {
  TrainReport (*train_predictor)(const Dataset& train, const Dataset& val,
                                 const TrainOptions& options, const std::string& out_path,
                                 const EpochCallback& on_epoch, bool show_progress);
  TrainReport (*fine_tune)(const std::string& base_path, const Dataset& data, const Dataset& val,
                           const FineTuneOptions& options, const std::string& out_path,
                           const EpochCallback& on_epoch, bool show_progress);
  std::vector<ParameterGroup> (*parameter_groups)(const ModelConfig& config);
  std::pair<std::int64_t, std::int64_t> (*count_parameters)(const std::string& path,
                                                            const std::string& unfreeze);
  PredictorFactory (*learned_predictor)(const std::string& path);
  PredictorFactory (*torchscript_predictor)(const std::string& path);
};

/// The plugin's `extern "C" const Backend* hindsight_learned_backend()`.
inline constexpr const char* kBackendEntry = "hindsight_learned_backend";

/// The plugin's table (loads the plugin on first use). Throws Unavailable
/// (core/error.h) naming `feature` when there is no plugin.
const Backend& TorchBackend(const std::string& feature);

}  // namespace hindsight::learned
