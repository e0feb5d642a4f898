#include "driving/planning/spline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace hindsight {
namespace {

constexpr double kDt = 0.1;

LaneCurve StraightAlongX() { return LaneCurve({{-100.0, 0.0}, {500.0, 0.0}}); }

// A left arc of radius `radius_m` about (0, radius_m), starting at the
// origin heading +x, sampled every degree.
LaneCurve LeftArc(double radius_m) {
  std::vector<Point2> points;
  for (int deg = 0; deg <= 90; ++deg) {
    const double a = deg * std::numbers::pi / 180.0;
    points.push_back({radius_m * std::sin(a), radius_m * (1.0 - std::cos(a))});
  }
  return LaneCurve(points);
}

PathPose At(double x_m, double y_m, double heading_rad, double speed_mps, double s_m,
            double lateral_m) {
  return PathPose{State{x_m, y_m, heading_rad, speed_mps}, s_m, lateral_m};
}

TEST(HermiteCurveTest, MatchesEndPointsAndDerivatives) {
  const HermiteCurve c({1.0, 2.0}, {3.0, 0.5}, {7.0, -1.0}, {-2.0, 4.0});
  EXPECT_DOUBLE_EQ(c.Position(0.0).x_m, 1.0);
  EXPECT_DOUBLE_EQ(c.Position(0.0).y_m, 2.0);
  EXPECT_NEAR(c.Position(1.0).x_m, 7.0, 1e-12);
  EXPECT_NEAR(c.Position(1.0).y_m, -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.Derivative(0.0).x_m, 3.0);
  EXPECT_DOUBLE_EQ(c.Derivative(0.0).y_m, 0.5);
  EXPECT_NEAR(c.Derivative(1.0).x_m, -2.0, 1e-12);
  EXPECT_NEAR(c.Derivative(1.0).y_m, 4.0, 1e-12);
  // Hermite basis at u = 0.5: (p0 + p1)/2 + (d0 − d1)/8.
  EXPECT_NEAR(c.Position(0.5).x_m, 4.0 + 5.0 / 8.0, 1e-12);
  EXPECT_NEAR(c.Position(0.5).y_m, 0.5 - 3.5 / 8.0, 1e-12);
}

TEST(HermiteCurveTest, PosesAlongTheChordGiveAStraightUniformSegment) {
  const HermiteCurve c = HermiteCurve::BetweenPoses({0.0, 0.0}, 0.0, {15.0, 0.0}, 0.0);
  EXPECT_NEAR(c.length_m(), 15.0, 1e-12);
  for (const double u : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(c.Position(u).x_m, 15.0 * u, 1e-12);
    EXPECT_NEAR(c.Position(u).y_m, 0.0, 1e-12);
    EXPECT_NEAR(c.ArcLength(u), 15.0 * u, 1e-12);
    EXPECT_NEAR(c.ParameterAt(15.0 * u), u, 1e-12);
    EXPECT_NEAR(c.Heading(u), 0.0, 1e-12);
  }
}

TEST(HermiteCurveTest, ArcLengthMatchesAFinePolylineAndInverts) {
  // A lane change: 30 m forward, 3.6 m left, both headings along +x.
  const HermiteCurve c = HermiteCurve::BetweenPoses({0.0, 0.0}, 0.0, {30.0, 3.6}, 0.0);
  const int n = 200000;
  double polyline_m = 0.0, half_m = 0.0;
  for (int i = 0; i < n; ++i) {
    const Point2 a = c.Position(static_cast<double>(i) / n);
    const Point2 b = c.Position(static_cast<double>(i + 1) / n);
    polyline_m += std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    if (i + 1 == n / 2) half_m = polyline_m;
  }
  EXPECT_NEAR(c.length_m(), polyline_m, 1e-8);
  EXPECT_NEAR(c.ArcLength(0.5), half_m, 1e-8);
  EXPECT_GT(c.length_m(), std::hypot(30.0, 3.6));  // longer than the chord
  double previous = -1.0;
  for (int i = 0; i <= 40; ++i) {
    const double u = i / 40.0;
    const double s = c.ArcLength(u);
    EXPECT_GT(s, previous);
    previous = s;
    EXPECT_NEAR(c.ParameterAt(s), u, 1e-10) << "u = " << u;
  }
  EXPECT_EQ(c.ParameterAt(-1.0), 0.0);
  EXPECT_EQ(c.ParameterAt(c.length_m() + 1.0), 1.0);
}

TEST(ClampedLinearDistanceTest, IntegratesTheClampedProfileExactly) {
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(10.0, 0.0, 1.5, 0.0, 30.0), 15.0);
  // 10·1.5 − 5·1.5²/2.
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(10.0, -5.0, 1.5, 0.0, 30.0), 9.375);
  // Stops at t = 1 after 2.5 m, then stays.
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(5.0, -5.0, 1.5, 0.0, 30.0), 2.5);
  // Reaches 30 m/s at t = 0.5 (14.5 m), then 30 m/s for 1 s.
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(28.0, 4.0, 1.5, 0.0, 30.0), 44.5);
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(0.0, -2.0, 1.5, 0.0, 30.0), 0.0);
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(0.0, 1.5, 1.5, 0.0, 30.0), 1.6875);
  EXPECT_DOUBLE_EQ(ClampedLinearDistance(7.0, 3.0, 0.0, 0.0, 30.0), 0.0);
}

TEST(BuildStageTest, KeepingTheLaneAtConstantSpeedIsExact) {
  const auto stage = BuildStage(StraightAlongX(), At(10.0, 0.0, 0.0, 10.0, 110.0, 0.0), {}, 15, kDt,
                                FeasibilityLimits{});
  ASSERT_TRUE(stage.has_value());
  ASSERT_EQ(stage->rows.size(), 15u);
  for (int h = 0; h < 15; ++h) {
    EXPECT_NEAR(stage->rows[h].x_m, 10.0 + (h + 1), 1e-9) << h;
    EXPECT_NEAR(stage->rows[h].y_m, 0.0, 1e-12);
    EXPECT_NEAR(stage->rows[h].heading_rad, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(stage->rows[h].speed_mps, 10.0);
  }
  EXPECT_NEAR(stage->end.s_m, 125.0, 1e-9);
  EXPECT_EQ(stage->end.lateral_m, 0.0);
}

TEST(BuildStageTest, BrakingToAStopStaysPutWithItsHeading) {
  // v0 = 5, a = −5: stops at t = 1.0 s (row 9) after 2.5 m.
  const auto stage = BuildStage(StraightAlongX(), At(0.0, 0.0, 0.0, 5.0, 100.0, 0.0),
                                {0.0, -5.0, 0.0}, 15, kDt, FeasibilityLimits{});
  ASSERT_TRUE(stage.has_value());
  for (int h = 0; h < 15; ++h) {
    const double t = std::min((h + 1) * kDt, 1.0);
    EXPECT_NEAR(stage->rows[h].x_m, 5.0 * t - 2.5 * t * t, 1e-9) << h;
    EXPECT_NEAR(stage->rows[h].speed_mps, std::max(0.0, 5.0 - 5.0 * (h + 1) * kDt), 1e-12);
    EXPECT_NEAR(stage->rows[h].heading_rad, 0.0, 1e-12);
  }
  for (int h = 10; h < 15; ++h) {
    EXPECT_EQ(stage->rows[h].x_m, stage->rows[9].x_m);
    EXPECT_EQ(stage->rows[h].y_m, stage->rows[9].y_m);
    EXPECT_EQ(stage->rows[h].speed_mps, 0.0);
  }
}

TEST(BuildStageTest, LaneChangeEndsOnTheTargetLaneAndCoversTheProfileDistance) {
  const auto stage = BuildStage(StraightAlongX(), At(0.0, 0.0, 0.0, 15.0, 100.0, 0.0),
                                {3.6, 0.0, 0.0}, 15, kDt, FeasibilityLimits{});
  ASSERT_TRUE(stage.has_value());
  const State& end = stage->rows.back();
  EXPECT_NEAR(end.y_m, 3.6, 1e-9);
  EXPECT_NEAR(end.heading_rad, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(end.speed_mps, 15.0);
  EXPECT_DOUBLE_EQ(stage->end.lateral_m, 3.6);
  EXPECT_NEAR(stage->end.s_m - 100.0, end.x_m, 1e-9);
  // The curve is 22.5 m long (15 m/s for 1.5 s), so the end lies short of 22.5 m.
  const HermiteCurve curve =
      HermiteCurve::BetweenPoses({0.0, 0.0}, 0.0, {end.x_m, end.y_m}, end.heading_rad);
  EXPECT_NEAR(curve.length_m(), 22.5, 1e-8);
  EXPECT_LT(end.x_m, 22.5);
  double y_prev = 0.0;
  for (const State& row : stage->rows) {
    EXPECT_GE(row.y_m, y_prev - 1e-12);  // moves left monotonically
    y_prev = row.y_m;
    EXPECT_GE(row.heading_rad, -1e-12);
    EXPECT_LT(row.heading_rad, 0.5);
  }
}

TEST(BuildStageTest, RowSpeedsMatchTheDistanceTravelledOnACurve) {
  const LaneCurve arc = LeftArc(50.0);
  const PathPose start = At(0.0, 0.0, 0.0, 12.0, 0.0, 0.0);
  for (const double lateral_m : {0.0, 3.6, -3.6}) {
    const auto stage = BuildStage(arc, start, {lateral_m, 1.0, 0.0}, 15, kDt, FeasibilityLimits{});
    ASSERT_TRUE(stage.has_value());
    const State* prev = &start.state;
    for (const State& row : stage->rows) {
      const double step_m = std::hypot(row.x_m - prev->x_m, row.y_m - prev->y_m);
      const double profile_m = 0.5 * (row.speed_mps + prev->speed_mps) * kDt;
      EXPECT_NEAR(step_m, profile_m, 2e-3) << "lateral " << lateral_m;
      prev = &row;
    }
    const Point2 target = arc.PointAt(stage->end.s_m, lateral_m);
    EXPECT_NEAR(stage->rows.back().x_m, target.x_m, 1e-9);
    EXPECT_NEAR(stage->rows.back().y_m, target.y_m, 1e-9);
  }
}

TEST(BuildStageTest, HeadingOffsetSetsTheEndHeading) {
  const auto stage = BuildStage(StraightAlongX(), At(0.0, 0.0, 0.0, 10.0, 100.0, 0.0),
                                {0.0, 0.0, 0.1}, 15, kDt, FeasibilityLimits{});
  ASSERT_TRUE(stage.has_value());
  EXPECT_NEAR(stage->rows.back().heading_rad, 0.1, 1e-12);
}

TEST(BuildStageTest, AtAStandstillItStaysPutWhateverTheTarget) {
  const PathPose start = At(3.0, 0.2, 0.05, 0.0, 103.0, 0.2);
  for (const StageTarget target : {StageTarget{0.0, 0.0, 0.0}, StageTarget{3.6, -2.0, 0.0}}) {
    const auto stage = BuildStage(StraightAlongX(), start, target, 15, kDt, FeasibilityLimits{});
    ASSERT_TRUE(stage.has_value());
    for (const State& row : stage->rows) {
      EXPECT_EQ(row.x_m, 3.0);
      EXPECT_EQ(row.y_m, 0.2);
      EXPECT_EQ(row.heading_rad, 0.05);
      EXPECT_EQ(row.speed_mps, 0.0);
    }
    EXPECT_EQ(stage->end.s_m, 103.0);
    EXPECT_EQ(stage->end.lateral_m, 0.2);
  }
}

TEST(BuildStageTest, LaneChangeShorterThanTheLateralMoveIsUnreachable) {
  // From rest at 1.5 m/s² the stage covers 1.69 m: less than the 3.6 m move.
  EXPECT_FALSE(BuildStage(StraightAlongX(), At(0.0, 0.0, 0.0, 0.0, 100.0, 0.0), {3.6, 1.5, 0.0}, 15,
                          kDt, FeasibilityLimits{})
                   .has_value());
  // Straight ahead from rest is fine.
  const auto ahead = BuildStage(StraightAlongX(), At(0.0, 0.0, 0.0, 0.0, 100.0, 0.0),
                                {0.0, 1.5, 0.0}, 15, kDt, FeasibilityLimits{});
  ASSERT_TRUE(ahead.has_value());
  EXPECT_NEAR(ahead->rows.back().x_m, 1.6875, 1e-9);
}

}  // namespace
}  // namespace hindsight
