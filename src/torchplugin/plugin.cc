// The plugin's entry points (core/plugin.h): its ABI string and one backend
// table per module. The only symbols libhindsight_torch.so exports.
#include "core/plugin.h"

#include <memory>
#include <string>

#include "generative/sampler.h"
#include "genplan/backend.h"
#include "learned/backend.h"
#include "torchplugin/cvae_sampler.h"
#include "torchplugin/genplan.h"
#include "torchplugin/learned.h"
#include "torchplugin/vqvae_sampler.h"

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

HINDSIGHT_PLUGIN_EXPORT const hindsight::genplan::Backend* hindsight_genplan_backend() {
  namespace genplan = hindsight::genplan;
  using Sampler = std::shared_ptr<const hindsight::JointSampler>;
  static const genplan::Backend table = {
      genplan::torch_impl::TrainVqVae,
      genplan::torch_impl::TrainCvae,
      [](const std::string& path) -> Sampler {
        return std::make_shared<const genplan::VqVaeSampler>(path);
      },
      [](const std::string& path) -> Sampler {
        return std::make_shared<const genplan::CvaeSampler>(path);
      },
  };
  return &table;
}
