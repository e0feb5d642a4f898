// Small hand-built maps and the vehicle / gap helpers of the traffic tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "driving/map/road_map.h"
#include "driving/traffic/traffic.h"
#include "geometry/box.h"

namespace hindsight::traffic_test {

inline Lane MakeLane(std::string id, std::vector<Point2> points, std::vector<std::string> succ = {},
                     double limit = 13.9) {
  Lane l;
  l.id = std::move(id);
  l.centerline = std::move(points);
  l.width_m = 3.6;
  l.successors = std::move(succ);
  l.speed_limit_mps = limit;
  return l;
}

/// `lanes` parallel lanes "l0" (rightmost, y = 0), "l1" (y = 3.6), ... along
/// +x from x = 0 to `length_m`.
inline RoadMap StraightRoad(int lanes, double length_m = 1000.0) {
  RoadMap m;
  for (int i = 0; i < lanes; ++i) {
    Lane l = MakeLane("l" + std::to_string(i), {{0.0, 3.6 * i}, {length_m, 3.6 * i}});
    if (i + 1 < lanes) l.left = "l" + std::to_string(i + 1);
    if (i > 0) l.right = "l" + std::to_string(i - 1);
    m.lanes.push_back(l);
  }
  return m;
}

/// Two one-lane roads crossing at the origin: west→east "w_in" (x -100..-5,
/// y = 0), connector "we" (-5..5), "e_out" (5..100); south→north "s_in"
/// (y -100..-5, x = 0), "sn", "n_out"; and a left turn "wn" from the end of
/// w_in to the start of n_out (a quarter circle of radius 5 about (-5, 5)).
/// Lane indices: w_in 0, we 1, e_out 2, s_in 3, sn 4, n_out 5, wn 6.
inline RoadMap CrossRoads() {
  RoadMap m;
  m.lanes.push_back(MakeLane("w_in", {{-100, 0}, {-5, 0}}, {"we", "wn"}));
  m.lanes.push_back(MakeLane("we", {{-5, 0}, {5, 0}}, {"e_out"}));
  m.lanes.push_back(MakeLane("e_out", {{5, 0}, {100, 0}}));
  m.lanes.push_back(MakeLane("s_in", {{0, -100}, {0, -5}}, {"sn"}));
  m.lanes.push_back(MakeLane("sn", {{0, -5}, {0, 5}}, {"n_out"}));
  m.lanes.push_back(MakeLane("n_out", {{0, 5}, {0, 100}}));
  std::vector<Point2> arc;
  for (int k = 0; k <= 16; ++k) {
    const double t = 0.5 * std::numbers::pi * k / 16;
    arc.push_back({-5.0 + 5.0 * std::sin(t), 5.0 - 5.0 * std::cos(t)});
  }
  m.lanes.push_back(MakeLane("wn", arc, {"n_out"}));
  return m;
}

/// A main lane "m0" (y = 0, x 0..250) continuing into "m0b" (x 250..600),
/// and an acceleration lane "acc" (y = -3.6, x 100..200) on its right that
/// ends (no successor) fed by a ramp "ramp" (x 0..100, y = -3.6).
/// Indices: m0 0, m0b 1, ramp 2, acc 3.
inline RoadMap MergeRoad() {
  RoadMap m;
  Lane m0 = MakeLane("m0", {{0, 0}, {250, 0}}, {"m0b"}, 20.0);
  m0.right = "acc";
  m.lanes.push_back(m0);
  m.lanes.push_back(MakeLane("m0b", {{250, 0}, {600, 0}}, {}, 20.0));
  m.lanes.push_back(MakeLane("ramp", {{0, -3.6}, {100, -3.6}}, {"acc"}, 20.0));
  Lane acc = MakeLane("acc", {{100, -3.6}, {200, -3.6}}, {}, 20.0);
  acc.left = "m0";
  m.lanes.push_back(acc);
  return m;
}

/// A vehicle `id` on lane route[0] of `route` at arc length `s` (m) with
/// speed `speed` (m/s) and driver parameters `params`; every other field
/// default.
inline Vehicle Car(const std::string& id, std::vector<int> route, double s, double speed,
                   const DriverParams& params = {}) {
  Vehicle v;
  v.id = id;
  v.route = std::move(route);
  v.s_m = s;
  v.speed_mps = speed;
  v.params = params;
  return v;
}

/// A step without the robot.
inline EgoView NoEgo() {
  EgoView e;
  e.present = false;
  return e;
}

/// The smallest separating-axis gap (m) between any two vehicles of the
/// world now, and between each vehicle and the ego when `ego.present`;
/// +inf when there is no pair.
inline double MinGap(const TrafficWorld& w, const EgoView& ego) {
  double best = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(w.vehicles().size());
  for (int i = 0; i < n; ++i) {
    const OrientedBox a = OrientedBox::FromState(w.Pose(i), w.vehicles()[i].size);
    for (int j = i + 1; j < n; ++j)
      best = std::min(
          best, SeparatingAxisGap(a, OrientedBox::FromState(w.Pose(j), w.vehicles()[j].size)));
    if (ego.present)
      best = std::min(best, SeparatingAxisGap(a, OrientedBox::FromState(ego.state, ego.size)));
  }
  return best;
}

}  // namespace hindsight::traffic_test
