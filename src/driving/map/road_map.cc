#include "driving/map/road_map.h"

#include <algorithm>

namespace hindsight {

int RoadMap::FindLane(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(lanes.size()); ++i)
    if (lanes[i].id == id) return i;
  return -1;
}

LaneLocator::LaneLocator(const RoadMap& map) {
  std::vector<std::vector<Point2>> lines;
  lines.reserve(map.lanes.size());
  for (const auto& lane : map.lanes) {
    lines.push_back(lane.centerline);
    widths_m_.push_back(lane.width_m);
    min_width_m_ = std::min(min_width_m_, lane.width_m);
  }
  index_ = PolylineIndex(std::move(lines));
}

LaneLocator::Nearest LaneLocator::Query(const Point2& p) const {
  const auto n = index_.Query(p);
  if (n.index < 0) return {};
  return {n.index, n.distance_m, widths_m_[n.index]};
}

LaneLocator::Nearest LaneLocator::QueryBruteForce(const Point2& p) const {
  const auto n = index_.QueryBruteForce(p);
  if (n.index < 0) return {};
  return {n.index, n.distance_m, widths_m_[n.index]};
}

}  // namespace hindsight
