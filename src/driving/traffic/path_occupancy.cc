// Path occupancy and lane ends (docs/traffic.md): every vehicle's path, who
// is in it ahead (car-following leaders, crossing users), the gap to a lane
// end on it, and the projection cache these searches share.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "driving/traffic/world_internal.h"

namespace hindsight {
namespace {

constexpr double kCrossingClearMargin_s = 0.5;  // a crossing user must be out this early

}  // namespace

bool TrafficStep::IsCrossing(double rel_heading_rad) {
  const double a = std::abs(rel_heading_rad);
  return a > kCrossingMin_rad && a < kCrossingMax_rad;
}

void TrafficStep::AppendPath(const std::vector<int>& route, int pos, double s, double speed,
                             std::vector<Piece>* out) const {
  const double horizon = s + Reach(speed);
  double sigma0 = 0.0;
  for (int k = pos; k < static_cast<int>(route.size()); ++k) {
    const int lane = route[k];
    const bool last = k + 1 == static_cast<int>(route.size());
    out->push_back({lane, sigma0, k == pos ? -kInf : 0.0, last ? kInf : topo_.length_m[lane]});
    sigma0 += topo_.length_m[lane];
    if (sigma0 >= horizon) break;
  }
}

void TrafficStep::BuildPath(int i) {
  const Vehicle& v = veh_[i];
  sc_.piece_begin[i] = static_cast<int>(sc_.pieces.size());
  AppendPath(v.route, v.route_pos, v.s_m, v.speed_mps, &sc_.pieces);
  sc_.piece_begin[i + 1] = static_cast<int>(sc_.pieces.size());
  if (v.route_pos > 0) {
    const int prev = v.route[v.route_pos - 1];
    sc_.prev_piece[i] = {prev, -topo_.length_m[prev], 0.0, topo_.length_m[prev]};
  }
}

const LaneCurve::Frenet& TrafficStep::Project(int user, int lane) {
  const std::size_t k = static_cast<std::size_t>(user) * net_.num_lanes() + lane;
  if (sc_.proj_stamp[k] != sc_.stamp) {
    const User& u = sc_.users[user];
    sc_.proj[k] = net_.curve(lane).Project({u.x, u.y});
    sc_.proj_stamp[k] = sc_.stamp;
  }
  return sc_.proj[k];
}

bool TrafficStep::CoordsOn(int user, int lane, bool within_ends, LaneCoords* out) {
  const User& u = sc_.users[user];
  if (u.lane == lane) {
    *out = {u.s, u.changing ? 0.0 : u.lat, u.changing ? 0.0 : u.yaw};
    return true;
  }
  const double margin = 0.5 * net_.width_m(lane) + u.hl + u.hw + 1.0;
  if (within_ends && !topo_.box[lane].Near({u.x, u.y}, margin)) return false;
  const LaneCurve::Frenet& f = Project(user, lane);
  *out = {f.s_m, f.lateral_m, WrapAngle(u.heading - net_.curve(lane).SegmentHeading(f.segment))};
  return true;
}

bool TrafficStep::LocateAhead(const Piece* pieces, int num_pieces, double s_self, double lat_self,
                              double horizon, int user, Hit* hit) {
  const User& u = sc_.users[user];
  for (int k = 0; k < num_pieces; ++k) {
    const Piece& p = pieces[k];
    LaneCoords c;
    const bool within_ends = std::isfinite(p.s_lo) && std::isfinite(p.s_hi);
    if (!CoordsOn(user, p.lane, within_ends, &c)) continue;
    if (c.s < p.s_lo || c.s > p.s_hi) continue;
    const double sigma = p.sigma0 + c.s;
    if (sigma <= s_self || sigma - s_self > horizon) continue;
    const double half_w = 0.5 * net_.width_m(p.lane);
    const double lo = std::min(lat_self, 0.0) - half_w, hi = std::max(lat_self, 0.0) + half_w;
    const double across = Across(u, c.rel);
    if (c.lat + across <= lo || c.lat - across >= hi) continue;
    *hit = {sigma, c.rel, c.lat, across, lo, hi};
    return true;
  }
  return false;
}

bool TrafficStep::ClearsBeforeArrival(int i, const Hit& hit, const User& u, double gap) const {
  const double v_lat = u.speed * std::sin(hit.rel);
  if (std::abs(v_lat) < kStoppedSpeed_mps) return false;
  const double exit = v_lat > 0 ? hit.hi - (hit.lat - hit.across) : (hit.lat + hit.across) - hit.lo;
  const IdmParams& p = veh_[i].params.idm;
  const double t_me =
      EarliestArrival(gap, veh_[i].speed_mps, p.max_accel_mps2, p.desired_speed_mps);
  return exit / std::abs(v_lat) + kCrossingClearMargin_s < t_me;
}

bool TrafficStep::ConsidersNearby(int i, int user) const {
  if (!Considers(i, user)) return false;
  const User& me = sc_.users[i];
  const User& u = sc_.users[user];
  const double reach = opt_.lookahead_m + me.hl + 20.0;
  const double dx = u.x - me.x, dy = u.y - me.y;
  return dx * dx + dy * dy <= reach * reach;
}

TrafficStep::Leader TrafficStep::NearestLeader(
    int i, const Piece* pieces, int num_pieces, double s_self, double lat_self,
    std::vector<TrafficWorld::Scratch::Crossing>* crossings) {
  const User& me = sc_.users[i];
  Leader best;
  for (int j = 0; j <= n_; ++j) {
    if (!ConsidersNearby(i, j)) continue;
    const User& u = sc_.users[j];
    Hit hit;
    if (!LocateAhead(pieces, num_pieces, s_self, lat_self, opt_.lookahead_m, j, &hit)) continue;
    const double along = Along(u, hit.rel);
    const double gap = hit.sigma - s_self - me.hl - along;
    if (IsCrossing(hit.rel)) {
      if (ClearsBeforeArrival(i, hit, u, gap)) continue;
      if (crossings != nullptr) {
        crossings->push_back({i, j, gap, hit.sigma, along});
        continue;
      }
      if (gap < best.gap) best = {gap, 0.0, hit.sigma, along, j};
      continue;
    }
    if (gap < best.gap)
      best = {gap, std::max(0.0, u.speed * std::cos(hit.rel)), hit.sigma, along, j};
  }
  return best;
}

double TrafficStep::LaneEndGap(int i, const Piece* pieces, int num_pieces, double s_self) const {
  for (int k = 0; k < num_pieces; ++k) {
    const Piece& p = pieces[k];
    if (topo_.ends[p.lane]) return p.sigma0 + topo_.end_s_m[p.lane] - s_self - sc_.users[i].hl;
  }
  return kInf;
}

void TrafficStep::FindLeaders(int i) {
  if (veh_[i].params.stopped) return;
  const Piece* pieces = sc_.pieces.data() + sc_.piece_begin[i];
  const int np = sc_.piece_begin[i + 1] - sc_.piece_begin[i];
  sc_.leaders[i] = NearestLeader(i, pieces, np, veh_[i].s_m, veh_[i].lateral_m, &sc_.crossings);
  sc_.end_gap[i] = LaneEndGap(i, pieces, np, veh_[i].s_m);
}

}  // namespace hindsight
