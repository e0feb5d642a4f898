#include "generative/sampler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

// S = 2, T = 3, D = 1 robot + 1 human; value = 100 s + 10 t + d.
JointActionSamples Small() {
  JointActionSamples j;
  j.num_samples = 2;
  j.horizon = 3;
  j.robot_dims = {{"turn_rate_radps", false}};
  j.human_dims = {{"heading_rad", true}};
  for (int s = 0; s < 2; ++s) {
    for (int t = 0; t < 3; ++t) {
      for (int d = 0; d < 2; ++d) j.values.push_back(100 * s + 10 * t + d);
    }
  }
  return j;
}

TEST(JointActionSamplesTest, WellFormedBatchIsValidAndIndexedSampleMajor) {
  const JointActionSamples j = Small();
  EXPECT_EQ(j.Validate(), "");
  EXPECT_EQ(j.dims(), 2);
  EXPECT_EQ(j.at(1, 2, 1), 121.0);
  EXPECT_EQ(j.at(0, 1, 0), 10.0);
  const auto r = j.row(1, 1);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], 110.0);
  EXPECT_EQ(r[1], 111.0);
  EXPECT_EQ(j.dim(1).name, "heading_rad");
  EXPECT_TRUE(j.dim(1).is_angle);
}

TEST(JointActionSamplesTest, WrongValuesSizeNamesTheFieldAndTheExpectedShape) {
  JointActionSamples j = Small();
  j.values.resize(10);
  EXPECT_EQ(j.Validate(),
            "values.size() = 10: expected num_samples * horizon * dims = 2 * 3 * 2 = 12");
}

TEST(JointActionSamplesTest, NonFiniteValueNamesSampleStepAndDimension) {
  JointActionSamples j = Small();
  j.values[(1 * 3 + 0) * 2 + 1] = std::nan("");
  EXPECT_EQ(j.Validate(), "values[s=1, t=0, d=1 'heading_rad'] = nan: must be finite");
}

TEST(JointActionSamplesTest, DegenerateShapesAndNamesAreRejected) {
  JointActionSamples j = Small();
  j.num_samples = 0;
  EXPECT_EQ(j.Validate(), "num_samples = 0: must be >= 1");
  j = Small();
  j.horizon = -1;
  EXPECT_EQ(j.Validate(), "horizon = -1: must be >= 1");
  j = Small();
  j.robot_dims.clear();
  EXPECT_THAT(j.Validate(), HasSubstr("robot_dims is empty"));
  j = Small();
  j.human_dims[0].name = "turn_rate_radps";
  EXPECT_EQ(j.Validate(), "human_dims[0].name = 'turn_rate_radps': duplicate dimension name");
  j = Small();
  j.robot_dims[0].name.clear();
  EXPECT_EQ(j.Validate(), "robot_dims[0].name is empty");
}

TEST(JointActionSamplesTest, NoHumanDimensionsIsValid) {
  JointActionSamples j;
  j.num_samples = 1;
  j.horizon = 2;
  j.robot_dims = {{"u", false}};
  j.values = {0.1, 0.2};
  EXPECT_EQ(j.Validate(), "");
  EXPECT_EQ(j.num_human_dims(), 0);
}

TEST(ActionTrajectoryTest, ValidateNamesTheFieldAndTheExpectedShape) {
  const ActionTrajectory a{2, 1, {0.0, 1.0}};
  EXPECT_EQ(a.Validate("executed_robot", 2, 1), "");
  EXPECT_EQ(a.Validate("candidates[2]", 6, 1), "candidates[2].horizon = 2: expected 6");
  EXPECT_EQ(a.Validate("observed_human", 2, 3), "observed_human.dims = 1: expected 3");
  const ActionTrajectory short_values{2, 1, {0.0}};
  EXPECT_EQ(short_values.Validate("x", 2, 1),
            "x.values.size() = 1: expected horizon * dims = 2 * 1 = 2");
  const ActionTrajectory inf{2, 1, {0.0, INFINITY}};
  EXPECT_EQ(inf.Validate("x", 2, 1), "x.values[t=1, d=0] = inf: must be finite");
  EXPECT_EQ(a.step(1)[0], 1.0);
  EXPECT_EQ(a.at(0, 0), 0.0);
}

TEST(SamplerContextTest, SetReplacesFindAndGetReadAndMissingKeyIsNamed) {
  SamplerContext c;
  c.Set("behaviour_cue", 0.2).Set("robot_goal", 1).Set("behaviour_cue", 0.4);
  ASSERT_EQ(c.values.size(), 2u);
  EXPECT_EQ(c.values[0].first, "behaviour_cue");
  EXPECT_EQ(c.Get("behaviour_cue"), 0.4);
  EXPECT_EQ(c.Find("robot_goal"), 1.0);
  EXPECT_FALSE(c.Find("sensor_bit").has_value());
  try {
    c.Get("sensor_bit");
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "SamplerContext: no value 'sensor_bit' (has: behaviour_cue, robot_goal)");
  }
  EXPECT_EQ(c.Validate(), "");
}

TEST(SamplerContextTest, ValidateRejectsDuplicatesEmptyNamesAndNonFiniteValues) {
  SamplerContext c;
  c.values = {{"a", 1.0}, {"a", 2.0}};
  EXPECT_EQ(c.Validate(), "values[1].name = 'a': duplicate");
  c.values = {{"", 1.0}};
  EXPECT_EQ(c.Validate(), "values[0].name is empty");
  c.values = {{"cue", NAN}};
  EXPECT_EQ(c.Validate(), "values[0] 'cue' = nan: must be finite");
}

// A Gaussian sampler: robot action ~ N(cue, 0.1), human heading ~ N(-cue, 0.1);
// `broken` returns one step too few (a model of the wrong horizon).
class FakeSampler : public JointSampler {
 public:
  explicit FakeSampler(bool broken = false) : broken_(broken) {}
  std::string name() const override { return "fake"; }
  int horizon() const override { return 3; }
  std::vector<ActionDim> robot_dims() const override { return {{"u_radps", false}}; }
  std::vector<ActionDim> human_dims() const override { return {{"heading_rad", true}}; }

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override {
    const double cue = context.Get("cue");
    JointActionSamples j;
    j.num_samples = num_samples;
    j.horizon = broken_ ? 2 : 3;
    j.robot_dims = robot_dims();
    j.human_dims = human_dims();
    for (int i = 0; i < num_samples * j.horizon; ++i) {
      j.values.push_back(rng.Normal(cue, 0.1));
      j.values.push_back(rng.Normal(-cue, 0.1));
    }
    return j;
  }

 private:
  bool broken_;
};

TEST(JointSamplerTest, SameSeedReplaysBitForBit) {
  const FakeSampler sampler;
  SamplerContext c;
  c.Set("cue", 0.3);
  Rng a(7), b(7), other(8);
  const JointActionSamples x = sampler.Sample(c, 5, a);
  const JointActionSamples y = sampler.Sample(c, 5, b);
  const JointActionSamples z = sampler.Sample(c, 5, other);
  EXPECT_EQ(x.values, y.values);
  EXPECT_NE(x.values, z.values);
  EXPECT_EQ(x.num_samples, 5);
  EXPECT_EQ(x.Validate(), "");
}

TEST(JointSamplerTest, RejectsBadRequestsAndShapesOfABrokenImplementation) {
  const FakeSampler sampler;
  SamplerContext c;
  c.Set("cue", 0.3);
  Rng rng(1);
  EXPECT_THROW(
      {
        try {
          sampler.Sample(c, 0, rng);
        } catch (const InvalidInput& e) {
          EXPECT_STREQ(e.what(), "sampler 'fake': num_samples = 0: must be >= 1");
          throw;
        }
      },
      InvalidInput);
  SamplerContext bad;
  bad.Set("cue", NAN);
  EXPECT_THROW(sampler.Sample(bad, 3, rng), InvalidInput);
  EXPECT_THROW(sampler.Sample(SamplerContext{}, 3, rng), InvalidInput);  // no "cue"
  const FakeSampler broken(true);
  try {
    broken.Sample(c, 3, rng);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "sampler 'fake' returned horizon = 2: expected horizon() = 3");
  }
}

TEST(RobotTrajectoriesTest, ExtractsTheRobotPartOfEverySample) {
  const auto r = RobotTrajectories(Small());
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].horizon, 3);
  EXPECT_EQ(r[1].dims, 1);
  EXPECT_EQ(r[1].values, (std::vector<double>{100, 110, 120}));
}

TEST(MeanRobotTrajectoryTest, LinearMeanAndCircularMeanAcrossPi) {
  JointActionSamples j;
  j.num_samples = 2;
  j.horizon = 1;
  j.robot_dims = {{"speed_mps", false}, {"heading_rad", true}};
  j.values = {1.0, kPi - 0.1, 2.0, -kPi + 0.1};
  const ActionTrajectory m = MeanRobotTrajectory(j);
  ASSERT_EQ(m.dims, 2);
  EXPECT_DOUBLE_EQ(m.at(0, 0), 1.5);
  // The arithmetic mean would be 0; the circular mean is +-pi.
  EXPECT_NEAR(std::abs(m.at(0, 1)), kPi, 1e-12);
  JointActionSamples bad = j;
  bad.values.pop_back();
  EXPECT_THROW(MeanRobotTrajectory(bad), InvalidInput);
}

TEST(ConstantActionGridTest, CartesianProductLastDimensionFastest) {
  const auto g = ConstantActionGrid({{-1.0, 1.0}, {0.0, 0.5, 1.0}}, 2);
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g[0].values, (std::vector<double>{-1.0, 0.0, -1.0, 0.0}));
  EXPECT_EQ(g[1].values, (std::vector<double>{-1.0, 0.5, -1.0, 0.5}));
  EXPECT_EQ(g[5].values, (std::vector<double>{1.0, 1.0, 1.0, 1.0}));
  EXPECT_EQ(g[3].Validate("g", 2, 2), "");
}

TEST(ConstantActionGridTest, RejectsDegenerateGrids) {
  EXPECT_THROW(ConstantActionGrid({{0.0}}, 0), InvalidInput);
  EXPECT_THROW(ConstantActionGrid({}, 3), InvalidInput);
  EXPECT_THROW(ConstantActionGrid({{0.0}, {}}, 3), InvalidInput);
  EXPECT_THROW(ConstantActionGrid({{NAN}}, 3), InvalidInput);
  EXPECT_EQ(ConstantActionGrid({{0.25}}, 3).size(), 1u);
}

}  // namespace
}  // namespace hindsight
