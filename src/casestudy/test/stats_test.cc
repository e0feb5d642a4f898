#include "casestudy/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"

namespace hindsight::casestudy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(StatsTest, MeanAndStdUseTheSampleStandardDeviation) {
  // {1, 2, 3}: mean 2, squares 1 + 0 + 1 = 2, / (3 − 1) = 1 -> std 1.
  const std::vector<double> v{1.0, 2.0, 3.0};
  const MeanStd s = MeanAndStd(v);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.std, 1.0);
  EXPECT_EQ(s.n, 3);
  // {2, 4, 4, 4, 5, 5, 7, 9}: mean 5, squares 9+1+1+1+0+0+4+16 = 32 -> sqrt(32 / 7).
  const std::vector<double> w{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(MeanAndStd(w).mean, 5.0);
  EXPECT_DOUBLE_EQ(MeanAndStd(w).std, std::sqrt(32.0 / 7.0));
}

TEST(StatsTest, MeanAndStdAreNaNForTooFewValues) {
  const MeanStd none = MeanAndStd({});
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_TRUE(std::isnan(none.std));
  EXPECT_EQ(none.n, 0);
  const std::vector<double> one{3.5};
  const MeanStd s = MeanAndStd(one);
  EXPECT_DOUBLE_EQ(s.mean, 3.5);
  EXPECT_TRUE(std::isnan(s.std));
  EXPECT_EQ(s.n, 1);
}

TEST(StatsTest, PercentChangeIsRelativeToTheBase) {
  EXPECT_DOUBLE_EQ(PercentChange(3.0, 4.0), -25.0);  // 100 · (3 − 4) / 4
  EXPECT_DOUBLE_EQ(PercentChange(6.0, 4.0), 50.0);
  EXPECT_DOUBLE_EQ(PercentChange(4.0, 4.0), 0.0);
  EXPECT_TRUE(std::isnan(PercentChange(1.0, 0.0)));
}

TEST(StatsTest, DistinctResamplesCountsMultisets) {
  // C(2n − 1, n).
  EXPECT_EQ(DistinctResamples(0), 1U);
  EXPECT_EQ(DistinctResamples(1), 1U);
  EXPECT_EQ(DistinctResamples(2), 3U);                                          // {00, 01, 11}
  EXPECT_EQ(DistinctResamples(3), 10U);                                         // C(5, 3)
  EXPECT_EQ(DistinctResamples(4), 35U);                                         // C(7, 4)
  EXPECT_EQ(DistinctResamples(20), 68923264410ULL);                             // C(39, 20)
  EXPECT_EQ(DistinctResamples(34), 14226520737620288370ULL);                    // C(67, 34) < 2^64
  EXPECT_EQ(DistinctResamples(35), std::numeric_limits<std::uint64_t>::max());  // saturates
  EXPECT_EQ(DistinctResamples(1000), std::numeric_limits<std::uint64_t>::max());
  EXPECT_THROW(DistinctResamples(-1), InvalidInput);
}

TEST(StatsTest, BootstrapIsNotTestableWithThreeScenes) {
  // d = {0, 1, 4}: the 10 multisets of 3 scenes have sums 0, 1, 2, 3, 4, 5,
  // 6, 8, 9, 12, all distinct, so 2000 resamples see all 10 means, and no
  // more: below kMinDistinctOutcomes = 20.
  const std::vector<double> a{0.0, 1.0, 4.0};
  const std::vector<double> b{0.0, 0.0, 0.0};
  const BootstrapCi ci = PairedBootstrapMeanDiff(a, b, 2000, 7);
  EXPECT_EQ(ci.distinct_outcomes, 10);
  EXPECT_EQ(static_cast<std::uint64_t>(ci.distinct_outcomes), DistinctResamples(3));
  EXPECT_FALSE(ci.testable);
  EXPECT_EQ(ci.resamples, 2000);
}

TEST(StatsTest, BootstrapEstimateIsTheMeanPairedDifference) {
  // d = {3 − 1, 5 − 1, 7 − 1} = {2, 4, 6}: mean 4; every resample mean lies in [2, 6].
  const std::vector<double> a{3.0, 5.0, 7.0};
  const std::vector<double> b{1.0, 1.0, 1.0};
  const BootstrapCi ci = PairedBootstrapMeanDiff(a, b, 1000, 1);
  EXPECT_DOUBLE_EQ(ci.estimate, 4.0);
  EXPECT_GE(ci.low, 2.0);
  EXPECT_LE(ci.low, ci.estimate);
  EXPECT_GE(ci.high, ci.estimate);
  EXPECT_LE(ci.high, 6.0);
}

TEST(StatsTest, BootstrapOfAConstantDifferenceHasZeroWidth) {
  const std::vector<double> a{3.0, 4.0, 5.0};
  const std::vector<double> b{1.0, 2.0, 3.0};
  const BootstrapCi ci = PairedBootstrapMeanDiff(a, b, 500, 3);
  EXPECT_DOUBLE_EQ(ci.estimate, 2.0);
  EXPECT_DOUBLE_EQ(ci.low, 2.0);
  EXPECT_DOUBLE_EQ(ci.high, 2.0);
  EXPECT_EQ(ci.distinct_outcomes, 1);
  // One scene, one resample: the interval is that scene's difference.
  const std::vector<double> one_a{5.0};
  const std::vector<double> one_b{0.0};
  const BootstrapCi single = PairedBootstrapMeanDiff(one_a, one_b, 1, 3);
  EXPECT_DOUBLE_EQ(single.low, 5.0);
  EXPECT_DOUBLE_EQ(single.high, 5.0);
}

TEST(StatsTest, BootstrapPercentilesMatchTheTwoSceneDistribution) {
  // d = {0, 2}: resample means 0 (prob 1/4), 1 (1/2), 2 (1/4).
  // level 0.95 -> quantiles 0.025 and 0.975: 0 and 2.
  // level 0.4  -> quantiles 0.3 and 0.7: both inside the mass of 1.
  const std::vector<double> a{0.0, 2.0};
  const std::vector<double> b{0.0, 0.0};
  const BootstrapCi wide = PairedBootstrapMeanDiff(a, b, 10000, 11, 0.95);
  EXPECT_DOUBLE_EQ(wide.estimate, 1.0);
  EXPECT_DOUBLE_EQ(wide.low, 0.0);
  EXPECT_DOUBLE_EQ(wide.high, 2.0);
  EXPECT_EQ(wide.distinct_outcomes, 3);
  const BootstrapCi narrow = PairedBootstrapMeanDiff(a, b, 10000, 11, 0.4);
  EXPECT_DOUBLE_EQ(narrow.low, 1.0);
  EXPECT_DOUBLE_EQ(narrow.high, 1.0);
}

TEST(StatsTest, BootstrapIsTestableWithManyScenes) {
  std::vector<double> a(30);
  const std::vector<double> b(30, 0.0);
  for (int i = 0; i < 30; ++i) a[i] = i;  // mean 14.5
  const BootstrapCi ci = PairedBootstrapMeanDiff(a, b, 2000, 5);
  EXPECT_DOUBLE_EQ(ci.estimate, 14.5);
  EXPECT_TRUE(ci.testable);
  EXPECT_GE(ci.distinct_outcomes, kMinDistinctOutcomes);
  EXPECT_LT(ci.low, ci.estimate);
  EXPECT_GT(ci.high, ci.estimate);
}

TEST(StatsTest, BootstrapReplaysFromItsSeed) {
  const std::vector<double> a{0.3, 1.2, -0.4, 2.2, 0.9, 1.7, -1.1, 0.05};
  const std::vector<double> b{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  const BootstrapCi x = PairedBootstrapMeanDiff(a, b, 1000, 42);
  const BootstrapCi y = PairedBootstrapMeanDiff(a, b, 1000, 42);
  EXPECT_EQ(x.low, y.low);  // bit for bit
  EXPECT_EQ(x.high, y.high);
  EXPECT_EQ(x.distinct_outcomes, y.distinct_outcomes);
  const BootstrapCi z = PairedBootstrapMeanDiff(a, b, 1000, 43);
  EXPECT_TRUE(x.low != z.low || x.high != z.high);
  EXPECT_EQ(x.estimate, z.estimate);
}

TEST(StatsTest, BootstrapRejectsBadInput) {
  const std::vector<double> three{1.0, 2.0, 3.0};
  const std::vector<double> two{1.0, 2.0};
  const std::vector<double> none;
  const std::vector<double> with_nan{1.0, kNaN, 3.0};
  const std::vector<double> with_inf{1.0, 2.0, kInf};
  EXPECT_THROW(PairedBootstrapMeanDiff(three, two, 100, 0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(none, none, 100, 0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(three, three, 0, 0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(three, three, 100, 0, 0.0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(three, three, 100, 0, 1.0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(three, three, 100, 0, kNaN), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(with_nan, three, 100, 0), InvalidInput);
  EXPECT_THROW(PairedBootstrapMeanDiff(three, with_inf, 100, 0), InvalidInput);
  try {
    PairedBootstrapMeanDiff(three, two, 100, 0);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("a.size() = 3, b.size() = 2"), std::string::npos)
        << e.what();
  }
}

TEST(StatsTest, SignFlipOfAllNegativeDifferencesReachesTheSmallestP) {
  // Sign sums of {−1, −2, −3}: the observed −6 is the least of the 8.
  const std::vector<double> d{-1.0, -2.0, -3.0};
  const PermutationTest t = SignFlipTestLess(d, 0);
  EXPECT_DOUBLE_EQ(t.p_value, 1.0 / 8.0);
  EXPECT_DOUBLE_EQ(t.min_p, 1.0 / 8.0);
  EXPECT_DOUBLE_EQ(t.statistic, -2.0);
  EXPECT_TRUE(t.exact);
  EXPECT_EQ(t.n, 3);
}

TEST(StatsTest, SignFlipCountsTiesWithTheObserved) {
  // {−1, 1}: sign sums −2, 0, 0, 2; observed 0; three are <= 0.
  const std::vector<double> d{-1.0, 1.0};
  EXPECT_DOUBLE_EQ(SignFlipTestLess(d, 0).p_value, 3.0 / 4.0);
}

TEST(StatsTest, SignFlipMatchesAHandWorkedMixedCase) {
  // {−1, −2, 3}: sign sums ±1 ±2 ±3 = 6, 4, 2, 0, 0, −2, −4, −6; observed 0;
  // five are <= 0.
  const std::vector<double> d{-1.0, -2.0, 3.0};
  const PermutationTest t = SignFlipTestLess(d, 0);
  EXPECT_DOUBLE_EQ(t.p_value, 5.0 / 8.0);
  EXPECT_DOUBLE_EQ(t.statistic, 0.0);
}

TEST(StatsTest, SignFlipOfPositiveDifferencesIsOne) {
  // {1, 2, 3}: the observed 6 is the largest sum; all 8 are <= it.
  const std::vector<double> d{1.0, 2.0, 3.0};
  EXPECT_DOUBLE_EQ(SignFlipTestLess(d, 0).p_value, 1.0);
}

TEST(StatsTest, SignFlipKeepsZeros) {
  // {0, −1}: sums −1, 1, −1, 1 (the zero flips to itself); two are <= −1.
  const std::vector<double> d{0.0, -1.0};
  const PermutationTest t = SignFlipTestLess(d, 0);
  EXPECT_DOUBLE_EQ(t.p_value, 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(t.min_p, 1.0 / 4.0);
  EXPECT_EQ(t.n, 2);
  const std::vector<double> zeros{0.0, 0.0, 0.0};
  EXPECT_DOUBLE_EQ(SignFlipTestLess(zeros, 0).p_value, 1.0);
}

TEST(StatsTest, SignFlipCountsTiesUpToRounding) {
  // {0.3, −0.1, −0.2}: the exact sums are ±0.6, ±0.4, ±0.2, 0, 0 -> p = 5/8.
  // In doubles the observed sum is −2.8e-17 and its mirror (−0.3, 0.1, 0.2)
  // sums to +2.8e-17: only the tolerance counts that tie.
  const std::vector<double> d{0.3, -0.1, -0.2};
  EXPECT_DOUBLE_EQ(SignFlipTestLess(d, 0).p_value, 5.0 / 8.0);
}

TEST(StatsTest, SignFlipIsExactUpToTwentyDifferences) {
  const std::vector<double> twenty(20, -1.0);
  const PermutationTest exact = SignFlipTestLess(twenty, 0);
  EXPECT_TRUE(exact.exact);
  EXPECT_DOUBLE_EQ(exact.p_value, std::ldexp(1.0, -20));
  EXPECT_DOUBLE_EQ(exact.min_p, SmallestAttainableP(20));

  const std::vector<double> twenty_one(21, -1.0);
  const PermutationTest mc = SignFlipTestLess(twenty_one, 0, 999);
  EXPECT_FALSE(mc.exact);
  EXPECT_DOUBLE_EQ(mc.min_p, 1.0 / 1000.0);
}

TEST(StatsTest, SignFlipMonteCarloAddsOneToCountAndDraws) {
  // 25 differences of −1: only the all-negative vector (prob 2^−25) reaches
  // −1, so 1000 draws count none: p = (1 + 0) / (1 + 1000).
  const std::vector<double> d(25, -1.0);
  const PermutationTest t = SignFlipTestLess(d, 9, 1000);
  EXPECT_DOUBLE_EQ(t.p_value, 1.0 / 1001.0);
  EXPECT_DOUBLE_EQ(t.p_value, t.min_p);
  // All zeros: every draw ties the observed 0: p = 1001 / 1001.
  const std::vector<double> zeros(30, 0.0);
  EXPECT_DOUBLE_EQ(SignFlipTestLess(zeros, 9, 1000).p_value, 1.0);
}

TEST(StatsTest, SignFlipMonteCarloApproximatesTheExactP) {
  // {−1, 0 × 20}: the zeros flip to themselves, so half the sign vectors give
  // the observed −1: p = 1/2.
  std::vector<double> d(21, 0.0);
  d[0] = -1.0;
  const PermutationTest t = SignFlipTestLess(d, 4, 20000);
  EXPECT_FALSE(t.exact);
  EXPECT_NEAR(t.p_value, 0.5, 0.02);
}

TEST(StatsTest, SignFlipReplaysFromItsSeed) {
  std::vector<double> d(30);
  for (int i = 0; i < 30; ++i) d[i] = (i % 3 == 0 ? 1.0 : -0.6) * (1.0 + 0.1 * i);
  const PermutationTest x = SignFlipTestLess(d, 21, 5000);
  const PermutationTest y = SignFlipTestLess(d, 21, 5000);
  EXPECT_EQ(x.p_value, y.p_value);
  const PermutationTest z = SignFlipTestLess(d, 22, 5000);
  EXPECT_NE(x.p_value, z.p_value);
  EXPECT_EQ(x.statistic, z.statistic);
}

TEST(StatsTest, SignFlipRejectsBadInput) {
  const std::vector<double> none;
  const std::vector<double> with_nan{-1.0, kNaN};
  const std::vector<double> ok{-1.0, 2.0};
  EXPECT_THROW(SignFlipTestLess(none, 0), InvalidInput);
  EXPECT_THROW(SignFlipTestLess(with_nan, 0), InvalidInput);
  EXPECT_THROW(SignFlipTestLess(ok, 0, 0), InvalidInput);
}

TEST(StatsTest, SmallestAttainablePIsTwoToTheMinusN) {
  EXPECT_DOUBLE_EQ(SmallestAttainableP(0), 1.0);
  EXPECT_DOUBLE_EQ(SmallestAttainableP(3), 0.125);
  EXPECT_DOUBLE_EQ(SmallestAttainableP(20), 1.0 / 1048576.0);
  const std::vector<double> d{-1.0, -2.0, -3.0};
  EXPECT_DOUBLE_EQ(SmallestAttainableP(3), SignFlipTestLess(d, 0).min_p);
  EXPECT_THROW(SmallestAttainableP(-1), InvalidInput);
}

}  // namespace
}  // namespace hindsight::casestudy
