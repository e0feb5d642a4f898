// Conflict points, lane ends and routes of a lane network (docs/traffic.md).
#include "driving/traffic/topology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr double kJoint_m = 1.0;      // lanes "run on" when within this
constexpr double kSamePoint_m = 0.5;  // duplicate hits / near an end
constexpr double kGiveWayStandoff_m = 10.0;
constexpr double kTurn_rad = std::numbers::pi / 6.0;

double Distance(const Point2& a, const Point2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

bool Contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Arc length at each point of a curve.
std::vector<double> Cumulative(const LaneCurve& c) {
  const auto& p = c.points();
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + Distance(p[i - 1], p[i]);
  return s;
}

// The crossing points of two polylines as (s_a, s_b) pairs.
void Crossings(const LaneCurve& a, const LaneCurve& b,
               std::vector<std::pair<double, double>>* out) {
  const auto& pa = a.points();
  const auto& pb = b.points();
  const std::vector<double> sa = Cumulative(a), sb = Cumulative(b);
  for (std::size_t i = 0; i + 1 < pa.size(); ++i) {
    const Point2& p = pa[i];
    const double rx = pa[i + 1].x_m - p.x_m, ry = pa[i + 1].y_m - p.y_m;
    const double ax0 = std::min(p.x_m, pa[i + 1].x_m), ax1 = std::max(p.x_m, pa[i + 1].x_m);
    const double ay0 = std::min(p.y_m, pa[i + 1].y_m), ay1 = std::max(p.y_m, pa[i + 1].y_m);
    for (std::size_t j = 0; j + 1 < pb.size(); ++j) {
      const Point2& q = pb[j];
      if (std::max(q.x_m, pb[j + 1].x_m) < ax0 || std::min(q.x_m, pb[j + 1].x_m) > ax1 ||
          std::max(q.y_m, pb[j + 1].y_m) < ay0 || std::min(q.y_m, pb[j + 1].y_m) > ay1)
        continue;
      const double qx = pb[j + 1].x_m - q.x_m, qy = pb[j + 1].y_m - q.y_m;
      const double denom = rx * qy - ry * qx;
      if (std::abs(denom) < 1e-12) continue;  // parallel
      const double wx = q.x_m - p.x_m, wy = q.y_m - p.y_m;
      const double t = (wx * qy - wy * qx) / denom;
      const double u = (wx * ry - wy * rx) / denom;
      if (t < 0 || t > 1 || u < 0 || u > 1) continue;
      out->emplace_back(sa[i] + t * (sa[i + 1] - sa[i]), sb[j] + u * (sb[j + 1] - sb[j]));
    }
  }
}

}  // namespace

bool RunsOnInto(const LaneNetwork& network, int lane, int next) {
  return Distance(network.curve(lane).points().back(), network.curve(next).points().front()) <
         kJoint_m;
}

TrafficWorld::Topology::Topology(const LaneNetwork& network) {
  const int n = network.num_lanes();
  conflicts.assign(n, {});
  give_way_s_m.assign(n, std::numeric_limits<double>::quiet_NaN());
  turn_rank.assign(n, 0);
  ends.assign(n, 0);
  length_m.assign(n, 0.0);
  box.assign(n, {});
  for (int i = 0; i < n; ++i) {
    const LaneCurve& c = network.curve(i);
    length_m[i] = c.length_m();
    LaneBox& b = box[i];
    b.min_x = b.max_x = c.points()[0].x_m;
    b.min_y = b.max_y = c.points()[0].y_m;
    for (const Point2& p : c.points()) {
      b.min_x = std::min(b.min_x, p.x_m), b.max_x = std::max(b.max_x, p.x_m);
      b.min_y = std::min(b.min_y, p.y_m), b.max_y = std::max(b.max_y, p.y_m);
    }
    const double turn = WrapAngle(c.HeadingAt(c.length_m()) - c.HeadingAt(0.0));
    turn_rank[i] = std::abs(turn) > kTurn_rad ? 1 : 0;
  }

  // Lane ends: no successor runs on from it while a neighbour runs on past
  // its end, or it
  // and a neighbour run on into a common successor and it is the one that
  // bends more (ties: the right one drops).
  auto continues = [&](int lane) {
    for (int s : network.successors(lane))
      if (RunsOnInto(network, lane, s)) return true;
    return false;
  };
  auto bend = [&](int lane) {
    const LaneCurve& c = network.curve(lane);
    double total = 0.0;
    for (int k = 1; k < c.num_segments(); ++k)
      total += std::abs(WrapAngle(c.SegmentHeading(k) - c.SegmentHeading(k - 1)));
    return total;
  };
  auto common_successor = [&](int a, int b) {
    for (int s : network.successors(a))
      if (RunsOnInto(network, a, s) && Contains(network.successors(b), s) &&
          RunsOnInto(network, b, s))
        return true;
    return false;
  };
  // Whether the neighbour (or its continuation, two lanes deep) still runs
  // on past the end of `lane` by more than a metre.
  auto runs_past = [&](int lane, int nb) {
    const Point2 end = network.curve(lane).points().back();
    std::vector<int> reach{nb};
    for (std::size_t k = 0; k < reach.size() && k < 8; ++k)
      for (int s : network.successors(reach[k]))
        if (RunsOnInto(network, reach[k], s) && !Contains(reach, s)) reach.push_back(s);
    for (int r : reach) {
      const LaneCurve::Frenet f = network.curve(r).Project(end);
      if (f.s_m >= 0 && f.s_m < length_m[r] - kJoint_m &&
          std::abs(f.lateral_m) < 1.5 * network.width_m(r))
        return true;
    }
    return false;
  };
  end_s_m.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    end_s_m[i] = length_m[i];
    int into = -1;  // the neighbour it ends into
    for (const int nb : {network.right(i), network.left(i)}) {
      if (nb < 0 || into >= 0) continue;
      if (!continues(i)) {
        if (runs_past(i, nb)) into = nb;
      } else if (common_successor(i, nb)) {
        const double bi = bend(i), bn = bend(nb);
        if (bi > bn + 1e-9 || (std::abs(bi - bn) <= 1e-9 && nb == network.left(i))) into = nb;
      }
    }
    if (into < 0) continue;
    ends[i] = 1;
    // The obstacle stands where a vehicle centred on the lane would be half
    // in the neighbour (a taper), else at the lane's end.
    const LaneCurve& c = network.curve(i);
    const LaneCurve& nc = network.curve(into);
    const double half = 0.5 * network.width_m(into);
    for (double s = 0.0; s < length_m[i]; s += 1.0) {
      const LaneCurve::Frenet f = nc.Project(c.PointAt(s));
      if (f.s_m >= 0 && f.s_m <= length_m[into] && std::abs(f.lateral_m) <= half) {
        end_s_m[i] = s;
        break;
      }
    }
  }

  // Conflict points between lanes that are not chained or side by side.
  std::vector<std::pair<double, double>> hits;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      // Neighbours that merge are a lane drop (MOBIL), not a conflict.
      if (Contains(network.successors(a), b) || Contains(network.successors(b), a) ||
          network.left(a) == b || network.right(a) == b || network.left(b) == a ||
          network.right(b) == a)
        continue;
      const LaneBox& ba = box[a];
      const LaneBox& bb = box[b];
      const double m = kJoint_m;
      if (ba.max_x + m < bb.min_x || bb.max_x + m < ba.min_x || ba.max_y + m < bb.min_y ||
          bb.max_y + m < ba.min_y)
        continue;
      hits.clear();
      Crossings(network.curve(a), network.curve(b), &hits);
      // Merge points: a common successor both run on into, ends together,
      // whether or not the polylines numerically touch.
      if (common_successor(a, b) &&
          Distance(network.curve(a).points().back(), network.curve(b).points().back()) < kJoint_m)
        hits.emplace_back(length_m[a], length_m[b]);
      std::sort(hits.begin(), hits.end());
      double last_a = -1e300, last_b = -1e300;
      for (const auto& [sa, sb] : hits) {
        if (std::abs(sa - last_a) < kSamePoint_m && std::abs(sb - last_b) < kSamePoint_m) continue;
        const bool both_start = sa < kSamePoint_m && sb < kSamePoint_m;
        if (both_start) continue;  // a diverge: not a conflict
        const bool merge = sa > length_m[a] - kSamePoint_m && sb > length_m[b] - kSamePoint_m;
        // A merge point is recorded once, at the lanes' ends.
        const double pa = merge ? length_m[a] : sa, pb = merge ? length_m[b] : sb;
        bool duplicate = false;
        for (const ConflictPoint& c : conflicts[a])
          if (c.other_lane == b && std::abs(c.s_m - pa) < kSamePoint_m &&
              std::abs(c.other_s_m - pb) < kSamePoint_m)
            duplicate = true;
        last_a = sa, last_b = sb;
        if (duplicate) continue;
        conflicts[a].push_back({pa, b, pb, merge});
        conflicts[b].push_back({pb, a, pa, merge});
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    auto& c = conflicts[i];
    std::sort(c.begin(), c.end(), [](const ConflictPoint& x, const ConflictPoint& y) {
      return x.s_m != y.s_m ? x.s_m < y.s_m : x.other_lane < y.other_lane;
    });
    if (!c.empty()) {
      give_way_s_m[i] = std::max(0.0, c.front().s_m - kGiveWayStandoff_m);
      any_conflicts = true;
    }
  }
}

std::vector<int> RouteAlongSuccessors(const LaneNetwork& network, int lane, double heading_rad,
                                      double min_length_m) {
  HINDSIGHT_CHECK(lane >= 0 && lane < network.num_lanes());
  constexpr int kMaxLanes = 256;
  std::vector<int> route{lane};
  double length = network.curve(lane).length_m();
  double want = heading_rad;
  while (length < min_length_m && static_cast<int>(route.size()) < kMaxLanes) {
    const int cur = route.back();
    int best = -1;
    double best_err = std::numeric_limits<double>::infinity();
    for (int s : network.successors(cur)) {
      if (!RunsOnInto(network, cur, s)) continue;
      const LaneCurve& c = network.curve(s);
      const double err = std::abs(WrapAngle(c.HeadingAt(c.length_m()) - want));
      if (err < best_err) best_err = err, best = s;
    }
    if (best < 0) break;
    route.push_back(best);
    const LaneCurve& c = network.curve(best);
    length += c.length_m();
    want = c.HeadingAt(c.length_m());
  }
  return route;
}

}  // namespace hindsight
