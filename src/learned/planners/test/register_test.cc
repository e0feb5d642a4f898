// The "vqvae:<checkpoint>" and "cvae:<checkpoint>" sampler specs.
#include "learned/planners/register.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"
#include "core/test/error_of.h"
#include "generative/sampler_registry.h"
#include "learned/planners/test/trained_models.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::Contains;
using ::testing::HasSubstr;

class RegisterTest : public ::testing::Test {
 protected:
  void SetUp() override { RegisterLearnedSamplers(); }
};

TEST_F(RegisterTest, BothFamiliesAreRegisteredAndRegisteringAgainIsHarmless) {
  RegisterLearnedSamplers();
  EXPECT_THAT(RegisteredSamplers(), Contains("vqvae:"));
  EXPECT_THAT(RegisteredSamplers(), Contains("cvae:"));
}

TEST_F(RegisterTest, SpecLoadsTheCheckpointAndSamplesLikeOpenVqVaeSampler) {
  const auto spec = MakeSampler("vqvae:" + testing::SmallVqVae().path);
  EXPECT_EQ(spec->name(), "vqvae");
  const auto direct = OpenVqVaeSampler(testing::SmallVqVae().path);
  const SamplerContext c = socialnav::SocialNavRuleSampler::ToSamplerContext({0.3, 1});
  Rng a(9), b(9);
  EXPECT_EQ(spec->Sample(c, 20, a).values, direct->Sample(c, 20, b).values);

  const auto cvae = MakeSampler("cvae:" + testing::SmallCvae().path);
  EXPECT_EQ(cvae->name(), "cvae");
  EXPECT_EQ(cvae->horizon(), 8);
}

TEST_F(RegisterTest, MissingArgumentOrFileIsAClearError) {
  EXPECT_EQ(ErrorOf([] { MakeSampler("vqvae"); }),
            "vqvae: needs a checkpoint path, e.g. vqvae:vqvae.pt");
  EXPECT_EQ(ErrorOf([] { MakeSampler("vqvae:"); }),
            "vqvae: needs a checkpoint path, e.g. vqvae:vqvae.pt");
  EXPECT_EQ(ErrorOf([] { MakeSampler("cvae"); }),
            "cvae: needs a checkpoint path, e.g. cvae:cvae.pt");
  EXPECT_THROW(MakeSampler("vqvae"), InvalidInput);
  EXPECT_THROW(MakeSampler("vqvae:/nonexistent-dir/m.pt"), IoError);
  EXPECT_THROW(MakeSampler("cvae:/nonexistent-dir/m.pt"), IoError);
  EXPECT_THAT(ErrorOf([] { MakeSampler("cvae:" + testing::SmallVqVae().path); }),
              HasSubstr("expected \"hindsight.cvae/1\""));
}

}  // namespace
}  // namespace hindsight::learned::planners
