// MOBIL lane changes (docs/traffic.md): when a driver reconsiders its lane,
// the candidates left and right judged by MOBIL on its leaders and followers
// there, the change itself and its smooth lateral profile.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "driving/traffic/world_internal.h"

namespace hindsight {
namespace {

constexpr double kMinChangeGap_m = 1.0;         // bumper gap a lane change needs both sides
constexpr double kMaxLaneChangeYaw_rad = 0.35;  // the largest lane-change yaw (20°)
constexpr double kMobilPhase = 0.6180339887498949;
constexpr double kLaneChangeRouteExtra_m = 200.0;

// Quintic smoothstep q(u) = 10u³ − 15u⁴ + 6u⁵ and its derivative.
double Smoothstep5(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double Smoothstep5Rate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

}  // namespace

std::pair<double, double> TrafficStep::LaneChangeLateral(const Vehicle& v) {
  if (v.lane_change_elapsed_s < 0) return {v.lateral_m, 0.0};
  const double duration = v.params.lane_change_duration_s;
  const double u = std::min(1.0, v.lane_change_elapsed_s / duration);
  return {v.lane_change_from_m * (1.0 - Smoothstep5(u)),
          -v.lane_change_from_m * Smoothstep5Rate(u) / duration};
}

double TrafficStep::LaneChangeYaw(const Vehicle& v) {
  const double rate = LaneChangeLateral(v).second;
  if (rate == 0.0) return 0.0;
  return std::clamp(std::atan2(rate, std::max(v.speed_mps, 1.0)), -kMaxLaneChangeYaw_rad,
                    kMaxLaneChangeYaw_rad);
}

bool TrafficStep::MobilTicks(int i, double dt_s, double time_s) const {
  const double phase = std::fmod(kMobilPhase * i, 1.0);
  const double now = std::floor(time_s / opt_.mobil_period_s + phase);
  const double before = std::floor((time_s - dt_s) / opt_.mobil_period_s + phase);
  return now > before;
}

TrafficStep::Follower TrafficStep::NearestFollower(int i, int lane, double s_self) {
  const double half_w = 0.5 * net_.width_m(lane);
  Follower best;
  double best_s = -kInf;
  for (int j = 0; j <= n_; ++j) {
    if (!ConsidersNearby(i, j)) continue;
    const User& u = sc_.users[j];
    LaneCoords c;
    if (!CoordsOn(j, lane, false, &c)) continue;
    if (c.s > s_self || c.s < s_self - opt_.lookahead_m) continue;
    if (std::abs(c.rel) > kCrossingMin_rad) continue;  // only users driving along the lane
    const double across = Across(u, c.rel);
    if (c.lat + across <= -half_w || c.lat - across >= half_w) continue;
    if (c.s > best_s) best_s = c.s, best = {j, c.s, Along(u, c.rel)};
  }
  return best;
}

TrafficStep::Candidate TrafficStep::Evaluate(int i, int target, bool to_right) {
  Candidate out;
  const Vehicle& v = veh_[i];
  const User& me = sc_.users[i];
  const LaneCurve& tc = net_.curve(target);
  const LaneCurve::Frenet& f = Project(i, target);
  if (f.s_m < 0 || f.s_m > topo_.length_m[target]) return out;
  if (std::abs(f.lateral_m) > 1.5 * net_.width_m(target)) return out;
  if (std::abs(WrapAngle(tc.SegmentHeading(f.segment) - me.heading)) > kParallel_rad) return out;
  // The route from the target lane, heading where the old route went.
  double remaining = topo_.length_m[v.lane()] - v.s_m;
  for (std::size_t k = v.route_pos + 1; k < v.route.size(); ++k)
    remaining += topo_.length_m[v.route[k]];
  double hint = tc.HeadingAt(tc.length_m());
  if (v.route_pos + 1 < static_cast<int>(v.route.size())) {
    const LaneCurve& nc = net_.curve(v.route[v.route_pos + 1]);
    hint = nc.HeadingAt(nc.length_m());
  }
  out.route = RouteAlongSuccessors(net_, target, hint,
                                   std::max(remaining, opt_.lookahead_m + kLaneChangeRouteExtra_m));
  sc_.tmp_pieces.clear();
  AppendPath(out.route, 0, f.s_m, v.speed_mps, &sc_.tmp_pieces);
  const Piece* pieces = sc_.tmp_pieces.data();
  const int np = static_cast<int>(sc_.tmp_pieces.size());
  const double s_new = f.s_m;

  const Leader lead = NearestLeader(i, pieces, np, s_new, 0.0, nullptr);
  if (lead.gap < kMinChangeGap_m) return out;
  MobilInputs in;
  in.me_now = sc_.accel_mobil[i];
  in.me_after = std::min(Idm(v.params, v.speed_mps, lead.speed, lead.gap),
                         Idm(v.params, v.speed_mps, 0.0, LaneEndGap(i, pieces, np, s_new)));
  // The new follower.
  const Follower nf = NearestFollower(i, target, s_new);
  if (nf.user >= 0) {
    const User& u = sc_.users[nf.user];
    const double gap_back = s_new - nf.s - me.hl - nf.along;
    if (gap_back < kMinChangeGap_m) return out;
    if (!u.stopped) {
      const DriverParams& q = FollowerParams(i, nf.user);
      const double gap_to_lead = lead.user >= 0 ? lead.sigma - nf.s - nf.along - lead.along : kInf;
      in.new_follower_now = Idm(q, u.speed, lead.speed, gap_to_lead);
      in.new_follower_after = Idm(q, u.speed, v.speed_mps, gap_back);
    }
  }
  // The old follower.
  const Follower of = NearestFollower(i, v.lane(), v.s_m);
  if (of.user >= 0 && !sc_.users[of.user].stopped) {
    const User& u = sc_.users[of.user];
    const DriverParams& q = FollowerParams(i, of.user);
    const Leader& ml = sc_.leaders[i];
    in.old_follower_now = Idm(q, u.speed, v.speed_mps, v.s_m - of.s - me.hl - of.along);
    const double gap_to_my_leader = ml.user >= 0 ? ml.sigma - of.s - of.along - ml.along : kInf;
    in.old_follower_after = Idm(q, u.speed, ml.speed, gap_to_my_leader);
  }
  in.bias_mps2 = to_right ? v.params.mobil.right_bias_mps2 : -v.params.mobil.right_bias_mps2;
  const MobilDecision d = EvaluateMobil(v.params.mobil, in);
  out.change = d.change;
  out.incentive = d.incentive_mps2;
  out.lane = target;
  out.s = f.s_m;
  out.lat = f.lateral_m;
  return out;
}

void TrafficStep::ConsiderLaneChange(int i) {
  Vehicle& v = veh_[i];
  const int lane = v.lane();
  if (v.params.stopped || v.lane_change_elapsed_s >= 0 || v.committed_lane >= 0 ||
      status_[i].yielding || !topo_.conflicts[lane].empty())
    return;
  if (!v.params.may_change_lanes && !topo_.ends[lane]) return;
  Candidate best;
  for (const bool to_right : {true, false}) {
    const int target = to_right ? net_.right(lane) : net_.left(lane);
    if (target < 0 || topo_.ends[target]) continue;
    Candidate c = Evaluate(i, target, to_right);
    if (c.change && c.incentive > best.incentive) best = std::move(c);
  }
  if (!best.change) return;
  v.route = std::move(best.route);
  v.route_pos = 0;
  v.s_m = best.s;
  v.lateral_m = best.lat;
  v.lane_change_from_m = best.lat;
  v.lane_change_elapsed_s = 0.0;
  v.committed_lane = -1;
  User& u = sc_.users[i];  // later deciders see it in its new lane
  u.lane = best.lane, u.s = best.s, u.lat = best.lat, u.changing = true;
  status_[i].changed_lane = true;
}

}  // namespace hindsight
