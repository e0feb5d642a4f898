#include "geometry/polyline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hindsight {
namespace {

TEST(PolylineTest, DistanceClampsAtSegmentEnds) {
  const std::vector<Point2> line{{0, 0}, {10, 0}};
  EXPECT_DOUBLE_EQ(DistanceToPolyline({5, 3}, line), 3.0);
  EXPECT_DOUBLE_EQ(DistanceToPolyline({-3, 4}, line), 5.0);  // beyond the start
  EXPECT_DOUBLE_EQ(DistanceToPolyline({13, 4}, line), 5.0);  // beyond the end
}

TEST(PolylineTest, SinglePointIsDegeneratePolyline) {
  const std::vector<Point2> dot{{1, 1}};
  EXPECT_DOUBLE_EQ(DistanceToPolyline({4, 5}, dot), 5.0);
}

TEST(PolylineIndexTest, EmptyIndexAnswersMinusOne) {
  PolylineIndex index;
  EXPECT_EQ(index.Query({0, 0}).index, -1);
}

TEST(PolylineIndexTest, TiesGoToTheFirstPolyline) {
  // Two parallel lanes equally far from the query point.
  PolylineIndex index({{{0, 1}, {10, 1}}, {{0, -1}, {10, -1}}});
  EXPECT_EQ(index.Query({5, 0}).index, 0);
  EXPECT_EQ(index.Query({5, -0.1}).index, 1);
}

TEST(PolylineIndexTest, MatchesBruteForceWithSparseFarApartPolylines) {
  // Two short lines 300 m apart: most cells between them are farther from
  // either than the margin and must fall back to the scan.
  PolylineIndex index({{{0, 0}, {5, 0}}, {{300, 300}, {305, 300}}}, 2.0, 10.0);
  for (double x = -20; x <= 330; x += 3.7)
    for (double y = -20; y <= 330; y += 4.1) {
      const auto fast = index.Query({x, y});
      const auto ref = index.QueryBruteForce({x, y});
      ASSERT_EQ(fast.index, ref.index);
      ASSERT_DOUBLE_EQ(fast.distance_m, ref.distance_m);
    }
}

TEST(PolylineIndexTest, MatchesBruteForceInsideAndFarOutsideTheGrid) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-50, 50);
  std::vector<std::vector<Point2>> lines;
  for (int l = 0; l < 6; ++l) {
    std::vector<Point2> pl;
    for (int k = 0; k < 20; ++k) pl.push_back({u(rng), u(rng)});
    lines.push_back(pl);
  }
  PolylineIndex index(lines, 3.0);
  std::uniform_real_distribution<double> q(-400, 400);
  for (int i = 0; i < 5000; ++i) {
    const Point2 p{q(rng) * (i % 2 ? 0.1 : 1.0), q(rng) * (i % 2 ? 0.1 : 1.0)};
    const auto fast = index.Query(p);
    const auto ref = index.QueryBruteForce(p);
    ASSERT_EQ(fast.index, ref.index) << p.x_m << "," << p.y_m;
    ASSERT_DOUBLE_EQ(fast.distance_m, ref.distance_m);
  }
}

}  // namespace
}  // namespace hindsight
