// The sampler conformance suite (generative/test/sampler_conformance.h) on
// the perception world's rule-based sampler, made through the registry as the
// CLI makes it.
#include <gtest/gtest.h>

#include "generative/sampler_registry.h"
#include "generative/test/sampler_conformance.h"
#include "perception/register.h"
#include "perception/world.h"

namespace hindsight::testing {
namespace {

INSTANTIATE_TEST_SUITE_P(Rules, SamplerConformanceTest,
                         ::testing::Values(SamplerCase{
                             "perception_rules",
                             [] {
                               perception::RegisterRuleSamplers();
                               return MakeSampler("perception-rules:");
                             },
                             perception::PerceptionRuleSampler::ToSamplerContext(true),
                             {"sensor_bit"}}),
                         SamplerCaseName);

}  // namespace
}  // namespace hindsight::testing
