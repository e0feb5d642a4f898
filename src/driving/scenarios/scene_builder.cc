// The SceneBuilder and the draws every scene template shares.
#include "driving/scenarios/scene_builder.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "driving/map/road_generators.h"

namespace hindsight::scenario_templates {

int DrawInt(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.Below(static_cast<std::uint64_t>(hi - lo + 1)));
}

BoxSize DrawCar(Rng& rng) {
  // One in ten is a van.
  if (rng.Bernoulli(0.1)) return {rng.Uniform(5.2, 5.9), rng.Uniform(2.0, 2.1)};
  return {rng.Uniform(4.1, 4.9), rng.Uniform(1.75, 1.95)};
}

BoxSize DrawTruck(Rng& rng, double min_length_m, double max_length_m) {
  return {rng.Uniform(min_length_m, max_length_m), 2.5};
}

std::vector<int> SceneBuilder::RouteFrom(int lane, const std::vector<int>& forced) {
  std::vector<int> route{lane};
  for (std::size_t i = 0; route.size() < 8; ++i) {
    const std::vector<int>& next = net_.successors(route.back());
    if (next.empty()) break;
    if (i < forced.size()) {
      route.push_back(forced[i]);
    } else {
      route.push_back(next[rng_.Below(next.size())]);
    }
  }
  return route;
}

State SceneBuilder::PoseAt(int lane, double s_m, double lateral_m, double speed_mps) const {
  const LaneCurve& c = net_.curve(lane);
  const Point2 p = c.PointAt(s_m, lateral_m);
  return State{p.x_m, p.y_m, c.HeadingAt(s_m), speed_mps};
}

void SceneBuilder::PlaceEgo(std::vector<int> route, double s_m, double speed_mps) {
  HINDSIGHT_CHECK(!route.empty() && s_m >= 0 && s_m <= Length(route.front()));
  ego_route_ = std::move(route);
  ego_s_ = s_m;
  ego_ = PoseAt(ego_route_.front(), s_m, 0.0, speed_mps);
  boxes_.push_back(OrientedBox::FromState(ego_, ego_size_));
}

bool SceneBuilder::AddHuman(std::vector<int> route, int route_pos, double s_m, double lateral_m,
                            double speed_mps, BoxSize size, const std::string& type,
                            const Role& role, bool changing_lane) {
  if (full()) return false;
  const int lane = route[route_pos];
  if (!(s_m >= 0.5 * size.length_m && s_m <= Length(lane) - 0.5 * size.length_m)) return false;
  const State pose = PoseAt(lane, s_m, lateral_m, speed_mps);
  const OrientedBox box = OrientedBox::FromState(pose, size);
  for (const OrientedBox& other : boxes_) {
    if (SeparatingAxisGap(box, other) < kSpawnClearanceM) return false;
  }
  Vehicle v;
  v.id = fmt::format("h{:02d}", num_humans());
  v.type = type;
  v.size = size;
  v.route = std::move(route);
  v.route_pos = route_pos;
  v.s_m = s_m;
  v.lateral_m = lateral_m;
  v.speed_mps = std::max(0.0, speed_mps);
  if (changing_lane) {
    v.lane_change_elapsed_s = 0.0;
    v.lane_change_from_m = lateral_m;
  }
  humans_.push_back(std::move(v));
  roles_.push_back(role);
  boxes_.push_back(box);
  return true;
}

std::vector<int> SceneBuilder::AddStream(const std::vector<int>& route, double s_from_m,
                                         double s_to_m, int count, Range gap_m, Range speed_mps) {
  std::vector<int> added;
  double rear_m = s_from_m;  // front bumper of the previous vehicle
  for (int i = 0; i < count && !full(); ++i) {
    const BoxSize size = DrawCar(rng_);
    const double s = rear_m + gap_m.Draw(rng_) + 0.5 * size.length_m;
    if (s > s_to_m) break;
    const double speed = speed_mps.Draw(rng_);
    if (AddHuman(route, 0, s, 0.0, speed, size, "vehicle", Role{})) {
      added.push_back(num_humans() - 1);
    }
    rear_m = s + 0.5 * size.length_m;
  }
  return added;
}

void SceneBuilder::TopUpWith(const std::function<void()>& try_add) {
  for (int tries = 0; tries < 200 && num_humans() < kMinHumans; ++tries) try_add();
}

void SceneBuilder::TopUp(const std::vector<std::vector<int>>& routes, Range s_m, Range speed_mps) {
  TopUpWith([&] {
    const std::vector<int>& route = routes[rng_.Below(routes.size())];
    const double s = s_m.Draw(rng_);
    const double speed = speed_mps.Draw(rng_);
    AddCar(route, s, speed);
  });
}

Scenario SceneBuilder::Finish(std::uint64_t params_seed, const std::string& behavior) {
  HINDSIGHT_CHECK(num_humans() >= kMinHumans && num_humans() <= kMaxHumans);
  const BehaviorDistribution distribution = BehaviorDistribution::Named(behavior);
  for (int i = 0; i < num_humans(); ++i) {
    Vehicle& v = humans_[i];
    Rng rng(DeriveSeed(params_seed, static_cast<std::uint64_t>(i)));
    v.params = distribution.Sample(rng, Limit(v.lane()));
    const Role& role = roles_[i];
    if (role.stopped) {
      v.params.stopped = true;
      v.params.may_change_lanes = false;
    }
    if (role.desired_speed_mps >= 0) v.params.idm.desired_speed_mps = role.desired_speed_mps;
    if (!role.may_change_lanes) v.params.may_change_lanes = false;
  }
  Scenario s;
  s.map = std::move(map_);
  s.ego_start = ego_;
  s.ego_size = ego_size_;
  s.ego_route = std::move(ego_route_);
  s.ego_speed_limit_mps = net_.speed_limit_mps(s.ego_route.front(), 13.9);
  s.humans = std::move(humans_);
  s.behavior = behavior;
  return s;
}

RoadMap DrawCarriageway(Rng& rng, int lanes, double speed_limit_mps, double length_m) {
  if (rng.Bernoulli(0.3)) {
    CurvedRoadOptions o;
    o.lanes = lanes;
    o.lead_in_m = rng.Uniform(80.0, 200.0);
    o.radius_m = rng.Uniform(150.0, 350.0);
    const double sign = rng.Bernoulli(0.5) ? 1.0 : -1.0;
    o.arc_rad = sign * rng.Uniform(0.4, 1.0);
    o.lead_out_m = std::max(60.0, length_m - o.lead_in_m - o.radius_m * std::abs(o.arc_rad));
    o.speed_limit_mps = speed_limit_mps;
    o.prefix = "l";
    return MakeCurvedRoad(o);
  }
  StraightRoadOptions o;
  o.lanes = lanes;
  o.length_m = length_m;
  o.speed_limit_mps = speed_limit_mps;
  o.prefix = "l";
  return MakeStraightRoad(o);
}

double RoadLength(double start_m, double speed_limit_mps, double duration_s) {
  return start_m + 1.1 * speed_limit_mps * duration_s + 250.0;
}

std::vector<std::vector<int>> SingleLaneRoutes(const SceneBuilder& b, int lanes) {
  std::vector<std::vector<int>> routes;
  for (int i = 0; i < lanes; ++i) routes.push_back({b.Lane(fmt::format("l{}", i))});
  return routes;
}

}  // namespace hindsight::scenario_templates
