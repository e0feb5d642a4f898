// Registers the learned generative planners as named samplers
// (generative/sampler_registry.h): "vqvae:<checkpoint>" (OpenVqVaeSampler,
// vqvae.h) and "cvae:<checkpoint>" (OpenCvaeSampler, cvae.h), from the
// LibTorch plugin when first made (core/plugin.h). The maker loads
// the checkpoint once and returns one shared, immutable sampler for every
// worker; an empty argument is an InvalidInput ("vqvae: needs a checkpoint
// path, e.g. vqvae:vqvae.pt"), a missing file an IoError, a broken one an
// InvalidInput naming the path. Call once at start-up (again is harmless).
#pragma once

namespace hindsight::learned::planners {

void RegisterLearnedSamplers();

}  // namespace hindsight::learned::planners
