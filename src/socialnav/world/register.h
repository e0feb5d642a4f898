// Registers the social-navigation rule-based generator as a named sampler
// (generative/sampler_registry.h): "socialnav-rules" (SocialNavRuleSampler,
// default world and options; no argument). The perception world's is in
// perception/register.h. Call once at start-up (again is harmless).
#pragma once

namespace hindsight::socialnav {

void RegisterRuleSamplers();

}  // namespace hindsight::socialnav
