#include "driving/map/lane_geometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/random.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

LaneCurve Straight10() { return LaneCurve({{0, 0}, {10, 0}}); }
// (0,0) -> (10,0) -> (10,10): a left turn at (10, 0).
LaneCurve LShape() { return LaneCurve({{0, 0}, {10, 0}, {10, 10}}); }

// A circle of radius r about the origin, sampled at `n` points from angle a0
// to a1 (counter-clockwise when a1 > a0).
std::vector<Point2> CirclePoints(double r, double a0, double a1, int n) {
  std::vector<Point2> pts;
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / (n - 1);
    pts.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return pts;
}

TEST(LaneCurveTest, ProjectsOntoAStraightSegment) {
  const LaneCurve c = Straight10();
  EXPECT_DOUBLE_EQ(c.length_m(), 10.0);
  auto f = c.Project({5, 1});
  EXPECT_DOUBLE_EQ(f.s_m, 5.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 1.0);  // + left of the direction of travel
  EXPECT_DOUBLE_EQ(f.distance_m, 1.0);
  EXPECT_EQ(f.segment, 0);
  f = c.Project({3, -2});
  EXPECT_DOUBLE_EQ(f.s_m, 3.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, -2.0);
}

TEST(LaneCurveTest, ExtendsTheEndSegmentsPastBothEnds) {
  const LaneCurve c = Straight10();
  auto f = c.Project({12, 1});
  EXPECT_DOUBLE_EQ(f.s_m, 12.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 1.0);
  EXPECT_DOUBLE_EQ(f.distance_m, std::sqrt(5.0));  // to the end point itself
  f = c.Project({-3, -1});
  EXPECT_DOUBLE_EQ(f.s_m, -3.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, -1.0);
  // The L-shape: before the first segment and past the last.
  const LaneCurve l = LShape();
  f = l.Project({-4, 2});
  EXPECT_EQ(f.segment, 0);
  EXPECT_DOUBLE_EQ(f.s_m, -4.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 2.0);
  f = l.Project({11, 13});
  EXPECT_EQ(f.segment, 1);
  EXPECT_DOUBLE_EQ(f.s_m, 23.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, -1.0);  // x = 11 is right of travel along +y
}

TEST(LaneCurveTest, ProjectsOntoTheNearestSegmentOfAnLShape) {
  const LaneCurve l = LShape();
  EXPECT_DOUBLE_EQ(l.length_m(), 20.0);
  auto f = l.Project({5, 1});
  EXPECT_EQ(f.segment, 0);
  EXPECT_DOUBLE_EQ(f.s_m, 5.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 1.0);
  f = l.Project({9, 5});  // 1 m from the second segment, 5 m from the first
  EXPECT_EQ(f.segment, 1);
  EXPECT_DOUBLE_EQ(f.s_m, 15.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 1.0);
  // Inside the corner, equally near both segments: ties to the lower index.
  f = l.Project({8, 2});
  EXPECT_EQ(f.segment, 0);
  EXPECT_DOUBLE_EQ(f.s_m, 8.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, 2.0);
}

TEST(LaneCurveTest, PointsOutsideACornerProjectToTheVertex) {
  const LaneCurve l = LShape();
  // (12, -2) is in the wedge outside the left turn at (10, 0): the foot is
  // the vertex, the point is on the right, sqrt(8) m away.
  auto f = l.Project({12, -2});
  EXPECT_EQ(f.segment, 0);
  EXPECT_DOUBLE_EQ(f.s_m, 10.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, -std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(f.distance_m, std::sqrt(8.0));
  // The mirror image: a right turn has its outside on the left.
  const LaneCurve r({{0, 0}, {10, 0}, {10, -10}});
  f = r.Project({12, 2});
  EXPECT_DOUBLE_EQ(f.s_m, 10.0);
  EXPECT_DOUBLE_EQ(f.lateral_m, std::sqrt(8.0));
}

TEST(LaneCurveTest, PointAtInvertsProjectAndExtrapolates) {
  const LaneCurve l = LShape();
  Point2 p = l.PointAt(15.0, 1.0);
  EXPECT_DOUBLE_EQ(p.x_m, 9.0);
  EXPECT_DOUBLE_EQ(p.y_m, 5.0);
  p = l.PointAt(5.0, -2.0);
  EXPECT_DOUBLE_EQ(p.x_m, 5.0);
  EXPECT_DOUBLE_EQ(p.y_m, -2.0);
  p = l.PointAt(-2.0);
  EXPECT_DOUBLE_EQ(p.x_m, -2.0);
  EXPECT_DOUBLE_EQ(p.y_m, 0.0);
  p = l.PointAt(25.0);
  EXPECT_DOUBLE_EQ(p.x_m, 10.0);
  EXPECT_DOUBLE_EQ(p.y_m, 15.0);
  for (const Point2 q : {Point2{3.0, 0.5}, Point2{9.5, 7.0}, Point2{-1.0, -1.0}}) {
    const auto f = l.Project(q);
    const Point2 back = l.PointAt(f.s_m, f.lateral_m);
    EXPECT_NEAR(back.x_m, q.x_m, 1e-12);
    EXPECT_NEAR(back.y_m, q.y_m, 1e-12);
  }
}

TEST(LaneCurveTest, HeadingIsThatOfTheSegmentContainingS) {
  const LaneCurve l = LShape();
  EXPECT_DOUBLE_EQ(l.HeadingAt(5.0), 0.0);
  EXPECT_DOUBLE_EQ(l.HeadingAt(10.0), kPi / 2);  // a vertex belongs to the next segment
  EXPECT_DOUBLE_EQ(l.HeadingAt(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(l.HeadingAt(100.0), kPi / 2);
  EXPECT_EQ(l.SegmentAt(9.999), 0);
  EXPECT_EQ(l.SegmentAt(10.0), 1);
  EXPECT_EQ(l.SegmentAt(20.0), 1);
  EXPECT_EQ(l.SegmentAt(-5.0), 0);
  EXPECT_DOUBLE_EQ(l.SegmentHeading(1), kPi / 2);
}

TEST(LaneCurveTest, CurvatureOfASampledCircleIsOneOverR) {
  const double r = 25.0;
  const LaneCurve ccw(CirclePoints(r, -0.3, 1.9, 40));
  for (double s = -5.0; s <= ccw.length_m() + 5.0; s += ccw.length_m() / 17)
    EXPECT_NEAR(ccw.CurvatureAt(s), 1.0 / r, 1e-12) << "s = " << s;
  const LaneCurve cw(CirclePoints(r, 1.0, -1.0, 30));  // clockwise: a right turn
  EXPECT_NEAR(cw.CurvatureAt(0.5 * cw.length_m()), -1.0 / r, 1e-12);
  // A straight polyline and a single segment have none.
  EXPECT_EQ(LaneCurve({{0, 0}, {1, 1}, {3, 3}}).CurvatureAt(1.0), 0.0);
  EXPECT_EQ(Straight10().CurvatureAt(5.0), 0.0);
}

TEST(LaneCurveTest, CurvatureInterpolatesBetweenVertices) {
  // Vertex 1 of (0,0),(1,0),(1,1): the circle through them has radius
  // sqrt(2)/2, curvature +sqrt(2). Both end points take that value.
  const LaneCurve c({{0, 0}, {1, 0}, {1, 1}, {1, 2}});  // vertex 2 is straight: 0
  EXPECT_NEAR(c.CurvatureAt(0.5), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.CurvatureAt(1.5), 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.CurvatureAt(2.5), 0.0, 1e-12);
}

TEST(LaneCurveTest, ConcatenatedDropsADuplicateJointPoint) {
  const LaneCurve a = Straight10();
  const LaneCurve joined = a.Concatenated(LaneCurve({{10, 0}, {10, 5}}));
  EXPECT_EQ(joined.points().size(), 3u);
  EXPECT_DOUBLE_EQ(joined.length_m(), 15.0);
  // Within 1e-6 m counts as the same point.
  EXPECT_EQ(a.Concatenated(LaneCurve({{10, 5e-7}, {10, 5}})).points().size(), 3u);
  // A gap becomes a segment of its own.
  const LaneCurve gapped = a.Concatenated(LaneCurve({{11, 0}, {12, 0}}));
  EXPECT_EQ(gapped.points().size(), 4u);
  EXPECT_DOUBLE_EQ(gapped.length_m(), 12.0);
  // An empty operand yields the other.
  EXPECT_EQ(LaneCurve().Concatenated(a).points().size(), 2u);
  EXPECT_EQ(a.Concatenated(LaneCurve()).points().size(), 2u);
}

TEST(LaneCurveTest, RejectsDegeneratePolylines) {
  EXPECT_THAT(ErrorOf([] { LaneCurve({{0, 0}}); }), HasSubstr("needs >= 2"));
  EXPECT_THAT(ErrorOf([] {
                LaneCurve({{0, 0}, {1, 0}, {1, 0}});
              }),
              HasSubstr("points 1 and 2 are 0 m apart"));
  EXPECT_THAT(ErrorOf([] {
                LaneCurve({{0, 0}, {std::nan(""), 0}});
              }),
              HasSubstr("point 1 = (nan, 0): must be finite"));
  EXPECT_TRUE(LaneCurve().empty());
  EXPECT_EQ(LaneCurve().length_m(), 0.0);
}

// The reference answer: every segment scanned, ties to the lower index.
int NearestSegmentBruteForce(const LaneCurve& c, const Point2& p, double* d2_out) {
  const auto& pts = c.points();
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int k = 0; k + 1 < static_cast<int>(pts.size()); ++k) {
    const double vx = pts[k + 1].x_m - pts[k].x_m, vy = pts[k + 1].y_m - pts[k].y_m;
    const double wx = p.x_m - pts[k].x_m, wy = p.y_m - pts[k].y_m;
    const double t = std::clamp((wx * vx + wy * vy) / (vx * vx + vy * vy), 0.0, 1.0);
    const double dx = wx - t * vx, dy = wy - t * vy;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) best_d2 = d2, best = k;
  }
  *d2_out = best_d2;
  return best;
}

TEST(LaneCurveTest, PrunedProjectionMatchesTheFullScan) {
  // A long wiggly curve that comes back near itself (an S on top of a loop).
  std::vector<Point2> pts;
  for (int i = 0; i < 400; ++i) {
    const double a = 0.03 * i;
    pts.push_back(
        {30.0 * std::cos(a) + 0.2 * i, 20.0 * std::sin(1.7 * a) + 3.0 * std::sin(0.9 * i)});
  }
  const LaneCurve c(pts);
  Rng rng(11);
  for (int q = 0; q < 3000; ++q) {
    const Point2 p{rng.Uniform(-45, 125), rng.Uniform(-35, 35)};
    double d2 = 0;
    const int expected = NearestSegmentBruteForce(c, p, &d2);
    const auto f = c.Project(p);
    ASSERT_EQ(f.segment, expected) << "query " << q;
    ASSERT_EQ(f.distance_m, std::sqrt(d2)) << "query " << q;
  }
}

RoadMap ThreeLanes() {
  RoadMap map;
  map.lanes.push_back({"l0", {{0, 0}, {100, 0}}, 3.6, "l1", std::nullopt, {"n0"}, 13.9});
  map.lanes.push_back({"l1",
                       {{0, 3.6}, {50, 3.6}, {50, 3.6}, {100, 3.6}},
                       3.0,
                       std::nullopt,
                       "l0",
                       {},
                       std::nullopt});
  map.lanes.push_back(
      {"back", {{100, -3.6}, {0, -3.6}}, 3.6, std::nullopt, std::nullopt, {}, 10.0});
  map.lanes.push_back({"n0", {{100, 0}, {150, 10}}, 3.6, std::nullopt, std::nullopt, {}, 13.9});
  return map;
}

TEST(LaneNetworkTest, IndexesTheLaneGraph) {
  const LaneNetwork net(ThreeLanes());
  ASSERT_EQ(net.num_lanes(), 4);
  EXPECT_EQ(net.id(1), "l1");
  EXPECT_EQ(net.Find("n0"), 3);
  EXPECT_EQ(net.Find("nope"), -1);
  EXPECT_EQ(net.left(0), 1);
  EXPECT_EQ(net.right(0), -1);
  EXPECT_EQ(net.right(1), 0);
  EXPECT_EQ(net.successors(0), std::vector<int>({3}));
  EXPECT_EQ(net.predecessors(3), std::vector<int>({0}));
  EXPECT_TRUE(net.predecessors(0).empty());
  EXPECT_DOUBLE_EQ(net.width_m(1), 3.0);
  EXPECT_DOUBLE_EQ(net.speed_limit_mps(0, 5.0), 13.9);
  EXPECT_DOUBLE_EQ(net.speed_limit_mps(1, 5.0), 5.0);  // none: the fallback
  EXPECT_EQ(net.curve(1).points().size(), 3u);         // the repeated point merged
  EXPECT_DOUBLE_EQ(net.curve(1).length_m(), 100.0);
  EXPECT_EQ(net.locator().Query({50, 3.0}).lane, 1);
}

TEST(LaneNetworkTest, RejectsBrokenMapsNamingTheLane) {
  RoadMap one_point = ThreeLanes();
  one_point.lanes[2].centerline = {{1, 1}, {1, 1}};
  EXPECT_THAT(ErrorOf([&] { LaneNetwork n(one_point); }),
              HasSubstr("map.lanes[2] (\"back\").centerline: 1 distinct point(s)"));
  RoadMap dangling = ThreeLanes();
  dangling.lanes[0].successors = {"n0", "gone"};
  EXPECT_THAT(ErrorOf([&] { LaneNetwork n(dangling); }),
              HasSubstr("map.lanes[0] (\"l0\").successors[1] = \"gone\": no lane"));
  RoadMap bad_left = ThreeLanes();
  bad_left.lanes[3].left = "x";
  EXPECT_THAT(ErrorOf([&] { LaneNetwork n(bad_left); }), HasSubstr("(\"n0\").left = \"x\""));
  RoadMap duplicate = ThreeLanes();
  duplicate.lanes[3].id = "l0";
  EXPECT_THAT(ErrorOf([&] { LaneNetwork n(duplicate); }),
              HasSubstr("map.lanes[3] (\"l0\").id: duplicate lane id"));
  RoadMap zero_width = ThreeLanes();
  zero_width.lanes[1].width_m = 0.0;
  EXPECT_THAT(ErrorOf([&] { LaneNetwork n(zero_width); }), HasSubstr("width_m = 0"));
}

TEST(LaneNetworkTest, EmptyMapHasNoLanes) {
  const LaneNetwork net{RoadMap{}};
  EXPECT_EQ(net.num_lanes(), 0);
  EXPECT_EQ(net.LaneOf({0, 0, 0, 0}), -1);
}

TEST(LaneNetworkTest, LaneOfPicksTheNearestLaneWithinHalfAWidth) {
  const LaneNetwork net(ThreeLanes());
  EXPECT_EQ(net.LaneOf({50, 0.3, 0, 10}), 0);
  EXPECT_EQ(net.LaneOf({50, 3.0, 0, 10}), 1);
  EXPECT_EQ(net.LaneOf({50, 1.8, 0, 10}), 0);  // equally near l0 and l1: the lower index
  // Bounds are inclusive: half a width (1.8) + slack (0.5).
  EXPECT_EQ(net.LaneOf({50, -2.29, 0, 10}), 0);
  EXPECT_EQ(net.LaneOf({50, -2.31, 0, 10}), -1);
  EXPECT_EQ(net.LaneOf({50, -2.31, 0, 10}, 0.6), 0);
  // Past the end the polyline distance counts, not the extended lateral.
  EXPECT_EQ(net.LaneOf({-2.0, 0, 0, 10}), 0);
  EXPECT_EQ(net.LaneOf({-3.0, 0, 0, 10}), -1);
}

TEST(LaneNetworkTest, LaneOfNeedsTheHeadingWithinSixtyDegrees) {
  const LaneNetwork net(ThreeLanes());
  EXPECT_EQ(net.LaneOf({50, 0, 1.0, 10}), 0);  // 57 degrees
  EXPECT_EQ(net.LaneOf({50, 0, -1.0, 10}), 0);
  EXPECT_EQ(net.LaneOf({50, 0, 1.1, 10}), -1);    // 63 degrees
  EXPECT_EQ(net.LaneOf({50, -3.0, kPi, 10}), 2);  // the opposing lane
  EXPECT_EQ(net.LaneOf({50, -3.0, 0, 10}), -1);   // wrong way on it, too far from l0
  EXPECT_EQ(net.LaneOf({50, -1.5, kPi, 10}), 2);  // nearer l0 but facing the other way
  // Along the successor's direction (about 11 degrees up).
  EXPECT_EQ(net.LaneOf({125, 5, std::atan2(10, 50), 10}), 3);
}

}  // namespace
}  // namespace hindsight
