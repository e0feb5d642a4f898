// Internal to the traffic module: the facts about a map that the traffic
// rules precompute once per world (docs/traffic.md describes the rules).
#pragma once

#include <vector>

#include "driving/map/lane_geometry.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

/// Axis-aligned bounding box of a lane centreline (m).
struct LaneBox {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  /// Whether p is within `margin_m` of the box.
  bool Near(const Point2& p, double margin_m) const {
    return p.x_m >= min_x - margin_m && p.x_m <= max_x + margin_m && p.y_m >= min_y - margin_m &&
           p.y_m <= max_y + margin_m;
  }
};

struct TrafficWorld::Topology {
  /// Builds every field from the network (O(segment pairs of lanes whose
  /// boxes overlap)).
  explicit Topology(const LaneNetwork& network);

  std::vector<std::vector<ConflictPoint>> conflicts;  ///< [lanes], by increasing s_m
  std::vector<double> give_way_s_m;  ///< [lanes]: the give-way line, NaN without conflicts
  std::vector<int> turn_rank;        ///< [lanes]: 0 straight (<= 30° heading change), 1 turn
  std::vector<char> ends;            ///< [lanes]: the lane ends while a neighbour continues
  std::vector<double> end_s_m;       ///< [lanes]: where an ending lane's obstacle stands
  std::vector<double> length_m;      ///< [lanes]
  std::vector<LaneBox> box;          ///< [lanes]
  bool any_conflicts = false;
};

/// Whether lane `next` starts within 1 m of the end of lane `lane`.
bool RunsOnInto(const LaneNetwork& network, int lane, int next);

}  // namespace hindsight
