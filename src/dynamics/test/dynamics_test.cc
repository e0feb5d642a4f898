#include "dynamics/dynamics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

// The unicycle ODE with constant (a, ω) integrated by RK4 in `n` substeps
// (no speed clamp): the reference for the closed-form arc.
State Rk4Unicycle(State s, double a, double w, double dt, int n) {
  const double h = dt / n;
  auto f = [&](const State& q) {
    return State{q.speed_mps * std::cos(q.heading_rad), q.speed_mps * std::sin(q.heading_rad), w,
                 a};
  };
  auto add = [](const State& q, const State& d, double k) {
    return State{q.x_m + k * d.x_m, q.y_m + k * d.y_m, q.heading_rad + k * d.heading_rad,
                 q.speed_mps + k * d.speed_mps};
  };
  for (int i = 0; i < n; ++i) {
    const State k1 = f(s), k2 = f(add(s, k1, h / 2)), k3 = f(add(s, k2, h / 2)),
                k4 = f(add(s, k3, h));
    s = {s.x_m + h / 6 * (k1.x_m + 2 * k2.x_m + 2 * k3.x_m + k4.x_m),
         s.y_m + h / 6 * (k1.y_m + 2 * k2.y_m + 2 * k3.y_m + k4.y_m),
         s.heading_rad +
             h / 6 * (k1.heading_rad + 2 * k2.heading_rad + 2 * k3.heading_rad + k4.heading_rad),
         s.speed_mps + h * a};
  }
  return s;
}

void ExpectStateNear(const State& a, const State& b, double tol) {
  EXPECT_NEAR(a.x_m, b.x_m, tol);
  EXPECT_NEAR(a.y_m, b.y_m, tol);
  EXPECT_NEAR(WrapAngle(a.heading_rad - b.heading_rad), 0.0, tol);
  EXPECT_NEAR(a.speed_mps, b.speed_mps, tol);
}

TEST(FeasibilityLimitsTest, DefaultsAreValidAndMatchTheDesign) {
  const FeasibilityLimits l;
  EXPECT_EQ(l.Validate(), "");
  EXPECT_EQ(l.min_speed_mps, 0.0);
  EXPECT_EQ(l.max_speed_mps, 30.0);
  EXPECT_EQ(l.min_accel_mps2, -6.0);
  EXPECT_EQ(l.max_accel_mps2, 4.0);
  EXPECT_EQ(l.yaw_rate_per_speed, 0.5);
}

TEST(FeasibilityLimitsTest, ValidateNamesTheBadField) {
  auto why = [](auto mutate) {
    FeasibilityLimits l;
    mutate(l);
    return l.Validate();
  };
  EXPECT_THAT(why([](auto& l) { l.min_speed_mps = std::nan(""); }),
              HasSubstr("min_speed_mps = nan"));
  EXPECT_THAT(why([](auto& l) { l.max_speed_mps = -1; }),
              HasSubstr("max_speed_mps = -1: must be finite and > min_speed_mps = 0"));
  EXPECT_THAT(why([](auto& l) { l.min_accel_mps2 = -INFINITY; }),
              HasSubstr("min_accel_mps2 = -inf"));
  EXPECT_THAT(why([](auto& l) { l.max_accel_mps2 = -6; }), HasSubstr("max_accel_mps2 = -6"));
  EXPECT_THAT(why([](auto& l) { l.yaw_rate_per_speed = -0.1; }),
              HasSubstr("yaw_rate_per_speed = -0.1"));
  EXPECT_THAT(why([](auto& l) { l.tolerance = -1e-3; }), HasSubstr("tolerance = -0.001"));
}

TEST(BicycleParamsTest, ValidateNamesTheBadField) {
  EXPECT_EQ(BicycleParams{}.Validate(), "");
  BicycleParams p;
  p.wheelbase_m = 0;
  EXPECT_THAT(p.Validate(), HasSubstr("wheelbase_m = 0"));
  p = {};
  p.max_steer_rad = kPi / 2;
  EXPECT_THAT(p.Validate(), HasSubstr("max_steer_rad = 1.57"));
  p.max_steer_rad = 0;
  EXPECT_THAT(p.Validate(), HasSubstr("max_steer_rad = 0"));
}

TEST(UnicycleTest, DrivesStraightAtConstantSpeed) {
  const State s{1, 2, 0.3, 5};
  const State n = StepUnicycle(s, {0, 0}, 0.1);
  EXPECT_DOUBLE_EQ(n.x_m, 1 + 0.5 * std::cos(0.3));
  EXPECT_DOUBLE_EQ(n.y_m, 2 + 0.5 * std::sin(0.3));
  EXPECT_DOUBLE_EQ(n.heading_rad, 0.3);
  EXPECT_DOUBLE_EQ(n.speed_mps, 5.0);
}

TEST(UnicycleTest, AcceleratesAlongTheHeading) {
  // v0 = 2, a = 3 for 2 s: v = 8, distance v0 T + a T² / 2 = 10.
  const State n = StepUnicycle({0, 0, kPi / 2, 2}, {3, 0}, 2.0);
  EXPECT_NEAR(n.x_m, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(n.y_m, 10.0);
  EXPECT_DOUBLE_EQ(n.speed_mps, 8.0);
}

TEST(UnicycleTest, QuarterTurnEndsOnTheCircle) {
  // v = 10, ω = 1 for π/2 s: a quarter circle of radius 10 turning left.
  const State n = StepUnicycle({0, 0, 0, 10}, {0, 1}, kPi / 2);
  EXPECT_NEAR(n.x_m, 10.0, 1e-12);
  EXPECT_NEAR(n.y_m, 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(n.heading_rad, kPi / 2);
}

TEST(UnicycleTest, ConstantTurnReturnsToTheStartAfterAFullPeriod) {
  constexpr int kSteps = 126;
  constexpr double kDt = 0.1;
  const double w = 2 * kPi / (kSteps * kDt);
  const double v = 10.0;
  const State start{3, -4, 0.7, v};
  State s = start;
  for (int i = 0; i < kSteps; ++i) {
    s = StepUnicycle(s, {0, w}, kDt);
    if (i + 1 == kSteps / 2) {
      // Half way round: a diameter 2v/ω to the left of the start.
      const double d = 2 * v / w;
      EXPECT_NEAR(s.x_m, start.x_m - d * std::sin(0.7), 1e-9);
      EXPECT_NEAR(s.y_m, start.y_m + d * std::cos(0.7), 1e-9);
    }
  }
  ExpectStateNear(s, start, 1e-9);
}

TEST(UnicycleTest, MatchesRk4WithAccelerationAtEveryTurnRate) {
  // Including turn rates either side of the series/closed-form switch at
  // |ω dt| = 0.5 and a tiny one where the closed form would cancel.
  for (const double w : {0.0, 1e-7, -3e-4, 0.2, 4.99999, 5.00001, -5.00001, 12.0}) {
    const State s{1, 1, -0.4, 6};
    const State exact = StepUnicycle(s, {1.5, w}, 0.1);
    const State ref = Rk4Unicycle(s, 1.5, w, 0.1, 2000);
    SCOPED_TRACE(w);
    ExpectStateNear(exact, ref, 1e-12);
  }
}

TEST(UnicycleTest, ClampsTheSpeedAndUsesTheClampedAcceleration) {
  // 29 m/s + 4 m/s² · 0.5 s would be 31: clamped to 30, so a = 2 over the step
  // and the distance 29 · 0.5 + 2 · 0.5² / 2 = 14.75.
  State n = StepUnicycle({0, 0, 0, 29}, {4, 0}, 0.5);
  EXPECT_DOUBLE_EQ(n.speed_mps, 30.0);
  EXPECT_DOUBLE_EQ(n.x_m, 14.75);
  // Braking to a stop never reverses: 1 m/s, −6 m/s² for 0.5 s stops at 0
  // with a = −2: distance 0.25.
  n = StepUnicycle({0, 0, 0, 1}, {-6, 0}, 0.5);
  EXPECT_DOUBLE_EQ(n.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(n.x_m, 0.25);
  // Custom limits.
  FeasibilityLimits slow;
  slow.max_speed_mps = 5.0;
  EXPECT_DOUBLE_EQ(StepUnicycle({0, 0, 0, 4}, {10, 0}, 1.0, slow).speed_mps, 5.0);
}

TEST(UnicycleTest, WrapsTheHeading) {
  const State n = StepUnicycle({0, 0, 3.1, 1}, {0, 1}, 0.1);
  EXPECT_NEAR(n.heading_rad, 3.2 - 2 * kPi, 1e-12);
}

TEST(UnicycleTest, RejectsBadStepInputs) {
  EXPECT_THAT(ErrorOf([] { StepUnicycle({}, {}, 0.0); }), HasSubstr("dt_s = 0: must be finite"));
  EXPECT_THAT(ErrorOf([] { StepUnicycle({}, {}, std::nan("")); }), HasSubstr("dt_s = nan"));
  FeasibilityLimits bad;
  bad.max_speed_mps = -1;
  EXPECT_THAT(ErrorOf([&] { StepUnicycle({}, {}, 0.1, bad); }),
              HasSubstr("StepUnicycle: limits.max_speed_mps = -1"));
}

TEST(BicycleTest, ZeroSteerEqualsTheUnicycle) {
  const State s{2, -1, 0.5, 7};
  const State b = StepBicycle(s, {1.2, 0.0}, {}, 0.1);
  const State u = StepUnicycle(s, {1.2, 0.0}, 0.1);
  EXPECT_EQ(b.x_m, u.x_m);
  EXPECT_EQ(b.y_m, u.y_m);
  EXPECT_EQ(b.heading_rad, u.heading_rad);
  EXPECT_EQ(b.speed_mps, u.speed_mps);
}

TEST(BicycleTest, YawRateIsMeanSpeedTimesTanSteerOverWheelbase) {
  // v0 = 10, a = 2 for 1 s: mean speed 11; δ = 0.1, L = 2.8.
  const BicycleParams p;
  const State b = StepBicycle({0, 0, 0, 10}, {2, 0.1}, p, 1.0);
  const double w = 11 * std::tan(0.1) / 2.8;
  EXPECT_NEAR(b.heading_rad, w, 1e-15);
  const State u = StepUnicycle({0, 0, 0, 10}, {2, w}, 1.0);
  EXPECT_EQ(b.x_m, u.x_m);
  EXPECT_EQ(b.y_m, u.y_m);
}

TEST(BicycleTest, ClampsTheSteeringAngle) {
  const BicycleParams p;  // max 0.6 rad
  const State a = StepBicycle({0, 0, 0, 10}, {0, 1.2}, p, 0.1);
  const State b = StepBicycle({0, 0, 0, 10}, {0, 0.6}, p, 0.1);
  EXPECT_EQ(a.heading_rad, b.heading_rad);
  const State c = StepBicycle({0, 0, 0, 10}, {0, -1.2}, p, 0.1);
  EXPECT_EQ(c.heading_rad, -b.heading_rad);
  BicycleParams bad;
  bad.wheelbase_m = -1;
  EXPECT_THAT(ErrorOf([&] { StepBicycle({}, {}, bad, 0.1); }),
              HasSubstr("StepBicycle: params.wheelbase_m = -1"));
}

// A feasible 5-row trajectory at 10 m/s turning gently, dt = 0.1.
std::vector<State> Feasible(const State& start) {
  std::vector<State> rows;
  State s = start;
  for (int i = 0; i < 5; ++i) rows.push_back(s = StepUnicycle(s, {1.0, 0.3}, 0.1));
  return rows;
}

TEST(FeasibilityTest, AcceptsAFeasibleTrajectory) {
  const State start{0, 0, 0, 10};
  const auto r = CheckFeasibility(start, Feasible(start), 0.1, {});
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.row, -1);
  EXPECT_EQ(r.reason, "");
  EXPECT_TRUE(CheckFeasibility(start, {}, 0.1, {}).feasible);  // empty: nothing to violate
}

TEST(FeasibilityTest, ReportsEachViolatedBoundWithItsRow) {
  const State start{0, 0, 0, 10};
  struct Case {
    int row;
    std::optional<double> speed_mps;  ///< nullopt: keep the row's speed
    double heading_change_rad;
    const char* reason;
  };
  // Row `row` gets speed `speed_mps` (the rows after it keep theirs) and a
  // heading change from the previous row.
  const Case cases[] = {
      {2, 31.0, 0.0, "speed 31 m/s > 30"},  // also an acceleration violation: speed first
      {3, -0.5, 0.0, "speed -0.5 m/s < 0"}, {1, 10.1 + 0.6, 0.0, "m/s² > 4"},
      {4, 10.4 - 0.7, 0.0, "m/s² < -6"},    {2, std::nullopt, 0.52, "|yaw rate| 5.2"},
  };
  for (const Case& c : cases) {
    auto rows = Feasible(start);
    if (c.speed_mps) rows[c.row].speed_mps = *c.speed_mps;
    if (c.heading_change_rad != 0)
      rows[c.row].heading_rad = rows[c.row - 1].heading_rad + c.heading_change_rad;
    const auto r = CheckFeasibility(start, rows, 0.1, {});
    SCOPED_TRACE(c.reason);
    EXPECT_FALSE(r.feasible);
    EXPECT_EQ(r.row, c.row);
    EXPECT_THAT(r.reason, HasSubstr(c.reason));
  }
}

TEST(FeasibilityTest, RespectsTheTolerance) {
  FeasibilityLimits l;
  l.tolerance = 1e-3;
  const State start{0, 0, 0, 10};
  // Acceleration 4 + 0.5e-3 m/s² is within the tolerance; 4 + 2e-3 is not.
  std::vector<State> rows{{1, 0, 0, 10 + 0.1 * (4 + 0.5e-3)}};
  EXPECT_TRUE(CheckFeasibility(start, rows, 0.1, l).feasible);
  rows[0].speed_mps = 10 + 0.1 * (4 + 2e-3);
  EXPECT_FALSE(CheckFeasibility(start, rows, 0.1, l).feasible);
  // Speed 30 + 0.5e-3 passes, 30 + 2e-3 does not.
  const State fast{0, 0, 0, 30};
  EXPECT_TRUE(CheckFeasibility(fast, std::vector<State>{{3, 0, 0, 30 + 0.5e-3}}, 0.1, l).feasible);
  EXPECT_FALSE(CheckFeasibility(fast, std::vector<State>{{3, 0, 0, 30 + 2e-3}}, 0.1, l).feasible);
  // With no tolerance, the bound itself is feasible.
  l.tolerance = 0;
  EXPECT_TRUE(CheckFeasibility(fast, std::vector<State>{{3, 0, 0, 30}}, 0.1, l).feasible);
}

TEST(FeasibilityTest, YawRateBoundUsesTheFasterRowAndWrapsHeadings) {
  // Slowing from 10 to 9.6 m/s while turning at 4.9 rad/s: within 0.5 · 10,
  // though above 0.5 · 9.6.
  const State start{0, 0, 0, 10};
  EXPECT_TRUE(CheckFeasibility(start, std::vector<State>{{1, 0, 0.49, 9.6}}, 0.1, {}).feasible);
  // From 3.1 rad to −3.1 rad is a turn of 0.083 rad, not 6.2.
  const State back{0, 0, 3.1, 10};
  EXPECT_TRUE(CheckFeasibility(back, std::vector<State>{{1, 0, -3.1, 10}}, 0.1, {}).feasible);
  // Standing still, any turn is infeasible (curvature bound).
  const State still{0, 0, 0, 0};
  const auto r = CheckFeasibility(still, std::vector<State>{{0, 0, 0.25, 0}}, 0.5, {});
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.reason, "|yaw rate| 0.5 rad/s > 0 (= 0.5 rad/m x 0 m/s)");
}

TEST(FeasibilityTest, NonFiniteStatesAreInfeasible) {
  const State start{0, 0, 0, 10};
  auto rows = Feasible(start);
  rows[3].x_m = std::nan("");
  auto r = CheckFeasibility(start, rows, 0.1, {});
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.row, 3);
  EXPECT_THAT(r.reason, HasSubstr("not finite"));
  r = CheckFeasibility({0, 0, 0, INFINITY}, Feasible(start), 0.1, {});
  EXPECT_EQ(r.row, -1);
  EXPECT_THAT(ErrorOf([&] { CheckFeasibility(start, rows, -0.1, {}); }),
              HasSubstr("CheckFeasibility: dt_s = -0.1"));
}

}  // namespace
}  // namespace hindsight
