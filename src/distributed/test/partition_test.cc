#include "distributed/partition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

using Bounds = std::vector<std::size_t>;

TEST(SplitByCostTest, EqualCostsGiveEqualBlocks) {
  const std::vector<double> ones(10, 1.0);
  EXPECT_EQ(SplitByCost(ones, 1), (Bounds{0, 10}));
  EXPECT_EQ(SplitByCost(ones, 2), (Bounds{0, 5, 10}));
  // 10 / 3: the prefix reaches 10/3 at item 4 (4 >= 3.33), 20/3 at item 7.
  EXPECT_EQ(SplitByCost(ones, 3), (Bounds{0, 4, 7, 10}));
}

TEST(SplitByCostTest, CostsMoveTheBounds) {
  // Totals 12: one expensive scene first takes a block of its own.
  const std::vector<double> costs{6, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(SplitByCost(costs, 2), (Bounds{0, 1, 7}));
  // 12 / 3 = 4: prefix 6 >= 4 after item 0; 8 >= 8 after item 2.
  EXPECT_EQ(SplitByCost(costs, 3), (Bounds{0, 1, 3, 7}));
}

TEST(SplitByCostTest, MorePartsThanItemsLeavesEmptyBlocks) {
  EXPECT_EQ(SplitByCost(std::vector<double>{1, 1}, 4), (Bounds{0, 1, 1, 2, 2}));
  EXPECT_EQ(SplitByCost(std::vector<double>{}, 3), (Bounds{0, 0, 0, 0}));
}

TEST(SplitByCostTest, ZeroCostsSplitByCount) {
  EXPECT_EQ(SplitByCost(std::vector<double>(7, 0.0), 3), (Bounds{0, 3, 5, 7}));
}

TEST(SplitByCostTest, BadInputIsRefused) {
  EXPECT_THROW(SplitByCost(std::vector<double>{1}, 0), InvalidInput);
  EXPECT_THROW(SplitByCost(std::vector<double>{1, -1}, 2), InvalidInput);
  EXPECT_THROW(SplitByCost(std::vector<double>{NAN}, 2), InvalidInput);
}

}  // namespace
}  // namespace hindsight
