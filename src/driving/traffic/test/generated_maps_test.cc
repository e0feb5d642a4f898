// The traffic rules on the procedurally generated maps the scenarios use
// (driving/map/road_generators.h): four-way intersections, the tapered on-ramp
// merge, a curved multi-lane road.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "driving/map/lane_geometry.h"
#include "driving/map/road_generators.h"
#include "driving/traffic/test/test_maps.h"
#include "driving/traffic/traffic.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

using namespace traffic_test;

constexpr double kDt = 0.1;

// The smallest gap between two vehicles; the stationary stand-in robot of
// these tests does not count.
double MinGap(const TrafficWorld& w) { return traffic_test::MinGap(w, NoEgo()); }

int Lane(const LaneNetwork& net, const std::string& id) {
  const int lane = net.Find(id);
  EXPECT_GE(lane, 0) << id;
  return lane;
}

TEST(GeneratedMapsTest, FourWayConflictsAreTheConnectorsCrossingsAndMerges) {
  const LaneNetwork net(MakeFourWayIntersection({}));
  const TrafficWorld w(&net, {});
  for (int lane = 0; lane < net.num_lanes(); ++lane) {
    const std::string& id = net.id(lane);
    const bool connector =
        id.find("_in") == std::string::npos && id.find("_out") == std::string::npos;
    EXPECT_EQ(!w.conflicts(lane).empty(), connector) << id;
    EXPECT_FALSE(w.LaneEnds(lane)) << id;
  }
  // The west-east straight crosses the south-north straight in the middle
  // of both, and merges with nothing.
  const int we = Lane(net, "w_e_0"), sn = Lane(net, "s_n_0");
  bool crosses = false;
  for (const ConflictPoint& c : w.conflicts(we)) {
    if (c.other_lane != sn) continue;
    crosses = true;
    EXPECT_FALSE(c.merge);
    EXPECT_NEAR(c.s_m, 0.5 * net.curve(we).length_m() + 1.8, 1e-6);  // sn runs at x = +1.8
  }
  EXPECT_TRUE(crosses);
  // n_out0 receives the straight from s, the right turn from e and the left
  // turn from w: sn merges with the two turns.
  int merges = 0;
  for (const ConflictPoint& c : w.conflicts(sn)) merges += c.merge;
  EXPECT_EQ(merges, 2);
}

TEST(GeneratedMapsTest, BusyFourWayIntersectionLetsEveryoneThrough) {
  for (const bool priority_road : {false, true}) {
    IntersectionOptions io;
    io.lanes = 1;
    const LaneNetwork net(MakeFourWayIntersection(io));
    TrafficOptions o;
    if (priority_road) o.priority_axis_rad = 0.0;
    const auto dist = BehaviorDistribution::Named("deployment");
    Rng rng(17);
    std::vector<Vehicle> cars;
    const char* arms[] = {"e", "n", "w", "s"};
    for (int a = 0; a < 4; ++a) {
      const int in = Lane(net, std::string(arms[a]) + "_in0");
      for (int k = 0; k < 3; ++k) {
        // Right, straight or left: successor k of the incoming lane.
        const int conn = net.successors(in)[(a + k) % net.successors(in).size()];
        const int out = net.successors(conn)[0];
        cars.push_back(Car(std::string(arms[a]) + std::to_string(k), {in, conn, out},
                           100.0 - 22.0 * k, 9.0, dist.Sample(rng, 13.9)));
      }
    }
    TrafficWorld w(&net, cars, o);
    double t = 0, min_gap = MinGap(w);
    for (int step = 0; step < 900; ++step) {
      t += kDt;
      w.Step(EgoView{State{0, -500, 0, 0}}, kDt, t);
      min_gap = std::min(min_gap, MinGap(w));
    }
    EXPECT_GT(min_gap, 0.0) << priority_road;
    for (const Vehicle& v : w.vehicles()) EXPECT_EQ(v.route_pos, 2) << v.id << " " << priority_road;
  }
}

TEST(GeneratedMapsTest, AQueuedVehicleNeverTakesPriorityOverItsLeader) {
  // A right-turner waits at the west line with a straight-on car behind it;
  // a left-turner waits at the east line. The straight-on car would have
  // priority over the left-turner, the left-turner over the right-turner,
  // and the right-turner blocks the straight-on car: without inheriting
  // keys along queues this deadlocks.
  const LaneNetwork net(MakeFourWayIntersection({}));
  const int w_in = Lane(net, "w_in0"), e_in = Lane(net, "e_in0");
  TrafficWorld w(&net, {Car("right", {w_in, Lane(net, "w_s_0"), Lane(net, "s_out0")}, 117, 0),
                        Car("straight", {w_in, Lane(net, "w_e_0"), Lane(net, "e_out0")}, 108, 0),
                        Car("left", {e_in, Lane(net, "e_s_0"), Lane(net, "s_out0")}, 117.4, 0)});
  double t = 0, min_gap = MinGap(w);
  for (int step = 0; step < 400; ++step) {
    t += kDt;
    w.Step(EgoView{State{0, -500, 0, 0}}, kDt, t);
    min_gap = std::min(min_gap, MinGap(w));
  }
  EXPECT_GT(min_gap, 0.0);
  for (const Vehicle& v : w.vehicles()) EXPECT_EQ(v.route_pos, 2) << v.id;
}

TEST(GeneratedMapsTest, TaperedAccelerationLaneEndsBeforeTheTaperAndMerges) {
  const LaneNetwork net(MakeOnRampMerge({}));
  const TrafficWorld topo(&net, {});
  const int m0 = Lane(net, "m0"), after = Lane(net, "m0_after"), accel = Lane(net, "accel"),
            ramp = Lane(net, "ramp"), m1 = Lane(net, "m1");
  EXPECT_TRUE(topo.LaneEnds(accel));  // it and m0 run into m0_after; it is the one that bends
  for (int lane : {m0, after, ramp, m1}) EXPECT_FALSE(topo.LaneEnds(lane));
  EXPECT_TRUE(topo.conflicts(accel).empty());  // a lane drop, not a give-way conflict

  // Main-lane traffic at 20 m/s with gaps; two cars come up the ramp.
  DriverParams main;
  main.may_change_lanes = false;
  std::vector<Vehicle> cars;
  for (int i = 0; i < 5; ++i)
    cars.push_back(Car("m" + std::to_string(i), {m0, after}, 250 - 45.0 * i, 20, main));
  cars.push_back(Car("r0", {ramp, accel, after}, 60, 18));
  cars.push_back(Car("r1", {ramp, accel, after}, 20, 18));
  TrafficWorld w(&net, cars);
  double t = 0, min_gap = MinGap(w);
  for (int step = 0; step < 300; ++step) {
    t += kDt;
    w.Step(EgoView{State{0, 100, 0, 0}}, kDt, t);
    min_gap = std::min(min_gap, MinGap(w));
  }
  EXPECT_GT(min_gap, 0.0);
  for (int i = 5; i < 7; ++i) {
    const Vehicle& v = w.vehicles()[i];
    EXPECT_TRUE(v.lane() == after || v.lane() == m1) << v.id << " on " << net.id(v.lane());
    EXPECT_EQ(v.lateral_m, 0.0) << v.id;
  }
}

TEST(GeneratedMapsTest, CurvedThreeLaneRoadKeepsPlatoonsApart) {
  CurvedRoadOptions co;
  co.lanes = 3;
  const LaneNetwork net(MakeCurvedRoad(co));
  const auto dist = BehaviorDistribution::Named("deployment");
  Rng rng(4);
  std::vector<Vehicle> cars;
  for (int i = 0; i < 15; ++i)
    cars.push_back(
        Car("c" + std::to_string(i), {i % 3}, 150.0 - 10.0 * i, 12.0, dist.Sample(rng, 20.0)));
  cars[4].params.stopped = true;
  TrafficWorld w(&net, cars);
  double t = 0, min_gap = MinGap(w);
  int changes = 0;
  for (int step = 0; step < 200; ++step) {
    t += kDt;
    w.Step(EgoView{State{0, 300, 0, 0}}, kDt, t);
    min_gap = std::min(min_gap, MinGap(w));
    for (const DriverStatus& s : w.status()) changes += s.changed_lane;
  }
  EXPECT_GT(min_gap, 0.0);
  EXPECT_GT(changes, 0);
}

}  // namespace
}  // namespace hindsight
