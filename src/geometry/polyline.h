// Polylines and nearest-polyline queries.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/types.h"

namespace hindsight {

/// Closest point of segment [a, b] to p (clamped at the ends) and its distance.
struct SegmentProjection {
  double distance_m = 0.0;
  double t = 0.0;  ///< in [0, 1]: where along [a, b] the closest point lies
};
SegmentProjection ProjectOnSegment(const Point2& p, const Point2& a, const Point2& b);

/// Distance (m) from p to a polyline of >= 1 points (segments clamped at their
/// ends; a single point is a degenerate polyline).
double DistanceToPolyline(const Point2& p, std::span<const Point2> polyline);

/// Answers "which polyline of a fixed set is nearest to p" quickly, with a
/// uniform grid over their segments. The answer is exact: the same index and
/// distance as a scan over every segment, ties going to the lowest polyline
/// index.
class PolylineIndex {
 public:
  struct Nearest {
    int index = -1;          ///< polyline index, -1 when the set is empty
    double distance_m = 0.0;
  };

  PolylineIndex() = default;
  /// `cell_m` is the grid spacing; the default suits road lanes.
  explicit PolylineIndex(std::vector<std::vector<Point2>> polylines, double cell_m = 8.0);

  Nearest Query(const Point2& p) const;
  /// Reference answer by scanning every segment (tests and oracles).
  Nearest QueryBruteForce(const Point2& p) const;
  bool empty() const { return polylines_.empty(); }

 private:
  struct Segment {
    Point2 a, b;
    int polyline;
  };
  std::vector<std::vector<Point2>> polylines_;
  std::vector<Segment> segments_;
  double cell_m_ = 8.0;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  long nx_ = 0, ny_ = 0;
  std::vector<std::size_t> cell_start_;  // CSR: cell -> [start, end) in cell_segments_
  std::vector<int> cell_segments_;
};

}  // namespace hindsight
