#include "driving/map/road_generators.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "core/error.h"

namespace hindsight {

namespace {

constexpr double kPi = std::numbers::pi;

// "<field> = <value>: must be finite and > 0" when x is not.
std::string Positive(const char* field, double x) {
  if (std::isfinite(x) && x > 0) return {};
  return fmt::format("{} = {}: must be finite and > 0", field, x);
}
std::string NonNegative(const char* field, double x) {
  if (std::isfinite(x) && x >= 0) return {};
  return fmt::format("{} = {}: must be finite and >= 0", field, x);
}
// The first non-empty message.
std::string First(std::initializer_list<std::string> messages) {
  for (const auto& m : messages)
    if (!m.empty()) return m;
  return {};
}

template <typename Options>
void ThrowIfInvalid(const char* what, const Options& options) {
  if (const std::string why = options.Validate(); !why.empty()) ThrowInvalid("{}: {}", what, why);
}

Lane MakeLane(std::string id, std::vector<Point2> centerline, double width_m,
              double speed_limit_mps) {
  Lane lane;
  lane.id = std::move(id);
  lane.centerline = std::move(centerline);
  lane.width_m = width_m;
  lane.speed_limit_mps = speed_limit_mps;
  return lane;
}

// Links lanes[first + i] for i in [0, count) as one carriageway: the left of
// lane i is lane i + 1.
void LinkNeighbours(std::vector<Lane>* lanes, int first, int count) {
  for (int i = 0; i + 1 < count; ++i) {
    (*lanes)[first + i].left = (*lanes)[first + i + 1].id;
    (*lanes)[first + i + 1].right = (*lanes)[first + i].id;
  }
}

// Segments for an arc of radius r turning |angle|, at most spacing_m long.
int ArcSegments(double radius_m, double angle_rad, double spacing_m) {
  return std::max(1, static_cast<int>(std::ceil(radius_m * std::abs(angle_rad) / spacing_m)));
}

// Appends the arc of `radius_m` about `centre` from polar angle `from_rad`
// to `to_rad` in `segments` equal steps, without its start point (the caller
// has it) and with its end point replaced by `end` (exact by construction).
void AppendArc(std::vector<Point2>* points, const Point2& centre, double radius_m, double from_rad,
               double to_rad, int segments, const Point2& end) {
  for (int k = 1; k < segments; ++k) {
    const double a = from_rad + (to_rad - from_rad) * k / segments;
    points->push_back({centre.x_m + radius_m * std::cos(a), centre.y_m + radius_m * std::sin(a)});
  }
  points->push_back(end);
}

// Rotation by quarter turns (exact: only swaps and negations).
Point2 RotateQuarter(const Point2& p, int quarters) {
  switch (((quarters % 4) + 4) % 4) {
    case 0:
      return p;
    case 1:
      return {-p.y_m, p.x_m};
    case 2:
      return {-p.x_m, -p.y_m};
    default:
      return {p.y_m, -p.x_m};
  }
}

std::vector<Point2> RotateQuarter(std::vector<Point2> points, int quarters) {
  for (auto& p : points) p = RotateQuarter(p, quarters);
  return points;
}

}  // namespace

// ---------------------------------------------------------------------------
// Straight road

std::string StraightRoadOptions::Validate() const {
  if (lanes < 1) return fmt::format("lanes = {}: must be >= 1", lanes);
  if (!(std::isfinite(origin.x_m) && std::isfinite(origin.y_m)))
    return fmt::format("origin = ({}, {}): must be finite", origin.x_m, origin.y_m);
  if (!std::isfinite(heading_rad))
    return fmt::format("heading_rad = {}: must be finite", heading_rad);
  if (prefix.empty()) return "prefix = \"\": must be non-empty";
  return First({Positive("length_m", length_m), Positive("lane_width_m", lane_width_m),
                Positive("speed_limit_mps", speed_limit_mps)});
}

RoadMap MakeStraightRoad(const StraightRoadOptions& o) {
  ThrowIfInvalid("straight road options", o);
  const double dx = std::cos(o.heading_rad), dy = std::sin(o.heading_rad);
  RoadMap map;
  for (int i = 0; i < o.lanes; ++i) {
    const double off = i * o.lane_width_m;  // along the left normal (-dy, dx)
    const Point2 start{o.origin.x_m - off * dy, o.origin.y_m + off * dx};
    const Point2 end{start.x_m + o.length_m * dx, start.y_m + o.length_m * dy};
    map.lanes.push_back(MakeLane(fmt::format("{}{}", o.prefix, i), {start, end}, o.lane_width_m,
                                 o.speed_limit_mps));
  }
  LinkNeighbours(&map.lanes, 0, o.lanes);
  return map;
}

// ---------------------------------------------------------------------------
// Curved road

std::string CurvedRoadOptions::Validate() const {
  if (lanes < 1) return fmt::format("lanes = {}: must be >= 1", lanes);
  if (std::string e =
          First({NonNegative("lead_in_m", lead_in_m), Positive("lane_width_m", lane_width_m)});
      !e.empty())
    return e;
  if (!(std::isfinite(radius_m) && radius_m > lanes * lane_width_m))
    return fmt::format("radius_m = {}: must be finite and > lanes * lane_width_m = {}", radius_m,
                       lanes * lane_width_m);
  if (!(std::abs(arc_rad) > 0 && std::abs(arc_rad) < 2 * kPi))
    return fmt::format("arc_rad = {}: |arc_rad| must be in (0, 2 pi)", arc_rad);
  if (prefix.empty()) return "prefix = \"\": must be non-empty";
  return First({NonNegative("lead_out_m", lead_out_m), Positive("speed_limit_mps", speed_limit_mps),
                Positive("point_spacing_m", point_spacing_m)});
}

RoadMap MakeCurvedRoad(const CurvedRoadOptions& o) {
  ThrowIfInvalid("curved road options", o);
  // Lane 0 starts at the origin heading +x; lane i is i widths to its left.
  // The turn's centre is on the inside: left (+y) for a left turn.
  const double sign = o.arc_rad > 0 ? 1.0 : -1.0;
  const Point2 centre{o.lead_in_m, sign * o.radius_m};
  const double from_rad = -sign * kPi / 2;
  const double to_rad = from_rad + o.arc_rad;
  const double outer_radius_m = sign > 0 ? o.radius_m : o.radius_m + (o.lanes - 1) * o.lane_width_m;
  // One angular step for every lane keeps point k of each lane abreast.
  const int segments = ArcSegments(outer_radius_m, o.arc_rad, o.point_spacing_m);
  const double out_dx = std::cos(o.arc_rad), out_dy = std::sin(o.arc_rad);
  RoadMap map;
  for (int i = 0; i < o.lanes; ++i) {
    const double y = i * o.lane_width_m;
    const double r = o.radius_m - sign * y;
    std::vector<Point2> points;
    if (o.lead_in_m > 0) points.push_back({0.0, y});
    points.push_back({o.lead_in_m, y});
    const Point2 arc_end{centre.x_m + r * std::cos(to_rad), centre.y_m + r * std::sin(to_rad)};
    AppendArc(&points, centre, r, from_rad, to_rad, segments, arc_end);
    if (o.lead_out_m > 0)
      points.push_back({arc_end.x_m + o.lead_out_m * out_dx, arc_end.y_m + o.lead_out_m * out_dy});
    map.lanes.push_back(MakeLane(fmt::format("{}{}", o.prefix, i), std::move(points),
                                 o.lane_width_m, o.speed_limit_mps));
  }
  LinkNeighbours(&map.lanes, 0, o.lanes);
  return map;
}

// ---------------------------------------------------------------------------
// Four-way intersection

std::string IntersectionOptions::Validate() const {
  if (lanes < 1 || lanes > 3) return fmt::format("lanes = {}: must be in 1..3", lanes);
  return First({Positive("arm_length_m", arm_length_m), Positive("lane_width_m", lane_width_m),
                NonNegative("corner_radius_m", corner_radius_m),
                Positive("speed_limit_mps", speed_limit_mps),
                Positive("point_spacing_m", point_spacing_m)});
}

double IntersectionHalfSize(const IntersectionOptions& o) {
  return o.lanes * o.lane_width_m + o.corner_radius_m;
}

RoadMap MakeFourWayIntersection(const IntersectionOptions& o) {
  ThrowIfInvalid("intersection options", o);
  // Every arm is built in the frame of the east arm and turned by a quarter
  // turn per arm (exactly). In that frame the incoming lanes run towards -x
  // at y = offset(i) > 0, the outgoing ones towards +x at y = -offset(i);
  // lane 0 is the rightmost (farthest from the centre line).
  static constexpr std::array<const char*, 4> kArms = {"e", "n", "w", "s"};
  const double b = IntersectionHalfSize(o);
  const double a = o.arm_length_m;
  const int n = o.lanes;
  auto offset = [&](int i) { return (n - i - 0.5) * o.lane_width_m; };
  const double w = o.lane_width_m, v = o.speed_limit_mps;

  RoadMap map;
  auto& lanes = map.lanes;
  for (int arm = 0; arm < 4; ++arm) {
    const int first_in = static_cast<int>(lanes.size());
    for (int i = 0; i < n; ++i)
      lanes.push_back(MakeLane(fmt::format("{}_in{}", kArms[arm], i),
                               RotateQuarter({{b + a, offset(i)}, {b, offset(i)}}, arm), w, v));
    LinkNeighbours(&lanes, first_in, n);
    const int first_out = static_cast<int>(lanes.size());
    for (int i = 0; i < n; ++i)
      lanes.push_back(MakeLane(fmt::format("{}_out{}", kArms[arm], i),
                               RotateQuarter({{b, -offset(i)}, {b + a, -offset(i)}}, arm), w, v));
    LinkNeighbours(&lanes, first_out, n);
  }
  // Connectors, in the east arm's frame: straight to the west arm (two
  // quarter turns on), right turn to the north arm (one on), left turn to
  // the south arm (three on). The turns are quarter circles about the box
  // corners: right about (b, b) with radius b - offset(0), left about
  // (b, -b) with radius b + offset(n - 1).
  auto in_index = [&](int arm, int i) { return arm * 2 * n + i; };
  auto out_id = [&](int arm, int i) { return fmt::format("{}_out{}", kArms[arm % 4], i); };
  auto add_connector = [&](int arm, int to_arm, int i, std::vector<Point2> local) {
    Lane lane = MakeLane(fmt::format("{}_{}_{}", kArms[arm], kArms[to_arm % 4], i),
                         RotateQuarter(std::move(local), arm), w, v);
    lane.successors = {out_id(to_arm, i)};
    lanes[in_index(arm, i)].successors.push_back(lane.id);
    lanes.push_back(std::move(lane));
  };
  for (int arm = 0; arm < 4; ++arm) {
    {  // Right turn from the rightmost lane.
      const double y = offset(0), r = b - y;
      std::vector<Point2> pts{{b, y}};
      AppendArc(&pts, {b, b}, r, -kPi / 2, -kPi, ArcSegments(r, kPi / 2, o.point_spacing_m),
                {y, b});
      add_connector(arm, arm + 1, 0, std::move(pts));
    }
    for (int i = 0; i < n; ++i) add_connector(arm, arm + 2, i, {{b, offset(i)}, {-b, offset(i)}});
    {  // Left turn from the leftmost lane.
      const double y = offset(n - 1), r = b + y;
      std::vector<Point2> pts{{b, y}};
      AppendArc(&pts, {b, -b}, r, kPi / 2, kPi, ArcSegments(r, kPi / 2, o.point_spacing_m),
                {-y, -b});
      add_connector(arm, arm + 3, n - 1, std::move(pts));
    }
  }
  return map;
}

// ---------------------------------------------------------------------------
// On-ramp merge

std::string MergeOptions::Validate() const {
  if (main_lanes < 1) return fmt::format("main_lanes = {}: must be >= 1", main_lanes);
  if (std::string e =
          First({Positive("length_m", length_m), NonNegative("merge_start_m", merge_start_m),
                 Positive("merge_length_m", merge_length_m)});
      !e.empty())
    return e;
  if (!(merge_start_m + merge_length_m < length_m))
    return fmt::format("merge_start_m + merge_length_m = {}: must be < length_m = {}",
                       merge_start_m + merge_length_m, length_m);
  if (!(std::isfinite(taper_length_m) && taper_length_m > 0 && taper_length_m < merge_length_m))
    return fmt::format("taper_length_m = {}: must be in (0, merge_length_m = {})", taper_length_m,
                       merge_length_m);
  if (std::string e = Positive("ramp_length_m", ramp_length_m); !e.empty()) return e;
  if (!(ramp_angle_rad > 0 && ramp_angle_rad < kPi / 2))
    return fmt::format("ramp_angle_rad = {}: must be in (0, pi/2)", ramp_angle_rad);
  return First({Positive("lane_width_m", lane_width_m),
                Positive("speed_limit_mps", speed_limit_mps),
                Positive("ramp_speed_limit_mps", ramp_speed_limit_mps),
                Positive("point_spacing_m", point_spacing_m)});
}

RoadMap MakeOnRampMerge(const MergeOptions& o) {
  ThrowIfInvalid("merge options", o);
  const double w = o.lane_width_m;
  const double x_start = o.merge_start_m;
  const double x_end = o.merge_start_m + o.merge_length_m;
  const double x_taper = x_end - o.taper_length_m;
  RoadMap map;
  auto& lanes = map.lanes;
  // Main carriageway: m0 (split at the merge end) ... m<main_lanes - 1>.
  lanes.push_back(MakeLane("m0", {{0, 0}, {x_end, 0}}, w, o.speed_limit_mps));
  for (int i = 1; i < o.main_lanes; ++i)
    lanes.push_back(
        MakeLane(fmt::format("m{}", i), {{0, i * w}, {o.length_m, i * w}}, w, o.speed_limit_mps));
  LinkNeighbours(&lanes, 0, o.main_lanes);
  Lane after = MakeLane("m0_after", {{x_end, 0}, {o.length_m, 0}}, w, o.speed_limit_mps);
  if (o.main_lanes > 1) after.left = "m1";
  lanes[0].successors = {after.id};
  lanes.push_back(std::move(after));

  // Acceleration lane: alongside m0 one width to its right from merge_start
  // to the taper, then a cosine taper onto m0's centreline at the merge end
  // (lateral offset -w (1 + cos(pi u)) / 2, u from 0 to 1: level at both ends).
  std::vector<Point2> accel{{x_start, -w}, {x_taper, -w}};
  const int taper_segments =
      std::max(2, static_cast<int>(std::ceil(o.taper_length_m / o.point_spacing_m)));
  for (int k = 1; k < taper_segments; ++k) {
    const double u = static_cast<double>(k) / taper_segments;
    accel.push_back({x_taper + u * o.taper_length_m, -w * 0.5 * (1 + std::cos(kPi * u))});
  }
  accel.push_back({x_end, 0});
  Lane accel_lane = MakeLane("accel", std::move(accel), w, o.speed_limit_mps);
  accel_lane.left = "m0";
  accel_lane.successors = {"m0_after"};
  lanes[0].right = "accel";

  // Ramp: a straight approach at ramp_angle_rad, then (its second half) a
  // right-hand arc that levels it onto the acceleration lane's start.
  const double alpha = o.ramp_angle_rad;
  const double arc_length_m = 0.5 * o.ramp_length_m;
  const double r = arc_length_m / alpha;
  const Point2 join{x_start, -w};
  const Point2 centre{join.x_m, join.y_m - r};
  // On a clockwise arc about `centre` the heading ψ is at polar angle ψ + π/2.
  const Point2 arc_start{centre.x_m - r * std::sin(alpha), centre.y_m + r * std::cos(alpha)};
  const double straight_m = o.ramp_length_m - arc_length_m;
  std::vector<Point2> ramp{
      {arc_start.x_m - straight_m * std::cos(alpha), arc_start.y_m - straight_m * std::sin(alpha)},
      arc_start};
  AppendArc(&ramp, centre, r, alpha + kPi / 2, kPi / 2, ArcSegments(r, alpha, o.point_spacing_m),
            join);
  Lane ramp_lane = MakeLane("ramp", std::move(ramp), w, o.ramp_speed_limit_mps);
  ramp_lane.successors = {"accel"};
  lanes.push_back(std::move(accel_lane));
  lanes.push_back(std::move(ramp_lane));
  return map;
}

}  // namespace hindsight
