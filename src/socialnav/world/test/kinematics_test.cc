#include "socialnav/world/kinematics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/test/error_of.h"

namespace hindsight::socialnav {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

AgentModel Dubins(double speed_mps, double max_turn_rate_radps) {
  return {Motion::kDubins, speed_mps, max_turn_rate_radps};
}
AgentModel Walker(double speed_mps) { return {Motion::kWalker, speed_mps, 0.0}; }

TEST(AgentModelTest, ValidatesSpeedAndTurnRate) {
  EXPECT_EQ(AgentModel{}.Validate(0.5), "");
  EXPECT_THAT(Dubins(0.0, 1.0).Validate(0.5), HasSubstr("speed_mps = 0"));
  EXPECT_THAT(Dubins(1.0, -1.0).Validate(0.5), HasSubstr("max_turn_rate_radps = -1"));
  // A heading action encodes the turn only while |u| dt < pi.
  EXPECT_THAT(Dubins(1.0, 7.0).Validate(0.5), HasSubstr("must be < pi"));
  // A pedestrian's turn rate is not bounded, so its field is ignored.
  EXPECT_EQ(Walker(1.2).Validate(0.5), "");
  EXPECT_THAT(Walker(kNaN).Validate(0.5), HasSubstr("speed_mps = nan"));
}

TEST(AgentModelTest, MaxTurnPerStepIsBoundTimesDtOrPi) {
  EXPECT_DOUBLE_EQ(Dubins(1.0, 1.0).MaxTurnPerStep(0.5), 0.5);
  EXPECT_DOUBLE_EQ(Walker(1.0).MaxTurnPerStep(0.5), kPi);
}

TEST(HeadingControllerTest, ValidatesGainAndNoise) {
  EXPECT_EQ(HeadingController{}.Validate(), "");
  EXPECT_THAT((HeadingController{0.0, 0.1}).Validate(), HasSubstr("gain = 0"));
  EXPECT_THAT((HeadingController{1.5, 0.1}).Validate(), HasSubstr("gain = 1.5"));
  EXPECT_THAT((HeadingController{1.0, -0.1}).Validate(), HasSubstr("noise_stddev_rad = -0.1"));
}

TEST(ControlledHeadingTest, CorrectsAFractionOfTheBearingError) {
  const HeadingController half{0.5, 0.1};
  // Goal straight up (+y) from a robot facing +x: error pi/2, turn pi/4.
  EXPECT_DOUBLE_EQ(ControlledHeading(0.0, {0, 0}, {0, 1}, half, kPi, 0.0), kPi / 4);
  // The noise is added before the clamp: pi/4 + 0.1 * 2.
  EXPECT_DOUBLE_EQ(ControlledHeading(0.0, {0, 0}, {0, 1}, half, kPi, 2.0), kPi / 4 + 0.2);
  // Saturation at the turn bound.
  EXPECT_DOUBLE_EQ(ControlledHeading(0.0, {0, 0}, {0, 1}, half, 0.3, 0.0), 0.3);
  EXPECT_DOUBLE_EQ(ControlledHeading(0.0, {0, 0}, {0, -1}, half, 0.3, 0.0), -0.3);
  // At the goal the bearing is undefined: no turn (only the noise).
  EXPECT_DOUBLE_EQ(ControlledHeading(1.0, {2, 2}, {2, 2}, half, kPi, 0.0), 1.0);
}

TEST(ControlledHeadingTest, TurnsTheShortWayAcrossPi) {
  // Facing 3.0 rad, goal at bearing -3.0 rad: the error is 2 pi - 6 = 0.283
  // (counter-clockwise across pi), not -6.
  const Point2 goal{std::cos(-3.0), std::sin(-3.0)};
  const double next = ControlledHeading(3.0, {0, 0}, goal, {1.0, 0.0}, kPi, 0.0);
  EXPECT_NEAR(next, -3.0, 1e-12);
  const double half = ControlledHeading(3.0, {0, 0}, goal, {0.5, 0.0}, kPi, 0.0);
  EXPECT_NEAR(half, 3.0 + 0.5 * (2 * kPi - 6.0), 1e-12);
}

TEST(PositionsTest, WalkerWalksOneStraightSegmentPerHeading) {
  const std::vector<double> headings{0.0, kPi / 2, kPi};
  const std::vector<Point2> p = Positions(Walker(2.0), {0, 0, 0}, headings, 0.5);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(p[0].x_m, 0.0);
  EXPECT_NEAR(p[1].x_m, 1.0, 1e-15);
  EXPECT_NEAR(p[1].y_m, 0.0, 1e-15);
  EXPECT_NEAR(p[2].x_m, 1.0, 1e-15);
  EXPECT_NEAR(p[2].y_m, 1.0, 1e-15);
  EXPECT_NEAR(p[3].x_m, 0.0, 1e-15);
  EXPECT_NEAR(p[3].y_m, 1.0, 1e-15);
}

TEST(PositionsTest, DubinsDrivesTheExactQuarterCircle) {
  // Heading 0 -> pi/2 over 1 s at 1 m/s: turn rate pi/2 rad/s, radius 2/pi,
  // end (r, r) on the circle centred at (0, r).
  const std::vector<double> headings{kPi / 2};
  const std::vector<Point2> p = Positions(Dubins(1.0, 2.0), {0, 0, 0}, headings, 1.0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[1].x_m, 2.0 / kPi, 1e-12);
  EXPECT_NEAR(p[1].y_m, 2.0 / kPi, 1e-12);
}

TEST(PositionsTest, DubinsTurnsTheShortWayAcrossPi) {
  // From heading 3.0 to -3.0 is a left turn of 0.283 rad, not a right turn of
  // 6 rad: the chord bisects the two headings at pi.
  const std::vector<double> headings{-3.0};
  const std::vector<Point2> p = Positions(Dubins(1.0, 1.0), {0, 0, 3.0}, headings, 0.5);
  EXPECT_LT(p[1].x_m, -0.49);
  EXPECT_NEAR(p[1].y_m, 0.0, 1e-12);
}

TEST(PositionsTest, DubinsMatchesAFineWalkerDiscretisation) {
  // The arc of each step against 2000 tiny straight segments along it.
  const std::vector<double> headings{0.4, 0.9, 0.5, -0.2};
  const double dt = 0.5, v = 1.3;
  const std::vector<Point2> arc = Positions(Dubins(v, 1.5), {1, -2, 0.1}, headings, dt);
  double x = 1, y = -2, th = 0.1;
  const int n = 2000;
  for (std::size_t t = 0; t < headings.size(); ++t) {
    const double u = WrapAngle(headings[t] - th) / dt;
    for (int i = 0; i < n; ++i) {
      const double mid = th + u * dt * (i + 0.5) / n;
      x += v * dt / n * std::cos(mid);
      y += v * dt / n * std::sin(mid);
    }
    th = headings[t];
    EXPECT_NEAR(arc[t + 1].x_m, x, 1e-7);
    EXPECT_NEAR(arc[t + 1].y_m, y, 1e-7);
  }
}

TEST(PositionsTest, NoActionsGiveTheStartAndBadInputThrows) {
  const std::vector<Point2> p = Positions(Walker(1.0), {3, 4, 0}, {}, 0.5);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].x_m, 3.0);
  const std::vector<double> bad{0.0, kNaN};
  EXPECT_THAT(ErrorOf([&] {
                Positions(Walker(1.0), {0, 0, 0}, bad, 0.5);
              }),
              HasSubstr("headings_rad[1] = nan"));
  EXPECT_THAT(ErrorOf([&] { Positions(Walker(1.0), {0, 0, 0}, {}, 0.0); }), HasSubstr("dt_s = 0"));
  EXPECT_THAT(ErrorOf([&] {
                Positions(Walker(-1.0), {0, 0, 0}, {}, 0.5);
              }),
              HasSubstr("model.speed_mps = -1"));
  EXPECT_THAT(ErrorOf([&] { Positions(Walker(1.0), {kNaN, 0, 0}, {}, 0.5); }), HasSubstr("start"));
}

TEST(MaxTurnRateTest, WrapsEveryTurn) {
  // Turns 0.5, -0.25 and wrap(-3.0 - 0.25) = 2 pi - 3.25 over 0.5 s each.
  const std::vector<double> headings{0.5, 0.25, -3.0};
  EXPECT_NEAR(MaxTurnRate(0.0, headings, 0.5), (2 * kPi - 3.25) / 0.5, 1e-12);
  EXPECT_EQ(MaxTurnRate(0.0, {}, 0.5), 0.0);
  EXPECT_THAT(ErrorOf([] { MaxTurnRate(kNaN, {}, 0.5); }), HasSubstr("start_heading_rad = nan"));
}

TEST(RolloutHeadingsTest, NoiseFreeWalkerWithUnitGainPointsAtTheGoal) {
  const std::vector<double> h =
      RolloutHeadings(Walker(1.0), {0, 0, 0}, {3, 3}, {1.0, 0.2}, 4, 0.5, nullptr);
  ASSERT_EQ(h.size(), 4u);
  for (double heading : h) EXPECT_NEAR(heading, kPi / 4, 1e-12);
}

TEST(RolloutHeadingsTest, DubinsRespectsItsTurnBoundUnderNoise) {
  Rng rng(3);
  const AgentModel robot = Dubins(1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const std::vector<double> h =
        RolloutHeadings(robot, {0, 0, 0}, {-1, 2}, {1.0, 0.3}, 6, 0.5, &rng);
    EXPECT_LE(MaxTurnRate(0.0, h, 0.5), 1.0 + 1e-12);
  }
}

TEST(RolloutHeadingsTest, DrawsOneNormalPerStepAndReplaysFromTheSeed) {
  Rng a(11), b(11), c(11);
  const std::vector<double> first =
      RolloutHeadings(Walker(1.2), {0, 0, 0}, {5, 1}, {0.6, 0.05}, 6, 0.5, &a);
  const std::vector<double> again =
      RolloutHeadings(Walker(1.2), {0, 0, 0}, {5, 1}, {0.6, 0.05}, 6, 0.5, &b);
  EXPECT_EQ(first, again);
  for (int t = 0; t < 6; ++t) c.Normal();
  EXPECT_EQ(a.Next(), c.Next());
}

TEST(RolloutHeadingsTest, RejectsBadArguments) {
  EXPECT_THAT(ErrorOf([] {
                RolloutHeadings(Walker(1), {}, {1, 0}, {}, -1, 0.5, nullptr);
              }),
              HasSubstr("num_steps = -1"));
  EXPECT_THAT(ErrorOf([] {
                RolloutHeadings(Walker(1), {}, {1, 0}, {2.0, 0.0}, 3, 0.5, nullptr);
              }),
              HasSubstr("controller.gain = 2"));
  EXPECT_THAT(ErrorOf([] {
                RolloutHeadings(Walker(1), {}, {kNaN, 0}, {}, 3, 0.5, nullptr);
              }),
              HasSubstr("goal"));
  EXPECT_TRUE(RolloutHeadings(Walker(1), {}, {1, 0}, {}, 0, 0.5, nullptr).empty());
}

TEST(MinDistanceTest, FindsTheClosestApproachBetweenStepTimes) {
  // Two agents crossing: a from (0,0) to (2,0), b from (2,1) to (0,1). At the
  // step times they are sqrt(5) apart; halfway through they are 1 m apart.
  const std::vector<Point2> a{{0, 0}, {2, 0}};
  const std::vector<Point2> b{{2, 1}, {0, 1}};
  EXPECT_NEAR(MinDistance(a, b), 1.0, 1e-15);
  // Agents moving apart: the minimum is at the start.
  const std::vector<Point2> c{{0, 0}, {-1, 0}, {-2, 0}};
  const std::vector<Point2> d{{3, 4}, {4, 4}, {5, 4}};
  EXPECT_DOUBLE_EQ(MinDistance(c, d), 5.0);
  // One step time only.
  const std::vector<Point2> e{{1, 1}};
  const std::vector<Point2> f{{4, 5}};
  EXPECT_DOUBLE_EQ(MinDistance(e, f), 5.0);
  // Identical paths.
  EXPECT_EQ(MinDistance(c, c), 0.0);
}

TEST(MinDistanceTest, FindNearestApproachSaysWhereBetweenWhichSteps) {
  // The crossing above: nearest halfway from step 0 to step 1.
  const std::vector<Point2> a{{0, 0}, {2, 0}};
  const std::vector<Point2> b{{2, 1}, {0, 1}};
  const NearestApproach n = FindNearestApproach(a, b);
  EXPECT_EQ(n.distance_m, MinDistance(a, b));
  EXPECT_EQ(n.step, 0u);
  EXPECT_DOUBLE_EQ(n.fraction, 0.5);
  // Moving apart: at the start (step 0, fraction 0), not at a later tie.
  const std::vector<Point2> c{{0, 0}, {-1, 0}, {-2, 0}};
  const std::vector<Point2> d{{3, 4}, {4, 4}, {5, 4}};
  const NearestApproach m = FindNearestApproach(c, d);
  EXPECT_EQ(m.distance_m, 5.0);
  EXPECT_EQ(m.step, 0u);
  EXPECT_EQ(m.fraction, 0.0);
  // Approaching over the second step: nearest at its end.
  const std::vector<Point2> e{{0, 0}, {1, 0}, {2, 0}};
  const std::vector<Point2> f{{5, 0}, {5, 0}, {5, 0}};
  const NearestApproach k = FindNearestApproach(e, f);
  EXPECT_EQ(k.distance_m, 3.0);
  EXPECT_EQ(k.step, 1u);
  EXPECT_EQ(k.fraction, 1.0);
  EXPECT_THAT(ErrorOf([] { FindNearestApproach({}, {}); }), HasSubstr("must be equal and >= 1"));
}

TEST(MinDistanceTest, RejectsMismatchedOrEmptyInput) {
  const std::vector<Point2> a{{0, 0}, {2, 0}};
  const std::vector<Point2> b{{0, 0}};
  EXPECT_THAT(ErrorOf([&] { MinDistance(a, b); }), HasSubstr("a.size() = 2, b.size() = 1"));
  EXPECT_THAT(ErrorOf([] { MinDistance({}, {}); }), HasSubstr("must be equal and >= 1"));
  EXPECT_THAT(ErrorOf([] { MinDistanceTo({}, {0, 0}); }), HasSubstr("empty"));
}

TEST(MinDistanceToTest, IsThePointToPolylineDistance) {
  const std::vector<Point2> path{{0, 0}, {2, 0}, {2, 2}};
  EXPECT_DOUBLE_EQ(MinDistanceTo(path, {1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(MinDistanceTo(path, {3, 3}), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(MinDistanceTo(path, {-3, -4}), 5.0);
  EXPECT_EQ(MinDistanceTo(path, {2, 1}), 0.0);
}

TEST(AngleHelpersTest, BearingAndCircularMean) {
  EXPECT_DOUBLE_EQ(Bearing({0, 0}, {0, 2}), kPi / 2);
  EXPECT_DOUBLE_EQ(Bearing({1, 0}, {0, 0}), kPi);
  EXPECT_EQ(Bearing({1, 1}, {1, 1}), 0.0);
  const std::vector<double> across{kPi - 0.1, -kPi + 0.1};
  EXPECT_NEAR(std::abs(CircularMean(across)), kPi, 1e-12);
  const std::vector<double> opposite{0.0, kPi};
  EXPECT_NEAR(std::abs(CircularMean(opposite)), kPi / 2, 1e-6);  // sin sums to 1e-16
  EXPECT_EQ(CircularMean({}), 0.0);
}

TEST(ValidateGoalSetTest, NamesTheOffendingGoal) {
  const std::vector<Point2> ok{{1, 0}, {0, 1}};
  EXPECT_EQ(ValidateGoalSet("goals", ok, {0, 0}), "");
  const std::vector<Point2> dup{{1, 0}, {1, 0}};
  EXPECT_THAT(ValidateGoalSet("goals", dup, {0, 0}), HasSubstr("goals[1] = (1, 0): must differ"));
  const std::vector<Point2> at_start{{0, 0}};
  EXPECT_THAT(ValidateGoalSet("goals", at_start, {0, 0}), HasSubstr("from the start"));
  const std::vector<Point2> nan{{kNaN, 0}};
  EXPECT_THAT(ValidateGoalSet("goals", nan, {0, 0}), HasSubstr("must be finite"));
}

}  // namespace
}  // namespace hindsight::socialnav
