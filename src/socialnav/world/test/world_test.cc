#include "socialnav/world/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "core/test/error_of.h"

namespace hindsight::socialnav {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr HumanGoal kHumanGoals[] = {HumanGoal::kLeft, HumanGoal::kStraight, HumanGoal::kRight};

TEST(OutcomeTest, IdsEnumerateHumanGoalTimesRobotGoal) {
  EXPECT_EQ(OutcomeId(HumanGoal::kLeft, 0), 0);
  EXPECT_EQ(OutcomeId(HumanGoal::kLeft, 1), 1);
  EXPECT_EQ(OutcomeId(HumanGoal::kStraight, 0), 2);
  EXPECT_EQ(OutcomeId(HumanGoal::kRight, 1), 5);
  for (int id = 0; id < kNumOutcomes; ++id)
    EXPECT_EQ(OutcomeId(OutcomeHumanGoal(id), OutcomeRobotGoal(id)), id);
  EXPECT_EQ(OutcomeName(4), "right/goal0");
  EXPECT_EQ(OutcomeName(3), "straight/goal1");
  EXPECT_THAT(ErrorOf([] { OutcomeId(HumanGoal::kLeft, 2); }), HasSubstr("robot_goal = 2"));
  EXPECT_THAT(ErrorOf([] { OutcomeName(6); }), HasSubstr("outcome id = 6"));
  EXPECT_THAT(ErrorOf([] { OutcomeHumanGoal(-1); }), HasSubstr("outcome id = -1"));
}

TEST(SocialNavWorldOptionsTest, DefaultsAreValidAndThePapersSetup) {
  const SocialNavWorldOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.dt_s, 0.5);     // 2 Hz
  EXPECT_EQ(o.num_steps, 6);  // 6 timesteps
  EXPECT_EQ(o.robot.motion, Motion::kDubins);
  EXPECT_EQ(o.human.motion, Motion::kWalker);
  EXPECT_NO_THROW(SocialNavWorld{o});
}

TEST(SocialNavWorldOptionsTest, ValidateNamesTheBrokenField) {
  auto broken = [](auto edit) {
    SocialNavWorldOptions o;
    edit(o);
    return o.Validate();
  };
  EXPECT_THAT(broken([](auto& o) { o.dt_s = 0; }), HasSubstr("dt_s = 0"));
  EXPECT_THAT(broken([](auto& o) { o.num_steps = 0; }), HasSubstr("num_steps = 0"));
  EXPECT_THAT(broken([](auto& o) { o.robot_start.heading_rad = kNaN; }), HasSubstr("robot_start"));
  EXPECT_THAT(broken([](auto& o) { o.robot_goals[1] = o.robot_goals[0]; }),
              HasSubstr("robot_goals[1] = (3, 3): must differ from robot_goals[0]"));
  EXPECT_THAT(broken([](auto& o) {
                o.human_goals[2] = {6, 0};
              }),
              HasSubstr("human_goals[2] = (6, 0): must differ from the start"));
  EXPECT_THAT(broken([](auto& o) { o.robot.motion = Motion::kWalker; }), HasSubstr("robot.motion"));
  EXPECT_THAT(broken([](auto& o) { o.human.speed_mps = 0; }), HasSubstr("human.speed_mps = 0"));
  EXPECT_THAT(broken([](auto& o) { o.robot.max_turn_rate_radps = 10; }),
              HasSubstr("robot.max_turn_rate_radps = 10"));
  EXPECT_THAT(broken([](auto& o) { o.human_controller.gain = 0; }),
              HasSubstr("human_controller.gain = 0"));
  EXPECT_THAT(broken([](auto& o) { o.proximity_radius_m = -1; }),
              HasSubstr("proximity_radius_m = -1"));
  EXPECT_THAT(broken([](auto& o) { o.cue_num_headings = 7; }),
              HasSubstr("cue_num_headings = 7: must be in [1, num_steps = 6]"));
}

TEST(SocialNavWorldTest, ConstructorRejectsInvalidOptionsAndMisorderedHumanGoals) {
  SocialNavWorldOptions o;
  o.dt_s = -1;
  EXPECT_THAT(ErrorOf([&] { SocialNavWorld{o}; }), HasSubstr("SocialNavWorldOptions.dt_s = -1"));
  // Left and right swapped: the cue anchors would run the wrong way.
  SocialNavWorldOptions swapped;
  std::swap(swapped.human_goals[0], swapped.human_goals[2]);
  EXPECT_THAT(ErrorOf([&] { SocialNavWorld{swapped}; }),
              HasSubstr("must order left > straight > right"));
}

TEST(SocialNavWorldTest, ConflictTableOfTheDefaultsIsTheDesignedOne) {
  const SocialNavWorld world;
  // A pedestrian turning to the robot's side conflicts with that robot goal.
  EXPECT_TRUE(world.Conflicts(HumanGoal::kLeft, 1));
  EXPECT_TRUE(world.Conflicts(HumanGoal::kRight, 0));
  EXPECT_FALSE(world.Conflicts(HumanGoal::kLeft, 0));
  EXPECT_FALSE(world.Conflicts(HumanGoal::kRight, 1));
  EXPECT_FALSE(world.Conflicts(HumanGoal::kStraight, 0));
  EXPECT_FALSE(world.Conflicts(HumanGoal::kStraight, 1));
  // The layout is mirror-symmetric about y = 0.
  EXPECT_NEAR(world.NominalMinDistance(HumanGoal::kRight, 0),
              world.NominalMinDistance(HumanGoal::kLeft, 1), 1e-12);
  EXPECT_NEAR(world.NominalMinDistance(HumanGoal::kStraight, 0),
              world.NominalMinDistance(HumanGoal::kStraight, 1), 1e-12);
  // The margins documented in world.h: 0.75 m in conflict, >= 1.9 m otherwise.
  EXPECT_NEAR(world.NominalMinDistance(HumanGoal::kRight, 0), 0.755, 0.005);
  EXPECT_NEAR(world.NominalMinDistance(HumanGoal::kStraight, 0), 1.914, 0.005);
  EXPECT_NEAR(world.NominalMinDistance(HumanGoal::kLeft, 0), 3.275, 0.005);
  EXPECT_THAT(ErrorOf([&] { world.NominalMinDistance(HumanGoal::kLeft, 2); }),
              HasSubstr("robot_goal = 2"));
}

TEST(SocialNavWorldTest, ProximityRadiusDecidesConflicts) {
  SocialNavWorldOptions o;
  o.proximity_radius_m = 2.0;  // now the straight pedestrian is too close as well
  const SocialNavWorld wide(o);
  EXPECT_TRUE(wide.Conflicts(HumanGoal::kStraight, 0));
  EXPECT_TRUE(wide.Conflicts(HumanGoal::kStraight, 1));
  EXPECT_FALSE(wide.Conflicts(HumanGoal::kLeft, 0));
}

TEST(SocialNavWorldTest, NominalTrajectoriesAreFeasibleAndHeadForTheirGoals) {
  const SocialNavWorld world;
  const SocialNavWorldOptions& o = world.options();
  for (int g = 0; g < kNumRobotGoals; ++g) {
    const std::vector<double>& h = world.NominalRobotHeadings(g);
    ASSERT_EQ(h.size(), 6u);
    EXPECT_LE(MaxTurnRate(o.robot_start.heading_rad, h, o.dt_s), 1.0 + 1e-12);
    const std::vector<Point2> p = world.RobotPositions(h);
    const double to_goal =
        std::hypot(p.back().x_m - o.robot_goals[g].x_m, p.back().y_m - o.robot_goals[g].y_m);
    EXPECT_LT(to_goal, 1.5);  // 4.24 m at the start, 3 m driven
  }
  // Mirror symmetry: goal 1's headings are goal 0's negated.
  for (int t = 0; t < 6; ++t)
    EXPECT_NEAR(world.NominalRobotHeadings(1)[t], -world.NominalRobotHeadings(0)[t], 1e-12);
  // First robot step saturates at 1 rad/s: heading 0.5 rad after 0.5 s.
  EXPECT_NEAR(world.NominalRobotHeadings(0)[0], 0.5, 1e-12);
  for (HumanGoal h : kHumanGoals) {
    const std::vector<Point2> p = world.HumanPositions(world.NominalHumanHeadings(h));
    const Point2 goal = o.human_goals[static_cast<int>(h)];
    EXPECT_LT(std::hypot(p.back().x_m - goal.x_m, p.back().y_m - goal.y_m),
              std::hypot(o.human_start.x_m - goal.x_m, o.human_start.y_m - goal.y_m) - 3.0);
  }
  // The straight pedestrian walks along y = 0 at 1.2 m/s: 3.6 m in 3 s.
  const std::vector<Point2> s =
      world.HumanPositions(world.NominalHumanHeadings(HumanGoal::kStraight));
  EXPECT_NEAR(s.back().x_m, 2.4, 1e-12);
  EXPECT_NEAR(s.back().y_m, 0.0, 1e-12);
  EXPECT_THAT(ErrorOf([&] { world.NominalRobotHeadings(-1); }), HasSubstr("goal = -1"));
}

TEST(SocialNavWorldTest, ClassifiesEveryNominalPrefixAsItsGoal) {
  const SocialNavWorld world;
  for (int n = 1; n <= 6; ++n) {
    for (HumanGoal h : kHumanGoals) {
      const std::span<const double> prefix(world.NominalHumanHeadings(h).data(), n);
      EXPECT_EQ(world.ClassifyHumanGoal(prefix), h) << "n = " << n;
    }
    for (int g = 0; g < kNumRobotGoals; ++g) {
      const std::span<const double> prefix(world.NominalRobotHeadings(g).data(), n);
      EXPECT_EQ(world.ClassifyRobotGoal(prefix), g) << "n = " << n;
    }
  }
  for (int id = 0; id < kNumOutcomes; ++id)
    EXPECT_EQ(world.ClassifyOutcome(world.NominalRobotHeadings(OutcomeRobotGoal(id)),
                                    world.NominalHumanHeadings(OutcomeHumanGoal(id))),
              id);
}

TEST(SocialNavWorldTest, ClassificationIgnoresWalkingSpeed) {
  // A slower pedestrian on the same headings goes the same way.
  SocialNavWorldOptions slow_options;
  slow_options.human.speed_mps = 0.6;
  const SocialNavWorld world, slow(slow_options);
  for (HumanGoal h : kHumanGoals)
    EXPECT_EQ(world.ClassifyHumanGoal(slow.NominalHumanHeadings(h)), h);
}

TEST(SocialNavWorldTest, ClassifyRejectsNoOrTooManyActions) {
  const SocialNavWorld world;
  EXPECT_THAT(ErrorOf([&] { world.ClassifyHumanGoal({}); }),
              HasSubstr("0 heading actions: must be in [1, num_steps = 6]"));
  const std::vector<double> seven(7, 0.0);
  EXPECT_THAT(ErrorOf([&] { world.ClassifyRobotGoal(seven); }), HasSubstr("7 heading actions"));
  EXPECT_THAT(ErrorOf([&] { world.RobotPositions(seven); }), HasSubstr("RobotPositions"));
}

TEST(SocialNavWorldTest, MinDistanceAndProximityOfNominalPairs) {
  const SocialNavWorld world;
  const auto& robot0 = world.NominalRobotHeadings(0);
  const auto& right = world.NominalHumanHeadings(HumanGoal::kRight);
  const auto& straight = world.NominalHumanHeadings(HumanGoal::kStraight);
  EXPECT_DOUBLE_EQ(world.MinRobotHumanDistance(robot0, right),
                   world.NominalMinDistance(HumanGoal::kRight, 0));
  EXPECT_TRUE(world.CloseProximity(robot0, right));
  EXPECT_FALSE(world.CloseProximity(robot0, straight));
  // No actions: the distance between the starts.
  EXPECT_DOUBLE_EQ(world.MinRobotHumanDistance({}, {}), 6.0);
  const std::vector<double> three(3, 0.0);
  EXPECT_THAT(ErrorOf([&] { world.MinRobotHumanDistance(robot0, three); }),
              HasSubstr("6 robot and 3 human heading actions: must be equal"));
}

TEST(BehaviorCueTest, NominalPedestriansLandInTheMiddleOfTheirBands) {
  const SocialNavWorld world;
  EXPECT_NEAR(world.BehaviorCue(world.NominalHumanHeadings(HumanGoal::kLeft)), 1.0 / 6, 1e-12);
  EXPECT_NEAR(world.BehaviorCue(world.NominalHumanHeadings(HumanGoal::kStraight)), 0.5, 1e-12);
  EXPECT_NEAR(world.BehaviorCue(world.NominalHumanHeadings(HumanGoal::kRight)), 5.0 / 6, 1e-12);
  // The anchors of world.h: ±0.6 · 30.96° = ±18.6° for the side goals.
  const double side = 0.6 * std::atan2(3.0, 5.0);
  EXPECT_NEAR(world.CueAnchor(HumanGoal::kLeft), side, 1e-12);
  EXPECT_NEAR(world.CueAnchor(HumanGoal::kRight), -side, 1e-12);
  EXPECT_NEAR(world.CueAnchor(HumanGoal::kStraight), 0.0, 1e-12);
}

TEST(BehaviorCueTest, MapsTheFirstHeadingLinearlyAndClamps) {
  const SocialNavWorld world;
  const double a = world.CueAnchor(HumanGoal::kLeft);  // > 0, counter-clockwise
  const double start = world.options().human_start.heading_rad;
  auto cue = [&](double relative) {
    const std::vector<double> h{start + relative, 0.0, 0.0};
    return world.BehaviorCue(h);
  };
  EXPECT_NEAR(cue(0.0), 0.5, 1e-12);
  EXPECT_NEAR(cue(a / 2), 1.0 / 3, 1e-12);      // band edge left/straight
  EXPECT_NEAR(cue(-a / 2), 2.0 / 3, 1e-12);     // band edge straight/right
  EXPECT_NEAR(cue(a * 1.25), 1.0 / 12, 1e-12);  // extrapolated beyond the anchor
  EXPECT_EQ(cue(2 * a), 0.0);                   // clamped
  EXPECT_EQ(cue(-3 * a), 1.0);
  // Across the ±pi seam: a heading of -pi + 0.01 is 0.01 rad to the left of pi.
  const std::vector<double> seam{-kPi + 0.01};
  EXPECT_NEAR(world.BehaviorCue(seam), 0.5 - 0.01 / (3 * a), 1e-12);
}

TEST(BehaviorCueTest, AveragesTheFirstHeadingsWhenAskedTo) {
  SocialNavWorldOptions o;
  o.cue_num_headings = 2;
  const SocialNavWorld world(o);
  // Nominal pedestrians still land in the band centres (the anchors use the
  // same statistic).
  EXPECT_NEAR(world.BehaviorCue(world.NominalHumanHeadings(HumanGoal::kRight)), 5.0 / 6, 1e-12);
  // Relative headings +0.1 and -0.1 average to straight ahead.
  const double start = o.human_start.heading_rad;
  const std::vector<double> h{start + 0.1, start - 0.1};
  EXPECT_NEAR(world.BehaviorCue(h), 0.5, 1e-12);
  const std::vector<double> one{start};
  EXPECT_THAT(ErrorOf([&] { world.BehaviorCue(one); }),
              HasSubstr("1 heading actions: needs at least cue_num_headings = 2"));
  const std::vector<double> nan{kNaN, 0.0};
  EXPECT_THAT(ErrorOf([&] { world.BehaviorCue(nan); }), HasSubstr("human_headings_rad[0] = nan"));
}

}  // namespace
}  // namespace hindsight::socialnav
