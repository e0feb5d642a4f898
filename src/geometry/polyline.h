// Polylines and nearest-polyline queries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.h"
#include "geometry/polyline_grid.h"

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

/// Answers "which polyline of a fixed set is nearest to p" quickly and
/// exactly: the same index and distance as a scan over every segment, ties
/// going to the lowest polyline index.
///
/// A uniform grid covers the polylines' bounding box plus a margin; each cell
/// keeps only the segments that can be nearest to some point of the cell
/// (those whose bounding box lies within U of the cell, U = the smallest over
/// segments of the largest distance from a cell corner: distance to a segment
/// is convex, so U bounds the nearest distance over the cell), so a query
/// scans a handful of segments. Points outside the grid, or in cells far from every polyline,
/// fall back to the full scan. Building costs O(segments x cells within the
/// margin of a segment).
class PolylineIndex {
 public:
  struct Nearest {
    int index = -1;  ///< polyline index, -1 when the set is empty
    double distance_m = 0.0;
  };

  PolylineIndex() = default;
  /// `cell_m` is the grid spacing (m), coarsened automatically for very large
  /// sets; `margin_m` how far beyond the polylines the grid reaches.
  explicit PolylineIndex(std::vector<std::vector<Point2>> polylines, double cell_m = 1.5,
                         double margin_m = 8.0);

  Nearest Query(const Point2& p) const;
  /// Reference answer by scanning every segment (tests and oracles).
  Nearest QueryBruteForce(const Point2& p) const;
  bool empty() const { return segments_.empty(); }
  /// The raw layout, for vectorised queries; valid while this index lives.
  PolylineGrid grid() const;

 private:
  using Segment = PolylineSegment;
  std::vector<Segment> segments_;
  double cell_m_ = 1.5;
  double inv_cell_m_ = 1.0 / 1.5;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  long nx_ = 0, ny_ = 0;
  std::vector<std::size_t> cell_start_;  // CSR: cell c -> [start[c], start[c+1]) in cell_segments_
  std::vector<Segment> cell_segments_;   // copies of the segments, nearest the cell's centre first
  std::vector<std::uint8_t> cell_scan_;  // 1: the cell is answered by the full scan
};

}  // namespace hindsight
