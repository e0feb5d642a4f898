#include "generative/sampler_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

// A sampler whose every value is the given constant.
class ConstantSampler : public JointSampler {
 public:
  explicit ConstantSampler(double value) : value_(value) {}
  std::string name() const override { return "constant"; }
  int horizon() const override { return 2; }
  std::vector<ActionDim> robot_dims() const override { return {{"u", false}}; }
  std::vector<ActionDim> human_dims() const override { return {}; }

 protected:
  JointActionSamples DoSample(const SamplerContext&, int num_samples, Rng&) const override {
    JointActionSamples s;
    s.num_samples = num_samples;
    s.horizon = 2;
    s.robot_dims = robot_dims();
    s.values.assign(static_cast<std::size_t>(num_samples) * 2, value_);
    return s;
  }

 private:
  double value_;
};

TEST(SamplerRegistryTest, MakesRegisteredFamiliesWithTheirArgument) {
  RegisterSampler("testconst", [](const std::string& argument) {
    return std::make_shared<const ConstantSampler>(static_cast<double>(argument.size()));
  });
  Rng rng(1);
  EXPECT_EQ(MakeSampler("testconst:abc")->Sample({}, 1, rng).values[0], 3.0);
  // A bare prefix is the family with an empty argument; ':' may appear in the argument.
  EXPECT_EQ(MakeSampler("testconst")->Sample({}, 1, rng).values[0], 0.0);
  EXPECT_EQ(MakeSampler("testconst:a:b")->Sample({}, 1, rng).values[0], 3.0);
  EXPECT_THAT(RegisteredSamplers(), ::testing::Contains("testconst:"));
}

TEST(SamplerRegistryTest, UnknownAndEmptySpecsNameWhatIsKnown) {
  RegisterSampler("testknown",
                  [](const std::string&) { return std::make_shared<const ConstantSampler>(0.0); });
  EXPECT_THAT(ErrorOf([] { MakeSampler("nope:x.pt"); }),
              HasSubstr("unknown sampler \"nope:x.pt\""));
  EXPECT_THAT(ErrorOf([] { MakeSampler("nope"); }), HasSubstr("testknown:<argument>"));
  EXPECT_THAT(ErrorOf([] { MakeSampler(""); }),
              HasSubstr("sampler spec \"\": must name a sampler"));
  EXPECT_THAT(ErrorOf([] { RegisterSampler("a:b", nullptr); }), HasSubstr("must not contain ':'"));
  EXPECT_THAT(ErrorOf([] { RegisterSampler("", nullptr); }), HasSubstr("must not be empty"));
  EXPECT_THAT(ErrorOf([] { RegisterSampler("x", nullptr); }), HasSubstr("maker is empty"));
}

TEST(SamplerRegistryTest, AMakersErrorReachesTheCaller) {
  RegisterSampler("testthrows",
                  [](const std::string& argument) -> std::shared_ptr<const JointSampler> {
                    ThrowInvalid("no checkpoint '{}'", argument);
                  });
  EXPECT_THAT(ErrorOf([] { MakeSampler("testthrows:m.pt"); }), HasSubstr("no checkpoint 'm.pt'"));
}

}  // namespace
}  // namespace hindsight
