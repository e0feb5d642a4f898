// Gap acceptance (docs/traffic.md): at a give-way line a driver checks every
// priority user heading for a conflict point of its lane, enters when each
// leaves an acceptable gap (after any hesitation), commits, or holds at the
// line.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "driving/traffic/world_internal.h"

namespace hindsight {
namespace {

constexpr double kMinPostEncroachment_s = 1.0;  // gap acceptance margin after clearing
constexpr double kClearMargin_m = 1.0;          // beyond half the other lane's width
constexpr double kEgoAccel_mps2 = 2.0;          // the ego's assumed start inside a conflict lane
constexpr double kEgoMaxSpeed_mps = 10.0;
constexpr double kStopBeforeLine_m = 1.0;  // where a yielding driver's front stops
constexpr double kCommitMargin_m = 2.0;    // commit zone beyond the stopping distance

}  // namespace

double TrafficStep::EarliestArrival(double d_m, double v_mps, double a_mps2, double vmax_mps) {
  if (d_m <= 0) return 0.0;
  const double v = std::max(0.0, v_mps);
  if (a_mps2 <= 0 || v >= vmax_mps) return v > 1e-9 ? d_m / v : kInf;
  const double t_acc = (vmax_mps - v) / a_mps2;
  const double d_acc = v * t_acc + 0.5 * a_mps2 * t_acc * t_acc;
  if (d_m <= d_acc) return (std::sqrt(v * v + 2.0 * a_mps2 * d_m) - v) / a_mps2;
  return t_acc + (d_m - d_acc) / vmax_mps;
}

void TrafficStep::BuildEgoTree() {
  sc_.ego_tree.clear();
  const User& e = sc_.users[ego_];
  if (!topo_.any_conflicts || !e.active) return;
  const int lane = net_.LaneOf(State{e.x, e.y, e.heading, e.speed});
  if (lane < 0) return;
  sc_.ego_s = Project(ego_, lane).s_m;
  const double horizon = sc_.ego_s + Reach(e.speed);
  sc_.ego_tree.push_back({lane, 0.0, -kInf, kInf});
  for (std::size_t k = 0; k < sc_.ego_tree.size(); ++k) {
    const Piece p = sc_.ego_tree[k];
    const double next0 = p.sigma0 + topo_.length_m[p.lane];
    if (next0 >= horizon) continue;
    for (int s : net_.successors(p.lane)) {
      bool seen = false;
      for (const Piece& q : sc_.ego_tree) seen = seen || q.lane == s;
      if (!seen) sc_.ego_tree.push_back({s, next0, 0.0, kInf});
    }
  }
}

double TrafficStep::WindowSigma0(int j, int lane) const {
  if (sc_.prev_piece[j].lane == lane) return sc_.prev_piece[j].sigma0;
  for (int k = sc_.piece_begin[j]; k < sc_.piece_begin[j + 1]; ++k)
    if (sc_.pieces[k].lane == lane) return sc_.pieces[k].sigma0;
  return std::numeric_limits<double>::quiet_NaN();
}

double TrafficStep::EgoSigma0(int lane) const {
  for (const Piece& p : sc_.ego_tree)
    if (p.lane == lane) return p.sigma0;
  return std::numeric_limits<double>::quiet_NaN();
}

void TrafficStep::GapAcceptance(int i, double dt_s) {
  Vehicle& v = veh_[i];
  const int gw = sc_.give_way_piece[i];
  if (v.params.stopped || gw < 0) return;
  const Piece& p = sc_.pieces[sc_.piece_begin[i] + gw];
  const int c = p.lane;
  if (v.committed_lane == c) return;
  const User& me = sc_.users[i];
  const double front = v.s_m + me.hl;
  const double line = p.sigma0 + topo_.give_way_s_m[c];
  const double d_line = line - front;
  const IdmParams& idm = v.params.idm;
  const double vmax = idm.desired_speed_mps, a = idm.max_accel_mps2;
  // Past the point of no return: go.
  if (v.speed_mps * v.speed_mps / (2.0 * opt_.max_brake_mps2) > d_line) {
    v.committed_lane = c;
    return;
  }
  const double t_line = EarliestArrival(d_line, v.speed_mps, a, vmax);
  bool accept = true;
  for (const ConflictPoint& cp : topo_.conflicts[c]) {
    const double d_point = p.sigma0 + cp.s_m - front;
    const double t_arrive = EarliestArrival(d_point, v.speed_mps, a, vmax);
    const double clear_extra = 0.5 * net_.width_m(cp.other_lane) + kClearMargin_m;
    const double t_clear =
        EarliestArrival(d_point + 2.0 * me.hl + clear_extra, v.speed_mps, a, vmax);
    const double need =
        std::max(t_line + v.params.critical_gap_s, t_clear + kMinPostEncroachment_s);
    const double their_clear_extra = 0.5 * net_.width_m(c) + kClearMargin_m;
    // Whether user j (path coordinate `s_j` of its centre on a window where
    // the other lane starts at sigma0) leaves an acceptable gap.
    auto acceptable = [&](int j, double sigma0, double s_j, bool ego) {
      const User& u = sc_.users[j];
      const double d_j = sigma0 + cp.other_s_m - (s_j + u.hl);
      const double to_clear = d_j + 2.0 * u.hl + their_clear_extra;
      if (to_clear < 0) return true;  // already cleared
      double t_j;
      if (d_j <= 0) {
        t_j = 0.0;
      } else if (u.stopped) {
        t_j = kInf;
      } else if (ego) {
        if (u.speed >= kStoppedSpeed_mps)
          t_j = d_j / u.speed;
        else
          t_j = sc_.ego_tree.front().lane == cp.other_lane
                    ? EarliestArrival(d_j, u.speed, kEgoAccel_mps2, kEgoMaxSpeed_mps)
                    : kInf;
      } else {
        const IdmParams& q = veh_[j].params.idm;
        t_j = EarliestArrival(d_j, u.speed, q.max_accel_mps2, q.desired_speed_mps);
      }
      if (t_j >= need) return true;
      const double t_j_clear = u.speed >= kStoppedSpeed_mps ? to_clear / u.speed : kInf;
      return t_j_clear + kMinPostEncroachment_s <= t_arrive;
    };
    for (int j = 0; j < n_ && accept; ++j) {
      if (j == i || !(sc_.keys[j] < sc_.keys[i])) continue;
      const double sigma0 = WindowSigma0(j, cp.other_lane);
      if (std::isnan(sigma0)) continue;
      if (!acceptable(j, sigma0, veh_[j].s_m, false)) accept = false;
    }
    if (accept && Considers(i, ego_) && !sc_.ego_tree.empty()) {
      const double sigma0 = EgoSigma0(cp.other_lane);
      if (!std::isnan(sigma0) && !acceptable(ego_, sigma0, sc_.ego_s, true)) accept = false;
    }
    if (!accept) break;
  }
  // A driver held at the line waits reaction_gap_s more once its gap opens.
  if (!accept) {
    v.hesitation_left_s = v.params.reaction_gap_s;
  } else if (v.hesitation_left_s > 0) {
    v.hesitation_left_s = std::max(0.0, v.hesitation_left_s - dt_s);
    if (v.hesitation_left_s > 0) accept = false;
  }
  if (accept) {
    const double stopping = v.speed_mps * v.speed_mps / (2.0 * idm.comfort_decel_mps2);
    if (d_line <= stopping + kCommitMargin_m) {
      v.committed_lane = c;
      v.hesitation_left_s = 0.0;
    }
    return;
  }
  // Hold at the line: a stopped obstacle s0 - 1 m beyond it.
  const double gap = d_line + idm.min_gap_m - kStopBeforeLine_m;
  const double hold = Idm(v.params, v.speed_mps, 0.0, gap);
  DriverStatus& st = status_[i];
  st.yielding = true;
  if (hold < sc_.accel[i]) {
    sc_.accel[i] = hold;
    st.accel_mps2 = hold, st.leader = DriverStatus::kVirtual, st.gap_m = gap;
  }
}

}  // namespace hindsight
