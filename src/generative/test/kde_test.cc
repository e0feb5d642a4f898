#include "generative/kde.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/test/error_of.h"
#include "core/types.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

// One-step samples from rows of D = robot.size() + human.size() values.
JointActionSamples OneStep(std::vector<ActionDim> robot, std::vector<ActionDim> human,
                           const std::vector<std::vector<double>>& rows) {
  JointActionSamples j;
  j.num_samples = static_cast<int>(rows.size());
  j.horizon = 1;
  j.robot_dims = std::move(robot);
  j.human_dims = std::move(human);
  for (const auto& r : rows) j.values.insert(j.values.end(), r.begin(), r.end());
  return j;
}

KdeOptions Fixed(std::vector<double> h) {
  KdeOptions o;
  o.bandwidth_rule = BandwidthRule::kFixed;
  o.fixed_bandwidths = std::move(h);
  return o;
}

// Composite Simpson's rule of f over [a, b] with n (even) intervals.
double Simpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

TEST(KdeOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(KdeOptions{}.Validate(), "");
  KdeOptions o;
  o.min_bandwidth = 0.0;
  EXPECT_EQ(o.Validate(), "min_bandwidth = 0: must be finite and > 0");
  o = Fixed({0.1, -0.2});
  EXPECT_EQ(o.Validate(), "fixed_bandwidths[1] = -0.2: must be finite and > 0");
  o = Fixed({});
  EXPECT_THAT(o.Validate(), HasSubstr("fixed_bandwidths is empty"));
  o = KdeOptions{};
  o.fixed_bandwidths = {0.1};
  EXPECT_THAT(o.Validate(), HasSubstr("bandwidth_rule = scott"));
  EXPECT_EQ(Fixed({0.1, 0.2}).Validate(), "");
}

TEST(ParseBandwidthSpecTest, ScottOrOneFixedBandwidthForEveryDimension) {
  EXPECT_EQ(ParseBandwidthSpec("scott", 2).bandwidth_rule, BandwidthRule::kScott);
  EXPECT_TRUE(ParseBandwidthSpec("scott", 2).fixed_bandwidths.empty());
  const KdeOptions fixed = ParseBandwidthSpec("0.25", 3);
  EXPECT_EQ(fixed.bandwidth_rule, BandwidthRule::kFixed);
  EXPECT_EQ(fixed.fixed_bandwidths, std::vector<double>({0.25, 0.25, 0.25}));
  EXPECT_EQ(fixed.Validate(), "");
  for (const char* bad : {"wide", "0", "-1", "nan", "inf", "0.1x", "", "Scott"})
    EXPECT_THAT(ErrorOf([&] { ParseBandwidthSpec(bad, 1); }),
                HasSubstr(std::string(bad) + ": must be scott or a fixed bandwidth"))
        << bad;
  EXPECT_THAT(ErrorOf([] { ParseBandwidthSpec("scott", 0); }), HasSubstr("dims = 0"));
}

TEST(StepKdeTest, RejectsFixedBandwidthsOfTheWrongSizeAndABadStep) {
  const auto j = OneStep({{"u", false}}, {{"h", true}}, {{0.0, 0.0}});
  try {
    StepKde(j, 0, Fixed({0.1}));
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("fixed_bandwidths has 1 values: expected one per joint "
                                    "dimension, D = 2 (D_R = 1 + D_H = 1)"));
  }
  EXPECT_THROW(StepKde(j, 1), InvalidInput);
  KdeOptions bad;
  bad.min_bandwidth = -1.0;
  EXPECT_THROW(StepKde(j, 0, bad), InvalidInput);
}

TEST(ScottBandwidthTest, GoldenValueByHandAndFloorForAConstantDimension) {
  // Dim 0: {0, 1, 2, 3}: mean 1.5, sample variance (2.25 + 0.25 + 0.25 + 2.25) / 3
  // = 5/3, sigma = 1.2909944487; S = 4, D = 2: factor 4^(-1/6) = 0.7937005259;
  // h0 = 1.0246629730. Dim 1 is constant: sigma = 0, h1 = the floor.
  const auto j =
      OneStep({{"a", false}}, {{"b", false}}, {{0.0, 5.0}, {1.0, 5.0}, {2.0, 5.0}, {3.0, 5.0}});
  KdeOptions o;
  o.min_bandwidth = 1e-3;
  const StepKde kde(j, 0, o);
  ASSERT_EQ(kde.bandwidths().size(), 2u);
  EXPECT_NEAR(kde.bandwidths()[0], 1.0246629730041619, 1e-13);
  EXPECT_EQ(kde.bandwidths()[1], 1e-3);
  EXPECT_EQ(ScottBandwidths(j, 0, 1e-3), kde.bandwidths());
}

TEST(ScottBandwidthTest, AngularDimensionUsesWrappedDeviationsFromTheCircularMean) {
  // pi - 0.1 and -pi + 0.1: circular mean pi, deviations -+0.1, sigma =
  // sqrt(0.02 / 1) = 0.1414213562; S = 2, D = 1: factor 2^(-1/5) = 0.8705505633;
  // h = 0.1231144413 (the linear sigma would be 4.37).
  const auto j = OneStep({{"heading_rad", true}}, {}, {{kPi - 0.1}, {-kPi + 0.1}});
  EXPECT_NEAR(ScottBandwidths(j, 0, 1e-6)[0], 0.12311444133449162, 1e-12);
}

TEST(ScottBandwidthTest, SingleSampleGetsTheFloor) {
  const auto j = OneStep({{"u", false}}, {}, {{0.3}});
  EXPECT_EQ(ScottBandwidths(j, 0, 0.05), std::vector<double>{0.05});
  EXPECT_THROW(ScottBandwidths(j, 0, 0.0), InvalidInput);
  EXPECT_THROW(ScottBandwidths(j, 2, 0.05), InvalidInput);
}

TEST(StandardNormalIntervalTest, CentralGoldenValueAndFarTailKeepsRelativePrecision) {
  EXPECT_NEAR(StandardNormalInterval(-1.0, 1.0), 0.6826894921370859, 1e-15);
  EXPECT_NEAR(StandardNormalInterval(-2.0, 0.0), 0.4772498680518208, 1e-15);
  // Q(30) = 4.906713927148187e-198; Q(31) is 1e-14 of it. 1 - 1 would give 0.
  EXPECT_NEAR(StandardNormalInterval(30.0, 31.0) / 4.906713927148187e-198, 1.0, 1e-12);
  EXPECT_NEAR(StandardNormalInterval(-31.0, -30.0) / 4.906713927148187e-198, 1.0, 1e-12);
  EXPECT_EQ(StandardNormalInterval(1.0, 1.0), 0.0);
}

TEST(StepKdeTest, DensityGoldenValueByHand) {
  // One sample at 0, h = 1: p(1) = phi(1) = exp(-1/2) / sqrt(2 pi).
  const auto j = OneStep({{"u", false}}, {}, {{0.0}});
  const StepKde kde(j, 0, Fixed({1.0}));
  EXPECT_NEAR(kde.Density(std::vector<double>{1.0}), 0.24197072451914337, 1e-15);
  // Two samples, h = 0.5: p(0) = (phi(0) + phi(2)) / (2 * 0.5).
  const auto two = OneStep({{"u", false}}, {}, {{0.0}, {1.0}});
  const StepKde k2(two, 0, Fixed({0.5}));
  EXPECT_NEAR(k2.Density(std::vector<double>{0.0}), 0.3989422804014327 + 0.05399096651318806,
              1e-14);
}

TEST(StepKdeTest, BoxProbabilityMatchesSimpsonIntegrationOfTheDensity1D) {
  const auto j = OneStep({{"u", false}}, {}, {{-0.4}, {0.05}, {0.1}, {0.7}, {1.3}});
  const StepKde kde(j, 0);  // Scott
  for (const double q : {-0.5, 0.0, 0.2, 1.0, 2.5}) {
    for (const double delta : {0.01, 0.1, 0.5}) {
      const double exact = kde.BoxProbability(std::vector<double>{q}, std::vector<double>{delta});
      const double numeric = Simpson([&](double x) { return kde.Density(std::vector<double>{x}); },
                                     q - delta, q + delta, 400);
      EXPECT_NEAR(exact, numeric, 1e-11) << "q = " << q << ", delta = " << delta;
    }
  }
}

TEST(StepKdeTest, BoxProbabilityMatchesSimpsonIntegrationOfTheDensity2DAcrossPi) {
  // A linear and an angular dimension; samples near +pi, the query box near
  // -pi straddles the wrap.
  const auto j =
      OneStep({{"u", false}, {"heading_rad", true}}, {},
              {{0.0, kPi - 0.02}, {0.2, -kPi + 0.05}, {-0.1, kPi - 0.15}, {0.3, 3.0}, {0.1, -3.0}});
  const StepKde kde(j, 0, Fixed({0.15, 0.1}));
  const std::vector<double> half = {0.1, 0.1};
  for (const std::vector<double>& q : std::vector<std::vector<double>>{
           {0.05, -kPi + 0.01}, {0.1, kPi - 0.05}, {0.0, -3.05}, {0.4, 2.9}}) {
    const double exact = kde.BoxProbability(q, half);
    const double numeric = Simpson(
        [&](double x) {
          return Simpson(
              [&](double y) {
                return kde.Density(std::vector<double>{x, y});
              },
              q[1] - half[1], q[1] + half[1], 200);
        },
        q[0] - half[0], q[0] + half[0], 200);
    EXPECT_NEAR(exact, numeric, 1e-10) << q[0] << ", " << q[1];
    EXPECT_GT(exact, 1e-3);
  }
}

TEST(StepKdeTest, SampleJustBelowPiAndQueryJustAbovePiAreCloseUnderWrapping) {
  // +pi - 0.01 and -pi + 0.01 are 0.02 apart on the circle: the same as a
  // linear sample at 0 and a query at 0.02.
  const auto angular = OneStep({{"heading_rad", true}}, {}, {{kPi - 0.01}});
  const auto linear = OneStep({{"x", false}}, {}, {{0.0}});
  const StepKde ka(angular, 0, Fixed({0.05}));
  const StepKde kl(linear, 0, Fixed({0.05}));
  const std::vector<double> half = {0.1};
  const double pa = ka.BoxProbability(std::vector<double>{-kPi + 0.01}, half);
  EXPECT_NEAR(pa, kl.BoxProbability(std::vector<double>{0.02}, half), 1e-14);
  EXPECT_GT(pa, 0.9);
  EXPECT_NEAR(ka.LogDensity(std::vector<double>{-kPi + 0.01}),
              kl.LogDensity(std::vector<double>{0.02}), 1e-12);
  // A linear dimension does not wrap: the same numbers are 2 pi apart.
  const auto unwrapped = OneStep({{"x", false}}, {}, {{kPi - 0.01}});
  EXPECT_LT(
      StepKde(unwrapped, 0, Fixed({0.05})).BoxProbability(std::vector<double>{-kPi + 0.01}, half),
      1e-300);
}

TEST(StepKdeTest, WrappedDifferenceIsTheNearestImageOfTheWrappedNormal) {
  // The exact wrapped normal sums the kernel over all images 2 pi k; with a
  // wide kernel (h = 1.2) the images matter and the approximation error is
  // bounded by 2 Phi(-(pi - delta) / h).
  const double h = 1.2, delta = 0.1, x = 2.5;
  const auto j = OneStep({{"a", true}}, {}, {{x}});
  const StepKde kde(j, 0, Fixed({h}));
  for (const double q : {-3.0, -1.0, 0.7, 3.1}) {
    double exact = 0.0;
    const double u = q - x;
    for (int k = -5; k <= 5; ++k) {
      exact += StandardNormalInterval((u + 2 * kPi * k - delta) / h, (u + 2 * kPi * k + delta) / h);
    }
    const double bound = 2.0 * StandardNormalInterval(-1e3, -(kPi - delta) / h);
    const double approx = kde.BoxProbability(std::vector<double>{q}, std::vector<double>{delta});
    EXPECT_LE(std::abs(approx - exact), bound) << q;
    EXPECT_LE(approx, exact);
  }
}

TEST(StepKdeTest, LogDensityIsExactFarFromSamplesAndClipsAtTheFloor) {
  const auto j = OneStep({{"u", false}}, {}, {{0.0}});
  const StepKde kde(j, 0, Fixed({1.0}));
  const std::vector<double> far = {100.0};
  EXPECT_EQ(kde.Density(far), 0.0);  // underflows
  EXPECT_NEAR(kde.LogDensity(far), -5000.0 - 0.5 * std::log(2.0 * kPi), 1e-9);
  EXPECT_EQ(kde.ClippedLogDensity(far), -20.0);
  EXPECT_EQ(kde.ClippedLogDensity(far, -1e4), kde.LogDensity(far));
  const std::vector<double> near = {0.0};
  EXPECT_NEAR(kde.ClippedLogDensity(near), -0.5 * std::log(2.0 * kPi), 1e-14);
}

TEST(StepKdeTest, QueriesOfTheWrongShapeOrValueNameTheArgument) {
  const auto j = OneStep({{"u", false}}, {{"heading_rad", true}}, {{0.0, 0.0}});
  const StepKde kde(j, 0, Fixed({1.0, 1.0}));
  try {
    kde.BoxProbability(std::vector<double>{0.0}, std::vector<double>{0.1, 0.1});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "StepKde (step 0): query.size() = 1: expected 2");
  }
  try {
    kde.BoxProbability(std::vector<double>{0.0, 0.0}, std::vector<double>{0.1, 0.0});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "StepKde (step 0): half_widths[1] 'heading_rad' = 0: must be finite and > 0");
  }
  try {
    kde.ConditionOnHuman(std::vector<double>{NAN}, std::vector<double>{0.1});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "StepKde (step 0): human_query[0] 'heading_rad' = nan: must be finite");
  }
  const HumanConditional c =
      kde.ConditionOnHuman(std::vector<double>{0.0}, std::vector<double>{0.1});
  EXPECT_THROW(c.RobotBoxProbability(std::vector<double>{0.0, 1.0}, std::vector<double>{0.1}),
               InvalidInput);
  EXPECT_THROW(c.RobotLogDensity(std::vector<double>{}), InvalidInput);
}

// Bayes, worked by hand: S = 2 samples (robot, human) = (0, 0) and (1, 1),
// h = 1, delta = 1. Box factors: a = Phi(1) - Phi(-1) = 0.6826894921 at
// distance 0, b = Phi(0) - Phi(-2) = 0.4772498681 at distance 1. Given the
// human at 0: the denominator is (a + b) / 2; robot at 0: (a^2 + b^2) / (a + b)
// = 0.5981626308; robot at 1: 2ab / (a + b) = 0.5617767294.
TEST(BayesConditionalTest, GoldenTwoSampleValuesByHand) {
  const auto j = OneStep({{"u", false}}, {{"v", false}}, {{0.0, 0.0}, {1.0, 1.0}});
  const StepKde kde(j, 0, Fixed({1.0, 1.0}));
  const std::vector<double> one = {1.0};
  const HumanConditional c = kde.ConditionOnHuman(std::vector<double>{0.0}, one);
  EXPECT_NEAR(c.human_box_probability(), 0.5799696800944534, 1e-15);
  EXPECT_NEAR(c.RobotBoxProbability(std::vector<double>{0.0}, one), 0.5981626307748326, 1e-15);
  EXPECT_NEAR(c.RobotBoxProbability(std::vector<double>{1.0}, one), 0.5617767294140740, 1e-15);
  EXPECT_FALSE(c.OutOfSupport(1e-12));
  // The numerator is the joint box probability: P(joint) = P(cond) * P(human).
  EXPECT_NEAR(kde.BoxProbability(std::vector<double>{1.0, 0.0}, std::vector<double>{1.0, 1.0}),
              c.RobotBoxProbability(std::vector<double>{1.0}, one) * c.human_box_probability(),
              1e-15);
}

TEST(BayesConditionalTest, SumsToOneOverAGridOfRobotBoxesTilingTheSupport) {
  // 2-D robot action (a turn rate and an angular heading) and a human heading;
  // 60 samples from two modes, the robot headings straddling +-pi. Robot boxes: the turn rate in
  // [-3, 3) by boxes of 2 * 0.05, the heading over (-pi, pi] by 32 boxes of 2 * pi / 32.
  Rng rng(11);
  std::vector<std::vector<double>> rows;
  for (int s = 0; s < 60; ++s) {
    const bool left = s % 2 == 0;
    rows.push_back({rng.Normal(left ? 0.5 : -0.5, 0.2),
                    WrapAngle(rng.Normal(left ? kPi - 0.2 : kPi + 0.2, 0.1)),
                    WrapAngle(rng.Normal(left ? 1.0 : -1.0, 0.2))});
  }
  const auto j = OneStep({{"turn_rate_radps", false}, {"heading_rad", true}},
                         {{"human_heading_rad", true}}, rows);
  const StepKde kde(j, 0);  // Scott
  // h << pi: the nearest-image kernel misses < 2 Phi(-(pi - delta) / h) of the circle.
  ASSERT_LT(kde.bandwidths()[1], 0.3);
  const std::vector<double> robot_half = {0.05, kPi / 32};
  for (const double human : {1.0, -1.0, 0.0, kPi}) {
    const HumanConditional c =
        kde.ConditionOnHuman(std::vector<double>{human}, std::vector<double>{0.1});
    double sum = 0.0;
    for (int i = 0; i < 60; ++i) {
      for (int k = 0; k < 32; ++k) {
        const std::vector<double> q = {-3.0 + 0.05 * (2 * i + 1), -kPi + kPi / 32 * (2 * k + 1)};
        sum += c.RobotBoxProbability(q, robot_half);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-9) << "human heading " << human;
  }
}

TEST(BayesConditionalTest, OutOfSupportWhenTheHumanDenominatorUnderflows) {
  const auto j = OneStep({{"u", false}}, {{"v", false}}, {{0.0, 0.0}, {0.1, 0.2}});
  const StepKde kde(j, 0, Fixed({0.1, 0.1}));
  const HumanConditional c =
      kde.ConditionOnHuman(std::vector<double>{50.0}, std::vector<double>{0.1});
  EXPECT_EQ(c.human_box_probability(), 0.0);
  EXPECT_TRUE(c.OutOfSupport(0.0));
  EXPECT_EQ(c.RobotBoxProbability(std::vector<double>{0.0}, std::vector<double>{0.1}), 0.0);
  // The log-density conditional stays finite (log-sum-exp): the nearer sample dominates.
  EXPECT_TRUE(std::isfinite(c.RobotLogDensity(std::vector<double>{0.1})));
  // Barely reachable (8 bandwidths): not underflowed, but below 1e-12.
  const HumanConditional tail =
      kde.ConditionOnHuman(std::vector<double>{1.0}, std::vector<double>{0.1});
  EXPECT_GT(tail.human_box_probability(), 0.0);
  EXPECT_FALSE(tail.OutOfSupport(0.0));
  EXPECT_TRUE(tail.OutOfSupport(1e-12));
  const HumanConditional inside =
      kde.ConditionOnHuman(std::vector<double>{0.1}, std::vector<double>{0.1});
  EXPECT_FALSE(inside.OutOfSupport(1e-12));
}

TEST(BayesConditionalTest, LogDensityConditionalIsJointMinusMarginal) {
  const auto j =
      OneStep({{"u", false}}, {{"heading_rad", true}}, {{0.0, 0.1}, {0.5, 3.0}, {-0.2, -3.1}});
  const StepKde kde(j, 0, Fixed({0.3, 0.4}));
  const HumanConditional c =
      kde.ConditionOnHuman(std::vector<double>{3.1}, std::vector<double>{0.1});
  const auto marginal = OneStep({{"heading_rad", true}}, {}, {{0.1}, {3.0}, {-3.1}});
  const StepKde km(marginal, 0, Fixed({0.4}));
  EXPECT_NEAR(c.human_log_density(), km.LogDensity(std::vector<double>{3.1}), 1e-13);
  EXPECT_NEAR(c.RobotLogDensity(std::vector<double>{0.2}),
              kde.LogDensity(std::vector<double>{0.2, 3.1}) - c.human_log_density(), 1e-13);
}

TEST(BayesConditionalTest, WithoutHumanDimensionsTheConditionalIsTheRobotMarginal) {
  const auto j = OneStep({{"u", false}}, {}, {{0.0}, {0.3}});
  const StepKde kde(j, 0, Fixed({0.2}));
  const HumanConditional c = kde.ConditionOnHuman({}, {});
  EXPECT_EQ(c.human_box_probability(), 1.0);
  EXPECT_EQ(c.human_log_density(), 0.0);
  const std::vector<double> q = {0.1}, half = {0.1};
  EXPECT_DOUBLE_EQ(c.RobotBoxProbability(q, half), kde.BoxProbability(q, half));
  EXPECT_NEAR(c.RobotLogDensity(q), kde.LogDensity(q), 1e-14);
}

}  // namespace
}  // namespace hindsight
