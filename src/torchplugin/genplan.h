// The LibTorch implementations behind genplan/backend.h (the plugin's table
// points at these): training the VQ-VAE (vqvae.cc) and the CVAE (cvae.cc).
// Each does what its namesake in genplan/vqvae.h or genplan/cvae.h documents;
// the samplers themselves are vqvae_sampler.h and cvae_sampler.h.
#pragma once

#include <span>
#include <string>

#include "genplan/cvae.h"
#include "genplan/vqvae.h"

namespace hindsight::genplan::torch_impl {

VqVaeTrainReport TrainVqVae(std::span<const socialnav::SocialNavDemo> demos,
                            const socialnav::SocialNavWorld& world,
                            const VqVaeTrainOptions& options, const std::string& out_path,
                            const EpochCallback& on_epoch);
CvaeTrainReport TrainCvae(std::span<const socialnav::PerceptionDemo> demos,
                          const socialnav::PerceptionWorld& world, const CvaeTrainOptions& options,
                          const std::string& out_path, const EpochCallback& on_epoch);

}  // namespace hindsight::genplan::torch_impl
