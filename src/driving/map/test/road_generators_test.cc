#include "driving/map/road_generators.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "core/test/error_of.h"
#include "driving/log/deployment.h"
#include "driving/log/test/small_deployment.h"
#include "driving/map/lane_geometry.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

double Dist(const Point2& a, const Point2& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

const Lane& LaneById(const RoadMap& map, const std::string& id) {
  const int i = map.FindLane(id);
  EXPECT_GE(i, 0) << "no lane " << id;
  return map.lanes[i < 0 ? 0 : i];
}

// A sample point of a lane is skipped by the neighbour check when this says so.
using SkipSample = std::function<bool(const Lane& lane, const Point2& p)>;

// The rules every generated map keeps:
// - a valid hindsight.deployment/1 map (ValidateDeployment accepts it);
// - a LaneNetwork builds from it;
// - every successor starts where its predecessor ends (within 1e-6 m) and
//   continues its direction (within `max_kink_rad`, the chord error of arcs);
// - a left (right) neighbour is one lane width to the left (right): every
//   vertex and segment midpoint of a lane projects onto the neighbour's
//   centreline (extended past its ends) at lateral -w (+w) within 1e-3 m
//   (the lane lies to the right of its left neighbour), w the mean of the
//   two widths.
void ExpectWellFormed(const RoadMap& map, double max_kink_rad = 0.1,
                      const SkipSample& skip = nullptr) {
  Deployment d = ::hindsight::testing::SmallDeployment();
  d.map = map;
  EXPECT_EQ(ErrorOf([&] { ValidateDeployment(d, "generated"); }), "");
  ASSERT_EQ(ErrorOf([&] { LaneNetwork n(map); }), "");
  const LaneNetwork net(map);
  ASSERT_EQ(net.num_lanes(), static_cast<int>(map.lanes.size()));
  for (int i = 0; i < net.num_lanes(); ++i) {
    const LaneCurve& c = net.curve(i);
    SCOPED_TRACE(net.id(i));
    for (int j : net.successors(i)) {
      const LaneCurve& next = net.curve(j);
      EXPECT_LE(Dist(c.points().back(), next.points().front()), 1e-6) << "to " << net.id(j);
      EXPECT_LE(std::abs(WrapAngle(next.HeadingAt(0.0) - c.HeadingAt(c.length_m()))), max_kink_rad)
          << "to " << net.id(j);
    }
    for (const auto& [neighbour, sign] : {std::pair{net.left(i), -1.0}, {net.right(i), 1.0}}) {
      if (neighbour < 0) continue;
      const auto& pts = c.points();
      int checked = 0;
      for (std::size_t k = 0; k < pts.size(); ++k) {
        std::vector<Point2> samples{pts[k]};
        if (k + 1 < pts.size())
          samples.push_back(
              {0.5 * (pts[k].x_m + pts[k + 1].x_m), 0.5 * (pts[k].y_m + pts[k + 1].y_m)});
        for (const Point2& p : samples) {
          if (skip && skip(map.lanes[i], p)) continue;
          const auto f = net.curve(neighbour).Project(p);
          EXPECT_NEAR(f.lateral_m, sign * 0.5 * (net.width_m(i) + net.width_m(neighbour)), 1e-3)
              << "neighbour " << net.id(neighbour) << " at (" << p.x_m << ", " << p.y_m << ")";
          ++checked;
        }
      }
      EXPECT_GT(checked, 0);
    }
  }
}

double MaxSegmentLength(const Lane& lane) {
  double m = 0;
  for (std::size_t k = 0; k + 1 < lane.centerline.size(); ++k)
    m = std::max(m, Dist(lane.centerline[k], lane.centerline[k + 1]));
  return m;
}

// ---------------------------------------------------------------------------

TEST(StraightRoadTest, DefaultsAreValidAndBadFieldsNamed) {
  EXPECT_EQ(StraightRoadOptions{}.Validate(), "");
  auto why = [](auto mutate) {
    StraightRoadOptions o;
    mutate(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](auto& o) { o.lanes = 0; }), HasSubstr("lanes = 0: must be >= 1"));
  EXPECT_THAT(why([](auto& o) { o.length_m = 0; }), HasSubstr("length_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.lane_width_m = -3; }), HasSubstr("lane_width_m = -3"));
  EXPECT_THAT(why([](auto& o) { o.speed_limit_mps = NAN; }), HasSubstr("speed_limit_mps = nan"));
  EXPECT_THAT(why([](auto& o) { o.origin.x_m = INFINITY; }), HasSubstr("origin = (inf, 0)"));
  EXPECT_THAT(why([](auto& o) { o.heading_rad = NAN; }), HasSubstr("heading_rad = nan"));
  EXPECT_THAT(why([](auto& o) { o.prefix = ""; }), HasSubstr("prefix"));
  StraightRoadOptions bad;
  bad.lanes = -1;
  EXPECT_THAT(ErrorOf([&] { MakeStraightRoad(bad); }),
              HasSubstr("straight road options: lanes = -1"));
}

TEST(StraightRoadTest, LanesSideBySideFromTheOrigin) {
  StraightRoadOptions o;
  o.origin = {10, 20};
  o.heading_rad = kPi / 2;  // north: the left of lane 0 is -x
  o.length_m = 80;
  const RoadMap map = MakeStraightRoad(o);
  ASSERT_EQ(map.lanes.size(), 3u);
  const Lane& l1 = LaneById(map, "l1");
  EXPECT_NEAR(l1.centerline.front().x_m, 10 - 3.6, 1e-12);
  EXPECT_NEAR(l1.centerline.front().y_m, 20, 1e-12);
  EXPECT_NEAR(l1.centerline.back().y_m, 100, 1e-12);
  EXPECT_EQ(l1.left, "l2");
  EXPECT_EQ(l1.right, "l0");
  EXPECT_EQ(LaneById(map, "l0").right, std::nullopt);
  EXPECT_EQ(LaneById(map, "l2").left, std::nullopt);
  EXPECT_EQ(l1.speed_limit_mps, 25.0);
  EXPECT_DOUBLE_EQ(l1.width_m, 3.6);
  ExpectWellFormed(map);
  o.lanes = 1;
  o.prefix = "road_";
  const RoadMap one = MakeStraightRoad(o);
  ASSERT_EQ(one.lanes.size(), 1u);
  EXPECT_EQ(one.lanes[0].id, "road_0");
  ExpectWellFormed(one);
}

// ---------------------------------------------------------------------------

TEST(CurvedRoadTest, DefaultsAreValidAndBadFieldsNamed) {
  EXPECT_EQ(CurvedRoadOptions{}.Validate(), "");
  auto why = [](auto mutate) {
    CurvedRoadOptions o;
    mutate(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](auto& o) { o.lanes = 0; }), HasSubstr("lanes = 0"));
  EXPECT_THAT(why([](auto& o) { o.lead_in_m = -1; }), HasSubstr("lead_in_m = -1"));
  EXPECT_THAT(why([](auto& o) { o.radius_m = 7.2; }),
              HasSubstr("radius_m = 7.2: must be finite and > lanes * lane_width_m = 7.2"));
  EXPECT_THAT(why([](auto& o) { o.arc_rad = 0; }), HasSubstr("arc_rad = 0"));
  EXPECT_THAT(why([](auto& o) { o.arc_rad = -7; }), HasSubstr("arc_rad = -7"));
  EXPECT_THAT(why([](auto& o) { o.lead_out_m = NAN; }), HasSubstr("lead_out_m = nan"));
  EXPECT_THAT(why([](auto& o) { o.lane_width_m = 0; }), HasSubstr("lane_width_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.speed_limit_mps = 0; }), HasSubstr("speed_limit_mps = 0"));
  EXPECT_THAT(why([](auto& o) { o.point_spacing_m = 0; }), HasSubstr("point_spacing_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.prefix = ""; }), HasSubstr("prefix"));
  CurvedRoadOptions bad;
  bad.arc_rad = 0;
  EXPECT_THAT(ErrorOf([&] { MakeCurvedRoad(bad); }), HasSubstr("curved road options: arc_rad"));
}

TEST(CurvedRoadTest, LeftTurnGoldenGeometry) {
  // Lead-in 100 m along +x, a quarter turn left of radius 120 about
  // (100, 120), lead-out 100 m north: lane 0 ends at (220, 220).
  const CurvedRoadOptions o;
  const RoadMap map = MakeCurvedRoad(o);
  ASSERT_EQ(map.lanes.size(), 2u);
  const LaneNetwork net(map);
  const LaneCurve& c0 = net.curve(0);
  EXPECT_NEAR(c0.points().back().x_m, 220, 1e-9);
  EXPECT_NEAR(c0.points().back().y_m, 220, 1e-9);
  EXPECT_NEAR(c0.HeadingAt(c0.length_m()), kPi / 2, 1e-12);
  // Lane 1 is inside: radius 116.4, ends at (216.4, 220).
  EXPECT_NEAR(net.curve(1).points().back().x_m, 216.4, 1e-9);
  EXPECT_NEAR(net.curve(1).points().back().y_m, 220, 1e-9);
  // Arc lengths within the chord error of 100 + r pi / 2 + 100.
  EXPECT_NEAR(c0.length_m(), 200 + 120 * kPi / 2, 0.01);
  EXPECT_NEAR(c0.CurvatureAt(100 + 60 * kPi / 2), 1.0 / 120, 1e-9);
  EXPECT_NEAR(net.curve(1).CurvatureAt(100 + 58 * kPi / 2), 1.0 / 116.4, 1e-9);
  // The lead-in takes the value of the vertex where it meets the arc (the
  // circle through it and its neighbours: nearly straight), far below 1/r.
  EXPECT_GT(c0.CurvatureAt(50), 0.0);
  EXPECT_LT(c0.CurvatureAt(50), 0.02 / 120);
  // The same number of arc points on both lanes, at most point_spacing apart.
  EXPECT_EQ(map.lanes[0].centerline.size(), map.lanes[1].centerline.size());
  EXPECT_LE(MaxSegmentLength(map.lanes[0]) - 100, 1e-9);  // the lead-in/out are 100
  for (const Lane& lane : map.lanes)
    for (std::size_t k = 2; k + 2 < lane.centerline.size(); ++k)
      EXPECT_LE(Dist(lane.centerline[k], lane.centerline[k + 1]), o.point_spacing_m + 1e-12);
  ExpectWellFormed(map);
}

TEST(CurvedRoadTest, RightTurnWithoutStraights) {
  CurvedRoadOptions o;
  o.lanes = 3;
  o.arc_rad = -kPi / 2;
  o.lead_in_m = 0;
  o.lead_out_m = 0;
  o.radius_m = 50;
  const RoadMap map = MakeCurvedRoad(o);
  const LaneNetwork net(map);
  // About (0, -50): lane 0 from (0, 0) to (50, -50); lane 2 (outside,
  // radius 57.2) from (0, 7.2) to (57.2, -50).
  EXPECT_NEAR(net.curve(0).points().front().y_m, 0, 1e-12);
  EXPECT_NEAR(net.curve(0).points().back().x_m, 50, 1e-9);
  EXPECT_NEAR(net.curve(2).points().front().y_m, 7.2, 1e-12);
  EXPECT_NEAR(net.curve(2).points().back().x_m, 57.2, 1e-9);
  EXPECT_NEAR(net.curve(2).points().back().y_m, -50, 1e-9);
  EXPECT_NEAR(net.curve(1).CurvatureAt(10), -1.0 / 53.6, 1e-9);
  EXPECT_LE(MaxSegmentLength(map.lanes[2]), o.point_spacing_m + 1e-12);
  EXPECT_EQ(map.lanes[1].left, "c2");
  EXPECT_EQ(map.lanes[1].right, "c0");
  ExpectWellFormed(map);
}

// ---------------------------------------------------------------------------

// Whether two lanes' centrelines cross: a common point that is not an end
// point of both (connectors that merge into or split from one lane touch at
// their shared ends, which does not count).
bool Cross(const Lane& a, const Lane& b) {
  auto is_end = [](const Lane& l, const Point2& p) {
    return Dist(p, l.centerline.front()) < 1e-6 || Dist(p, l.centerline.back()) < 1e-6;
  };
  for (std::size_t i = 0; i + 1 < a.centerline.size(); ++i) {
    for (std::size_t j = 0; j + 1 < b.centerline.size(); ++j) {
      const Point2 p = a.centerline[i],
                   r{a.centerline[i + 1].x_m - p.x_m, a.centerline[i + 1].y_m - p.y_m};
      const Point2 q = b.centerline[j],
                   s{b.centerline[j + 1].x_m - q.x_m, b.centerline[j + 1].y_m - q.y_m};
      const double denom = r.x_m * s.y_m - r.y_m * s.x_m;
      if (std::abs(denom) < 1e-12) continue;  // parallel
      const double qpx = q.x_m - p.x_m, qpy = q.y_m - p.y_m;
      const double t = (qpx * s.y_m - qpy * s.x_m) / denom;
      const double u = (qpx * r.y_m - qpy * r.x_m) / denom;
      if (t < -1e-12 || t > 1 + 1e-12 || u < -1e-12 || u > 1 + 1e-12) continue;
      const Point2 x{p.x_m + t * r.x_m, p.y_m + t * r.y_m};
      if (is_end(a, x) && is_end(b, x)) continue;
      return true;
    }
  }
  return false;
}

TEST(IntersectionTest, DefaultsAreValidAndBadFieldsNamed) {
  EXPECT_EQ(IntersectionOptions{}.Validate(), "");
  auto why = [](auto mutate) {
    IntersectionOptions o;
    mutate(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](auto& o) { o.lanes = 4; }), HasSubstr("lanes = 4: must be in 1..3"));
  EXPECT_THAT(why([](auto& o) { o.lanes = 0; }), HasSubstr("lanes = 0"));
  EXPECT_THAT(why([](auto& o) { o.arm_length_m = 0; }), HasSubstr("arm_length_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.lane_width_m = -1; }), HasSubstr("lane_width_m = -1"));
  EXPECT_THAT(why([](auto& o) { o.corner_radius_m = -1; }),
              HasSubstr("corner_radius_m = -1: must be finite and >= 0"));
  EXPECT_THAT(why([](auto& o) { o.speed_limit_mps = 0; }), HasSubstr("speed_limit_mps = 0"));
  EXPECT_THAT(why([](auto& o) { o.point_spacing_m = 0; }), HasSubstr("point_spacing_m = 0"));
  IntersectionOptions bad;
  bad.lanes = 9;
  EXPECT_THAT(ErrorOf([&] { MakeFourWayIntersection(bad); }),
              HasSubstr("intersection options: lanes = 9"));
}

TEST(IntersectionTest, ArmsAndTurnsGoldenGeometry) {
  const IntersectionOptions o;  // 1 lane, width 3.6, corner radius 6
  EXPECT_DOUBLE_EQ(IntersectionHalfSize(o), 9.6);
  const RoadMap map = MakeFourWayIntersection(o);
  EXPECT_EQ(map.lanes.size(), 4u * 2 + 4u * 3);
  // East arm: incoming westbound at y = 1.8 ending at the box edge x = 9.6.
  const Lane& e_in = LaneById(map, "e_in0");
  EXPECT_NEAR(e_in.centerline.front().x_m, 129.6, 1e-12);
  EXPECT_NEAR(e_in.centerline.back().x_m, 9.6, 1e-12);
  EXPECT_NEAR(e_in.centerline.back().y_m, 1.8, 1e-12);
  EXPECT_EQ(e_in.successors, (std::vector<std::string>{"e_n_0", "e_w_0", "e_s_0"}));
  // North arm: outgoing northbound at x = 1.8.
  const Lane& n_out = LaneById(map, "n_out0");
  EXPECT_NEAR(n_out.centerline.front().x_m, 1.8, 1e-12);
  EXPECT_NEAR(n_out.centerline.front().y_m, 9.6, 1e-12);
  EXPECT_NEAR(n_out.centerline.back().y_m, 129.6, 1e-12);
  // Right turn: radius 7.8 about (9.6, 9.6); left turn: radius 11.4 about (9.6, -9.6).
  const LaneNetwork net(map);
  const LaneCurve& right = net.curve(net.Find("e_n_0"));
  const LaneCurve& left = net.curve(net.Find("e_s_0"));
  EXPECT_NEAR(right.CurvatureAt(0.5 * right.length_m()), -1 / 7.8, 1e-9);
  EXPECT_NEAR(left.CurvatureAt(0.5 * left.length_m()), 1 / 11.4, 1e-9);
  EXPECT_NEAR(right.length_m(), 7.8 * kPi / 2, 0.01);
  EXPECT_NEAR(left.length_m(), 11.4 * kPi / 2, 0.01);
  EXPECT_LE(MaxSegmentLength(LaneById(map, "e_s_0")), o.point_spacing_m + 1e-12);
  for (const Point2& p : LaneById(map, "e_n_0").centerline)
    EXPECT_NEAR(Dist(p, {9.6, 9.6}), 7.8, 1e-9);
  EXPECT_EQ(LaneById(map, "e_s_0").successors, std::vector<std::string>{"s_out0"});
  // The south arm's straight runs north at x = 1.8.
  const Lane& s_n = LaneById(map, "s_n_0");
  EXPECT_NEAR(s_n.centerline.front().x_m, 1.8, 1e-12);
  EXPECT_NEAR(s_n.centerline.front().y_m, -9.6, 1e-12);
  // A vehicle on the east arm heading west is on e_in0.
  EXPECT_EQ(net.LaneOf({50, 1.8, kPi, 10}), net.Find("e_in0"));
  EXPECT_EQ(net.LaneOf({50, -1.8, 0, 10}), net.Find("e_out0"));
  ExpectWellFormed(map, 0.07);  // arcs of 1 m steps on radii >= 7.8 m
}

TEST(IntersectionTest, ConnectorsForEveryMovementFromEveryArm) {
  for (int lanes = 1; lanes <= 3; ++lanes) {
    IntersectionOptions o;
    o.lanes = lanes;
    const RoadMap map = MakeFourWayIntersection(o);
    SCOPED_TRACE(lanes);
    EXPECT_EQ(map.lanes.size(), 4u * 2 * lanes + 4u * (lanes + 2));
    const char* arms[] = {"e", "n", "w", "s"};
    for (int a = 0; a < 4; ++a) {
      const std::string from = arms[a], right = arms[(a + 1) % 4], straight = arms[(a + 2) % 4],
                        left = arms[(a + 3) % 4];
      EXPECT_GE(map.FindLane(from + "_" + right + "_0"), 0);
      EXPECT_GE(map.FindLane(from + "_" + left + "_" + std::to_string(lanes - 1)), 0);
      for (int i = 0; i < lanes; ++i) {
        const std::string s = from + "_" + straight + "_" + std::to_string(i);
        ASSERT_GE(map.FindLane(s), 0) << s;
        EXPECT_EQ(LaneById(map, s).successors,
                  std::vector<std::string>{straight + "_out" + std::to_string(i)});
        EXPECT_EQ(LaneById(map, from + "_in" + std::to_string(i)).successors.size(),
                  1u + (i == 0) + (i == lanes - 1));
      }
    }
    ExpectWellFormed(map, 0.07);
  }
}

TEST(IntersectionTest, ConnectorsCrossWhereMovementsConflict) {
  for (int lanes = 1; lanes <= 2; ++lanes) {
    IntersectionOptions o;
    o.lanes = lanes;
    const RoadMap map = MakeFourWayIntersection(o);
    SCOPED_TRACE(lanes);
    const int last = lanes - 1;
    auto conn = [&](const std::string& from, const std::string& to, int i) -> const Lane& {
      return LaneById(map, from + "_" + to + "_" + std::to_string(i));
    };
    for (int i = 0; i < lanes; ++i) {
      for (int j = 0; j < lanes; ++j) {
        // Straights cross the perpendicular straights, not the parallel ones.
        EXPECT_TRUE(Cross(conn("e", "w", i), conn("n", "s", j)));
        EXPECT_TRUE(Cross(conn("e", "w", i), conn("s", "n", j)));
        EXPECT_FALSE(Cross(conn("e", "w", i), conn("w", "e", j)));
      }
      // A left turn crosses the opposing straights...
      EXPECT_TRUE(Cross(conn("e", "s", last), conn("w", "e", i)));
      EXPECT_TRUE(Cross(conn("n", "e", last), conn("s", "n", i)));
      // ...and the straights from the arm on its left.
      EXPECT_TRUE(Cross(conn("e", "s", last), conn("s", "n", i)));
    }
    // Left turns from perpendicular arms cross; opposing left turns pass
    // each other (they do not cross with a 6 m corner radius).
    EXPECT_TRUE(Cross(conn("e", "s", last), conn("n", "e", last)));
    EXPECT_TRUE(Cross(conn("e", "s", last), conn("s", "w", last)));
    EXPECT_FALSE(Cross(conn("e", "s", last), conn("w", "n", last)));
    // A left turn and the straight it merges with touch only at their end.
    EXPECT_FALSE(Cross(conn("e", "s", last), conn("n", "s", last)));
    // Right turns cross no other connector (they merge and split only).
    for (const Lane& a : map.lanes) {
      if (a.id.find("_in") != std::string::npos || a.id.find("_out") != std::string::npos) continue;
      for (const std::string r : {"e_n_0", "n_w_0", "w_s_0", "s_e_0"}) {
        if (a.id == r) continue;
        EXPECT_FALSE(Cross(LaneById(map, r), a)) << r << " x " << a.id;
      }
    }
  }
}

// ---------------------------------------------------------------------------

TEST(MergeTest, DefaultsAreValidAndBadFieldsNamed) {
  EXPECT_EQ(MergeOptions{}.Validate(), "");
  auto why = [](auto mutate) {
    MergeOptions o;
    mutate(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](auto& o) { o.main_lanes = 0; }), HasSubstr("main_lanes = 0"));
  EXPECT_THAT(why([](auto& o) { o.length_m = -5; }), HasSubstr("length_m = -5"));
  EXPECT_THAT(why([](auto& o) { o.merge_start_m = -1; }), HasSubstr("merge_start_m = -1"));
  EXPECT_THAT(why([](auto& o) { o.merge_length_m = 0; }), HasSubstr("merge_length_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.length_m = 300; }),
              HasSubstr("merge_start_m + merge_length_m = 300: must be < length_m = 300"));
  EXPECT_THAT(why([](auto& o) { o.taper_length_m = 100; }),
              HasSubstr("taper_length_m = 100: must be in (0, merge_length_m = 100)"));
  EXPECT_THAT(why([](auto& o) { o.ramp_length_m = 0; }), HasSubstr("ramp_length_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.ramp_angle_rad = 0; }), HasSubstr("ramp_angle_rad = 0"));
  EXPECT_THAT(why([](auto& o) { o.lane_width_m = 0; }), HasSubstr("lane_width_m = 0"));
  EXPECT_THAT(why([](auto& o) { o.speed_limit_mps = 0; }), HasSubstr("speed_limit_mps = 0"));
  EXPECT_THAT(why([](auto& o) { o.ramp_speed_limit_mps = -1; }),
              HasSubstr("ramp_speed_limit_mps = -1"));
  EXPECT_THAT(why([](auto& o) { o.point_spacing_m = 0; }), HasSubstr("point_spacing_m = 0"));
  MergeOptions bad;
  bad.main_lanes = 0;
  EXPECT_THAT(ErrorOf([&] { MakeOnRampMerge(bad); }), HasSubstr("merge options: main_lanes = 0"));
}

TEST(MergeTest, RampJoinsTheAccelerationLaneWhichMergesIntoM0) {
  const MergeOptions o;  // merge 200..300, taper from 260, width 3.6
  const RoadMap map = MakeOnRampMerge(o);
  std::vector<std::string> ids;
  for (const Lane& l : map.lanes) ids.push_back(l.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"m0", "m1", "m0_after", "accel", "ramp"}));
  const Lane& m0 = LaneById(map, "m0");
  EXPECT_EQ(m0.successors, std::vector<std::string>{"m0_after"});
  EXPECT_EQ(m0.right, "accel");
  EXPECT_EQ(m0.left, "m1");
  EXPECT_NEAR(m0.centerline.back().x_m, 300, 1e-12);
  EXPECT_EQ(LaneById(map, "m1").right, "m0");
  EXPECT_EQ(LaneById(map, "m0_after").left, "m1");
  EXPECT_NEAR(LaneById(map, "m0_after").centerline.back().x_m, 500, 1e-12);
  const Lane& accel = LaneById(map, "accel");
  EXPECT_EQ(accel.left, "m0");
  EXPECT_EQ(accel.successors, std::vector<std::string>{"m0_after"});
  EXPECT_NEAR(accel.centerline.front().x_m, 200, 1e-12);
  EXPECT_NEAR(accel.centerline.front().y_m, -3.6, 1e-12);
  EXPECT_NEAR(accel.centerline[1].x_m, 260, 1e-12);
  EXPECT_EQ(accel.speed_limit_mps, 25.0);
  const Lane& ramp = LaneById(map, "ramp");
  EXPECT_EQ(ramp.successors, std::vector<std::string>{"accel"});
  EXPECT_EQ(ramp.speed_limit_mps, 20.0);
  const LaneNetwork net(map);
  const LaneCurve& rc = net.curve(net.Find("ramp"));
  EXPECT_NEAR(rc.length_m(), 120, 0.01);
  EXPECT_NEAR(rc.HeadingAt(0), 0.25, 1e-12);           // the approach angle
  EXPECT_NEAR(rc.CurvatureAt(100), -0.25 / 60, 1e-9);  // the levelling arc: radius 60 / 0.25
  EXPECT_EQ(net.predecessors(net.Find("m0_after")),
            (std::vector<int>{net.Find("m0"), net.Find("accel")}));
  // The ramp stays right of the main road and crosses none of it.
  for (const Point2& p : ramp.centerline) EXPECT_LE(p.y_m, -3.6 + 1e-9);
  EXPECT_FALSE(Cross(ramp, m0));
  // A car on the acceleration lane heading east is on it.
  EXPECT_EQ(net.LaneOf({230, -3.6, 0, 20}), net.Find("accel"));
  // The neighbour rule holds outside the taper, where accel leaves m0's side.
  const double x_taper = 260;
  ExpectWellFormed(map, 0.1, [&](const Lane& lane, const Point2& p) {
    return (lane.id == "accel" || lane.id == "m0") && p.x_m > x_taper + 1e-9;
  });
}

TEST(MergeTest, SingleMainLane) {
  MergeOptions o;
  o.main_lanes = 1;
  o.merge_start_m = 0;
  const RoadMap map = MakeOnRampMerge(o);
  EXPECT_EQ(map.lanes.size(), 4u);
  EXPECT_EQ(LaneById(map, "m0").left, std::nullopt);
  EXPECT_EQ(LaneById(map, "m0_after").left, std::nullopt);
  ExpectWellFormed(map, 0.1, [&](const Lane& lane, const Point2& p) {
    return (lane.id == "accel" || lane.id == "m0") && p.x_m > 60 + 1e-9;
  });
}

}  // namespace
}  // namespace hindsight
