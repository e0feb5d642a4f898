#include "core/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

namespace hindsight {
namespace {

// Golden values come from an independent Python transcription of SplitMix64
// and xoshiro256** that reproduces the algorithms' published test vectors
// (SplitMix64 from 0: 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4; xoshiro256**
// from the state {1, 2, 3, 4}: 11520, 0, 1509978240, 1215971899390074240).

TEST(SplitMix64Test, MatchesThePublishedSequence) {
  EXPECT_EQ(SplitMix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(0x9E3779B97F4A7C15ULL), 0x6e789e6aa1b965f4ULL);
}

TEST(RngTest, FirstValuesArePinned) {
  Rng rng(42);
  EXPECT_EQ(rng.Next(), 0x5c8961e1f2055d33ULL);
  EXPECT_EQ(rng.Next(), 0xe182e8e848466886ULL);
  EXPECT_EQ(rng.Next(), 0x9f7313650e290a18ULL);
  Rng u(42);
  EXPECT_EQ(u.Uniform(), 0.36147128835911724);
  EXPECT_EQ(u.Uniform(), 0.880903774938156);
  EXPECT_EQ(u.Uniform(), 0.6228496667592119);
  Rng below(7);
  const std::vector<std::uint64_t> expected{8, 6, 2, 1, 6, 4, 5, 1};
  for (std::uint64_t e : expected) EXPECT_EQ(below.Below(10), e);
  // Box-Muller goes through the C library's log, cos and sin: equal to the
  // last few ulps, not bit for bit across libraries.
  Rng normal(2024);
  EXPECT_NEAR(normal.Normal(), 0.158967314798568, 1e-14);
  EXPECT_NEAR(normal.Normal(), 2.100040335615306, 1e-14);  // the pair's second value
}

TEST(RngTest, SameSeedReplaysTheSameSequence) {
  Rng a(123456789), b(123456789), c(123456790);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double ua = a.Uniform(), na = a.Normal(2.0, 3.0);
    const std::uint64_t ba = a.Below(17);
    EXPECT_EQ(ua, b.Uniform());
    EXPECT_EQ(na, b.Normal(2.0, 3.0));
    EXPECT_EQ(ba, b.Below(17));
    EXPECT_EQ(a.Bernoulli(0.3), b.Bernoulli(0.3));
    differs = differs || c.Uniform() != ua;
    c.Normal(2.0, 3.0);  // keep c in step with a
    c.Below(17);
    c.Bernoulli(0.3);
  }
  EXPECT_TRUE(differs);  // a neighbouring seed gives another sequence
}

TEST(RngTest, UniformIsInTheHalfOpenUnitInterval) {
  Rng rng(1);
  double lo = 1.0, hi = 0.0, sum = 0.0;
  constexpr int kDraws = 100000;
  for (int i = 0; i < kDraws; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u), hi = std::max(hi, u), sum += u;
  }
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
  // Mean 1/2, standard error 1/sqrt(12 n) ≈ 9e-4: 5 sigma.
  EXPECT_NEAR(sum / kDraws, 0.5, 5e-3);
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.Uniform(-2.0, 3.0);
    ASSERT_GE(x, -2.0);
    ASSERT_LT(x, 3.0);
  }
}

TEST(RngTest, NormalHasTheRequestedMeanAndVariance) {
  Rng rng(99);
  constexpr int kDraws = 100000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Normal(1.5, 2.0);
    ASSERT_TRUE(std::isfinite(x));
    sum += x, sum2 += x * x;
  }
  const double mean = sum / kDraws;
  const double var = sum2 / kDraws - mean * mean;
  // Standard errors: 2 / sqrt(n) ≈ 0.0063 for the mean, 4 sqrt(2 / n) ≈ 0.018
  // for the variance; 5 sigma.
  EXPECT_NEAR(mean, 1.5, 0.032);
  EXPECT_NEAR(var, 4.0, 0.09);
}

TEST(RngTest, BelowStaysInRangeAndCoversIt) {
  Rng rng(5);
  for (const std::uint64_t n : {1ULL, 2ULL, 7ULL, 1000ULL, (1ULL << 63) + 3}) {
    std::set<std::uint64_t> seen;
    for (int i = 0; i < 2000; ++i) {
      const std::uint64_t k = rng.Below(n);
      ASSERT_LT(k, n);
      if (n <= 7) seen.insert(k);
    }
    if (n <= 7) {
      EXPECT_EQ(seen.size(), n);  // every value drawn
    }
  }
}

TEST(RngTest, BernoulliFollowsItsProbability) {
  Rng rng(8);
  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += rng.Bernoulli(0.25);
  EXPECT_NEAR(hits / 1e5, 0.25, 0.007);  // 5 sigma
  EXPECT_FALSE(rng.Bernoulli(0.0));
  EXPECT_TRUE(rng.Bernoulli(1.0));
}

TEST(DeriveSeedTest, StreamsDifferAndArePinned) {
  EXPECT_EQ(DeriveSeed(42, 0), 0x45fdaa92f22a7a13ULL);
  EXPECT_EQ(DeriveSeed(42, 1), 0x89ad1bdbb209c529ULL);
  std::set<std::uint64_t> seeds;
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL})
    for (std::uint64_t stream = 0; stream < 100; ++stream) seeds.insert(DeriveSeed(seed, stream));
  EXPECT_EQ(seeds.size(), 300u);
  // Generators of neighbouring streams do not start alike.
  Rng a(DeriveSeed(7, 0)), b(DeriveSeed(7, 1));
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.Below(2) == b.Below(2);
  EXPECT_GT(equal, 20);
  EXPECT_LT(equal, 80);
}

}  // namespace
}  // namespace hindsight
