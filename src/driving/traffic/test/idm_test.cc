// IDM and MOBIL: golden values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "driving/traffic/traffic.h"

namespace hindsight {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

IdmParams Params20() {
  IdmParams p;  // a = 3, b = 5, T = 1.5, s0 = 5, δ = 4
  p.desired_speed_mps = 20.0;
  return p;
}

TEST(IdmTest, FreeRoadAtDesiredSpeedIsZero) {
  const IdmParams p = Params20();
  EXPECT_DOUBLE_EQ(IdmAcceleration(p, 20.0, 0.0, kInf), 0.0);
}

TEST(IdmTest, StandstillOnFreeRoadIsMaxAccel) {
  const IdmParams p = Params20();
  EXPECT_DOUBLE_EQ(IdmAcceleration(p, 0.0, 0.0, kInf), 3.0);
}

TEST(IdmTest, FreeRoadHalfDesiredSpeed) {
  // a (1 - (1/2)^4) = 3 * 15/16.
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, kInf), 3.0 * 15.0 / 16.0);
}

TEST(IdmTest, GapEqualToDesiredGapAtEqualSpeeds) {
  // Δv = 0: s* = s0 + vT = 5 + 15 = 20; at s = s*: a (1 - (v/v0)^4 - 1) = -3/16.
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 10.0, 20.0), -3.0 / 16.0);
}

TEST(IdmTest, ApproachingASlowerLeader) {
  // s* = 5 + 15 + 10 * 5 / (2 sqrt(15)) = 20 + 25/sqrt(15) = 26.45497224367903;
  // a = 3 (1 - 1/16 - (s*/30)^2) = 0.4796148119539079.
  EXPECT_NEAR(IdmAcceleration(Params20(), 10.0, 5.0, 30.0), 0.4796148119539079, 1e-12);
}

TEST(IdmTest, FasterLeaderDoesNotShrinkTheDesiredGapBelowS0) {
  // vT + vΔv/(2√ab) = 15 + 10 * (-40) / 7.746 < 0 → s* = s0 = 5; at s = 10:
  // 3 (1 - 1/16 - 1/4) = 2.0625.
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 50.0, 10.0), 3.0 * (1 - 1.0 / 16 - 0.25));
}

TEST(IdmTest, StandstillAtMinGapIsInEquilibrium) {
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 0.0, 0.0, 5.0), 0.0);
}

TEST(IdmTest, NonPositiveGapBrakesAtTheLimit) {
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, 0.0), -9.0);
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, -3.0, 7.0), -7.0);
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, std::nan("")), -9.0);
}

TEST(IdmTest, ClampedToBrakingLimit) {
  // s* = 5 + 15 + 10*10/7.746 = 32.9; (32.9/1)^2 → far below -9.
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, 1.0), -9.0);
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), 10.0, 0.0, 1.0, 4.0), -4.0);
}

TEST(IdmTest, OtherExponentsUsePow) {
  IdmParams p = Params20();
  p.exponent = 2.0;
  EXPECT_DOUBLE_EQ(IdmAcceleration(p, 10.0, 0.0, kInf), 3.0 * 0.75);
}

TEST(IdmTest, NegativeSpeedCountsAsStandstill) {
  EXPECT_DOUBLE_EQ(IdmAcceleration(Params20(), -1.0, 0.0, kInf), 3.0);
}

TEST(IdmTest, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(IdmParams{}.Validate(), "");
  IdmParams p;
  p.desired_speed_mps = 0.0;
  EXPECT_NE(p.Validate().find("idm.desired_speed_mps = 0"), std::string::npos) << p.Validate();
  p = {};
  p.time_gap_s = -1;
  EXPECT_NE(p.Validate().find("time_gap_s = -1"), std::string::npos);
  p = {};
  p.min_gap_m = std::nan("");
  EXPECT_NE(p.Validate().find("min_gap_m"), std::string::npos);
  EXPECT_EQ(MobilParams{}.Validate(), "");
  MobilParams m;
  m.safe_braking_mps2 = 0;
  EXPECT_NE(m.Validate().find("mobil.safe_braking_mps2 = 0"), std::string::npos);
  EXPECT_EQ(DriverParams{}.Validate(), "");
  DriverParams d;
  d.lane_change_duration_s = 0;
  EXPECT_NE(d.Validate().find("lane_change_duration_s = 0"), std::string::npos);
  EXPECT_EQ(TrafficOptions{}.Validate(), "");
  TrafficOptions o;
  o.lookahead_m = -5;
  EXPECT_NE(o.Validate().find("lookahead_m = -5"), std::string::npos);
}

TEST(MobilTest, ChangesOnlyAboveTheGainThreshold) {
  MobilParams p;  // Δa_th = 0.2, p = 0, b_safe = 2
  MobilInputs in;
  in.me_now = -1.0;
  in.me_after = -1.0 + 0.2 - 1e-9;  // just below the threshold
  EXPECT_FALSE(EvaluateMobil(p, in).change);
  EXPECT_TRUE(EvaluateMobil(p, in).safe);
  EXPECT_LT(EvaluateMobil(p, in).incentive_mps2, 0.0);
  in.me_after = -1.0 + 0.2 + 1e-9;  // just above
  EXPECT_TRUE(EvaluateMobil(p, in).change);
  EXPECT_NEAR(EvaluateMobil(p, in).incentive_mps2, 1e-9, 1e-12);
}

TEST(MobilTest, UnsafeNeverChangesWhateverTheGain) {
  MobilParams p;
  MobilInputs in;
  in.me_now = -5.0, in.me_after = 3.0;
  in.new_follower_after = -2.0 - 1e-9;  // brakes a little harder than b_safe = 2
  const MobilDecision d = EvaluateMobil(p, in);
  EXPECT_FALSE(d.safe);
  EXPECT_FALSE(d.change);
  EXPECT_GT(d.incentive_mps2, 0.0);
  in.new_follower_after = -2.0;  // exactly b_safe is still safe
  EXPECT_TRUE(EvaluateMobil(p, in).change);
}

TEST(MobilTest, PolitenessWeighsTheFollowersGolden) {
  MobilParams p;
  p.politeness = 0.5;
  MobilInputs in;
  in.me_now = 0.0, in.me_after = 1.0;
  in.new_follower_now = 0.5, in.new_follower_after = -1.0;  // Δ = -1.5
  in.old_follower_now = -0.5, in.old_follower_after = 0.0;  // Δ = +0.5
  // 1 + 0.5 (-1.5 + 0.5) - 0.2 = 0.3.
  EXPECT_NEAR(EvaluateMobil(p, in).incentive_mps2, 0.3, 1e-12);
  EXPECT_TRUE(EvaluateMobil(p, in).change);
  p.politeness = 1.0;  // 1 - 1 - 0.2 < 0
  EXPECT_FALSE(EvaluateMobil(p, in).change);
  p.politeness = -0.3;  // an aggressive driver gains from the others' loss: 1 + 0.3 - 0.2
  EXPECT_NEAR(EvaluateMobil(p, in).incentive_mps2, 1.1, 1e-12);
}

TEST(MobilTest, BiasIsAddedToTheIncentive) {
  MobilParams p;
  MobilInputs in;
  in.me_after = 0.1;  // 0.1 - 0.2 < 0 without bias
  EXPECT_FALSE(EvaluateMobil(p, in).change);
  in.bias_mps2 = 0.15;
  EXPECT_NEAR(EvaluateMobil(p, in).incentive_mps2, 0.05, 1e-12);
  EXPECT_TRUE(EvaluateMobil(p, in).change);
}

}  // namespace
}  // namespace hindsight
