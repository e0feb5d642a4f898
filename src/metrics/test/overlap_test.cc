#include "metrics/overlap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(OnlyInTest, KeepsTheScenesNoOtherSetFound) {
  const FailureSet grm{"grm", {7, 2, 5, 2}};
  const FailureSet rm{"rm", {5, 9}};
  const FailureSet ade{"ade", {1, 7}};
  const std::vector<FailureSet> rm_only{rm};
  EXPECT_EQ(OnlyIn(grm, rm_only), (std::vector<std::size_t>{2, 7}));  // sorted, once
  const std::vector<FailureSet> both{rm, ade};
  EXPECT_EQ(OnlyIn(grm, both), (std::vector<std::size_t>{2}));
  EXPECT_EQ(OnlyIn(grm, {}), (std::vector<std::size_t>{2, 5, 7}));
  EXPECT_TRUE(OnlyIn(FailureSet{"x", {}}, both).empty());
}

TEST(OverlapTest, IsNotSymmetricWhenSetSizesDiffer) {
  // A = {0, 1, 2, 3}, B = {2, 3}: |A ∩ B| = 2.
  const std::vector<std::size_t> a{0, 1, 2, 3}, b{3, 2};
  EXPECT_DOUBLE_EQ(Overlap(a, b), 0.5);  // 2 / |A| = 2 / 4
  EXPECT_DOUBLE_EQ(Overlap(b, a), 1.0);  // 2 / |B| = 2 / 2
}

TEST(OverlapTest, IsNaNForAnEmptyFirstSetAndCountsDuplicatesOnce) {
  const std::vector<std::size_t> none, b{1, 2};
  EXPECT_TRUE(std::isnan(Overlap(none, b)));
  EXPECT_DOUBLE_EQ(Overlap(b, none), 0.0);
  const std::vector<std::size_t> dup{1, 1, 5};  // the set {1, 5}
  EXPECT_DOUBLE_EQ(Overlap(dup, b), 0.5);
}

TEST(OverlapTest, MatrixRowIsTheSetWhoseFailuresAreCovered) {
  const std::vector<FailureSet> sets{{"grm", {0, 1, 2, 3}}, {"ade", {2, 3}}, {"none", {}}};
  const OverlapMatrix m = ComputeOverlapMatrix(sets);
  ASSERT_EQ(m.names.size(), 3u);
  EXPECT_EQ(m.names[1], "ade");
  EXPECT_DOUBLE_EQ(m.at(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.at(0, 1), 0.5);  // half of grm's failures are ade's
  EXPECT_DOUBLE_EQ(m.at(1, 0), 1.0);  // all of ade's failures are grm's
  EXPECT_DOUBLE_EQ(m.at(0, 2), 0.0);
  EXPECT_TRUE(std::isnan(m.at(2, 0)));
  EXPECT_TRUE(std::isnan(m.at(2, 2)));
  EXPECT_TRUE(ComputeOverlapMatrix({}).values.empty());
}

TEST(SpearmanTest, MatchesHandComputedValueWithTiesAndDropsNaNPairs) {
  // After dropping the NaN pairs: x = {1, 2, 2, 3}, y = {1, 3, 2, 4}.
  // Ranks: x -> {1, 2.5, 2.5, 4}, y -> {1, 3, 2, 4}; both means 2.5.
  // dx = {-1.5, 0, 0, 1.5}, dy = {-1.5, 0.5, -0.5, 1.5}.
  // sum dx dy = 4.5, sum dx^2 = 4.5, sum dy^2 = 5 -> rho = 4.5 / sqrt(22.5) = sqrt(0.9).
  const std::vector<double> x{1, 2, kNaN, 2, 3, 7};
  const std::vector<double> y{1, 3, 5, 2, 4, kNaN};
  EXPECT_NEAR(SpearmanCorrelation(x, y), std::sqrt(0.9), 1e-15);
}

TEST(SpearmanTest, IsOneForMonotoneAndMinusOneForReversed) {
  const std::vector<double> x{0.1, 0.5, 0.7, 2.0}, y{1, 10, 100, 1000}, r{4, 3, 2, 1};
  EXPECT_NEAR(SpearmanCorrelation(x, y), 1.0, 1e-15);
  EXPECT_NEAR(SpearmanCorrelation(x, r), -1.0, 1e-15);
}

TEST(SpearmanTest, IsNaNForTooFewPairsOrZeroVariance) {
  const std::vector<double> one{1.0}, other{2.0};
  EXPECT_TRUE(std::isnan(SpearmanCorrelation(one, other)));
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({}, {})));
  const std::vector<double> x{1, 2, kNaN}, y{kNaN, 3, 4};  // one pair left
  EXPECT_TRUE(std::isnan(SpearmanCorrelation(x, y)));
  const std::vector<double> flat{2, 2, 2}, z{1, 2, 3};
  EXPECT_TRUE(std::isnan(SpearmanCorrelation(flat, z)));
  EXPECT_THROW(SpearmanCorrelation(flat, one), InvalidInput);
}

}  // namespace
}  // namespace hindsight
