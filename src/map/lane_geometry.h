// Lane geometry: arc-length (Frenet) coordinates along a lane centreline and
// an indexed view of a RoadMap's lane graph (neighbours, successors), for the
// drivers, the planner and the predictors.
#pragma once

#include <vector>

#include "core/types.h"
#include "map/road_map.h"

namespace hindsight {

/// Arc-length parametrisation of a polyline (a lane centreline, or a route
/// made of several). s runs from 0 at the first point to length_m() at the
/// last; lateral offsets are positive to the LEFT of the direction of travel.
/// Beyond either end the curve continues along its end segment, so s may be
/// negative or exceed length_m() (agents that run off a lane stay defined).
class LaneCurve {
 public:
  LaneCurve() = default;
  /// Throws InvalidInput unless `points` has >= 2 points and every
  /// consecutive pair is distinct (> 1e-9 m apart).
  explicit LaneCurve(std::vector<Point2> points);

  /// Frenet coordinates of a point.
  struct Frenet {
    double s_m = 0.0;        ///< arc length of the foot point (extended past the ends)
    double lateral_m = 0.0;  ///< signed offset, + left of the direction of travel
    int segment = 0;         ///< index of the segment the foot lies on
  };

  double length_m() const { return cumulative_m_.empty() ? 0.0 : cumulative_m_.back(); }
  const std::vector<Point2>& points() const { return points_; }
  bool empty() const { return points_.empty(); }

  /// Nearest point of the curve (ties to the lower segment); s extended
  /// linearly past the ends when the foot falls beyond them.
  Frenet Project(const Point2& p) const;
  /// The point at arc length s (extrapolated past the ends) offset by
  /// `lateral_m` along the left normal.
  Point2 PointAt(double s_m, double lateral_m = 0.0) const;
  /// Direction of travel at arc length s (rad; the heading of the segment
  /// containing s, clamped to the end segments).
  double HeadingAt(double s_m) const;
  /// Signed curvature at s (1/m, + for a left turn), from the heading change
  /// between the neighbouring segments; 0 on a straight polyline.
  double CurvatureAt(double s_m) const;
  /// This curve followed by `next` (its first point dropped when it equals
  /// this curve's last point within 1e-6 m).
  LaneCurve Concatenated(const LaneCurve& next) const;

 private:
  int SegmentAt(double s_m) const;
  std::vector<Point2> points_;
  std::vector<double> cumulative_m_;  ///< [points]: arc length at each point
};

/// An indexed view of a RoadMap: lane curves and the lane graph by index.
/// Holds copies: the map may go away. Lane indices follow map file order.
class LaneNetwork {
 public:
  LaneNetwork() = default;
  /// Throws InvalidInput when a lane has < 2 distinct centreline points or a
  /// left/right/successor id names no lane.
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
  /// centreline is within half a width (+ `slack_m`) and whose direction is
  /// within 60° of the heading, the nearest; -1 when none qualifies.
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
  LaneLocator locator_;
};

}  // namespace hindsight
