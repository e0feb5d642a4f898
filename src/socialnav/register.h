// Registers the rule-based generators as named samplers
// (generative/sampler_registry.h): "socialnav-rules" (SocialNavRuleSampler,
// default world and options) and "perception-rules" (PerceptionRuleSampler).
// Both take no argument. Call once at start-up (again is harmless).
#pragma once

namespace hindsight::socialnav {

void RegisterRuleSamplers();

}  // namespace hindsight::socialnav
