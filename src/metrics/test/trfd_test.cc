#include "metrics/trfd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

const std::vector<double> kPredicted{1.0, 2.0, 3.0, 4.0, 5.0};

TEST(TrfdTest, QIsFractionOfPredictedRewardsStrictlyGreater) {
  // r_exec = 3: predictions 4, 5 are greater -> q = 2/5; 3 itself does not count.
  EXPECT_DOUBLE_EQ(ComputeTrfd(kPredicted, 3.0)->q, 0.4);
  // As good as the best prediction: q = 0. Worse than all: q = 1.
  EXPECT_DOUBLE_EQ(ComputeTrfd(kPredicted, 5.0)->q, 0.0);
  EXPECT_DOUBLE_EQ(ComputeTrfd(kPredicted, 0.5)->q, 1.0);
  EXPECT_EQ(ComputeTrfd(kPredicted, 0.5)->predicted, 5);
}

TEST(TrfdTest, FlagsOnlyWhenQExceedsOneMinusP) {
  // r_exec = 1.5: q = 4/5 = 0.8 = 1 - 0.2 exactly: not flagged (strict).
  const auto boundary = ComputeTrfd(kPredicted, 1.5, 0.2);
  EXPECT_DOUBLE_EQ(boundary->q, 0.8);
  EXPECT_FALSE(boundary->flagged);
  // r_exec = 0.5: q = 1 > 0.8: flagged (realised reward below every prediction).
  EXPECT_TRUE(ComputeTrfd(kPredicted, 0.5, 0.2)->flagged);
  // A larger p flags more: q = 0.8 > 1 - 0.5.
  EXPECT_TRUE(ComputeTrfd(kPredicted, 1.5, 0.5)->flagged);
}

TEST(TrfdTest, IsNulloptWithoutPredictedRewards) { EXPECT_FALSE(ComputeTrfd({}, 1.0).has_value()); }

TEST(TrfdTest, ThrowsUnlessPIsInOpenUnitInterval) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ComputeTrfd(kPredicted, 1.0, 0.0), InvalidInput);
  EXPECT_THROW(ComputeTrfd(kPredicted, 1.0, 1.0), InvalidInput);
  EXPECT_THROW(ComputeTrfd(kPredicted, 1.0, -0.1), InvalidInput);
  EXPECT_THROW(ComputeTrfd(kPredicted, 1.0, nan), InvalidInput);
  EXPECT_THROW(ComputeTrfd({}, 1.0, 1.5), InvalidInput);  // validated even when empty
  const std::vector<double> bad{1.0, nan};
  EXPECT_THROW(ComputeTrfd(bad, 1.0), InvalidInput);
  EXPECT_THROW(ComputeTrfd(kPredicted, nan), InvalidInput);
}

TEST(TrfdTest, SceneIsFlaggedWhenAnyReplanIsAndScoresMaxQ) {
  const std::vector<TrfdResult> replans{{0.2, false, 5}, {1.0, true, 5}, {0.4, false, 5}};
  const auto scene = AggregateTrfd(replans);
  ASSERT_TRUE(scene.has_value());
  EXPECT_DOUBLE_EQ(scene->max_q, 1.0);
  EXPECT_TRUE(scene->flagged);
  EXPECT_EQ(scene->flagged_replans, 1);
  EXPECT_EQ(scene->replans, 3);
  const std::vector<TrfdResult> calm{{0.2, false, 5}, {0.6, false, 5}};
  EXPECT_FALSE(AggregateTrfd(calm)->flagged);
  EXPECT_DOUBLE_EQ(AggregateTrfd(calm)->max_q, 0.6);
  EXPECT_FALSE(AggregateTrfd({}).has_value());
}

TEST(EquallyWeightedSamplesTest, SharesSamplesByLargestRemainder) {
  // 0.6 / 0.25 / 0.15 of 20 samples: exactly 12, 5, 3 copies.
  const std::vector<double> values{-1.0, -2.0, -3.0};
  const std::vector<double> weights{0.6, 0.25, 0.15};
  const auto s = EquallyWeightedSamples(values, weights, 20);
  ASSERT_EQ(s.size(), 20u);
  EXPECT_EQ(std::count(s.begin(), s.end(), -1.0), 12);
  EXPECT_EQ(std::count(s.begin(), s.end(), -2.0), 5);
  EXPECT_EQ(std::count(s.begin(), s.end(), -3.0), 3);
  // 1/3 each of 10: floors 3,3,3; the one left goes to the lowest mode on a tie.
  const auto t = EquallyWeightedSamples(values, std::vector<double>{1, 1, 1}, 10);
  EXPECT_EQ(std::count(t.begin(), t.end(), -1.0), 4);
  EXPECT_EQ(std::count(t.begin(), t.end(), -3.0), 3);
  // Unnormalised weights; zero total goes to mode 0.
  EXPECT_EQ(EquallyWeightedSamples(values, std::vector<double>{0, 0, 0}, 4),
            (std::vector<double>{-1, -1, -1, -1}));
}

TEST(EquallyWeightedSamplesTest, RejectsBadInput) {
  const std::vector<double> v{1.0, 2.0};
  EXPECT_THROW(EquallyWeightedSamples(v, std::vector<double>{1.0}, 5), InvalidInput);
  EXPECT_THROW(EquallyWeightedSamples(v, std::vector<double>{1.0, -1.0}, 5), InvalidInput);
  EXPECT_THROW(EquallyWeightedSamples(v, std::vector<double>{1.0, 1.0}, 0), InvalidInput);
  EXPECT_THROW(EquallyWeightedSamples({}, {}, 3), InvalidInput);
}

}  // namespace
}  // namespace hindsight
