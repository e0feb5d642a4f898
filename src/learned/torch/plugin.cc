// The plugin's entry points (core/plugin.h): its ABI string and one backend
// table per module. The only symbols libhindsight_torch.so exports.
#include "core/plugin.h"

#include <memory>
#include <string>

#include "generative/sampler.h"
#include "learned/planners/backend.h"
#include "learned/predictor/backend.h"
#include "learned/torch/cvae_sampler.h"
#include "learned/torch/genplan.h"
#include "learned/torch/learned.h"
#include "learned/torch/vqvae_sampler.h"

#define HINDSIGHT_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

HINDSIGHT_PLUGIN_EXPORT const char* hindsight_torch_plugin_abi() {
  static const std::string abi = hindsight::TorchPluginAbi();
  return abi.c_str();
}

HINDSIGHT_PLUGIN_EXPORT const hindsight::learned::Backend* hindsight_learned_backend() {
  namespace impl = hindsight::learned::torch_impl;
  static const hindsight::learned::Backend table = {
      impl::TrainPredictor,
      impl::FineTune,
      impl::ParameterGroups,
      impl::CountParameters,
      impl::MakeLearnedPredictorFactory,
      impl::MakeTorchScriptPredictorFactory,
  };
  return &table;
}

HINDSIGHT_PLUGIN_EXPORT const hindsight::learned::planners::Backend* hindsight_planners_backend() {
  namespace planners = hindsight::learned::planners;
  using Sampler = std::shared_ptr<const hindsight::JointSampler>;
  static const planners::Backend table = {
      planners::torch_impl::TrainVqVae,
      planners::torch_impl::TrainCvae,
      [](const std::string& path) -> Sampler {
        return std::make_shared<const planners::VqVaeSampler>(path);
      },
      [](const std::string& path) -> Sampler {
        return std::make_shared<const planners::CvaeSampler>(path);
      },
  };
  return &table;
}
