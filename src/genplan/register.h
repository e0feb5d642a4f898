// Registers the learned generative planners as named samplers
// (generative/sampler_registry.h): "vqvae:<checkpoint>" and
// "cvae:<checkpoint>". Call once at start-up (again is harmless).
#pragma once

namespace hindsight::genplan {

void RegisterLearnedSamplers();

}  // namespace hindsight::genplan
