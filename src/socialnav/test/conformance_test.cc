// The sampler conformance suite (generative/test/sampler_conformance.h) on
// the two rule-based samplers, made through the registry as the CLI makes them.
#include <gtest/gtest.h>

#include "generative/sampler_registry.h"
#include "generative/test/sampler_conformance.h"
#include "socialnav/perception.h"
#include "socialnav/register.h"
#include "socialnav/rule_based.h"

namespace hindsight::testing {
namespace {

std::shared_ptr<const JointSampler> Registered(const std::string& spec) {
  socialnav::RegisterRuleSamplers();
  return MakeSampler(spec);
}

INSTANTIATE_TEST_SUITE_P(
    Rules, SamplerConformanceTest,
    ::testing::Values(SamplerCase{"socialnav_rules",
                                  [] { return Registered("socialnav-rules:"); },
                                  socialnav::SocialNavRuleSampler::ToSamplerContext({0.4, 1}),
                                  {"behaviour_cue", "robot_goal"}},
                      SamplerCase{"perception_rules",
                                  [] { return Registered("perception-rules:"); },
                                  socialnav::PerceptionRuleSampler::ToSamplerContext(true),
                                  {"sensor_bit"}}),
    SamplerCaseName);

}  // namespace
}  // namespace hindsight::testing
