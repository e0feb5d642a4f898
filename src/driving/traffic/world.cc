// TrafficWorld: construction, the step (the rules in order: docs/traffic.md)
// and the motion that ends it. The rules themselves are in path_occupancy.cc,
// priority.cc, gap_acceptance.cc and lane_change.cc.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "core/error.h"
#include "driving/traffic/traffic.h"
#include "driving/traffic/world_internal.h"

namespace hindsight {

TrafficWorld::ScratchHolder::ScratchHolder() : p(std::make_unique<Scratch>()) {}
TrafficWorld::ScratchHolder::ScratchHolder(const ScratchHolder&) : p(std::make_unique<Scratch>()) {}
TrafficWorld::ScratchHolder& TrafficWorld::ScratchHolder::operator=(const ScratchHolder&) {
  return *this;  // scratch content is never copied
}
TrafficWorld::ScratchHolder::ScratchHolder(ScratchHolder&&) noexcept = default;
TrafficWorld::ScratchHolder& TrafficWorld::ScratchHolder::operator=(ScratchHolder&&) noexcept =
    default;
TrafficWorld::ScratchHolder::~ScratchHolder() = default;

// ---------------------------------------------------------------------------
// Construction.

TrafficWorld::TrafficWorld(const LaneNetwork* network, std::vector<Vehicle> vehicles,
                           const TrafficOptions& options)
    : network_(network), vehicles_(std::move(vehicles)), options_(options) {
  if (network_ == nullptr) ThrowInvalid("traffic world: network is null");
  if (std::string e = options_.Validate(); !e.empty()) ThrowInvalid("traffic options: {}", e);
  const int lanes = network_->num_lanes();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    const std::string who = fmt::format("traffic vehicle {} (\"{}\")", i, v.id);
    if (v.route.empty()) ThrowInvalid("{}: route is empty", who);
    for (std::size_t k = 0; k < v.route.size(); ++k) {
      if (v.route[k] < 0 || v.route[k] >= lanes)
        ThrowInvalid("{}: route[{}] = {}: not a lane index (the map has {} lanes)", who, k,
                     v.route[k], lanes);
      if (k > 0) {
        const auto& succ = network_->successors(v.route[k - 1]);
        if (std::find(succ.begin(), succ.end(), v.route[k]) == succ.end())
          ThrowInvalid("{}: route[{}] = \"{}\" is not a successor of route[{}] = \"{}\"", who, k,
                       network_->id(v.route[k]), k - 1, network_->id(v.route[k - 1]));
      }
    }
    if (v.route_pos < 0 || v.route_pos >= static_cast<int>(v.route.size()))
      ThrowInvalid("{}: route_pos = {}: must be in [0, {})", who, v.route_pos, v.route.size());
    if (!std::isfinite(v.s_m)) ThrowInvalid("{}: s_m = {}: must be finite", who, v.s_m);
    if (!std::isfinite(v.lateral_m))
      ThrowInvalid("{}: lateral_m = {}: must be finite", who, v.lateral_m);
    if (!(std::isfinite(v.speed_mps) && v.speed_mps >= 0))
      ThrowInvalid("{}: speed_mps = {}: must be finite and >= 0", who, v.speed_mps);
    if (!(std::isfinite(v.size.length_m) && v.size.length_m > 0 && std::isfinite(v.size.width_m) &&
          v.size.width_m > 0))
      ThrowInvalid("{}: size = {} x {} m: both must be finite and > 0", who, v.size.length_m,
                   v.size.width_m);
    if (std::string e = v.params.Validate(); !e.empty()) ThrowInvalid("{}: params.{}", who, e);
    if (!std::isfinite(v.lane_change_elapsed_s) || !std::isfinite(v.lane_change_from_m) ||
        !std::isfinite(v.hesitation_left_s))
      ThrowInvalid("{}: lane change / hesitation state must be finite", who);
    if (v.committed_lane < -1 || v.committed_lane >= lanes)
      ThrowInvalid("{}: committed_lane = {}: must be -1 or a lane index", who, v.committed_lane);
    if (v.params.stopped) v.speed_mps = 0.0;
    // s past the end of a lane that the route continues from: onto the next.
    while (v.route_pos + 1 < static_cast<int>(v.route.size()) &&
           v.s_m > network_->curve(v.lane()).length_m()) {
      v.s_m -= network_->curve(v.lane()).length_m();
      ++v.route_pos;
    }
    while (v.route_pos > 0 && v.s_m < 0) {
      --v.route_pos;
      v.s_m += network_->curve(v.lane()).length_m();
    }
  }
  topology_ = std::make_shared<const Topology>(*network_);
}

const std::vector<ConflictPoint>& TrafficWorld::conflicts(int lane) const {
  HINDSIGHT_CHECK(lane >= 0 && lane < network_->num_lanes());
  return topology_->conflicts[lane];
}

bool TrafficWorld::LaneEnds(int lane) const {
  HINDSIGHT_CHECK(lane >= 0 && lane < network_->num_lanes());
  return topology_->ends[lane] != 0;
}

State TrafficWorld::Pose(int i) const {
  HINDSIGHT_CHECK(i >= 0 && i < static_cast<int>(vehicles_.size()));
  const Vehicle& v = vehicles_[i];
  const LaneCurve& c = network_->curve(v.lane());
  const Point2 p = c.PointAt(v.s_m, v.lateral_m);
  return {p.x_m, p.y_m, WrapAngle(c.HeadingAt(v.s_m) + TrafficStep::LaneChangeYaw(v)), v.speed_mps};
}

// ---------------------------------------------------------------------------
// The step.

void TrafficWorld::Step(const EgoView& ego, double dt_s, double time_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0))
    ThrowInvalid("traffic step: dt_s = {}: must be finite and > 0", dt_s);
  if (!std::isfinite(time_s)) ThrowInvalid("traffic step: time_s = {}: must be finite", time_s);
  if (ego.present) {
    const State& e = ego.state;
    if (!(std::isfinite(e.x_m) && std::isfinite(e.y_m) && std::isfinite(e.heading_rad) &&
          std::isfinite(e.speed_mps)))
      ThrowInvalid("traffic step: ego state ({}, {}, {}, {}): must be finite", e.x_m, e.y_m,
                   e.heading_rad, e.speed_mps);
    if (!(ego.size.length_m > 0 && ego.size.width_m > 0 && std::isfinite(ego.size.length_m) &&
          std::isfinite(ego.size.width_m)))
      ThrowInvalid("traffic step: ego size = {} x {} m: both must be finite and > 0",
                   ego.size.length_m, ego.size.width_m);
  }
  TrafficStep(*network_, *topology_, options_, vehicles_, status_, *scratch_.p)
      .Run(ego, dt_s, time_s);
}

void TrafficStep::Run(const EgoView& ego, double dt_s, double time_s) {
  Prepare(ego);
  for (int i = 0; i < n_; ++i) BuildPath(i);
  BuildEgoTree();
  for (int i = 0; i < n_; ++i) FindGiveWay(i);
  for (int i = 0; i < n_; ++i) FindLeaders(i);
  InheritQueueKeys();
  ResolveCrossings();
  for (int i = 0; i < n_; ++i) GapAcceptance(i, dt_s);
  for (int i = 0; i < n_; ++i)
    if (MobilTicks(i, dt_s, time_s)) ConsiderLaneChange(i);
  for (int i = 0; i < n_; ++i) Move(i, dt_s);
}

void TrafficStep::Prepare(const EgoView& ego) {
  sc_.users.assign(n_ + 1, User{});
  for (int i = 0; i < n_; ++i) {
    const Vehicle& v = veh_[i];
    const LaneCurve& c = net_.curve(v.lane());
    const Point2 p = c.PointAt(v.s_m, v.lateral_m);
    User& u = sc_.users[i];
    u.x = p.x_m, u.y = p.y_m;
    u.yaw = LaneChangeYaw(v);
    u.heading = c.HeadingAt(v.s_m) + u.yaw;
    u.speed = v.speed_mps;
    u.hl = 0.5 * v.size.length_m, u.hw = 0.5 * v.size.width_m;
    u.lane = v.lane(), u.s = v.s_m, u.lat = v.lateral_m;
    u.changing = v.lane_change_elapsed_s >= 0;
    u.stopped = v.params.stopped;
    u.active = true;
  }
  User& e = sc_.users[ego_];
  e.active = ego.present;
  e.x = ego.state.x_m, e.y = ego.state.y_m, e.heading = ego.state.heading_rad;
  e.speed = std::max(0.0, ego.state.speed_mps);
  e.hl = 0.5 * ego.size.length_m, e.hw = 0.5 * ego.size.width_m;

  const std::size_t cache = static_cast<std::size_t>(n_ + 1) * net_.num_lanes();
  if (sc_.proj.size() != cache) {
    sc_.proj.assign(cache, {});
    sc_.proj_stamp.assign(cache, 0);
    sc_.stamp = 0;
  }
  if (++sc_.stamp == 0) {  // wrapped: invalidate everything
    std::fill(sc_.proj_stamp.begin(), sc_.proj_stamp.end(), 0);
    sc_.stamp = 1;
  }
  sc_.pieces.clear();
  sc_.piece_begin.assign(n_ + 1, 0);
  sc_.prev_piece.assign(n_, Piece{});
  sc_.keys.assign(n_, {});
  sc_.leaders.assign(n_, Leader{});
  sc_.crossings.clear();
  sc_.end_gap.assign(n_, kInf);
  sc_.accel_mobil.assign(n_, 0.0);
  sc_.accel.assign(n_, 0.0);
  sc_.give_way_piece.assign(n_, -1);
  sc_.inside.assign(n_, 0);
  status_.assign(n_, DriverStatus{});
}

void TrafficStep::Move(int i, double dt_s) {
  Vehicle& v = veh_[i];
  if (v.params.stopped) {
    v.speed_mps = 0.0;
    return;
  }
  const double a = sc_.accel[i];
  const double v0 = v.speed_mps;
  double v1 = v0 + a * dt_s;
  double dist;
  if (v1 < 0) {
    dist = a < 0 ? v0 * v0 / (-2.0 * a) : 0.0;
    v1 = 0.0;
  } else {
    dist = 0.5 * (v0 + v1) * dt_s;
  }
  v.speed_mps = v1;
  v.s_m += dist;
  while (v.route_pos + 1 < static_cast<int>(v.route.size()) && v.s_m > topo_.length_m[v.lane()]) {
    v.s_m -= topo_.length_m[v.lane()];
    ++v.route_pos;
  }
  if (v.lane_change_elapsed_s >= 0) {
    v.lane_change_elapsed_s += dt_s;
    if (v.lane_change_elapsed_s >= v.params.lane_change_duration_s) {
      v.lateral_m = 0.0;
      v.lane_change_elapsed_s = -1.0;
      v.lane_change_from_m = 0.0;
    } else {
      v.lateral_m = LaneChangeLateral(v).first;
    }
  }
  status_[i].accel_mps2 = a;
}

}  // namespace hindsight
