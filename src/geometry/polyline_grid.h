// The raw layout of a PolylineIndex (geometry/polyline.h), for vectorised
// nearest-polyline queries (driving/reward/lane_kernel.h). Plain data only, and no
// C++ library header: per-instruction-set translation units include it, and
// an inline function or template instantiated there could be picked by the
// linker for code that runs on any CPU.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hindsight {

/// A segment a -> a + v of polyline `polyline`, with 1/|v|² precomputed (0
/// for a point). Its squared distance to p, clamped at the ends, is
///   w = p - a;  t = ((w.x·v.x + w.y·v.y) · inv_len2) clamped to [0, 1];
///   d = w - t·v;  d² = d.x·d.x + d.y·d.y
/// in this order of IEEE operations, without fused multiply-adds: every
/// query of the project computes it so, and so agrees on ties exactly.
struct PolylineSegment {
  double ax, ay, vx, vy, inv_len2;
  std::int32_t polyline;  ///< index of the polyline it belongs to
  std::int32_t id;        ///< index in PolylineGrid::segments
};

/// The index: every segment in order, and a uniform grid of cells whose
/// lists hold every segment that can be nearest to a point of the cell.
/// A point p falls in cell (floor(fx), floor(fy)), fx = (p.x - origin_x) ·
/// inv_cell (likewise fy); a point outside [0, nx) x [0, ny), or in a cell
/// with scan[c] set, is answered by scanning every segment. A cell's list is
/// empty exactly when scan[c] is set.
struct PolylineGrid {
  const PolylineSegment* segments = nullptr;
  std::size_t num_segments = 0;
  double origin_x = 0.0, origin_y = 0.0, inv_cell = 0.0;
  long nx = 0, ny = 0;
  const std::size_t* cell_start = nullptr;  ///< [nx·ny + 1]: cell c is [start[c], start[c+1])
  const PolylineSegment* cell_segments = nullptr;
  std::size_t num_cell_segments = 0;
  const std::uint8_t* cell_scan = nullptr;  ///< [nx·ny]
};

}  // namespace hindsight
