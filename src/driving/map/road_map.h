// The road map of a scene: lanes as centreline polylines (docs/method.md §4.1 `map`).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/polyline.h"

namespace hindsight {

/// One lane. Fields mirror `map.lanes[i]` of hindsight.deployment/1.
struct Lane {
  std::string id;
  std::vector<Point2> centerline;         ///< world frame, >= 1 point
  double width_m = 3.6;                   ///< full lane width
  std::optional<std::string> left;        ///< id of the lane to the left, if any
  std::optional<std::string> right;       ///< id of the lane to the right, if any
  std::vector<std::string> successors;    ///< ids of lanes this one flows into
  std::optional<double> speed_limit_mps;  ///< absent when unknown

  bool operator==(const Lane&) const = default;
};

/// The lanes of a scene, in file order (the order breaks nearest-lane ties).
struct RoadMap {
  std::vector<Lane> lanes;

  /// Index of the lane with this id, or -1.
  int FindLane(const std::string& id) const;
  bool operator==(const RoadMap&) const = default;
};

/// Nearest-lane queries over a RoadMap (docs/method.md §4.2 `lane` term): the lane
/// whose centreline polyline is nearest, ties to the first in file order.
/// Holds a copy of the geometry: the map may go away.
class LaneLocator {
 public:
  struct Nearest {
    int lane = -1;            ///< lane index; -1 when the map has no lanes
    double distance_m = 0.0;  ///< distance from the query point to that centreline
    double width_m = 0.0;     ///< that lane's width
  };

  LaneLocator() = default;
  explicit LaneLocator(const RoadMap& map);
  Nearest Query(const Point2& p) const;
  /// The same answer by scanning every segment (the exact oracle's path).
  Nearest QueryBruteForce(const Point2& p) const;
  bool empty() const { return index_.empty(); }
  /// The index's raw layout (polyline i is lane i), for vectorised queries
  /// (driving/reward/lane_kernel.h); valid while this locator lives.
  PolylineGrid grid() const { return index_.grid(); }
  /// Lane widths by lane index, [lanes].
  const double* widths_m() const { return widths_m_.data(); }
  /// The narrowest lane's width (+inf without lanes).
  double min_width_m() const { return min_width_m_; }

 private:
  PolylineIndex index_;
  std::vector<double> widths_m_;
  double min_width_m_ = std::numeric_limits<double>::infinity();
};

}  // namespace hindsight
