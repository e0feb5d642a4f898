// The sampler conformance suite (generative/test/sampler_conformance.h) on
// the VQ-VAE and CVAE samplers, loaded from tiny models trained for it
// (learned/planners/test/trained_models.h: the contract does not need a good model,
// and each test runs in its own process).
#include "generative/test/sampler_conformance.h"

#include <gtest/gtest.h>

#include <memory>

#include "learned/planners/test/trained_models.h"
#include "learned/torch/cvae_sampler.h"
#include "learned/torch/vqvae_sampler.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::SamplerCase;
using ::hindsight::testing::SamplerCaseName;
using ::hindsight::testing::SamplerConformanceTest;

INSTANTIATE_TEST_SUITE_P(
    Torch, SamplerConformanceTest,
    ::testing::Values(
        SamplerCase{"vqvae",
                    [] { return std::make_shared<const VqVaeSampler>(testing::TinyVqVaePath()); },
                    socialnav::SocialNavRuleSampler::ToSamplerContext({0.4, 1}),
                    {"behaviour_cue", "robot_goal"}},
        SamplerCase{"cvae",
                    [] { return std::make_shared<const CvaeSampler>(testing::TinyCvaePath()); },
                    perception::PerceptionRuleSampler::ToSamplerContext(true),
                    {"sensor_bit"}}),
    SamplerCaseName);

}  // namespace
}  // namespace hindsight::learned::planners
