#include "geometry/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/error.h"

namespace hindsight {

SegmentProjection ProjectOnSegment(const Point2& p, const Point2& a, const Point2& b) {
  const double vx = b.x_m - a.x_m, vy = b.y_m - a.y_m;
  const double wx = p.x_m - a.x_m, wy = p.y_m - a.y_m;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? (wx * vx + wy * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = wx - t * vx, dy = wy - t * vy;
  return {std::sqrt(dx * dx + dy * dy), t};
}

double DistanceToPolyline(const Point2& p, std::span<const Point2> polyline) {
  HINDSIGHT_CHECK(!polyline.empty());
  if (polyline.size() == 1) return ProjectOnSegment(p, polyline[0], polyline[0]).distance_m;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    best = std::min(best, ProjectOnSegment(p, polyline[i], polyline[i + 1]).distance_m);
  }
  return best;
}

namespace {

PolylineSegment SegmentOf(const Point2& a, const Point2& b, int polyline, std::size_t id) {
  const double vx = b.x_m - a.x_m, vy = b.y_m - a.y_m;
  const double len2 = vx * vx + vy * vy;
  return {
      a.x_m, a.y_m, vx, vy, len2 > 0 ? 1.0 / len2 : 0.0, polyline, static_cast<std::int32_t>(id)};
}

// Squared distance from p to the segment, clamped at its ends, by the
// formula of PolylineSegment. Every query compares these (not their square
// roots), so they agree on ties exactly.
inline double DistanceSquared(const PolylineSegment& s, const Point2& p) {
  const double wx = p.x_m - s.ax, wy = p.y_m - s.ay;
  double t = (wx * s.vx + wy * s.vy) * s.inv_len2;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  const double dx = wx - t * s.vx, dy = wy - t * s.vy;
  return dx * dx + dy * dy;
}

// Distance between two axis-aligned rectangles (0 when they touch).
double RectRectDistance(double ax0, double ay0, double ax1, double ay1, double bx0, double by0,
                        double bx1, double by1) {
  const double dx = std::max({bx0 - ax1, 0.0, ax0 - bx1});
  const double dy = std::max({by0 - ay1, 0.0, ay0 - by1});
  return std::sqrt(dx * dx + dy * dy);
}

}  // namespace

PolylineIndex::PolylineIndex(std::vector<std::vector<Point2>> polylines, double cell_m,
                             double margin_m)
    : cell_m_(cell_m) {
  HINDSIGHT_CHECK(cell_m_ > 0 && margin_m >= 0);
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  for (int i = 0; i < static_cast<int>(polylines.size()); ++i) {
    const auto& pl = polylines[i];
    HINDSIGHT_CHECK(!pl.empty());
    if (pl.size() == 1) segments_.push_back(SegmentOf(pl[0], pl[0], i, segments_.size()));
    for (std::size_t k = 0; k + 1 < pl.size(); ++k)
      segments_.push_back(SegmentOf(pl[k], pl[k + 1], i, segments_.size()));
    for (const auto& q : pl) {
      min_x = std::min(min_x, q.x_m), max_x = std::max(max_x, q.x_m);
      min_y = std::min(min_y, q.y_m), max_y = std::max(max_y, q.y_m);
    }
  }
  if (segments_.empty()) return;
  origin_x_ = min_x - margin_m;
  origin_y_ = min_y - margin_m;
  const double span_x = max_x - min_x + 2 * margin_m, span_y = max_y - min_y + 2 * margin_m;
  auto cells_along = [&](double span) { return static_cast<long>(std::floor(span / cell_m_)) + 1; };
  nx_ = cells_along(span_x);
  ny_ = cells_along(span_y);
  // Keep the grid modest for very spread-out sets: coarser cells only make the
  // per-cell lists longer, never the answer wrong.
  while (static_cast<double>(nx_) * static_cast<double>(ny_) > 2.5e5) {
    cell_m_ *= 2;
    nx_ = cells_along(span_x);
    ny_ = cells_along(span_y);
  }
  // Lists also hold segments up to kSlackM beyond the bound, so that a point
  // rounded into a neighbouring cell is still answered exactly.
  constexpr double kSlackM = 1e-6;
  const std::size_t num_segments = segments_.size();
  const std::size_t num_cells = static_cast<std::size_t>(nx_ * ny_);
  // Each segment only looks at the cells within `reach` of its bounding box.
  const double reach = std::max(margin_m, 2 * cell_m_);
  auto cell_range = [&](double lo, double hi, double origin, long n) {
    const long a = static_cast<long>(std::floor((lo - reach - origin) / cell_m_));
    const long b = static_cast<long>(std::floor((hi + reach - origin) / cell_m_));
    return std::pair<long, long>{std::clamp(a, 0L, n - 1), std::clamp(b, 0L, n - 1)};
  };
  std::vector<double> box(4 * num_segments);  // segment bounding boxes
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto& seg = segments_[s];
    box[4 * s + 0] = std::min(seg.ax, seg.ax + seg.vx);
    box[4 * s + 1] = std::min(seg.ay, seg.ay + seg.vy);
    box[4 * s + 2] = std::max(seg.ax, seg.ax + seg.vx);
    box[4 * s + 3] = std::max(seg.ay, seg.ay + seg.vy);
  }
  // Pass 1: U_c, a bound of the nearest distance over every point of cell c:
  // the distance to one segment is convex, so over the cell it is largest at
  // a corner, and U_c = min over segments of the largest corner distance
  // bounds the nearest distance everywhere in the cell. Squared distances at
  // the grid's vertices, a square root a cell at the end.
  std::vector<double> upper(num_cells, std::numeric_limits<double>::infinity());
  std::vector<double> corner;  // one segment's squared distances at the vertices of its range
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto [x0, x1] = cell_range(box[4 * s], box[4 * s + 2], origin_x_, nx_);
    const auto [y0, y1] = cell_range(box[4 * s + 1], box[4 * s + 3], origin_y_, ny_);
    const long vx = x1 - x0 + 2;  // vertices per row
    corner.resize(static_cast<std::size_t>(vx * (y1 - y0 + 2)));
    for (long y = y0; y <= y1 + 1; ++y) {
      double* out = corner.data() + (y - y0) * vx;
      const double py = origin_y_ + y * cell_m_;
      for (long x = x0; x <= x1 + 1; ++x)
        out[x - x0] = DistanceSquared(segments_[s], {origin_x_ + x * cell_m_, py});
    }
    for (long cy = y0; cy <= y1; ++cy) {
      double* row = upper.data() + static_cast<std::size_t>(cy * nx_);
      const double* lo = corner.data() + (cy - y0) * vx;
      const double* hi = lo + vx;
      for (long cx = x0; cx <= x1; ++cx) {
        const long i = cx - x0;
        const double d2 = std::max(std::max(lo[i], lo[i + 1]), std::max(hi[i], hi[i + 1]));
        row[cx] = std::min(row[cx], d2);
      }
    }
  }
  for (double& u : upper) u = std::sqrt(u);
  // Pass 2: a segment whose bounding box is farther than U_c from cell c can be
  // nearest to no point of it. A cell with U_c > reach might need segments
  // that pass 1 never showed it: it keeps no list and is answered by the scan.
  // The (cell, segment) pairs go into the lists by a counting sort on the
  // cell; each list is then ordered for the lane kernel (below).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  cell_start_.assign(num_cells + 1, 0);
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto [x0, x1] = cell_range(box[4 * s], box[4 * s + 2], origin_x_, nx_);
    const auto [y0, y1] = cell_range(box[4 * s + 1], box[4 * s + 3], origin_y_, ny_);
    for (long cy = y0; cy <= y1; ++cy) {
      const double cy0 = origin_y_ + cy * cell_m_;
      for (long cx = x0; cx <= x1; ++cx) {
        const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
        if (!(upper[c] <= reach)) continue;
        const double cx0 = origin_x_ + cx * cell_m_;
        // Each axis gap alone bounds the distance from below: most pairs end here.
        const double bound = upper[c] + kSlackM;
        if (box[4 * s] - (cx0 + cell_m_) > bound || cx0 - box[4 * s + 2] > bound ||
            box[4 * s + 1] - (cy0 + cell_m_) > bound || cy0 - box[4 * s + 3] > bound)
          continue;
        if (RectRectDistance(cx0, cy0, cx0 + cell_m_, cy0 + cell_m_, box[4 * s], box[4 * s + 1],
                             box[4 * s + 2], box[4 * s + 3]) <= bound) {
          pairs.emplace_back(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(s));
          ++cell_start_[c + 1];
        }
      }
    }
  }
  inv_cell_m_ = 1.0 / cell_m_;
  cell_scan_.assign(num_cells, 0);
  for (std::size_t c = 0; c < num_cells; ++c) {
    cell_scan_[c] = !(upper[c] <= reach);
    cell_start_[c + 1] += cell_start_[c];
  }
  cell_segments_.resize(pairs.size());
  std::vector<std::size_t> next(cell_start_.begin(), cell_start_.end() - 1);
  for (const auto& [c, s] : pairs) cell_segments_[next[c]++] = segments_[s];
  // Each list nearest to the cell's centre first (ties by index): a query's
  // answer does not depend on the order, and a vectorised query that stops
  // early (driving/reward/lane_kernel.h) stops more often.
  for (std::size_t c = 0; c < num_cells; ++c) {
    const auto first = cell_segments_.begin() + static_cast<std::ptrdiff_t>(cell_start_[c]);
    const auto last = cell_segments_.begin() + static_cast<std::ptrdiff_t>(cell_start_[c + 1]);
    if (last - first < 2) continue;
    const long cy = static_cast<long>(c) / nx_, cx = static_cast<long>(c) % nx_;
    const Point2 centre{origin_x_ + (cx + 0.5) * cell_m_, origin_y_ + (cy + 0.5) * cell_m_};
    std::sort(first, last, [&](const Segment& a, const Segment& b) {
      const double da = DistanceSquared(a, centre), db = DistanceSquared(b, centre);
      return da < db || (da == db && a.id < b.id);
    });
  }
}

PolylineGrid PolylineIndex::grid() const {
  PolylineGrid g;
  g.segments = segments_.data();
  g.num_segments = segments_.size();
  g.origin_x = origin_x_, g.origin_y = origin_y_, g.inv_cell = inv_cell_m_;
  g.nx = nx_, g.ny = ny_;
  g.cell_start = cell_start_.data();
  g.cell_segments = cell_segments_.data();
  g.num_cell_segments = cell_segments_.size();
  g.cell_scan = cell_scan_.data();
  return g;
}

PolylineIndex::Nearest PolylineIndex::QueryBruteForce(const Point2& p) const {
  int best_index = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const auto& seg : segments_) {
    const double d2 = DistanceSquared(seg, p);
    if (d2 < best_d2 || (d2 == best_d2 && seg.polyline < best_index)) {
      best_d2 = d2;
      best_index = seg.polyline;
    }
  }
  if (best_index < 0) return {};
  return {best_index, std::sqrt(best_d2)};
}

PolylineIndex::Nearest PolylineIndex::Query(const Point2& p) const {
  if (segments_.empty()) return {};
  // Multiplying by the inverse may put a point within rounding of a cell
  // border into the neighbouring cell: the lists carry a slack for that.
  const double fx = (p.x_m - origin_x_) * inv_cell_m_;
  const double fy = (p.y_m - origin_y_) * inv_cell_m_;
  if (!(fx >= 0 && fy >= 0 && fx < static_cast<double>(nx_) && fy < static_cast<double>(ny_))) {
    return QueryBruteForce(p);  // outside the grid (or not finite)
  }
  const std::size_t c =
      static_cast<std::size_t>(static_cast<long>(fy) * nx_ + static_cast<long>(fx));
  if (cell_scan_[c]) return QueryBruteForce(p);
  // Squared distances in the loop; one square root for the winner.
  int best_index = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const Segment& seg = cell_segments_[k];
    const double d2 = DistanceSquared(seg, p);
    if (d2 < best_d2 || (d2 == best_d2 && seg.polyline < best_index)) {
      best_d2 = d2;
      best_index = seg.polyline;
    }
  }
  const Nearest best{best_index, std::sqrt(best_d2)};
  HINDSIGHT_CHECK(best.index >= 0);
  return best;
}

}  // namespace hindsight
