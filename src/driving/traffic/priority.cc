// Priority (docs/traffic.md): the give-way line ahead of each vehicle, the
// key (group, t, index) that orders vehicles at conflicts, queues that
// inherit their head's key, and which of two mutually crossing vehicles
// brakes; then the car-following acceleration of every vehicle.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "driving/traffic/world_internal.h"

namespace hindsight {

void TrafficStep::FindGiveWay(int i) {
  const Vehicle& v = veh_[i];
  const User& me = sc_.users[i];
  const double front = v.s_m + me.hl;
  const int b = sc_.piece_begin[i], e = sc_.piece_begin[i + 1];
  double past_line = -kInf;  // how far the front is past the current lane's line
  for (int k = b; k < e; ++k) {
    const Piece& p = sc_.pieces[k];
    if (topo_.conflicts[p.lane].empty()) continue;
    const double line = p.sigma0 + topo_.give_way_s_m[p.lane];
    if (front >= line) {
      if (k == b) past_line = front - line, sc_.inside[i] = 1;
      continue;
    }
    sc_.give_way_piece[i] = k - b;
    break;
  }
  if (v.committed_lane >= 0 && v.committed_lane != v.lane()) {
    bool ahead = false;
    for (int k = b; k < e; ++k) ahead = ahead || sc_.pieces[k].lane == v.committed_lane;
    if (!ahead) veh_[i].committed_lane = -1;  // left it behind (or a lane change)
  }
  TrafficWorld::Scratch::Key& key = sc_.keys[i];
  key.index = i;
  const double vmax = v.params.idm.desired_speed_mps, a = v.params.idm.max_accel_mps2;
  const int gw = sc_.give_way_piece[i];
  if (gw < 0) {
    key.group = 0;
    key.t = sc_.inside[i] ? -past_line / std::max(v.speed_mps, 1.0) : 0.0;
    return;
  }
  const Piece& p = sc_.pieces[b + gw];
  const double d_line = p.sigma0 + topo_.give_way_s_m[p.lane] - front;
  key.t = EarliestArrival(d_line, v.speed_mps, a, vmax);
  if (v.params.stopped || sc_.inside[i] || veh_[i].committed_lane == p.lane) {
    key.group = 0;
  } else {
    const LaneCurve& c = net_.curve(p.lane);
    const double axis = opt_.priority_axis_rad;
    bool minor = false;
    if (!std::isnan(axis)) {  // off the priority road's axis (either direction)
      const double off = std::abs(WrapAngle(c.HeadingAt(topo_.give_way_s_m[p.lane]) - axis));
      minor = std::min(off, kPi - off) > kParallel_rad;
    }
    key.group = 1 + (minor ? 2 : 0) + topo_.turn_rank[p.lane];
  }
}

void TrafficStep::InheritQueueKeys() {
  for (int pass = 0; pass < n_; ++pass) {
    bool changed = false;
    for (int j = 0; j < n_; ++j) {
      const int l = sc_.leaders[j].user;
      if (l < 0 || l == ego_ || sc_.give_way_piece[l] < 0) continue;
      const auto& lp = sc_.pieces[sc_.piece_begin[l] + sc_.give_way_piece[l]];
      if (veh_[l].committed_lane == lp.lane || veh_[l].params.stopped) continue;
      if (sc_.keys[j] < sc_.keys[l]) sc_.keys[j] = sc_.keys[l], changed = true;
    }
    if (!changed) break;
  }
}

void TrafficStep::ResolveCrossings() {
  for (const TrafficWorld::Scratch::Crossing& c : sc_.crossings) {
    const int i = c.vehicle, j = c.user;
    if (j != ego_) {
      bool mutual = false;
      for (const TrafficWorld::Scratch::Crossing& d : sc_.crossings)
        mutual = mutual || (d.vehicle == j && d.user == i);
      if (mutual && sc_.keys[i] < sc_.keys[j]) continue;
    }
    Leader& best = sc_.leaders[i];
    if (c.gap < best.gap) best = {c.gap, 0.0, c.sigma, c.along, j};
  }
  for (int i = 0; i < n_; ++i) {
    const Vehicle& v = veh_[i];
    if (v.params.stopped) continue;
    const Leader& l = sc_.leaders[i];
    const double follow = Idm(v.params, v.speed_mps, l.speed, l.gap);
    const double end = Idm(v.params, v.speed_mps, 0.0, sc_.end_gap[i]);
    sc_.accel_mobil[i] = sc_.accel[i] = std::min(follow, end);
    DriverStatus& st = status_[i];
    st.accel_mps2 = sc_.accel[i];
    if (end < follow) {
      st.leader = DriverStatus::kVirtual, st.gap_m = sc_.end_gap[i];
    } else {
      st.leader = l.user < 0 ? DriverStatus::kNone : l.user == ego_ ? DriverStatus::kEgo : l.user;
      st.gap_m = l.gap;
    }
  }
}

}  // namespace hindsight
