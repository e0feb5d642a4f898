// The torch-backed functions of vqvae.h and cvae.h: each forwards to the
// LibTorch plugin (backend.h), loaded on first call.
#include "learned/planners/backend.h"

#include "core/plugin.h"

namespace hindsight::learned::planners {

const Backend& TorchBackend(const std::string& feature) {
  return TorchPluginTable<Backend>(kBackendEntry, feature);
}

VqVaeTrainReport TrainVqVae(std::span<const socialnav::SocialNavDemo> demos,
                            const socialnav::SocialNavWorld& world,
                            const VqVaeTrainOptions& options, const std::string& out_path,
                            const EpochCallback& on_epoch) {
  return TorchBackend("training the VQ-VAE").train_vqvae(demos, world, options, out_path, on_epoch);
}

CvaeTrainReport TrainCvae(std::span<const perception::PerceptionDemo> demos,
                          const perception::PerceptionWorld& world, const CvaeTrainOptions& options,
                          const std::string& out_path, const EpochCallback& on_epoch) {
  return TorchBackend("training the CVAE").train_cvae(demos, world, options, out_path, on_epoch);
}

std::shared_ptr<const JointSampler> OpenVqVaeSampler(const std::string& checkpoint_path) {
  return TorchBackend("the vqvae: sampler").open_vqvae(checkpoint_path);
}

std::shared_ptr<const JointSampler> OpenCvaeSampler(const std::string& checkpoint_path) {
  return TorchBackend("the cvae: sampler").open_cvae(checkpoint_path);
}

}  // namespace hindsight::learned::planners
