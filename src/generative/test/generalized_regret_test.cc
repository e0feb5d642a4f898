#include "generative/generalized_regret.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/random.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

// [S, T, D] samples; row(s, t) gives the D joint values.
JointActionSamples Build(int num_samples, int horizon, std::vector<ActionDim> robot,
                         std::vector<ActionDim> human,
                         const std::function<std::vector<double>(int, int)>& row) {
  JointActionSamples j;
  j.num_samples = num_samples;
  j.horizon = horizon;
  j.robot_dims = std::move(robot);
  j.human_dims = std::move(human);
  for (int s = 0; s < num_samples; ++s) {
    for (int t = 0; t < horizon; ++t) {
      const auto r = row(s, t);
      j.values.insert(j.values.end(), r.begin(), r.end());
    }
  }
  return j;
}

// A constant 1-D trajectory of `horizon` steps.
ActionTrajectory Constant(double value, int horizon, int dims = 1) {
  return ActionTrajectory{horizon, dims, std::vector<double>(horizon * dims, value)};
}

// The social-navigation shape: the human heads left (+0.8 rad) and the robot
// turns right (-0.5 rad/s), or the other way round; S = 200, T = 3.
JointActionSamples Bimodal() {
  Rng rng(3);
  return Build(200, 3, {{"turn_rate_radps", false}}, {{"heading_rad", true}}, [&](int s, int) {
    const bool left = s % 2 == 0;
    return std::vector<double>{rng.Normal(left ? -0.5 : 0.5, 0.05),
                               rng.Normal(left ? 0.8 : -0.8, 0.05)};
  });
}

GeneralizedRegretOptions FixedUnit() {
  GeneralizedRegretOptions o;
  o.kde.bandwidth_rule = BandwidthRule::kFixed;
  o.kde.fixed_bandwidths = {1.0, 1.0};
  o.box_half_width = 1.0;
  return o;
}

TEST(GeneralizedRegretOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(GeneralizedRegretOptions{}.Validate(), "");
  GeneralizedRegretOptions o;
  o.box_half_width = 0.0;
  EXPECT_EQ(o.Validate(), "box_half_width = 0: must be finite and > 0");
  o = {};
  o.box_half_widths = {0.1, NAN};
  EXPECT_EQ(o.Validate(), "box_half_widths[1] = nan: must be finite and > 0");
  o = {};
  o.log_density_floor = -INFINITY;
  EXPECT_EQ(o.Validate(), "log_density_floor = -inf: must be finite");
  o = {};
  o.min_support_probability = -1e-3;
  EXPECT_EQ(o.Validate(), "min_support_probability = -0.001: must be finite and >= 0");
  o = {};
  o.kde.min_bandwidth = NAN;
  EXPECT_EQ(o.Validate(), "kde.min_bandwidth = nan: must be finite and > 0");
  EXPECT_EQ(FixedUnit().Validate(), "");
}

// S = 2 samples (robot, human) = (0, 0), (1, 1), h = 1, delta = 1, the human
// observed at 0 (kde_test.cc works the factors by hand: a = Phi(1) - Phi(-1),
// b = Phi(0) - Phi(-2), c = Phi(3) - Phi(1)). P(robot 0) = (a^2 + b^2)/(a + b)
// = 0.5981626308, P(robot 1) = 2ab/(a + b) = 0.5617767294, P(robot 2) =
// (ac + b^2)/(a + b) = 0.2889445445. Executing robot 1: GRM = (a - b)^2/(a + b)
// = 0.0363859014, best = candidate 0.
TEST(GeneralizedRegretTest, GoldenTwoSampleValueByHand) {
  const auto j = Build(2, 1, {{"u", false}}, {{"v", false}}, [](int s, int) {
    return std::vector<double>{double(s), double(s)};
  });
  const std::vector<ActionTrajectory> candidates = {Constant(0, 1), Constant(1, 1), Constant(2, 1)};
  const auto r =
      ComputeGeneralizedRegret(j, candidates, Constant(1, 1), Constant(0, 1), FixedUnit());
  ASSERT_EQ(r.steps.size(), 1u);
  const auto& st = r.steps[0];
  EXPECT_NEAR(st.grm, 0.03638590136075859, 1e-15);
  EXPECT_EQ(st.best, 0);
  EXPECT_NEAR(st.exec_likelihood, 0.5617767294140740, 1e-15);
  EXPECT_NEAR(st.best_likelihood, 0.5981626307748326, 1e-15);
  ASSERT_EQ(r.candidate_likelihoods.size(), 3u);
  EXPECT_NEAR(r.candidate_likelihoods[2], 0.28894454450670004, 1e-15);
  EXPECT_EQ(r.candidate_likelihoods[1], st.exec_likelihood);
  EXPECT_NEAR(st.human_box_probability, 0.5799696800944534, 1e-15);
  EXPECT_FALSE(st.out_of_support);
  EXPECT_EQ(r.avg, st.grm);
  EXPECT_EQ(r.wst, st.grm);
  EXPECT_EQ(r.avg_in_support, st.grm);
  EXPECT_EQ(r.num_candidates, 3);
  EXPECT_EQ(r.bandwidths, (std::vector<double>{1.0, 1.0}));
  // Per-dimension half widths of 1 are the same box.
  GeneralizedRegretOptions per_dim = FixedUnit();
  per_dim.box_half_width = 0.3;
  per_dim.box_half_widths = {1.0, 1.0};
  EXPECT_EQ(
      ComputeGeneralizedRegret(j, candidates, Constant(1, 1), Constant(0, 1), per_dim).steps[0].grm,
      st.grm);
}

TEST(GeneralizedRegretTest, IsExactlyZeroWhenTheExecutedActionIsTheMostLikely) {
  const JointActionSamples j = Bimodal();
  const std::vector<ActionTrajectory> candidates = RobotTrajectories(j);
  const ActionTrajectory human = Constant(0.8, 3);
  // Find the most likely candidate action per step, then execute it.
  const auto first = ComputeGeneralizedRegret(j, candidates, Constant(0.0, 3), human);
  ActionTrajectory executed = Constant(0.0, 3);
  for (int t = 0; t < 3; ++t) {
    ASSERT_NE(first.steps[t].best, kExecutedIsBest);
    executed.values[t] = candidates[first.steps[t].best].at(t, 0);
  }
  const auto r = ComputeGeneralizedRegret(j, candidates, executed, human);
  for (const auto& st : r.steps) {
    EXPECT_EQ(st.grm, 0.0);
    EXPECT_EQ(st.best, kExecutedIsBest);
    EXPECT_FALSE(st.out_of_support);
  }
  EXPECT_EQ(r.avg, 0.0);
  EXPECT_EQ(r.wst, 0.0);
  // The conditional mode turns right (about -0.5 rad/s) when the human goes left.
  EXPECT_NEAR(executed.values[0], -0.5, 0.1);
  // No candidates: the executed action is the only one.
  EXPECT_EQ(ComputeGeneralizedRegret(j, {}, Constant(3.0, 3), human).wst, 0.0);
}

TEST(GeneralizedRegretTest, MispredictionThatMattersScoresHighAndNamesTheBestCandidate) {
  const JointActionSamples j = Bimodal();
  const auto grid = ConstantActionGrid({{-1.0, -0.5, 0.0, 0.5, 1.0}}, 3);
  // The human went left; the robot turned left too (as if it predicted right).
  const auto wrong = ComputeGeneralizedRegret(j, grid, Constant(0.5, 3), Constant(0.8, 3));
  // The robot reacted correctly.
  const auto right = ComputeGeneralizedRegret(j, grid, Constant(-0.5, 3), Constant(0.8, 3));
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(wrong.steps[t].best, 1) << t;  // -0.5 rad/s
    EXPECT_LT(wrong.steps[t].exec_likelihood, 1e-3);
    // Scott's h (about 0.2 rad/s here) spreads the mode over more than the box.
    EXPECT_GT(wrong.steps[t].grm, 0.3);
    EXPECT_NEAR(wrong.steps[t].grm, wrong.steps[t].best_likelihood, 1e-3);
    EXPECT_EQ(right.steps[t].grm, 0.0);  // the executed action ties grid point 1: executed wins
  }
  EXPECT_GT(wrong.avg, 0.3);
  EXPECT_EQ(right.avg, 0.0);
}

TEST(GeneralizedRegretTest, LogDensityVariantIsNonNegativeZeroAtTheModeAndClipped) {
  const JointActionSamples j = Bimodal();
  const auto grid = ConstantActionGrid({{-1.0, -0.5, 0.0, 0.5, 1.0}}, 3);
  GeneralizedRegretOptions o;
  o.likelihood = RegretLikelihood::kLogDensity;
  const auto at_grid = ComputeGeneralizedRegret(j, grid, Constant(-0.5, 3), Constant(0.8, 3), o);
  EXPECT_EQ(at_grid.wst, 0.0);
  const auto far = ComputeGeneralizedRegret(j, grid, Constant(5.0, 3), Constant(0.8, 3), o);
  for (const auto& st : far.steps) {
    EXPECT_EQ(st.exec_likelihood, -20.0);  // clipped at Trajectron++'s floor
    EXPECT_EQ(st.best, 1);
    EXPECT_GT(st.grm, 20.0);  // the mode's log-density is positive (a narrow kernel)
    EXPECT_NEAR(st.grm, st.best_likelihood + 20.0, 1e-12);
  }
  o.log_density_floor = -5.0;
  EXPECT_EQ(ComputeGeneralizedRegret(j, grid, Constant(5.0, 3), Constant(0.8, 3), o)
                .steps[0]
                .exec_likelihood,
            -5.0);
}

TEST(GeneralizedRegretTest, FlagsStepsWhoseHumanActionIsOutsideTheSupport) {
  // A linear human dimension; at step 1 the observed human is 100 bandwidths away.
  const auto j = Build(3, 3, {{"u", false}}, {{"speed_mps", false}}, [](int s, int t) {
    return std::vector<double>{0.1 * s, 1.0 + 0.1 * s + 0.01 * t};
  });
  GeneralizedRegretOptions o;
  o.kde.bandwidth_rule = BandwidthRule::kFixed;
  o.kde.fixed_bandwidths = {0.1, 0.1};
  ActionTrajectory human = Constant(1.1, 3);
  human.values[1] = 11.0;
  const auto r =
      ComputeGeneralizedRegret(j, {Constant(0.0, 3), Constant(0.2, 3)}, Constant(0.1, 3), human, o);
  EXPECT_FALSE(r.steps[0].out_of_support);
  EXPECT_TRUE(r.steps[1].out_of_support);
  EXPECT_FALSE(r.steps[2].out_of_support);
  EXPECT_EQ(r.steps[1].human_box_probability, 0.0);
  EXPECT_EQ(r.steps[1].grm, 0.0);  // every conditional is 0 by definition
  EXPECT_EQ(r.num_out_of_support, 1);
  EXPECT_TRUE(r.any_out_of_support());
  EXPECT_DOUBLE_EQ(r.avg, (r.steps[0].grm + r.steps[2].grm) / 3.0);
  EXPECT_DOUBLE_EQ(r.avg_in_support, (r.steps[0].grm + r.steps[2].grm) / 2.0);
  EXPECT_EQ(r.wst, std::max(r.steps[0].grm, r.steps[2].grm));
  // Every step out of support: no in-support mean.
  const auto all =
      ComputeGeneralizedRegret(j, {Constant(0.0, 3)}, Constant(0.1, 3), Constant(-50.0, 3), o);
  EXPECT_EQ(all.num_out_of_support, 3);
  EXPECT_TRUE(std::isnan(all.avg_in_support));
  // 8 bandwidths from the nearest sample: P(box) = 5e-16, reachable but below
  // the default 1e-12; with threshold 0 only underflow flags and it is kept.
  human.values[1] = 2.1;
  const auto strict = ComputeGeneralizedRegret(j, {Constant(0.0, 3)}, Constant(0.1, 3), human, o);
  EXPECT_TRUE(strict.steps[1].out_of_support);
  EXPECT_GT(strict.steps[1].human_box_probability, 0.0);
  o.min_support_probability = 0.0;
  const auto lenient = ComputeGeneralizedRegret(j, {Constant(0.0, 3)}, Constant(0.1, 3), human, o);
  EXPECT_FALSE(lenient.steps[1].out_of_support);
}

TEST(GeneralizedRegretTest, PerceptionCaseWithoutHumanDimensions) {
  // docs/method.md §3's second case in miniature: the robot's turn rate under the
  // true condition (obstacle: +0.6 rad/s) and under the sensor's reading.
  // Executed = the mean of the samples under the reading; candidates = the
  // samples under the truth; likelihoods from the truth's KDE.
  Rng rng(5);
  auto draw = [&](double mean) {
    return Build(100, 4, {{"turn_rate_radps", false}}, {},
                 [&](int, int) { return std::vector<double>{rng.Normal(mean, 0.05)}; });
  };
  const JointActionSamples truth = draw(0.6), misread = draw(-0.6), read_right = draw(0.6);
  const ActionTrajectory no_human{4, 0, {}};
  const auto candidates = RobotTrajectories(truth);
  const auto wrong =
      ComputeGeneralizedRegret(truth, candidates, MeanRobotTrajectory(misread), no_human);
  const auto right =
      ComputeGeneralizedRegret(truth, candidates, MeanRobotTrajectory(read_right), no_human);
  EXPECT_GT(wrong.avg, 0.5);
  EXPECT_LT(right.avg, 0.05);
  EXPECT_GE(right.avg, 0.0);
  EXPECT_EQ(wrong.num_out_of_support, 0);
  EXPECT_EQ(wrong.steps[0].human_box_probability, 1.0);
}

TEST(GeneralizedRegretTest, AveragesAreTheMeanAndMaxOfTheSteps) {
  const JointActionSamples j = Bimodal();
  const auto grid = ConstantActionGrid({{-1.0, -0.5, 0.0, 0.5, 1.0}}, 3);
  ActionTrajectory executed{3, 1, {-0.5, 0.0, 0.5}};
  const auto r = ComputeGeneralizedRegret(j, grid, executed, Constant(0.8, 3));
  const double a = r.steps[0].grm, b = r.steps[1].grm, c = r.steps[2].grm;
  EXPECT_EQ(a, 0.0);
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  EXPECT_DOUBLE_EQ(r.avg, (a + b + c) / 3.0);
  EXPECT_EQ(r.wst, c);
}

TEST(GeneralizedRegretTest, ShapeErrorsNameTheArgument) {
  const JointActionSamples j = Bimodal();
  const ActionTrajectory human = Constant(0.8, 3);
  auto message = [&](const std::vector<ActionTrajectory>& candidates,
                     const ActionTrajectory& executed, const ActionTrajectory& observed,
                     const GeneralizedRegretOptions& o = {}) -> std::string {
    try {
      ComputeGeneralizedRegret(j, candidates, executed, observed, o);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({Constant(0, 3), Constant(0, 5)}, Constant(0, 3), human),
            "ComputeGeneralizedRegret: candidates[1].horizon = 5: expected 3");
  EXPECT_EQ(message({}, Constant(0, 3, 2), human),
            "ComputeGeneralizedRegret: executed_robot.dims = 2: expected 1");
  EXPECT_EQ(message({}, Constant(0, 3), ActionTrajectory{3, 1, {0.8, 0.8}}),
            "ComputeGeneralizedRegret: observed_human.values.size() = 2: expected horizon * dims "
            "= 3 * 1 = 3");
  GeneralizedRegretOptions o;
  o.box_half_widths = {0.1, 0.1, 0.1};
  EXPECT_THAT(message({}, Constant(0, 3), human, o),
              HasSubstr("box_half_widths has 3 values: expected one per joint dimension, D = 2"));
  o = {};
  o.box_half_width = -1.0;
  EXPECT_THAT(message({}, Constant(0, 3), human, o),
              HasSubstr("GeneralizedRegretOptions.box_half_width = -1"));
  EXPECT_EQ(message({}, Constant(0, 3), human), "no error");
  JointActionSamples bad = j;
  bad.values.pop_back();
  try {
    ComputeGeneralizedRegret(bad, {}, Constant(0, 3), human);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("ComputeGeneralizedRegret: samples.values.size() = 1199"));
  }
}

}  // namespace
}  // namespace hindsight
