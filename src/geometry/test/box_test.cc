#include "geometry/box.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace hindsight {
namespace {

// Reference separating-axis gap from the boxes' corners: for each of the four
// edge normals, the gap between the two projected intervals.
double BruteForceGap(const OrientedBox& a, const OrientedBox& b) {
  const auto ca = a.Corners(), cb = b.Corners();
  double best = -std::numeric_limits<double>::infinity();
  for (double heading :
       {a.heading_rad, a.heading_rad + M_PI / 2, b.heading_rad, b.heading_rad + M_PI / 2}) {
    const double ux = std::cos(heading), uy = std::sin(heading);
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (const auto& p : ca) {
      const double t = p.x_m * ux + p.y_m * uy;
      amin = std::min(amin, t), amax = std::max(amax, t);
    }
    for (const auto& p : cb) {
      const double t = p.x_m * ux + p.y_m * uy;
      bmin = std::min(bmin, t), bmax = std::max(bmax, t);
    }
    best = std::max(best, std::max(bmin - amax, amin - bmax));
  }
  return best;
}

// Polygon overlap by point-in-convex-polygon and edge intersection tests,
// independent of the separating-axis idea.
bool Inside(const Point2& p, const std::array<Point2, 4>& poly) {
  for (int i = 0; i < 4; ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % 4];
    const double cross = (b.x_m - a.x_m) * (p.y_m - a.y_m) - (b.y_m - a.y_m) * (p.x_m - a.x_m);
    if (cross < 0) return false;
  }
  return true;
}
bool SegmentsCross(const Point2& p1, const Point2& p2, const Point2& q1, const Point2& q2) {
  auto orient = [](const Point2& a, const Point2& b, const Point2& c) {
    return (b.x_m - a.x_m) * (c.y_m - a.y_m) - (b.y_m - a.y_m) * (c.x_m - a.x_m);
  };
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
  const double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}
bool PolygonsOverlap(const OrientedBox& a, const OrientedBox& b) {
  const auto ca = a.Corners(), cb = b.Corners();
  for (const auto& p : ca)
    if (Inside(p, cb)) return true;
  for (const auto& p : cb)
    if (Inside(p, ca)) return true;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (SegmentsCross(ca[i], ca[(i + 1) % 4], cb[j], cb[(j + 1) % 4])) return true;
  return false;
}

TEST(SeparatingAxisGapTest, UnitSquaresCornerToCornerIsNotEuclidean) {
  // docs/method.md §4.2's example: unit squares offset by (3, 3): d = 2, Euclidean 2.83.
  const OrientedBox a{{0, 0}, 0.0, 0.5, 0.5};
  const OrientedBox b{{3, 3}, 0.0, 0.5, 0.5};
  EXPECT_DOUBLE_EQ(SeparatingAxisGap(a, b), 2.0);
}

TEST(SeparatingAxisGapTest, OverlapGivesMinusSmallestPenetration) {
  // Two 4 x 2 boxes side by side overlapping by 0.5 m across: depth 0.5.
  const OrientedBox a{{0, 0}, 0.0, 2.0, 1.0};
  const OrientedBox b{{1, 1.5}, 0.0, 2.0, 1.0};
  EXPECT_DOUBLE_EQ(SeparatingAxisGap(a, b), -0.5);
}

TEST(SeparatingAxisGapTest, RotatedBoxHandWorked) {
  // A unit square rotated by 45 degrees reaches sqrt(2)/2 along x; centred at
  // x = 2 next to an axis-aligned unit square, the x-axis gap is 2 - 0.5 - 0.7071.
  const OrientedBox a{{0, 0}, 0.0, 0.5, 0.5};
  const OrientedBox b{{2, 0}, M_PI / 4, 0.5, 0.5};
  EXPECT_NEAR(SeparatingAxisGap(a, b), 2.0 - 0.5 - std::sqrt(0.5), 1e-12);
}

TEST(SeparatingAxisGapTest, MatchesBruteForceAndPolygonOverlapOnRandomBoxes) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(-6, 6), ang(-M_PI, M_PI), ext(0.2, 3.0);
  int overlapping = 0;
  for (int i = 0; i < 20000; ++i) {
    const OrientedBox a{{pos(rng), pos(rng)}, ang(rng), ext(rng), ext(rng)};
    const OrientedBox b{{pos(rng), pos(rng)}, ang(rng), ext(rng), ext(rng)};
    const double d = SeparatingAxisGap(a, b);
    ASSERT_NEAR(d, BruteForceGap(a, b), 1e-9) << i;
    ASSERT_NEAR(d, SeparatingAxisGap(b, a), 1e-9) << i;
    const bool overlap = PolygonsOverlap(a, b);
    overlapping += overlap;
    if (std::abs(d) > 1e-9) {
      ASSERT_EQ(d < 0, overlap) << i << " d=" << d;
    }
  }
  EXPECT_GT(overlapping, 1000);  // both signs were exercised
}

}  // namespace
}  // namespace hindsight
