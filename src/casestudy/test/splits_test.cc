#include "casestudy/splits.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace hindsight::casestudy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Ids = std::vector<std::string>;

/// "s00", "s01", ...: n ids whose string order is their index order.
Ids MakeIds(int n, const char* prefix = "s") {
  Ids ids;
  for (int i = 0; i < n; ++i) ids.push_back(fmt::format("{}{:02d}", prefix, i));
  return ids;
}

/// Positions of `subset` in `all`; fails the test when one is missing.
std::vector<int> Positions(const Ids& all, const Ids& subset) {
  std::vector<int> p;
  for (const std::string& id : subset) {
    const auto it = std::find(all.begin(), all.end(), id);
    EXPECT_NE(it, all.end()) << id;
    p.push_back(static_cast<int>(it - all.begin()));
  }
  return p;
}

bool StrictlyIncreasing(const std::vector<int>& v) {
  return std::adjacent_find(v.begin(), v.end(), [](int a, int b) { return a >= b; }) == v.end();
}

TEST(SplitsTest, RankDescendingOrdersByScoreThenIdWithNaNLast) {
  const std::vector<RankedScene> scenes{{"b", 1.0}, {"d", kNaN},  {"a", 1.0},
                                        {"c", 3.0}, {"a0", kNaN}, {"e", 0.5}};
  EXPECT_EQ(RankDescending(scenes), (Ids{"c", "a", "b", "e", "a0", "d"}));
  EXPECT_TRUE(RankDescending({}).empty());
}

TEST(SplitsTest, RankDescendingRejectsDuplicateIds) {
  EXPECT_THROW(RankDescending({{"a", 1.0}, {"a", 2.0}}), InvalidInput);
}

TEST(SplitsTest, DefaultHoldoutSizesAreThePapersAndValid) {
  const HoldoutSizes sizes;
  EXPECT_EQ(sizes.high, 3);
  EXPECT_EQ(sizes.low, 17);
  EXPECT_EQ(sizes.Validate(), "");
  EXPECT_EQ((HoldoutSizes{-1, 17}.Validate()), "high = -1: must be >= 0");
  EXPECT_NE((HoldoutSizes{3, -2}.Validate()), "");
}

TEST(SplitsTest, ScaledHoldoutScalesThePapersSplitWithN) {
  auto sizes = [](int n) {
    const HoldoutSizes s = ScaledHoldout(n);
    return std::vector<int>{s.high, s.low};
  };
  EXPECT_EQ(sizes(96), (std::vector<int>{3, 17}));
  EXPECT_EQ(sizes(480), (std::vector<int>{15, 85}));
  EXPECT_EQ(sizes(12), (std::vector<int>{1, 2}));  // 0.375 -> 0 -> at least 1; 2.125 -> 2
  EXPECT_EQ(sizes(48), (std::vector<int>{2, 9}));  // 1.5 and 8.5 round away from zero
  EXPECT_EQ(sizes(2), (std::vector<int>{1, 1}));
  EXPECT_EQ(sizes(1), (std::vector<int>{0, 0}));
  EXPECT_EQ(sizes(0), (std::vector<int>{0, 0}));
  EXPECT_THROW(ScaledHoldout(-1), InvalidInput);
}

TEST(SplitsTest, StratifiedHoldoutDrawsEachStratumAndKeepsRankOrder) {
  const Ids ranked = MakeIds(20);  // s00 .. s03 flagged
  const Split split = StratifiedHoldout(ranked, 4, HoldoutSizes{2, 5}, 17);
  ASSERT_EQ(split.heldout_high.size(), 2U);
  ASSERT_EQ(split.heldout_low.size(), 5U);
  ASSERT_EQ(split.pool.size(), 13U);
  const std::vector<int> high = Positions(ranked, split.heldout_high);
  const std::vector<int> low = Positions(ranked, split.heldout_low);
  const std::vector<int> pool = Positions(ranked, split.pool);
  for (int p : high) EXPECT_LT(p, 4);
  for (int p : low) EXPECT_GE(p, 4);
  EXPECT_TRUE(StrictlyIncreasing(high));
  EXPECT_TRUE(StrictlyIncreasing(low));
  EXPECT_TRUE(StrictlyIncreasing(pool));
  // Disjoint and covering.
  std::multiset<std::string> all(split.heldout_high.begin(), split.heldout_high.end());
  all.insert(split.heldout_low.begin(), split.heldout_low.end());
  all.insert(split.pool.begin(), split.pool.end());
  EXPECT_EQ(all, (std::multiset<std::string>(ranked.begin(), ranked.end())));
}

TEST(SplitsTest, StratifiedHoldoutReplaysFromItsSeed) {
  const Ids ranked = MakeIds(40);
  const Split a = StratifiedHoldout(ranked, 8, HoldoutSizes{3, 10}, 5);
  const Split b = StratifiedHoldout(ranked, 8, HoldoutSizes{3, 10}, 5);
  EXPECT_EQ(a.heldout_high, b.heldout_high);
  EXPECT_EQ(a.heldout_low, b.heldout_low);
  EXPECT_EQ(a.pool, b.pool);
  const Split c = StratifiedHoldout(ranked, 8, HoldoutSizes{3, 10}, 6);
  EXPECT_TRUE(a.heldout_high != c.heldout_high || a.heldout_low != c.heldout_low);
}

TEST(SplitsTest, StratifiedHoldoutDrawsTheStrataIndependently) {
  // The low stratum has its own stream: changing sizes.high leaves it alone.
  const Ids ranked = MakeIds(40);
  const Split a = StratifiedHoldout(ranked, 8, HoldoutSizes{1, 10}, 5);
  const Split b = StratifiedHoldout(ranked, 8, HoldoutSizes{4, 10}, 5);
  EXPECT_EQ(a.heldout_low, b.heldout_low);
}

TEST(SplitsTest, StratifiedHoldoutIsUniformWithinAStratum) {
  // 2 of 4 flagged scenes: each is held out with probability 1/2.
  const Ids ranked = MakeIds(10);
  std::vector<int> picked(4, 0);
  constexpr int kSeeds = 4000;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Split s = StratifiedHoldout(ranked, 4, HoldoutSizes{2, 1}, seed);
    for (int p : Positions(ranked, s.heldout_high)) ++picked[p];
  }
  for (int count : picked) EXPECT_NEAR(count / static_cast<double>(kSeeds), 0.5, 0.04);
}

TEST(SplitsTest, StratifiedHoldoutOfWholeOrEmptyStrata) {
  const Ids ranked = MakeIds(6);
  const Split all = StratifiedHoldout(ranked, 2, HoldoutSizes{2, 4}, 1);
  EXPECT_EQ(all.heldout_high, (Ids{"s00", "s01"}));
  EXPECT_EQ(all.heldout_low, (Ids{"s02", "s03", "s04", "s05"}));
  EXPECT_TRUE(all.pool.empty());
  const Split none = StratifiedHoldout(ranked, 2, HoldoutSizes{0, 0}, 1);
  EXPECT_TRUE(none.heldout_high.empty());
  EXPECT_TRUE(none.heldout_low.empty());
  EXPECT_EQ(none.pool, ranked);
}

TEST(SplitsTest, StratifiedHoldoutRejectsSizesBeyondWhatIsAvailable) {
  const Ids ranked = MakeIds(10);
  EXPECT_THROW(StratifiedHoldout(ranked, 4, HoldoutSizes{5, 1}, 0), InvalidInput);
  EXPECT_THROW(StratifiedHoldout(ranked, 4, HoldoutSizes{1, 7}, 0), InvalidInput);
  EXPECT_THROW(StratifiedHoldout(ranked, 11, HoldoutSizes{1, 1}, 0), InvalidInput);
  EXPECT_THROW(StratifiedHoldout(ranked, -1, HoldoutSizes{0, 1}, 0), InvalidInput);
  EXPECT_THROW(StratifiedHoldout(ranked, 4, HoldoutSizes{-1, 1}, 0), InvalidInput);
  EXPECT_THROW(StratifiedHoldout({"a", "b", "a"}, 1, HoldoutSizes{1, 1}, 0), InvalidInput);
  try {
    StratifiedHoldout(ranked, 4, HoldoutSizes{5, 1}, 0);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("sizes.high = 5: exceeds the 4 flagged"),
              std::string::npos)
        << e.what();
  }
  try {
    StratifiedHoldout(ranked, 4, HoldoutSizes{1, 7}, 0);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("sizes.low = 7: exceeds the 6 unflagged"),
              std::string::npos)
        << e.what();
  }
}

TEST(SplitsTest, LowestAndHighestKAreThePoolsEndsInPoolOrder) {
  const Ids pool = MakeIds(10, "p");
  EXPECT_EQ(LowestK(pool, 3), (Ids{"p07", "p08", "p09"}));
  EXPECT_EQ(HighestK(pool, 3), (Ids{"p00", "p01", "p02"}));
  EXPECT_TRUE(LowestK(pool, 0).empty());
  EXPECT_TRUE(HighestK(pool, 0).empty());
  EXPECT_EQ(LowestK(pool, 10), pool);
  EXPECT_EQ(HighestK(pool, 10), pool);
  EXPECT_THROW(LowestK(pool, 11), InvalidInput);
  EXPECT_THROW(HighestK(pool, 11), InvalidInput);
  EXPECT_THROW(LowestK(pool, -1), InvalidInput);
  EXPECT_THROW(HighestK(pool, -1), InvalidInput);
}

TEST(SplitsTest, RandomKIsASeededSubsetInPoolOrder) {
  const Ids pool = MakeIds(30, "p");
  const Ids a = RandomK(pool, 8, 3);
  ASSERT_EQ(a.size(), 8U);
  EXPECT_TRUE(StrictlyIncreasing(Positions(pool, a)));
  EXPECT_EQ(a, RandomK(pool, 8, 3));
  EXPECT_NE(a, RandomK(pool, 8, 4));
  EXPECT_EQ(RandomK(pool, 30, 3), pool);
  EXPECT_TRUE(RandomK(pool, 0, 3).empty());
  EXPECT_THROW(RandomK(pool, 31, 3), InvalidInput);
  EXPECT_THROW(RandomK(pool, -1, 3), InvalidInput);
}

TEST(SplitsTest, DoseMixForcesTheHighestAndDrawsTheRest) {
  const Ids pool = MakeIds(30, "p");
  const Ids mix = DoseMix(pool, 2, 6, 8);
  ASSERT_EQ(mix.size(), 6U);
  EXPECT_EQ(mix[0], "p00");
  EXPECT_EQ(mix[1], "p01");
  const std::vector<int> positions = Positions(pool, mix);
  EXPECT_TRUE(StrictlyIncreasing(positions));
  EXPECT_EQ(mix, DoseMix(pool, 2, 6, 8));
}

TEST(SplitsTest, DoseMixEndsAreRandomKAndHighestK) {
  const Ids pool = MakeIds(60, "p");
  EXPECT_EQ(DoseMix(pool, 20, 20, 5), HighestK(pool, 20));
  const Ids random = DoseMix(pool, 0, 20, 5);
  EXPECT_EQ(random, RandomK(pool, 20, 5));
  EXPECT_NE(random, HighestK(pool, 20));
  // No forced scenes: the top scene is drawn like any other (20 of 60 -> 1/3).
  int top = 0;
  constexpr int kSeeds = 600;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Ids m = DoseMix(pool, 0, 20, seed);
    top += std::count(m.begin(), m.end(), "p00");
  }
  EXPECT_NEAR(top / static_cast<double>(kSeeds), 1.0 / 3.0, 0.07);
}

TEST(SplitsTest, DoseMixRejectsBadCounts) {
  const Ids pool = MakeIds(10, "p");
  EXPECT_THROW(DoseMix(pool, 3, 2, 0), InvalidInput);   // high_count > total
  EXPECT_THROW(DoseMix(pool, 2, 11, 0), InvalidInput);  // total > pool
  EXPECT_THROW(DoseMix(pool, -1, 2, 0), InvalidInput);
  EXPECT_THROW(DoseMix(pool, 0, -1, 0), InvalidInput);
  EXPECT_THROW(DoseMix({"a", "a"}, 0, 1, 0), InvalidInput);
}

TEST(SplitsTest, FlaggedInPoolKeepsPoolOrderAndIgnoresHeldOutIds) {
  const Ids pool = MakeIds(10, "p");
  const Ids flagged{"p05", "x99", "p01"};  // x99 is held out
  EXPECT_EQ(FlaggedInPool(pool, flagged), (Ids{"p01", "p05"}));
  EXPECT_TRUE(FlaggedInPool(pool, {}).empty());
  EXPECT_TRUE(FlaggedInPool({}, flagged).empty());
}

}  // namespace
}  // namespace hindsight::casestudy
