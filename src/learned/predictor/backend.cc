// The torch-backed functions of training.h and learned_predictor.h: each
// forwards to the LibTorch plugin (backend.h), loaded on first call.
#include "learned/predictor/backend.h"

#include "core/plugin.h"
#include "learned/predictor/learned_predictor.h"
#include "learned/predictor/training.h"

namespace hindsight::learned {

const Backend& TorchBackend(const std::string& feature) {
  return TorchPluginTable<Backend>(kBackendEntry, feature);
}

TrainReport TrainPredictor(const Dataset& train, const Dataset& val, const TrainOptions& options,
                           const std::string& out_path, const EpochCallback& on_epoch,
                           bool show_progress) {
  return TorchBackend("training the learned predictor")
      .train_predictor(train, val, options, out_path, on_epoch, show_progress);
}

TrainReport FineTune(const std::string& base_path, const Dataset& data, const Dataset& val,
                     const FineTuneOptions& options, const std::string& out_path,
                     const EpochCallback& on_epoch, bool show_progress) {
  return TorchBackend("fine-tuning the learned predictor")
      .fine_tune(base_path, data, val, options, out_path, on_epoch, show_progress);
}

std::vector<ParameterGroup> ParameterGroups(const ModelConfig& config) {
  return TorchBackend("the learned predictor's parameter groups").parameter_groups(config);
}

std::pair<std::int64_t, std::int64_t> CountParameters(const std::string& path,
                                                      const std::string& unfreeze) {
  return TorchBackend("reading a learned checkpoint").count_parameters(path, unfreeze);
}

PredictorFactory MakeLearnedPredictorFactory(const std::string& path) {
  return TorchBackend("the learned: predictor").learned_predictor(path);
}

PredictorFactory MakeTorchScriptPredictorFactory(const std::string& path) {
  return TorchBackend("the torchscript: predictor").torchscript_predictor(path);
}

}  // namespace hindsight::learned
