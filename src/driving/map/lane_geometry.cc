#include "driving/map/lane_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/error.h"

namespace hindsight {

namespace {

constexpr double kMinPointGap_m = 1e-9;
constexpr double kJointTolerance_m = 1e-6;

double Cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

double Distance(const Point2& a, const Point2& b) {
  return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
}

bool Finite(const Point2& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m); }

// Signed curvature (1/m) of the circle through a, b, c (Menger curvature):
// 2 cross(b - a, c - b) / (|b - a| |c - b| |c - a|); 0 for collinear points.
double ThreePointCurvature(const Point2& a, const Point2& b, const Point2& c) {
  const double cross = Cross(b.x_m - a.x_m, b.y_m - a.y_m, c.x_m - b.x_m, c.y_m - b.y_m);
  const double denom = Distance(a, b) * Distance(b, c) * Distance(a, c);
  return denom > 0 ? 2.0 * cross / denom : 0.0;
}

}  // namespace

LaneCurve::LaneCurve(std::vector<Point2> points) : points_(std::move(points)) {
  const std::size_t n = points_.size();
  if (n < 2) ThrowInvalid("lane curve: {} point(s): needs >= 2", n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!Finite(points_[i]))
      ThrowInvalid("lane curve: point {} = ({}, {}): must be finite", i, points_[i].x_m,
                   points_[i].y_m);
  }
  cumulative_m_.assign(n, 0.0);
  direction_.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double len = Distance(points_[i], points_[i + 1]);
    if (!(len > kMinPointGap_m))
      ThrowInvalid(
          "lane curve: points {} and {} are {} m apart: consecutive points must be > {} m "
          "apart",
          i, i + 1, len, kMinPointGap_m);
    cumulative_m_[i + 1] = cumulative_m_[i] + len;
    direction_[i] = {(points_[i + 1].x_m - points_[i].x_m) / len,
                     (points_[i + 1].y_m - points_[i].y_m) / len};
  }
  vertex_curvature_.assign(n, 0.0);
  if (n >= 3) {
    for (std::size_t i = 1; i + 1 < n; ++i)
      vertex_curvature_[i] = ThreePointCurvature(points_[i - 1], points_[i], points_[i + 1]);
    vertex_curvature_[0] = vertex_curvature_[1];
    vertex_curvature_[n - 1] = vertex_curvature_[n - 2];
  }
  const int segments = static_cast<int>(n) - 1;
  for (int first = 0; first < segments; first += kBlockSegments) {
    const int last_point = std::min(first + kBlockSegments, segments);  // inclusive
    Box box{points_[first].x_m, points_[first].y_m, points_[first].x_m, points_[first].y_m};
    for (int i = first + 1; i <= last_point; ++i) {
      box.min_x = std::min(box.min_x, points_[i].x_m);
      box.max_x = std::max(box.max_x, points_[i].x_m);
      box.min_y = std::min(box.min_y, points_[i].y_m);
      box.max_y = std::max(box.max_y, points_[i].y_m);
    }
    blocks_.push_back(box);
  }
}

LaneCurve::Frenet LaneCurve::Project(const Point2& p) const {
  HINDSIGHT_CHECK(!empty());
  const int segments = num_segments();
  const int num_blocks = static_cast<int>(blocks_.size());

  // Squared distance from p to segment k, clamped at its ends.
  auto segment_d2 = [&](int k) {
    const Point2& a = points_[k];
    const Point2& b = points_[k + 1];
    const double vx = b.x_m - a.x_m, vy = b.y_m - a.y_m;
    const double wx = p.x_m - a.x_m, wy = p.y_m - a.y_m;
    double t = (wx * vx + wy * vy) / (vx * vx + vy * vy);
    t = std::clamp(t, 0.0, 1.0);
    const double dx = wx - t * vx, dy = wy - t * vy;
    return dx * dx + dy * dy;
  };
  // Squared distance from p to a block's bounding box: a lower bound of the
  // distance to every segment in the block.
  auto block_d2 = [&](int b) {
    const Box& box = blocks_[b];
    const double dx = std::max({box.min_x - p.x_m, 0.0, p.x_m - box.max_x});
    const double dy = std::max({box.min_y - p.y_m, 0.0, p.y_m - box.max_y});
    return dx * dx + dy * dy;
  };

  double best_d2 = std::numeric_limits<double>::infinity();
  int best = -1;
  auto scan_block = [&](int b) {
    const int end = std::min((b + 1) * kBlockSegments, segments);
    for (int k = b * kBlockSegments; k < end; ++k) {
      const double d2 = segment_d2(k);
      if (d2 < best_d2 || (d2 == best_d2 && k < best)) best_d2 = d2, best = k;
    }
  };
  // Best-first seed: the block whose box is nearest, then every block that
  // may still hold a nearer (or equally near, lower-index) segment. The
  // bound is loosened by a relative 1e-9 so that rounding in the box and
  // segment distances can never prune the true nearest segment.
  int seed = 0;
  if (num_blocks > 1) {
    double seed_d2 = std::numeric_limits<double>::infinity();
    for (int b = 0; b < num_blocks; ++b) {
      const double d2 = block_d2(b);
      if (d2 < seed_d2) seed_d2 = d2, seed = b;
    }
  }
  scan_block(seed);
  for (int b = 0; b < num_blocks; ++b) {
    if (b == seed) continue;
    if (block_d2(b) > best_d2 * (1.0 + 1e-9)) continue;
    scan_block(b);
  }
  HINDSIGHT_CHECK(best >= 0);

  // The foot on segment `best`, its line extended before the first and past
  // the last segment.
  const Point2& a = points_[best];
  const Point2& d = direction_[best];
  const double len = cumulative_m_[best + 1] - cumulative_m_[best];
  const double wx = p.x_m - a.x_m, wy = p.y_m - a.y_m;
  double along = wx * d.x_m + wy * d.y_m;
  const double lo = best == 0 ? -std::numeric_limits<double>::infinity() : 0.0;
  const double hi = best == segments - 1 ? std::numeric_limits<double>::infinity() : len;
  Frenet f;
  f.segment = best;
  f.distance_m = std::sqrt(best_d2);
  if (along >= lo && along <= hi) {
    f.s_m = cumulative_m_[best] + along;
    f.lateral_m = Cross(d.x_m, d.y_m, wx, wy);
    return f;
  }
  // The foot is an interior vertex: p is in the wedge outside a corner.
  const int v = along < lo ? best : best + 1;
  const Point2& q = points_[v];
  const double tx = direction_[v - 1].x_m + direction_[v].x_m;
  const double ty = direction_[v - 1].y_m + direction_[v].y_m;
  const double side = Cross(tx, ty, p.x_m - q.x_m, p.y_m - q.y_m);
  f.s_m = cumulative_m_[v];
  f.lateral_m = side < 0 ? -Distance(p, q) : Distance(p, q);
  return f;
}

int LaneCurve::SegmentAt(double s_m) const {
  HINDSIGHT_CHECK(!empty());
  // Interior vertices cumulative_m_[1 .. n-2]: the number of them <= s is
  // the segment index.
  const auto first = cumulative_m_.begin() + 1;
  const auto last = cumulative_m_.end() - 1;
  return static_cast<int>(std::upper_bound(first, last, s_m) - first);
}

Point2 LaneCurve::PointAt(double s_m, double lateral_m) const {
  const int k = SegmentAt(s_m);
  const Point2& a = points_[k];
  const Point2& d = direction_[k];
  const double along = s_m - cumulative_m_[k];
  return {a.x_m + along * d.x_m - lateral_m * d.y_m, a.y_m + along * d.y_m + lateral_m * d.x_m};
}

double LaneCurve::SegmentHeading(int segment) const {
  HINDSIGHT_CHECK(segment >= 0 && segment < num_segments());
  const Point2& d = direction_[segment];
  return std::atan2(d.y_m, d.x_m);
}

double LaneCurve::HeadingAt(double s_m) const { return SegmentHeading(SegmentAt(s_m)); }

double LaneCurve::CurvatureAt(double s_m) const {
  const int k = SegmentAt(s_m);
  const double len = cumulative_m_[k + 1] - cumulative_m_[k];
  const double u = std::clamp((s_m - cumulative_m_[k]) / len, 0.0, 1.0);
  return (1.0 - u) * vertex_curvature_[k] + u * vertex_curvature_[k + 1];
}

LaneCurve LaneCurve::Concatenated(const LaneCurve& next) const {
  if (empty()) return next;
  if (next.empty()) return *this;
  std::vector<Point2> points = points_;
  const bool same_joint = Distance(points_.back(), next.points_.front()) <= kJointTolerance_m;
  points.insert(points.end(), next.points_.begin() + (same_joint ? 1 : 0), next.points_.end());
  return LaneCurve(std::move(points));
}

LaneNetwork::LaneNetwork(const RoadMap& map) : locator_(map) {
  const int n = static_cast<int>(map.lanes.size());
  auto lane_name = [&](int i) { return fmt::format("map.lanes[{}] (\"{}\")", i, map.lanes[i].id); };
  for (int i = 0; i < n; ++i) {
    if (!index_of_.emplace(map.lanes[i].id, i).second)
      ThrowInvalid("{}.id: duplicate lane id", lane_name(i));
  }
  ids_.reserve(n);
  curves_.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Lane& lane = map.lanes[i];
    std::vector<Point2> points;
    points.reserve(lane.centerline.size());
    for (std::size_t k = 0; k < lane.centerline.size(); ++k) {
      const Point2& q = lane.centerline[k];
      if (!Finite(q))
        ThrowInvalid("{}.centerline[{}] = ({}, {}): must be finite", lane_name(i), k, q.x_m, q.y_m);
      if (points.empty() || Distance(points.back(), q) > kMinPointGap_m) points.push_back(q);
    }
    if (points.size() < 2)
      ThrowInvalid("{}.centerline: {} distinct point(s): a lane network needs >= 2", lane_name(i),
                   points.size());
    if (!(std::isfinite(lane.width_m) && lane.width_m > 0))
      ThrowInvalid("{}.width_m = {}: must be finite and > 0", lane_name(i), lane.width_m);
    ids_.push_back(lane.id);
    curves_.emplace_back(std::move(points));
    widths_m_.push_back(lane.width_m);
    speed_limits_mps_.push_back(lane.speed_limit_mps ? *lane.speed_limit_mps
                                                     : std::numeric_limits<double>::quiet_NaN());
    const auto& pts = curves_.back().points();
    double min_x = pts[0].x_m, max_x = min_x, min_y = pts[0].y_m, max_y = min_y;
    for (const auto& q : pts) {
      min_x = std::min(min_x, q.x_m), max_x = std::max(max_x, q.x_m);
      min_y = std::min(min_y, q.y_m), max_y = std::max(max_y, q.y_m);
    }
    box_min_x_.push_back(min_x), box_max_x_.push_back(max_x);
    box_min_y_.push_back(min_y), box_max_y_.push_back(max_y);
  }
  auto resolve = [&](int i, const std::string& field, const std::string& id) {
    const int j = Find(id);
    if (j < 0)
      ThrowInvalid("{}.{} = \"{}\": no lane with this id in the map", lane_name(i), field, id);
    return j;
  };
  left_.assign(n, -1);
  right_.assign(n, -1);
  successors_.assign(n, {});
  predecessors_.assign(n, {});
  for (int i = 0; i < n; ++i) {
    const Lane& lane = map.lanes[i];
    if (lane.left) left_[i] = resolve(i, "left", *lane.left);
    if (lane.right) right_[i] = resolve(i, "right", *lane.right);
    for (std::size_t k = 0; k < lane.successors.size(); ++k) {
      const int j = resolve(i, fmt::format("successors[{}]", k), lane.successors[k]);
      successors_[i].push_back(j);
      predecessors_[j].push_back(i);
    }
  }
}

double LaneNetwork::speed_limit_mps(int lane, double fallback_mps) const {
  const double v = speed_limits_mps_[lane];
  return std::isnan(v) ? fallback_mps : v;
}

int LaneNetwork::Find(const std::string& id) const {
  const auto it = index_of_.find(id);
  return it == index_of_.end() ? -1 : it->second;
}

int LaneNetwork::LaneOf(const State& pose, double slack_m) const {
  constexpr double kMaxHeadingError_rad = std::numbers::pi / 3.0;
  const Point2 p = pose.position();
  int best = -1;
  double best_distance_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_lanes(); ++i) {
    const double bound_m = 0.5 * widths_m_[i] + slack_m;
    const double dx = std::max({box_min_x_[i] - p.x_m, 0.0, p.x_m - box_max_x_[i]});
    const double dy = std::max({box_min_y_[i] - p.y_m, 0.0, p.y_m - box_max_y_[i]});
    if (dx > bound_m || dy > bound_m) continue;
    const LaneCurve::Frenet f = curves_[i].Project(p);
    if (!(f.distance_m <= bound_m) || !(f.distance_m < best_distance_m)) continue;
    const double lane_heading_rad = curves_[i].SegmentHeading(f.segment);
    if (std::abs(WrapAngle(pose.heading_rad - lane_heading_rad)) > kMaxHeadingError_rad) continue;
    best = i;
    best_distance_m = f.distance_m;
  }
  return best;
}

}  // namespace hindsight
