// The sampler conformance suite (generative/test/sampler_conformance.h) on
// the social-navigation rule-based sampler, made through the registry as the CLI makes it.
#include <gtest/gtest.h>

#include "generative/sampler_registry.h"
#include "generative/test/sampler_conformance.h"
#include "socialnav/world/register.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::testing {
namespace {

std::shared_ptr<const JointSampler> Registered(const std::string& spec) {
  socialnav::RegisterRuleSamplers();
  return MakeSampler(spec);
}

INSTANTIATE_TEST_SUITE_P(Rules, SamplerConformanceTest,
                         ::testing::Values(SamplerCase{
                             "socialnav_rules",
                             [] { return Registered("socialnav-rules:"); },
                             socialnav::SocialNavRuleSampler::ToSamplerContext({0.4, 1}),
                             {"behaviour_cue", "robot_goal"}}),
                         SamplerCaseName);

}  // namespace
}  // namespace hindsight::testing
