// The perception world's rule sampler as a sampler spec (generative/sampler_registry.h).
#pragma once

namespace hindsight::perception {

/// Registers "perception-rules" (PerceptionRuleSampler, no argument). Idempotent.
void RegisterRuleSamplers();

}  // namespace hindsight::perception
