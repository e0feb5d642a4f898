#include "driving/map/road_map.h"

#include <gtest/gtest.h>

namespace hindsight {
namespace {

RoadMap TwoLaneRoad() {
  RoadMap map;
  map.lanes.push_back({"l0", {{0, 0}, {100, 0}}, 3.6, "l1", std::nullopt, {}, 13.9});
  map.lanes.push_back({"l1", {{0, 3.6}, {100, 3.6}}, 3.0, std::nullopt, "l0", {}, 13.9});
  return map;
}

TEST(RoadMapTest, FindsLanesById) {
  const auto map = TwoLaneRoad();
  EXPECT_EQ(map.FindLane("l1"), 1);
  EXPECT_EQ(map.FindLane("nope"), -1);
}

TEST(LaneLocatorTest, ReportsNearestLaneAndItsWidth) {
  const LaneLocator locator(TwoLaneRoad());
  const auto n = locator.Query({50, 3.0});
  EXPECT_EQ(n.lane, 1);
  EXPECT_NEAR(n.distance_m, 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(n.width_m, 3.0);
  EXPECT_EQ(locator.Query({50, 1.8}).lane, 0);  // exactly between: first in file order
}

TEST(LaneLocatorTest, EmptyMapHasNoLane) {
  const LaneLocator locator(RoadMap{});
  EXPECT_TRUE(locator.empty());
  EXPECT_EQ(locator.Query({0, 0}).lane, -1);
}

}  // namespace
}  // namespace hindsight
