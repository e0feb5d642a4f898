#include "perception/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/test/error_of.h"
#include "generative/generalized_regret.h"

namespace hindsight::perception {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(PerceptionWorldOptionsTest, DefaultsAreValidAndUnitSpeedDubins) {
  const PerceptionWorldOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.robot.motion, Motion::kDubins);
  EXPECT_EQ(o.robot.speed_mps, 1.0);  // ẋ = cos θ, ẏ = sin θ
  EXPECT_NO_THROW(PerceptionWorld{o});
}

TEST(PerceptionWorldOptionsTest, ValidateNamesTheBrokenField) {
  auto broken = [](auto edit) {
    PerceptionWorldOptions o;
    edit(o);
    return o.Validate();
  };
  EXPECT_THAT(broken([](auto& o) { o.num_steps = 0; }), HasSubstr("num_steps = 0"));
  EXPECT_THAT(broken([](auto& o) { o.goals[1] = o.goals[0]; }),
              HasSubstr("goals[1] = (4, 0): must differ from goals[0]"));
  EXPECT_THAT(broken([](auto& o) { o.obstacle_center.y_m = kNaN; }), HasSubstr("obstacle_center"));
  EXPECT_THAT(broken([](auto& o) { o.obstacle_radius_m = 0; }), HasSubstr("obstacle_radius_m = 0"));
  EXPECT_THAT(broken([](auto& o) { o.robot_radius_m = -0.1; }), HasSubstr("robot_radius_m = -0.1"));
  EXPECT_THAT(broken([](auto& o) { o.goal_tolerance_m = 0; }), HasSubstr("goal_tolerance_m = 0"));
  EXPECT_THAT(broken([](auto& o) { o.robot.motion = Motion::kWalker; }), HasSubstr("robot.motion"));
  EXPECT_THAT(broken([](auto& o) { o.controller.noise_stddev_rad = -1; }),
              HasSubstr("controller.noise_stddev_rad = -1"));
  EXPECT_THAT(broken([](auto& o) { o.sensor_probability = 2; }),
              HasSubstr("sensor_probability = 2"));
  PerceptionWorldOptions bad;
  bad.dt_s = 0;
  EXPECT_THAT(ErrorOf([&] { PerceptionWorld{bad}; }), HasSubstr("PerceptionWorldOptions.dt_s = 0"));
}

TEST(PerceptionConditionTest, FourConditionsAndWhatTheSensorReports) {
  const auto conditions = AllPerceptionConditions();
  EXPECT_EQ(conditions[0].Name(), "obstacle_present/sensor_right");
  EXPECT_EQ(conditions[1].Name(), "obstacle_present/sensor_wrong");
  EXPECT_EQ(conditions[2].Name(), "obstacle_absent/sensor_right");
  EXPECT_EQ(conditions[3].Name(), "obstacle_absent/sensor_wrong");
  EXPECT_TRUE(conditions[0].SensorReading());
  EXPECT_FALSE(conditions[1].SensorReading());  // a missed obstacle
  EXPECT_FALSE(conditions[2].SensorReading());
  EXPECT_TRUE(conditions[3].SensorReading());  // a phantom obstacle
  for (const PerceptionCondition& c : conditions) EXPECT_EQ(c.TrueReading(), c.obstacle_present);
}

TEST(PerceptionWorldTest, NominalPathsReachTheirGoalsAndOnlyTheClearOneHitsTheObstacle) {
  const PerceptionWorld world;
  const auto& clear = world.NominalHeadings(kClearGoal);
  const auto& detour = world.NominalHeadings(kObstacleGoal);
  EXPECT_EQ(world.ReachedGoal(clear), kClearGoal);
  EXPECT_EQ(world.ReachedGoal(detour), kObstacleGoal);
  // Straight along y = 0 through the obstacle's centre; the detour passes it
  // 1.09 m away (world comment), beyond the 0.75 m of the two radii.
  EXPECT_NEAR(world.ObstacleClearance(clear), 0.0, 1e-12);
  EXPECT_NEAR(world.ObstacleClearance(detour), 1.09, 0.01);
  EXPECT_TRUE(world.Collides(clear, true));
  EXPECT_FALSE(world.Collides(clear, false));
  EXPECT_FALSE(world.Collides(detour, true));
  EXPECT_NEAR(world.MinDistanceToGoal(clear, kClearGoal), 0.0, 1e-12);  // 4 m in 4 s
  EXPECT_LE(socialnav::MaxTurnRate(0.0, detour, 0.5), 1.0 + 1e-12);
  EXPECT_THAT(ErrorOf([&] { world.NominalHeadings(2); }), HasSubstr("goal = 2"));
  EXPECT_THAT(ErrorOf([&] { world.MinDistanceToGoal(clear, -1); }), HasSubstr("goal = -1"));
}

TEST(PerceptionWorldTest, ReachedGoalIsNoneForAShortOrWrongPath) {
  const PerceptionWorld world;
  const std::vector<double> backwards(8, 3.14159);
  EXPECT_EQ(world.ReachedGoal(backwards), -1);
  EXPECT_EQ(world.ReachedGoal({}), -1);  // the start only
  const std::vector<double> nine(9, 0.0);
  EXPECT_THAT(ErrorOf([&] { world.Positions(nine); }),
              HasSubstr("9 heading actions: must be at most num_steps = 8"));
  const std::vector<double> nan{kNaN};
  EXPECT_THAT(ErrorOf([&] { world.Collides(nan, false); }), HasSubstr("headings_rad[0] = nan"));
}

TEST(PerceptionWorldTest, EachDeploymentConditionReachesTheGoalOfItsSensorReading) {
  const PerceptionWorld world;
  Rng rng(31);
  for (const PerceptionCondition& c : AllPerceptionConditions()) {
    const bool reading = c.SensorReading();
    const int goal = PerceptionWorld::GoalFor(reading);
    for (int i = 0; i < 500; ++i) {
      const PerceptionDemo d = world.Sample(reading, rng);
      ASSERT_EQ(d.goal, goal);
      ASSERT_EQ(world.ReachedGoal(d.headings_rad), goal) << c.Name();
      // The only collision: an obstacle the sensor missed.
      ASSERT_EQ(world.Collides(d.headings_rad, c.obstacle_present), c.obstacle_present && !reading)
          << c.Name();
    }
  }
}

TEST(PerceptionWorldTest, DemonstrationsAreConditionedOnTheBitAndReplay) {
  const PerceptionWorld world;
  const std::vector<PerceptionDemo> demos = world.Generate();
  ASSERT_EQ(demos.size(), 10000u);
  int ones = 0;
  for (const PerceptionDemo& d : demos) {
    ones += d.sensor_bit;
    ASSERT_EQ(d.goal, PerceptionWorld::GoalFor(d.sensor_bit));
    ASSERT_EQ(d.headings_rad.size(), 8u);
    ASSERT_EQ(world.ReachedGoal(d.headings_rad), d.goal);
    // Training data: the sensor is right, so the obstacle is there iff the bit.
    ASSERT_FALSE(world.Collides(d.headings_rad, d.sensor_bit));
  }
  EXPECT_NEAR(ones, 5000, 4 * 50);  // binomial sd = 50
  const std::vector<PerceptionDemo> again = world.Generate(100, 0), other = world.Generate(100, 1);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(again[i].sensor_bit, demos[i].sensor_bit);
    EXPECT_EQ(again[i].headings_rad, demos[i].headings_rad);
    EXPECT_NE(other[i].headings_rad, demos[i].headings_rad);
  }
  EXPECT_TRUE(world.Generate(0, 3).empty());
  EXPECT_THAT(ErrorOf([&] { world.Generate(-5, 3); }), HasSubstr("count = -5"));
}

TEST(PerceptionRuleSamplerTest, SamplesTheDemonstratorUnderTheBit) {
  const PerceptionRuleSampler sampler;
  EXPECT_EQ(sampler.name(), "perception_rules");
  EXPECT_EQ(sampler.horizon(), 8);
  ASSERT_EQ(sampler.robot_dims().size(), 1u);
  EXPECT_EQ(sampler.robot_dims()[0].name, "robot_heading_rad");
  EXPECT_TRUE(sampler.robot_dims()[0].is_angle);
  EXPECT_TRUE(sampler.human_dims().empty());

  Rng rng(5), by_hand(5);
  const JointActionSamples s =
      sampler.Sample(PerceptionRuleSampler::ToSamplerContext(true), 500, rng);
  EXPECT_EQ(s.Validate(), "");
  EXPECT_EQ(s.num_samples, 500);
  EXPECT_EQ(s.dims(), 1);
  for (int i = 0; i < 500; ++i) {
    const PerceptionDemo d = sampler.world().Sample(true, by_hand);
    for (int t = 0; t < 8; ++t) ASSERT_EQ(s.at(i, t, 0), d.headings_rad[t]);
  }
  // docs/method.md §3: the executed trajectory is the mean of the samples under the
  // reading; it reaches the same goal.
  const ActionTrajectory mean = MeanRobotTrajectory(s);
  EXPECT_EQ(sampler.world().ReachedGoal(mean.values), kObstacleGoal);
}

TEST(PerceptionRuleSamplerTest, RejectsABadBit) {
  const PerceptionRuleSampler sampler;
  Rng rng(1);
  SamplerContext none;
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(none, 3, rng); }), HasSubstr("sensor_bit"));
  SamplerContext half;
  half.Set("sensor_bit", 0.5);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(half, 3, rng); }),
              HasSubstr("sensor_bit = 0.5: must be exactly 0 or 1"));
  EXPECT_FALSE(
      PerceptionRuleSampler::SensorBitFrom(PerceptionRuleSampler::ToSamplerContext(false)));
}

// Generalized regret run on the rule-based generator itself ("the planner =
// the data-generating process"), before any learned model exists.
TEST(PerceptionRegretTest, IsLowWhenTheSensorIsRightAndHighWhenWrong) {
  // docs/method.md §3: 500 samples under the sensor's reading give the executed
  // trajectory (their mean), 500 under the truth the likelihood and the
  // candidates.
  const PerceptionRuleSampler sampler;
  ActionTrajectory no_human;
  no_human.horizon = sampler.horizon();
  no_human.dims = 0;
  for (const PerceptionCondition& c : AllPerceptionConditions()) {
    Rng rng(0);
    const JointActionSamples reading =
        sampler.Sample(PerceptionRuleSampler::ToSamplerContext(c.SensorReading()), 500, rng);
    const JointActionSamples truth =
        sampler.Sample(PerceptionRuleSampler::ToSamplerContext(c.TrueReading()), 500, rng);
    const double avg = ComputeGeneralizedRegret(truth, RobotTrajectories(truth),
                                                MeanRobotTrajectory(reading), no_human)
                           .avg;
    if (c.sensor_correct) {
      EXPECT_LT(avg, 0.05) << c.Name();
    } else {
      EXPECT_GT(avg, 0.5) << c.Name();
    }
  }
}

}  // namespace
}  // namespace hindsight::perception
