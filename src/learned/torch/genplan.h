// The LibTorch implementations behind learned/planners/backend.h (the plugin's table
// points at these): training the VQ-VAE (vqvae.cc) and the CVAE (cvae.cc).
// Each does what its namesake in learned/planners/vqvae.h or learned/planners/cvae.h documents;
// the samplers themselves are vqvae_sampler.h and cvae_sampler.h.
#pragma once

#include <span>
#include <string>

#include "learned/planners/cvae.h"
#include "learned/planners/vqvae.h"

namespace hindsight::learned::planners::torch_impl {

VqVaeTrainReport TrainVqVae(std::span<const socialnav::SocialNavDemo> demos,
                            const socialnav::SocialNavWorld& world,
                            const VqVaeTrainOptions& options, const std::string& out_path,
                            const EpochCallback& on_epoch);
CvaeTrainReport TrainCvae(std::span<const perception::PerceptionDemo> demos,
                          const perception::PerceptionWorld& world, const CvaeTrainOptions& options,
                          const std::string& out_path, const EpochCallback& on_epoch);

}  // namespace hindsight::learned::planners::torch_impl
