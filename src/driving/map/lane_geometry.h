// Lane geometry: arc-length (Frenet) coordinates along a lane centreline and
// an indexed view of a RoadMap's lane graph (neighbours, successors), for the
// drivers, the planner and the predictors.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "core/types.h"
#include "driving/map/road_map.h"

namespace hindsight {

/// Arc-length parametrisation of a polyline (a lane centreline, or a route
/// made of several). s runs from 0 at the first point to length_m() at the
/// last; lateral offsets are positive to the LEFT of the direction of travel.
/// Beyond either end the curve continues along its end segment, so s may be
/// negative or exceed length_m() (agents that run off a lane stay defined).
///
/// Queries are exact and cheap: Project scans only the blocks of
/// kBlockSegments consecutive segments whose bounding box can hold a point
/// nearer than the best found so far (O(n / kBlockSegments) box tests plus a
/// few blocks of segments per query); the other queries are O(log n).
class LaneCurve {
 public:
  /// Segments per bounding-box block of Project's pruned scan.
  static constexpr int kBlockSegments = 8;

  LaneCurve() = default;
  /// Throws InvalidInput unless `points` has >= 2 points, all finite, and
  /// every consecutive pair is distinct (> 1e-9 m apart).
  explicit LaneCurve(std::vector<Point2> points);

  /// Frenet coordinates of a point.
  struct Frenet {
    double s_m = 0.0;        ///< arc length of the foot point (extended past the ends)
    double lateral_m = 0.0;  ///< signed offset, + left of the direction of travel
    int segment = 0;         ///< index of the segment the foot lies on
    /// Distance (m) from the point to the polyline itself (segments clamped
    /// at the ends, as the `tpp` lane term measures it): equals |lateral_m|
    /// except beyond the ends and in the wedge outside a corner.
    double distance_m = 0.0;
  };

  double length_m() const { return cumulative_m_.empty() ? 0.0 : cumulative_m_.back(); }
  const std::vector<Point2>& points() const { return points_; }
  bool empty() const { return points_.empty(); }
  int num_segments() const { return empty() ? 0 : static_cast<int>(points_.size()) - 1; }

  /// Frenet coordinates of `p` (finite). The segment is the one nearest to p
  /// (distance to the segment clamped at its ends; ties to the lower index).
  /// The foot is the nearest point of that segment, except on the first
  /// (last) segment, whose line is extended before the start (past the end):
  /// there s < 0 (s > length_m()) and lateral_m is the perpendicular offset
  /// from the extended line. When the foot is an interior vertex (p lies in
  /// the wedge outside a corner), |lateral_m| is the distance to that vertex,
  /// on the side given by the bisector of the two segments.
  /// Precondition: !empty().
  Frenet Project(const Point2& p) const;
  /// The point at arc length s (extrapolated past the ends) offset by
  /// `lateral_m` along the left normal of the segment containing s.
  /// Precondition: !empty().
  Point2 PointAt(double s_m, double lateral_m = 0.0) const;
  /// Direction of travel at arc length s (rad; the heading of the segment
  /// containing s, clamped to the end segments; a vertex belongs to the
  /// segment that starts there). Precondition: !empty().
  double HeadingAt(double s_m) const;
  /// Signed curvature at s (1/m, + for a left turn): at each interior vertex
  /// the curvature of the circle through it and its two neighbours (so a
  /// sampled circle of radius R gives exactly 1/R), at the end points that of
  /// the adjacent interior vertex, linearly interpolated in s along each
  /// segment and clamped past the ends; 0 on a straight polyline or a single
  /// segment. Precondition: !empty().
  double CurvatureAt(double s_m) const;
  /// Index of the segment containing arc length s (clamped to the end
  /// segments; a vertex belongs to the segment that starts there).
  /// Precondition: !empty().
  int SegmentAt(double s_m) const;
  /// Heading (rad) of segment `segment`, in [0, num_segments()).
  double SegmentHeading(int segment) const;
  /// This curve followed by `next` (its first point dropped when it equals
  /// this curve's last point within 1e-6 m; otherwise the joint is a new
  /// segment). An empty operand yields the other.
  LaneCurve Concatenated(const LaneCurve& next) const;

 private:
  struct Box {
    double min_x, min_y, max_x, max_y;
  };
  std::vector<Point2> points_;
  std::vector<double> cumulative_m_;      ///< [points]: arc length at each point
  std::vector<Point2> direction_;         ///< [segments]: unit direction of each segment
  std::vector<double> vertex_curvature_;  ///< [points]: see CurvatureAt
  std::vector<Box> blocks_;               ///< [ceil(segments / kBlockSegments)]
};

/// An indexed view of a RoadMap: lane curves and the lane graph by index.
/// Holds copies: the map may go away. Lane indices follow map file order.
class LaneNetwork {
 public:
  LaneNetwork() = default;
  /// Consecutive centreline points closer than 1e-9 m are merged (a log may
  /// repeat a point). Throws InvalidInput, naming the lane, when lane ids are
  /// duplicated, a lane has < 2 distinct or non-finite centreline points, a
  /// width is not finite and > 0, or a left/right/successor id names no lane.
  explicit LaneNetwork(const RoadMap& map);

  int num_lanes() const { return static_cast<int>(curves_.size()); }
  const LaneCurve& curve(int lane) const { return curves_[lane]; }
  double width_m(int lane) const { return widths_m_[lane]; }
  /// Speed limit, or `fallback_mps` when the lane has none.
  double speed_limit_mps(int lane, double fallback_mps) const;
  int left(int lane) const { return left_[lane]; }    ///< -1 when none
  int right(int lane) const { return right_[lane]; }  ///< -1 when none
  const std::vector<int>& successors(int lane) const { return successors_[lane]; }
  /// Lanes that list `lane` as a successor.
  const std::vector<int>& predecessors(int lane) const { return predecessors_[lane]; }
  const std::string& id(int lane) const { return ids_[lane]; }
  /// Index of the lane with this id, or -1.
  int Find(const std::string& id) const;

  /// The lane an agent at `pose` most plausibly drives in: among lanes whose
  /// centreline polyline is within half a width + `slack_m` of the position
  /// (Frenet::distance_m, inclusive) and whose direction at the foot point
  /// is within 60° of the heading (inclusive), the nearest; ties to the lower
  /// index; -1 when none qualifies. Lanes whose bounding box is farther than
  /// the bound are skipped without projecting.
  int LaneOf(const State& pose, double slack_m = 0.5) const;

  /// The nearest-lane locator of the `tpp` lane term, over the same map.
  const LaneLocator& locator() const { return locator_; }

 private:
  std::vector<std::string> ids_;
  std::vector<LaneCurve> curves_;
  std::vector<double> widths_m_;
  std::vector<double> speed_limits_mps_;  ///< NaN when none
  std::vector<int> left_, right_;
  std::vector<std::vector<int>> successors_, predecessors_;
  std::vector<double> box_min_x_, box_min_y_, box_max_x_, box_max_y_;  ///< [lanes]
  std::unordered_map<std::string, int> index_of_;
  LaneLocator locator_;
};

}  // namespace hindsight
