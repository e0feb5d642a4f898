// The named behavior distributions.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "core/random.h"
#include "core/test/error_of.h"
#include "driving/traffic/traffic.h"

namespace hindsight {
namespace {

using testing::ErrorOf;

constexpr double kLimit = 20.0;

TEST(BehaviorDistributionTest, NamesAreSourceAndTheTwoDeployments) {
  EXPECT_EQ(BehaviorDistribution::Names(),
            (std::vector<std::string>{"source", "deployment", "deployment-hard"}));
  for (const std::string& n : BehaviorDistribution::Names())
    EXPECT_EQ(BehaviorDistribution::Named(n).name(), n);
}

TEST(BehaviorDistributionTest, UnknownNameThrowsNamingIt) {
  const std::string e = ErrorOf([] { BehaviorDistribution::Named("sauce"); });
  EXPECT_NE(e.find("\"sauce\""), std::string::npos) << e;
  EXPECT_NE(e.find("source, deployment, deployment-hard"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { BehaviorDistribution::Named(""); }), "");
}

TEST(BehaviorDistributionTest, SpeedLimitMustBePositive) {
  const auto d = BehaviorDistribution::Named("source");
  Rng rng(1);
  EXPECT_NE(ErrorOf([&] { d.Sample(rng, 0.0); }).find("speed_limit_mps = 0"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { d.Nominal(-1.0); }), "");
}

TEST(BehaviorDistributionTest, SamplesAreDeterministicGivenTheRngState) {
  for (const std::string& n : BehaviorDistribution::Names()) {
    const auto d = BehaviorDistribution::Named(n);
    Rng a(42), b(42), c(43);
    bool any_difference = false;
    for (int i = 0; i < 50; ++i) {
      const DriverParams x = d.Sample(a, kLimit), y = d.Sample(b, kLimit), z = d.Sample(c, kLimit);
      EXPECT_EQ(x.idm.desired_speed_mps, y.idm.desired_speed_mps);
      EXPECT_EQ(x.idm.time_gap_s, y.idm.time_gap_s);
      EXPECT_EQ(x.mobil.safe_braking_mps2, y.mobil.safe_braking_mps2);
      EXPECT_EQ(x.critical_gap_s, y.critical_gap_s);
      EXPECT_EQ(x.reacts_to_ego, y.reacts_to_ego);
      EXPECT_EQ(x.style, y.style);
      any_difference = any_difference || x.idm.time_gap_s != z.idm.time_gap_s;
    }
    EXPECT_TRUE(any_difference) << n;
  }
}

TEST(BehaviorDistributionTest, SourceStaysInItsDocumentedRanges) {
  const auto d = BehaviorDistribution::Named("source");
  Rng rng(7);
  for (int i = 0; i < 2000; ++i) {
    const DriverParams p = d.Sample(rng, kLimit);
    ASSERT_EQ(p.Validate(), "");
    EXPECT_GE(p.idm.desired_speed_mps, 0.9 * kLimit);
    EXPECT_LE(p.idm.desired_speed_mps, 1.1 * kLimit);
    EXPECT_GE(p.idm.time_gap_s, 1.2);
    EXPECT_LE(p.idm.time_gap_s, 1.8);
    EXPECT_GE(p.idm.max_accel_mps2, 2.5);
    EXPECT_LE(p.idm.max_accel_mps2, 3.5);
    EXPECT_EQ(p.idm.exponent, 4.0);
    EXPECT_EQ(p.mobil.politeness, 0.0);
    EXPECT_EQ(p.mobil.gain_threshold_mps2, 0.2);
    EXPECT_TRUE(p.reacts_to_ego);
    EXPECT_FALSE(p.stopped);
    EXPECT_EQ(p.reaction_gap_s, 0.0);
    EXPECT_EQ(p.style, "normal");
  }
}

TEST(BehaviorDistributionTest, DeploymentIsShiftedAsDocumented) {
  const auto src = BehaviorDistribution::Named("source");
  const auto dep = BehaviorDistribution::Named("deployment");
  Rng a(11), b(11);
  const int n = 4000;
  double src_speed_min = 1e9, src_speed_max = 0, dep_speed_min = 1e9, dep_speed_max = 0;
  std::map<std::string, int> styles;
  int ignores = 0, aggressive_cut_in = 0, hesitant_slow = 0;
  for (int i = 0; i < n; ++i) {
    const DriverParams s = src.Sample(a, kLimit);
    const DriverParams p = dep.Sample(b, kLimit);
    ASSERT_EQ(p.Validate(), "");
    src_speed_min = std::min(src_speed_min, s.idm.desired_speed_mps);
    src_speed_max = std::max(src_speed_max, s.idm.desired_speed_mps);
    dep_speed_min = std::min(dep_speed_min, p.idm.desired_speed_mps);
    dep_speed_max = std::max(dep_speed_max, p.idm.desired_speed_mps);
    ++styles[p.style];
    ignores += !p.reacts_to_ego;
    if (p.style == "aggressive") {
      EXPECT_LE(p.idm.time_gap_s, 0.9);
      EXPECT_GE(p.mobil.safe_braking_mps2, 5.0);
      EXPECT_LT(p.mobil.politeness, 0.0);
      aggressive_cut_in += p.mobil.gain_threshold_mps2 <= 0.05;
    }
    if (p.style == "hesitant") {
      EXPECT_GE(p.idm.time_gap_s, 2.0);
      EXPECT_GE(p.critical_gap_s, 6.0);
      EXPECT_GE(p.reaction_gap_s, 1.0);
      hesitant_slow += p.idm.desired_speed_mps <= 0.9 * kLimit;
    }
  }
  // Mixture weights 30 / 30 / 40 %, within 3 standard errors.
  EXPECT_NEAR(styles["hesitant"] / double(n), 0.3, 0.03);
  EXPECT_NEAR(styles["aggressive"] / double(n), 0.3, 0.03);
  EXPECT_NEAR(styles["normal"] / double(n), 0.4, 0.03);
  EXPECT_EQ(aggressive_cut_in, styles["aggressive"]);
  EXPECT_EQ(hesitant_slow, styles["hesitant"]);
  // 0.3 * 0.4 + 0.4 * 0.1 = 16 % ignore the robot.
  EXPECT_NEAR(ignores / double(n), 0.16, 0.02);
  // Speeds spread wider than in the source.
  EXPECT_LT(dep_speed_min, src_speed_min - 0.15 * kLimit);
  EXPECT_GT(dep_speed_max, src_speed_max + 0.15 * kLimit);
}

TEST(BehaviorDistributionTest, DeploymentHardIsShiftedFurtherAsDocumented) {
  const auto hard = BehaviorDistribution::Named("deployment-hard");
  Rng rng(13);
  const int n = 4000;
  std::map<std::string, int> styles;
  int ignores = 0;
  for (int i = 0; i < n; ++i) {
    const DriverParams p = hard.Sample(rng, kLimit);
    ASSERT_EQ(p.Validate(), "");
    ++styles[p.style];
    ignores += !p.reacts_to_ego;
    if (p.style == "aggressive") {
      EXPECT_GE(p.idm.desired_speed_mps, 1.15 * kLimit);
      EXPECT_LE(p.idm.time_gap_s, 0.7);
      EXPECT_LE(p.critical_gap_s, 1.8);
      EXPECT_EQ(p.mobil.politeness, -0.5);
    }
  }
  // Mixture weights 20 / 60 / 20 %, within 3 standard errors.
  EXPECT_NEAR(styles["hesitant"] / double(n), 0.2, 0.02);
  EXPECT_NEAR(styles["aggressive"] / double(n), 0.6, 0.025);
  EXPECT_NEAR(styles["normal"] / double(n), 0.2, 0.02);
  // 0.6 * 0.7 + 0.2 * 0.2 = 46 % ignore the robot.
  EXPECT_NEAR(ignores / double(n), 0.46, 0.025);
}

TEST(BehaviorDistributionTest, SourceNominalIsTheDesignDefaultDriver) {
  const DriverParams p = BehaviorDistribution::Named("source").Nominal(13.9);
  EXPECT_DOUBLE_EQ(p.idm.desired_speed_mps, 13.9);
  EXPECT_DOUBLE_EQ(p.idm.max_accel_mps2, 3.0);
  EXPECT_DOUBLE_EQ(p.idm.comfort_decel_mps2, 5.0);
  EXPECT_DOUBLE_EQ(p.idm.time_gap_s, 1.5);
  EXPECT_DOUBLE_EQ(p.idm.min_gap_m, 5.0);
  EXPECT_DOUBLE_EQ(p.idm.exponent, 4.0);
  EXPECT_DOUBLE_EQ(p.mobil.politeness, 0.0);
  EXPECT_DOUBLE_EQ(p.mobil.gain_threshold_mps2, 0.2);
  EXPECT_DOUBLE_EQ(p.mobil.safe_braking_mps2, 2.0);
  EXPECT_DOUBLE_EQ(p.critical_gap_s, 4.0);
  EXPECT_DOUBLE_EQ(p.lane_change_duration_s, 3.0);
  EXPECT_TRUE(p.reacts_to_ego);
  EXPECT_EQ(p.style, "nominal");
}

TEST(BehaviorDistributionTest, DeploymentNominalIsTheMixtureMean) {
  const DriverParams p = BehaviorDistribution::Named("deployment").Nominal(kLimit);
  // T: 0.3 * 2.5 + 0.3 * 0.7 + 0.4 * 1.5 = 1.56; v0: (0.3 * 0.8 + 0.3 * 1.2 + 0.4 * 1.0) L.
  EXPECT_NEAR(p.idm.time_gap_s, 1.56, 1e-12);
  EXPECT_NEAR(p.idm.desired_speed_mps, 1.0 * kLimit, 1e-12);
  EXPECT_NEAR(p.mobil.politeness, 0.3 * 0.35 - 0.3 * 0.3, 1e-12);
  EXPECT_TRUE(p.reacts_to_ego);  // 84 % do
  EXPECT_TRUE(p.may_change_lanes);
  EXPECT_EQ(p.Validate(), "");
  // The empirical mean of samples agrees.
  const auto dep = BehaviorDistribution::Named("deployment");
  Rng rng(3);
  double sum = 0;
  for (int i = 0; i < 20000; ++i) sum += dep.Sample(rng, kLimit).idm.time_gap_s;
  EXPECT_NEAR(sum / 20000, 1.56, 0.02);
}

}  // namespace
}  // namespace hindsight
