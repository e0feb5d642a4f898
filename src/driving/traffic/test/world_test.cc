// The traffic world: car following, the robot as a leader, lane changes,
// yielding at intersections, merges, determinism, FromPoses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/test/error_of.h"
#include "driving/map/lane_geometry.h"
#include "driving/traffic/test/test_maps.h"
#include "driving/traffic/traffic.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

using testing::ErrorOf;
using namespace traffic_test;

constexpr double kDt = 0.1;

DriverParams Stopped() {
  DriverParams p;
  p.stopped = true;
  return p;
}

// Ten cars "c0" (the leader, at s = lead_s_m) .. "c9" on lane 0 at their
// equilibrium spacing at 13 m/s: 29 m centre to centre, a 24.5 m gap
// (s0 + vT) between 4.5 m bodies.
std::vector<Vehicle> Platoon(double lead_s_m) {
  std::vector<Vehicle> cars;
  for (int i = 0; i < 10; ++i)
    cars.push_back(Car("c" + std::to_string(i), {0}, lead_s_m - i * 29.0, 13.0));
  return cars;
}

// Steps `steps` times from time t0, checking that no two boxes ever overlap;
// returns the smallest gap seen.
double Simulate(TrafficWorld& w, const EgoView& ego, int steps, double* t = nullptr) {
  double time = t ? *t : 0.0;
  double min_gap = MinGap(w, ego);
  for (int k = 0; k < steps; ++k) {
    time += kDt;
    w.Step(ego, kDt, time);
    min_gap = std::min(min_gap, MinGap(w, ego));
  }
  if (t) *t = time;
  return min_gap;
}

// --- construction and options ----------------------------------------------

TEST(TrafficWorldTest, RejectsInvalidVehiclesNamingThem) {
  const LaneNetwork net(CrossRoads());
  auto error = [&](Vehicle v) {
    return ErrorOf([&] { TrafficWorld(&net, {Car("ok", {0}, 0, 0), v}); });
  };
  EXPECT_NE(error(Car("a", {}, 0, 0)).find("vehicle 1 (\"a\"): route is empty"), std::string::npos);
  EXPECT_NE(error(Car("b", {0, 9}, 0, 0)).find("route[1] = 9"), std::string::npos);
  EXPECT_NE(error(Car("c", {0, 2}, 0, 0)).find("not a successor"), std::string::npos);
  Vehicle v = Car("d", {0, 1}, 0, 0);
  v.route_pos = 2;
  EXPECT_NE(error(v).find("route_pos = 2"), std::string::npos);
  EXPECT_NE(error(Car("e", {0}, 0, -1)).find("speed_mps = -1"), std::string::npos);
  v = Car("f", {0}, 0, 0);
  v.size.width_m = 0;
  EXPECT_NE(error(v).find("size"), std::string::npos);
  v = Car("g", {0}, 0, 0);
  v.params.idm.time_gap_s = -2;
  EXPECT_NE(error(v).find("params.idm.time_gap_s = -2"), std::string::npos);
  EXPECT_EQ(error(Car("h", {0, 1, 2}, 10, 5)), "");
  TrafficOptions o;
  o.mobil_period_s = 0;
  EXPECT_NE(ErrorOf([&] { TrafficWorld(&net, {}, o); }).find("mobil_period_s = 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { TrafficWorld(nullptr, {}); }), "");
}

TEST(TrafficWorldTest, StepRejectsBadTimeAndEgo) {
  const LaneNetwork net(StraightRoad(1));
  TrafficWorld w(&net, {Car("a", {0}, 0, 10)});
  EXPECT_NE(ErrorOf([&] { w.Step(NoEgo(), 0.0, 0.0); }).find("dt_s = 0"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { w.Step(NoEgo(), -0.1, 0.0); }), "");
  EXPECT_NE(ErrorOf([&] { w.Step(NoEgo(), kDt, std::nan("")); }).find("time_s"), std::string::npos);
  EgoView ego;
  ego.state.x_m = std::nan("");
  EXPECT_NE(ErrorOf([&] { w.Step(ego, kDt, kDt); }).find("ego state"), std::string::npos);
  ego.state.x_m = 0;
  ego.size.width_m = 0;
  EXPECT_NE(ErrorOf([&] { w.Step(ego, kDt, kDt); }).find("ego size"), std::string::npos);
  ego.present = false;  // an absent ego is not checked
  EXPECT_EQ(ErrorOf([&] { w.Step(ego, kDt, kDt); }), "");
}

TEST(TrafficWorldTest, PositionsPastALaneEndMoveAlongTheRoute) {
  const LaneNetwork net(CrossRoads());
  Vehicle a = Car("a", {0, 1, 2}, 100, 5);  // w_in is 95 m long: 5 m into "we"
  Vehicle b = Car("b", {0, 1, 2}, -2, 5);
  b.route_pos = 2;                          // 2 m before the start of e_out: 8 m into "we"
  Vehicle c = Car("c", {0, 1, 2}, 150, 5);  // past the end of the route: stays
  c.route_pos = 2;
  const TrafficWorld w(&net, {a, b, c});
  EXPECT_EQ(w.vehicles()[0].route_pos, 1);
  EXPECT_NEAR(w.vehicles()[0].s_m, 5.0, 1e-12);
  EXPECT_EQ(w.vehicles()[1].route_pos, 1);
  EXPECT_NEAR(w.vehicles()[1].s_m, 8.0, 1e-12);
  EXPECT_EQ(w.vehicles()[2].route_pos, 2);
  EXPECT_EQ(w.vehicles()[2].s_m, 150.0);
  EXPECT_NEAR(w.Pose(2).x_m, 155.0, 1e-9);  // on e_out's extension
}

TEST(TrafficWorldTest, EmptyWorldSteps) {
  const LaneNetwork net(StraightRoad(2));
  TrafficWorld w(&net, {});
  w.Step(EgoView{}, kDt, kDt);
  EXPECT_TRUE(w.vehicles().empty());
  EXPECT_TRUE(w.status().empty());
}

// --- car following ----------------------------------------------------------

TEST(TrafficWorldTest, FreeVehicleReachesItsDesiredSpeed) {
  const LaneNetwork net(StraightRoad(1, 2000));
  TrafficWorld w(&net, {Car("a", {0}, 0, 0)});
  w.Step(NoEgo(), kDt, kDt);
  EXPECT_DOUBLE_EQ(w.status()[0].accel_mps2, 3.0);  // standstill, free road: a
  EXPECT_EQ(w.status()[0].leader, DriverStatus::kNone);
  EXPECT_NEAR(w.vehicles()[0].speed_mps, 0.3, 1e-12);
  EXPECT_NEAR(w.vehicles()[0].s_m, 0.5 * 3.0 * kDt * kDt, 1e-12);
  Simulate(w, NoEgo(), 400);
  EXPECT_NEAR(w.vehicles()[0].speed_mps, 13.9, 0.05);
}

TEST(TrafficWorldTest, StopsBehindAStoppedVehicle) {
  const LaneNetwork net(StraightRoad(1));
  TrafficWorld w(&net, {Car("truck", {0}, 150, 0, Stopped()), Car("a", {0}, 0, 13.9)});
  const double min_gap = Simulate(w, NoEgo(), 400);
  EXPECT_GT(min_gap, 0.0);
  EXPECT_LT(w.vehicles()[1].speed_mps, 0.05);
  EXPECT_EQ(w.vehicles()[0].s_m, 150.0);  // the stopped vehicle never moves
  EXPECT_EQ(w.status()[1].leader, 0);
  const double gap = 150.0 - w.vehicles()[1].s_m - 4.5;
  EXPECT_GE(gap, 5.0 - 0.5);  // IDM stops at about s0 = 5 m
  EXPECT_LE(gap, 5.0 + 1.0);
}

TEST(TrafficWorldTest, PlatoonOfTenWithABrakingLeaderNeverCollides) {
  const LaneNetwork net(StraightRoad(1, 3000));
  TrafficWorld w(&net, Platoon(400.0));
  double t = 0;
  EXPECT_GT(Simulate(w, NoEgo(), 50, &t), 0.0);
  // The leader brakes as hard as it can (desired speed far below its speed)
  // down to 1 m/s, then the platoon creeps on.
  w.mutable_vehicles()[0].params.idm.desired_speed_mps = 1.0;
  const double min_gap = Simulate(w, NoEgo(), 400, &t);
  EXPECT_GT(min_gap, 0.5);
  for (int i = 1; i < 10; ++i) EXPECT_LT(w.vehicles()[i].speed_mps, 1.5);
}

TEST(TrafficWorldTest, PlatoonBehindAnEgoBrakingToAStopNeverCollides) {
  const LaneNetwork net(StraightRoad(1, 3000));
  TrafficWorld w(&net, Platoon(370.0));
  EgoView ego;
  ego.state = {400.0, 0.0, 0.0, 13.0};
  double t = 0, min_gap = MinGap(w, ego);
  for (int k = 0; k < 400; ++k) {
    // 6 m/s² to a standstill.
    const double v = std::max(0.0, ego.state.speed_mps - 6.0 * kDt);
    ego.state.x_m += 0.5 * (v + ego.state.speed_mps) * kDt;
    ego.state.speed_mps = v;
    t += kDt;
    w.Step(ego, kDt, t);
    min_gap = std::min(min_gap, MinGap(w, ego));
  }
  EXPECT_GT(min_gap, 0.5);
  for (int i = 0; i < 10; ++i) EXPECT_LT(w.vehicles()[i].speed_mps, 0.05);
  EXPECT_EQ(w.status()[0].leader, DriverStatus::kEgo);
}

TEST(TrafficWorldTest, ReactsToTheEgoAsALeader) {
  const LaneNetwork net(StraightRoad(1));
  EgoView ego;
  ego.state = {120.0, 0.0, 0.0, 0.0};  // standing in the lane
  TrafficWorld w(&net, {Car("a", {0}, 0, 12)});
  EXPECT_GT(Simulate(w, ego, 300), 0.0);
  EXPECT_LT(w.vehicles()[0].speed_mps, 0.05);
  EXPECT_EQ(w.status()[0].leader, DriverStatus::kEgo);
  EXPECT_NEAR(120.0 - w.vehicles()[0].s_m - 4.5, 5.0, 1.0);

  // A driver that ignores the robot drives through it.
  DriverParams blind;
  blind.reacts_to_ego = false;
  TrafficWorld v(&net, {Car("b", {0}, 0, 12, blind)});
  Simulate(v, ego, 300);
  EXPECT_GT(v.vehicles()[0].s_m, 200.0);
  // An absent ego is no leader either.
  EgoView gone = ego;
  gone.present = false;
  TrafficWorld u(&net, {Car("c", {0}, 0, 12)});
  Simulate(u, gone, 300);
  EXPECT_GT(u.vehicles()[0].s_m, 200.0);
}

TEST(TrafficWorldTest, EgoInTheNextLaneIsNotALeaderButOneStraddlingTheLineIs) {
  const LaneNetwork net(StraightRoad(2));
  TrafficWorld w(&net, {Car("a", {0}, 0, 10)});
  EgoView ego;
  ego.state = {40.0, 3.6, 0.0, 0.0};  // centred in l1
  w.Step(ego, kDt, kDt);
  EXPECT_EQ(w.status()[0].leader, DriverStatus::kNone);
  ego.state.y_m = 2.6;  // its right edge 1.65 m from l0's centre: inside the lane
  w.Step(ego, kDt, 2 * kDt);
  EXPECT_EQ(w.status()[0].leader, DriverStatus::kEgo);
  EXPECT_NEAR(w.status()[0].gap_m, 40.0 - w.vehicles()[0].s_m - 4.5, 1.1);
}

// --- lane changes -------------------------------------------------------------

TEST(TrafficWorldTest, ChangesLaneAroundAStoppedVehicleSmoothly) {
  const LaneNetwork net(StraightRoad(2));
  DriverParams p;
  p.mobil.gain_threshold_mps2 = 0.2;
  TrafficWorld w(&net, {Car("truck", {0}, 100, 0, Stopped()), Car("a", {0}, 0, 10, p)});
  double t = 0, min_gap = MinGap(w, NoEgo());
  double last_lateral = 0;
  int changes = 0;
  for (int k = 0; k < 300; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    min_gap = std::min(min_gap, MinGap(w, NoEgo()));
    const Vehicle& v = w.vehicles()[1];
    if (w.status()[1].changed_lane) {
      ++changes;
      EXPECT_EQ(v.lane(), 1);
      EXPECT_NEAR(v.lateral_m, -3.6, 0.2);  // the offset from l1's centre, then decaying
      last_lateral = v.lateral_m;
    } else if (changes > 0) {
      EXPECT_GE(v.lateral_m, last_lateral - 1e-12);  // monotone towards 0
      last_lateral = v.lateral_m;
    }
  }
  EXPECT_EQ(changes, 1);
  EXPECT_GT(min_gap, 0.0);
  const Vehicle& v = w.vehicles()[1];
  EXPECT_EQ(v.lane(), 1);
  EXPECT_EQ(v.lateral_m, 0.0);
  EXPECT_LT(v.lane_change_elapsed_s, 0.0);
  EXPECT_GT(v.s_m, 150.0);
}

TEST(TrafficWorldTest, LaneChangeFollowsTheQuinticProfile) {
  const LaneNetwork net(StraightRoad(2));
  Vehicle v = Car("a", {1}, 50, 10);
  v.lateral_m = -3.6;
  v.lane_change_from_m = -3.6;
  v.lane_change_elapsed_s = 0.0;
  v.params.lane_change_duration_s = 2.0;
  TrafficWorld w(&net, {v});
  double t = 0;
  Simulate(w, NoEgo(), 10, &t);  // 1 s: u = 1/2, q = 1/2
  EXPECT_NEAR(w.vehicles()[0].lateral_m, -1.8, 1e-9);
  // Heading points into the lane: lateral rate 3.6 * 30/16 / 2 m/s at 10+ m/s.
  EXPECT_GT(w.Pose(0).heading_rad, 0.2);
  Simulate(w, NoEgo(), 5, &t);  // u = 3/4: q = 10(27/64) - 15(81/256) + 6(243/1024) = 0.896484375
  EXPECT_NEAR(w.vehicles()[0].lateral_m, -3.6 * (1 - 0.896484375), 1e-9);
  Simulate(w, NoEgo(), 5, &t);
  EXPECT_EQ(w.vehicles()[0].lateral_m, 0.0);
  EXPECT_NEAR(w.Pose(0).heading_rad, 0.0, 1e-12);
}

TEST(TrafficWorldTest, NoLaneChangeIntoAnOccupiedGap) {
  const LaneNetwork net(StraightRoad(2));
  // a is stuck behind the truck; b drives right beside a in l1 at the same speed.
  std::vector<Vehicle> cars = {Car("truck", {0}, 60, 0, Stopped()), Car("a", {0}, 20, 5),
                               Car("b", {1}, 21, 5)};
  cars[2].params.may_change_lanes = false;
  cars[2].params.idm.desired_speed_mps = 5.0;
  TrafficWorld w(&net, cars);
  double t = 0;
  for (int k = 0; k < 15; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    EXPECT_EQ(w.vehicles()[1].lane(), 0) << k;  // b blocks it while beside it
  }
}

TEST(TrafficWorldTest, NeverChangesLanesWhenNotAllowed) {
  const LaneNetwork net(StraightRoad(2));
  DriverParams p;
  p.may_change_lanes = false;
  TrafficWorld w(&net, {Car("truck", {0}, 100, 0, Stopped()), Car("a", {0}, 0, 10, p)});
  Simulate(w, NoEgo(), 300);
  EXPECT_EQ(w.vehicles()[1].lane(), 0);
  EXPECT_LT(w.vehicles()[1].speed_mps, 0.05);
}

TEST(TrafficWorldTest, AggressiveDriverCutsInFrontOfTheEgoWhereACarefulOneWaits) {
  const LaneNetwork net(StraightRoad(2));
  EgoView ego;
  ego.state = {26.0, 3.6, 0.0, 12.0};  // in l1, 12 m/s
  auto run = [&](DriverParams p) {
    // `a` in l0 at 12 m/s, 16 m ahead of the ego's centre (a gap of about
    // 10 m when it first considers changing), behind a stopped car.
    TrafficWorld w(&net, {Car("slow", {0}, 70, 3, Stopped()), Car("a", {0}, 42, 12, p)});
    EgoView e = ego;
    double t = 0;
    for (int k = 0; k < 10; ++k) {
      e.state.x_m += e.state.speed_mps * kDt;
      t += kDt;
      w.Step(e, kDt, t);
      if (w.status()[1].changed_lane) return true;
    }
    return false;
  };
  const DriverParams careful;  // T = 1.5 s, b_safe = 2: the ego would brake harder
  EXPECT_FALSE(run(careful));
  DriverParams aggressive;  // judges the ego by its own short gaps
  aggressive.idm.time_gap_s = 0.6;
  aggressive.idm.min_gap_m = 2.0;
  aggressive.idm.max_accel_mps2 = 4.0;
  aggressive.mobil.safe_braking_mps2 = 7.0;
  aggressive.mobil.politeness = -0.3;
  aggressive.mobil.gain_threshold_mps2 = 0.0;
  EXPECT_TRUE(run(aggressive));
  DriverParams blind = careful;
  blind.reacts_to_ego = false;
  EXPECT_TRUE(run(blind));
}

TEST(TrafficWorldTest, NewFollowerReactsAtOnceToACutIn) {
  const LaneNetwork net(StraightRoad(2));
  // x has just switched from l1 into l0 (3.6 m left of l0's centre); f
  // drives in l0 20 m behind it, faster.
  Vehicle x = Car("x", {0}, 60, 8);
  x.lateral_m = x.lane_change_from_m = 3.6;
  x.lane_change_elapsed_s = 0.0;
  TrafficWorld w(&net, {x, Car("f", {0}, 35, 14)});
  w.Step(NoEgo(), kDt, kDt);
  EXPECT_EQ(w.status()[1].leader, 0);
  EXPECT_LT(w.status()[1].accel_mps2, 0.0);
  EXPECT_GT(Simulate(w, NoEgo(), 100), 0.0);
}

TEST(TrafficWorldTest, LaneChangeYawIsBounded) {
  const LaneNetwork net(StraightRoad(2));
  Vehicle v = Car("a", {1}, 50, 0);  // a lane change from standstill
  v.lateral_m = v.lane_change_from_m = -3.6;
  v.lane_change_elapsed_s = 0.0;
  v.params.lane_change_duration_s = 1.5;
  v.params.stopped = false;
  TrafficWorld w(&net, {v, Car("truck", {0}, 54, 0, Stopped())});
  double max_yaw = 0;
  for (int k = 0; k < 15; ++k) {
    w.Step(NoEgo(), kDt, (k + 1) * kDt);
    max_yaw = std::max(max_yaw, std::abs(w.Pose(0).heading_rad));
  }
  EXPECT_LE(max_yaw, 0.35 + 1e-12);
  EXPECT_GT(max_yaw, 0.3);
}

// --- intersections ------------------------------------------------------------

TEST(TrafficWorldTest, ConflictPointsOfTheCrossRoads) {
  const LaneNetwork net(CrossRoads());
  const TrafficWorld w(&net, {});
  // we (1) x sn (4) cross at their middles.
  ASSERT_EQ(w.conflicts(1).size(), 1u);
  EXPECT_EQ(w.conflicts(1)[0].other_lane, 4);
  EXPECT_NEAR(w.conflicts(1)[0].s_m, 5.0, 1e-9);
  EXPECT_NEAR(w.conflicts(1)[0].other_s_m, 5.0, 1e-9);
  EXPECT_FALSE(w.conflicts(1)[0].merge);
  // sn (4): crossing we and merging with wn at n_out.
  ASSERT_EQ(w.conflicts(4).size(), 2u);
  EXPECT_EQ(w.conflicts(4)[1].other_lane, 6);
  EXPECT_TRUE(w.conflicts(4)[1].merge);
  EXPECT_NEAR(w.conflicts(4)[1].s_m, 10.0, 1e-9);
  // wn diverges from we at their common start: no conflict between them.
  ASSERT_EQ(w.conflicts(6).size(), 1u);
  EXPECT_EQ(w.conflicts(6)[0].other_lane, 4);
  for (int lane : {0, 2, 3, 5}) EXPECT_TRUE(w.conflicts(lane).empty()) << lane;
}

TEST(TrafficWorldTest, YieldsToCrossingVehiclesThenGoes) {
  const LaneNetwork net(CrossRoads());
  TrafficOptions o;
  o.priority_axis_rad = 0.0;  // west-east is the priority road
  // Two crossing cars 2 s apart (less than the critical gap of 4 s); the
  // minor car is 15 m from its line at 4 m/s.
  TrafficWorld w(&net,
                 {Car("cross1", {0, 1, 2}, 75, 12), Car("cross2", {0, 1, 2}, 51, 12),
                  Car("minor", {3, 4, 5}, 80, 4)},
                 o);
  double t = 0, min_gap = MinGap(w, NoEgo());
  bool yielded = false, slowed_at_line = false, both_passed_first = false;
  for (int k = 0; k < 300; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    min_gap = std::min(min_gap, MinGap(w, NoEgo()));
    EXPECT_FALSE(w.status()[0].yielding);
    EXPECT_FALSE(w.status()[1].yielding);
    const Vehicle& m = w.vehicles()[2];
    if (w.status()[2].yielding) yielded = true;
    if (m.lane() == 3 && m.speed_mps < 1.0 && m.s_m + 2.25 < 95.0) slowed_at_line = true;
    if (m.lane() == 4) {
      both_passed_first = w.vehicles()[0].lane() == 2 && w.vehicles()[1].lane() == 2;
      EXPECT_TRUE(both_passed_first);
    }
  }
  EXPECT_TRUE(yielded);
  EXPECT_TRUE(slowed_at_line);
  EXPECT_TRUE(both_passed_first);
  EXPECT_GT(min_gap, 0.0);
  EXPECT_EQ(w.vehicles()[2].lane(), 5);  // it went on afterwards
}

TEST(TrafficWorldTest, EnteringFirstWithAnAmpleGap) {
  const LaneNetwork net(CrossRoads());
  // The crossing car is 90 m away: an ample gap, the minor car does not stop.
  TrafficWorld w(&net, {Car("cross", {0, 1, 2}, 0, 10), Car("minor", {3, 4, 5}, 80, 8)});
  double t = 0;
  double min_speed = 1e9;
  for (int k = 0; k < 40; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    min_speed = std::min(min_speed, w.vehicles()[1].speed_mps);
  }
  EXPECT_GT(min_speed, 7.0);
  EXPECT_GE(w.vehicles()[1].route_pos, 1);
}

TEST(TrafficWorldTest, TurningVehicleYieldsToStraightTrafficEvenWhenFirst) {
  const LaneNetwork net(CrossRoads());
  // The left-turner (w_in → wn → n_out) is nearer its line, but turning
  // traffic yields to straight traffic (sn → n_out).
  TrafficWorld w(&net, {Car("turn", {0, 6, 5}, 80, 6), Car("straight", {3, 4, 5}, 70, 10)});
  double t = 0;
  bool turn_yielded = false;
  for (int k = 0; k < 300; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    turn_yielded = turn_yielded || w.status()[0].yielding;
    EXPECT_FALSE(w.status()[1].yielding);
    EXPECT_GT(MinGap(w, NoEgo()), 0.0);
  }
  EXPECT_TRUE(turn_yielded);
  EXPECT_EQ(w.vehicles()[0].lane(), 5);
  EXPECT_EQ(w.vehicles()[1].lane(), 5);
  // Straight went first: it is ahead on n_out.
  EXPECT_GT(w.vehicles()[1].s_m, w.vehicles()[0].s_m);
}

TEST(TrafficWorldTest, YieldsToTheEgoCrossing) {
  const LaneNetwork net(CrossRoads());
  auto run = [&](DriverParams p) {
    TrafficWorld w(&net, {Car("minor", {3, 4, 5}, 75, 6, p)});
    EgoView ego;
    ego.state = {-40.0, 0.0, 0.0, 10.0};  // on w_in, crossing at 10 m/s
    double t = 0;
    bool yielded = false;
    for (int k = 0; k < 100; ++k) {
      ego.state.x_m += ego.state.speed_mps * kDt;
      t += kDt;
      w.Step(ego, kDt, t);
      yielded = yielded || w.status()[0].yielding;
    }
    return yielded;
  };
  EXPECT_TRUE(run(DriverParams{}));
  DriverParams blind;
  blind.reacts_to_ego = false;
  EXPECT_FALSE(run(blind));
}

TEST(TrafficWorldTest, BusyIntersectionNeitherDeadlocksNorCollides) {
  const LaneNetwork net(CrossRoads());
  std::vector<Vehicle> cars;
  // Two streams of five, arriving together; one stream partly turns left.
  for (int i = 0; i < 5; ++i) {
    cars.push_back(Car("w" + std::to_string(i),
                       i % 2 ? std::vector<int>{0, 6, 5} : std::vector<int>{0, 1, 2}, 70 - 16.0 * i,
                       9));
    cars.push_back(Car("s" + std::to_string(i), {3, 4, 5}, 70 - 16.0 * i, 9));
  }
  TrafficWorld w(&net, cars);
  const double min_gap = Simulate(w, NoEgo(), 900);
  EXPECT_GT(min_gap, 0.0);
  for (const Vehicle& v : w.vehicles()) EXPECT_EQ(v.route_pos, 2) << v.id << " did not get through";
}

TEST(TrafficWorldTest, SymmetricArrivalsAreBrokenDeterministically) {
  const LaneNetwork net(CrossRoads());
  // Both exactly 30 m from their lines at 8 m/s: the lower index goes first.
  TrafficWorld w(&net, {Car("a", {0, 1, 2}, 65, 8), Car("b", {3, 4, 5}, 65, 8)});
  double t = 0;
  int first_in = -1;
  for (int k = 0; k < 300; ++k) {
    t += kDt;
    w.Step(NoEgo(), kDt, t);
    EXPECT_GT(MinGap(w, NoEgo()), 0.0);
    if (first_in < 0) {
      if (w.vehicles()[0].route_pos >= 1) first_in = 0;
      if (w.vehicles()[1].route_pos >= 1) first_in = first_in < 0 ? 1 : 2;
    }
  }
  EXPECT_EQ(first_in, 0);
  EXPECT_EQ(w.vehicles()[0].route_pos, 2);
  EXPECT_EQ(w.vehicles()[1].route_pos, 2);
}

TEST(TrafficWorldTest, HesitantDriverWaitsLongerAtTheLine) {
  const LaneNetwork net(CrossRoads());
  TrafficOptions o;
  o.priority_axis_rad = 0.0;
  // A crossing car passes; the minor car has waited for it, then it waits
  // its reaction gap on top.
  auto entry_time = [&](double reaction_s) {
    DriverParams p;
    p.reaction_gap_s = reaction_s;
    TrafficWorld w(&net, {Car("cross", {0, 1, 2}, 70, 12), Car("minor", {3, 4, 5}, 85, 2, p)}, o);
    double t = 0;
    for (int k = 0; k < 400; ++k) {
      t += kDt;
      w.Step(NoEgo(), kDt, t);
      if (w.vehicles()[1].route_pos >= 1) return t;
    }
    return 1e9;
  };
  const double prompt = entry_time(0.0), hesitant = entry_time(2.0);
  EXPECT_LT(prompt, 1e9);
  EXPECT_NEAR(hesitant, prompt + 2.0, 0.6);
}

TEST(TrafficWorldTest, PriorityRoadGoesFirstEvenWhenTheMinorArrivesFirst) {
  const LaneNetwork net(CrossRoads());
  // The minor car stands 1.5 m before its line (first come); the west-east
  // car is 40 m from its line at 12 m/s.
  auto minor_went_first = [&](double axis) {
    TrafficOptions o;
    o.priority_axis_rad = axis;
    TrafficWorld w(&net, {Car("major", {0, 1, 2}, 55, 12), Car("minor", {3, 4, 5}, 91.25, 0)}, o);
    double t = 0;
    for (int k = 0; k < 200; ++k) {
      t += kDt;
      w.Step(NoEgo(), kDt, t);
      EXPECT_GT(MinGap(w, NoEgo()), 0.0);
      if (w.vehicles()[1].route_pos >= 1 && w.vehicles()[0].route_pos == 0) return true;
      if (w.vehicles()[0].route_pos >= 1 && w.vehicles()[1].route_pos == 0) return false;
    }
    ADD_FAILURE() << "nobody entered";
    return false;
  };
  EXPECT_TRUE(minor_went_first(std::nan("")));            // first come, first served
  EXPECT_FALSE(minor_went_first(0.0));                    // west-east has priority
  EXPECT_FALSE(minor_went_first(std::numbers::pi));       // either direction along the axis
  EXPECT_TRUE(minor_went_first(0.5 * std::numbers::pi));  // south-north has priority
}

TEST(TrafficWorldTest, PriorityAxisMustBeFiniteOrNaN) {
  TrafficOptions o;
  o.priority_axis_rad = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.Validate().find("priority_axis_rad = inf"), std::string::npos) << o.Validate();
  o.priority_axis_rad = 1.0;
  EXPECT_EQ(o.Validate(), "");
}

TEST(TrafficWorldTest, StoppedCrossingVehicleIsALeaderButOneThatClearsInTimeIsNot) {
  const LaneNetwork net(CrossRoads());
  // `a` is committed to the west-east connector, 30 m from the crossing.
  Vehicle a = Car("a", {0, 1, 2}, 70, 12);
  a.committed_lane = 1;
  // b crosses in the box at 12 m/s, already at the crossing: out in 0.6 s.
  Vehicle b = Car("b", {3, 4, 5}, 4, 12);
  b.route_pos = 1;  // on sn, 1 m before the crossing
  TrafficWorld moving(&net, {a, b});
  moving.Step(NoEgo(), kDt, kDt);
  EXPECT_NE(moving.status()[0].leader, 1);
  EXPECT_GT(moving.status()[0].accel_mps2, 0.0);
  // The same car standing there blocks the way.
  b.speed_mps = 0;
  b.params.stopped = true;
  TrafficWorld blocked(&net, {a, b});
  blocked.Step(NoEgo(), kDt, kDt);
  EXPECT_EQ(blocked.status()[0].leader, 1);
  EXPECT_LT(blocked.status()[0].accel_mps2, -1.0);
  EXPECT_GT(Simulate(blocked, NoEgo(), 100), 0.0);
  EXPECT_LT(blocked.vehicles()[0].speed_mps, 0.05);
}

// --- merges -------------------------------------------------------------------

TEST(TrafficWorldTest, AccelerationLaneEndsAndMergesIntoAGap) {
  const LaneNetwork net(MergeRoad());
  const TrafficWorld topo(&net, {});
  EXPECT_TRUE(topo.LaneEnds(3));
  for (int lane : {0, 1, 2}) EXPECT_FALSE(topo.LaneEnds(lane));
  // Main-lane traffic with one 60 m gap; the merging car must use it.
  std::vector<Vehicle> cars;
  DriverParams main;
  main.idm.desired_speed_mps = 15.0;
  main.may_change_lanes = false;
  for (int i = 0; i < 6; ++i) {
    const double s = 200 - 25.0 * i - (i >= 3 ? 40.0 : 0.0);
    cars.push_back(Car("m" + std::to_string(i), {0, 1}, s, 15, main));
  }
  cars.push_back(Car("merger", {2, 3}, 60, 14));
  TrafficWorld w(&net, cars);
  const double min_gap = Simulate(w, NoEgo(), 400);
  EXPECT_GT(min_gap, 0.0);
  const Vehicle& m = w.vehicles().back();
  EXPECT_TRUE(m.lane() == 0 || m.lane() == 1) << m.lane();
  EXPECT_EQ(m.lateral_m, 0.0);
}

TEST(TrafficWorldTest, BlockedMergerStopsBeforeTheLaneEnd) {
  const LaneNetwork net(MergeRoad());
  // A stopped queue fills m0 beside the acceleration lane: no gap.
  std::vector<Vehicle> cars;
  for (int i = 0; i < 12; ++i)
    cars.push_back(Car("q" + std::to_string(i), {0, 1}, 240 - 7.0 * i, 0, Stopped()));
  cars.push_back(Car("merger", {2, 3}, 80, 14));
  TrafficWorld w(&net, cars);
  EXPECT_GT(Simulate(w, NoEgo(), 300), 0.0);
  const Vehicle& m = w.vehicles().back();
  EXPECT_EQ(m.lane(), 3);
  EXPECT_LT(m.speed_mps, 0.05);
  EXPECT_LT(m.s_m + 2.25, 100.0);  // its front before the end of "acc"
  EXPECT_EQ(w.status().back().leader, DriverStatus::kVirtual);
}

// --- determinism and copies -----------------------------------------------------

std::vector<Vehicle> BusyRoad(std::uint64_t seed) {
  const auto dist = BehaviorDistribution::Named("deployment");
  Rng rng(seed);
  std::vector<Vehicle> cars;
  for (int i = 0; i < 15; ++i) {
    const int lane = i % 3;
    Vehicle v = Car("v" + std::to_string(i), {lane}, 20.0 + 14.0 * i + rng.Uniform(0, 3),
                    rng.Uniform(8, 14), dist.Sample(rng, 13.9));
    if (i == 7) v.params = Stopped();
    cars.push_back(v);
  }
  return cars;
}

void ExpectIdentical(const TrafficWorld& a, const TrafficWorld& b) {
  ASSERT_EQ(a.vehicles().size(), b.vehicles().size());
  for (std::size_t i = 0; i < a.vehicles().size(); ++i) {
    const Vehicle& x = a.vehicles()[i];
    const Vehicle& y = b.vehicles()[i];
    EXPECT_EQ(x.route, y.route);
    EXPECT_EQ(x.route_pos, y.route_pos);
    EXPECT_EQ(x.s_m, y.s_m);  // bit-identical, not near
    EXPECT_EQ(x.lateral_m, y.lateral_m);
    EXPECT_EQ(x.speed_mps, y.speed_mps);
    EXPECT_EQ(x.lane_change_elapsed_s, y.lane_change_elapsed_s);
    EXPECT_EQ(x.hesitation_left_s, y.hesitation_left_s);
    EXPECT_EQ(x.committed_lane, y.committed_lane);
  }
}

TEST(TrafficWorldTest, TwoWorldsSteppedIdenticallyAreBitIdentical) {
  const LaneNetwork net(StraightRoad(3));
  TrafficWorld a(&net, BusyRoad(5)), b(&net, BusyRoad(5));
  EgoView ego;
  ego.state = {60.0, 3.6, 0.0, 9.0};
  int lane_changes = 0;
  double t = 0;
  for (int k = 0; k < 300; ++k) {
    ego.state.x_m += ego.state.speed_mps * kDt;
    t += kDt;
    a.Step(ego, kDt, t);
    b.Step(ego, kDt, t);
    for (const DriverStatus& s : a.status()) lane_changes += s.changed_lane;
  }
  ExpectIdentical(a, b);
  EXPECT_GT(lane_changes, 0);  // the scene exercised MOBIL
}

TEST(TrafficWorldTest, CopiesAreIndependentAndReplayExactly) {
  const LaneNetwork net(CrossRoads());
  std::vector<Vehicle> cars = {Car("a", {0, 1, 2}, 40, 10), Car("b", {3, 4, 5}, 40, 10),
                               Car("c", {0, 6, 5}, 10, 10)};
  TrafficWorld w(&net, cars);
  double t = 0;
  Simulate(w, NoEgo(), 20, &t);
  TrafficWorld copy = w;
  const TrafficWorld frozen = w;
  double t1 = t, t2 = t;
  Simulate(w, NoEgo(), 60, &t1);
  Simulate(copy, NoEgo(), 60, &t2);
  ExpectIdentical(w, copy);
  EXPECT_NE(frozen.vehicles()[0].s_m, w.vehicles()[0].s_m);
  TrafficWorld assigned(&net, {});
  assigned = frozen;
  double t3 = t;
  Simulate(assigned, NoEgo(), 60, &t3);
  ExpectIdentical(w, assigned);
}

// --- FromPoses ------------------------------------------------------------------

TEST(TrafficWorldTest, FromPosesPlacesVehiclesOnTheirLanes) {
  const LaneNetwork net(CrossRoads());
  const std::vector<State> poses = {
      {-50.0, 0.4, 0.0, 9.0},                     // on w_in, 0.4 m left
      {0.0, -30.0, 0.5 * std::numbers::pi, 7.0},  // on s_in
      {30.0, 40.0, 0.0, 5.0},                     // off the road
  };
  std::vector<int> unplaced;
  const std::vector<BoxSize> sizes(3, BoxSize{4.5, 1.9});
  const std::vector<DriverParams> params(3);
  const TrafficWorld w = TrafficWorld::FromPoses(&net, poses, sizes, params, &unplaced);
  ASSERT_EQ(w.vehicles().size(), 2u);
  EXPECT_EQ(unplaced, std::vector<int>{2});
  const Vehicle& a = w.vehicles()[0];
  EXPECT_EQ(a.id, "0");
  EXPECT_EQ(a.route, (std::vector<int>{0, 1, 2}));  // straight on: we, not the left turn
  EXPECT_NEAR(a.s_m, 50.0, 1e-9);
  EXPECT_NEAR(a.lateral_m, 0.4, 1e-9);
  EXPECT_EQ(a.speed_mps, 9.0);
  EXPECT_GE(a.lane_change_elapsed_s, 0.0);  // drifting back to the centre
  const Vehicle& b = w.vehicles()[1];
  EXPECT_EQ(b.id, "1");
  EXPECT_EQ(b.route, (std::vector<int>{3, 4, 5}));
  EXPECT_NEAR(b.s_m, 70.0, 1e-9);
  EXPECT_LT(b.lane_change_elapsed_s, 0.0);
  EXPECT_NE(ErrorOf([&] {
              TrafficWorld::FromPoses(&net, poses, {}, params, nullptr);
            }).find("3 poses, 0 sizes"),
            std::string::npos);
}

TEST(TrafficWorldTest, FromPosesReadsLaneChangesFromOffsetAndHeading) {
  const LaneNetwork net(StraightRoad(2));
  const std::vector<State> poses = {
      {50.0, 1.0, 0.1, 10.0},  // 1 m left of l0's centre, heading left: changing into l1
      {80.0, 1.0, 0.0, 10.0},  // 1 m left, heading straight: drifting back to l0's centre
      {110.0, 1.2, 0.0, 0.0},  // standing 1.2 m off centre (parked): stays there
  };
  const TrafficWorld w = TrafficWorld::FromPoses(&net, poses, std::vector<BoxSize>(3, {4.5, 1.9}),
                                                 std::vector<DriverParams>(3), nullptr);
  ASSERT_EQ(w.vehicles().size(), 3u);
  const Vehicle& a = w.vehicles()[0];
  EXPECT_EQ(a.lane(), 1);
  EXPECT_NEAR(a.lateral_m, 1.0 - 3.6, 1e-9);
  EXPECT_GE(a.lane_change_elapsed_s, 0.0);
  EXPECT_EQ(a.lane_change_from_m, a.lateral_m);
  const Vehicle& b = w.vehicles()[1];
  EXPECT_EQ(b.lane(), 0);
  EXPECT_NEAR(b.lateral_m, 1.0, 1e-9);
  EXPECT_GE(b.lane_change_elapsed_s, 0.0);
  const Vehicle& c = w.vehicles()[2];
  EXPECT_EQ(c.lane(), 0);
  EXPECT_NEAR(c.lateral_m, 1.2, 1e-9);
  EXPECT_LT(c.lane_change_elapsed_s, 0.0);
  for (int i = 0; i < 3; ++i) {  // the poses are where they were observed
    EXPECT_NEAR(w.Pose(i).x_m, poses[i].x_m, 1e-9);
    EXPECT_NEAR(w.Pose(i).y_m, poses[i].y_m, 1e-9);
  }
}

TEST(TrafficWorldTest, FromPosesReproducesAWorldsPoses) {
  const LaneNetwork net(StraightRoad(3));
  TrafficWorld w(&net, BusyRoad(9));
  double t = 0;
  Simulate(w, NoEgo(), 30, &t);
  std::vector<State> poses;
  std::vector<BoxSize> sizes;
  std::vector<DriverParams> params;
  for (int i = 0; i < static_cast<int>(w.vehicles().size()); ++i) {
    poses.push_back(w.Pose(i));
    sizes.push_back(w.vehicles()[i].size);
    params.push_back(w.vehicles()[i].params);
  }
  std::vector<int> unplaced;
  const TrafficWorld r = TrafficWorld::FromPoses(&net, poses, sizes, params, &unplaced);
  EXPECT_TRUE(unplaced.empty());
  ASSERT_EQ(r.vehicles().size(), poses.size());
  for (int i = 0; i < static_cast<int>(poses.size()); ++i) {
    EXPECT_NEAR(r.Pose(i).x_m, poses[i].x_m, 1e-9);
    EXPECT_NEAR(r.Pose(i).y_m, poses[i].y_m, 1e-9);
    EXPECT_EQ(r.Pose(i).speed_mps, poses[i].speed_mps);
  }
}

TEST(TrafficWorldTest, RouteAlongSuccessorsFollowsTheHeading) {
  const LaneNetwork net(CrossRoads());
  EXPECT_EQ(RouteAlongSuccessors(net, 0, 0.0, 1000), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(RouteAlongSuccessors(net, 0, 0.5 * std::numbers::pi, 1000),
            (std::vector<int>{0, 6, 5}));
  EXPECT_EQ(RouteAlongSuccessors(net, 0, 0.0, 10), (std::vector<int>{0}));    // long enough
  EXPECT_EQ(RouteAlongSuccessors(net, 2, 0.0, 1000), (std::vector<int>{2}));  // no successor
}

}  // namespace
}  // namespace hindsight
