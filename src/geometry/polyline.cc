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

PolylineIndex::Segment PolylineIndex::Segment::Of(const Point2& a, const Point2& b, int polyline) {
  const double vx = b.x_m - a.x_m, vy = b.y_m - a.y_m;
  const double len2 = vx * vx + vy * vy;
  return {a.x_m, a.y_m, vx, vy, len2 > 0 ? 1.0 / len2 : 0.0, polyline};
}

// Squared distance from p to the segment, clamped at its ends. Both queries
// compare these (not their square roots), with this one formula, so they
// agree on ties exactly.
inline double PolylineIndex::Segment::DistanceSquared(const Point2& p) const {
  const double wx = p.x_m - ax, wy = p.y_m - ay;
  double t = (wx * vx + wy * vy) * inv_len2;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  const double dx = wx - t * vx, dy = wy - t * vy;
  return dx * dx + dy * dy;
}

namespace {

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
    if (pl.size() == 1) segments_.push_back(Segment::Of(pl[0], pl[0], i));
    for (std::size_t k = 0; k + 1 < pl.size(); ++k)
      segments_.push_back(Segment::Of(pl[k], pl[k + 1], i));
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
  const double half_diagonal = cell_m_ * std::numbers::sqrt2 / 2;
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
  // Pass 1: U_c = (distance from the cell centre to its nearest segment) + half
  // the cell diagonal bounds the nearest distance of every point of the cell.
  std::vector<double> upper(num_cells, std::numeric_limits<double>::infinity());
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto [x0, x1] = cell_range(box[4 * s], box[4 * s + 2], origin_x_, nx_);
    const auto [y0, y1] = cell_range(box[4 * s + 1], box[4 * s + 3], origin_y_, ny_);
    for (long cy = y0; cy <= y1; ++cy) {
      for (long cx = x0; cx <= x1; ++cx) {
        const Point2 centre{origin_x_ + (cx + 0.5) * cell_m_, origin_y_ + (cy + 0.5) * cell_m_};
        double& u = upper[static_cast<std::size_t>(cy * nx_ + cx)];
        u = std::min(u, std::sqrt(segments_[s].DistanceSquared(centre)) + half_diagonal);
      }
    }
  }
  // Pass 2: a segment whose bounding box is farther than U_c from cell c can be
  // nearest to no point of it. A cell with U_c > reach might need segments
  // that pass 1 never showed it: it keeps no list and is answered by the scan.
  std::vector<std::vector<int>> lists(num_cells);
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto [x0, x1] = cell_range(box[4 * s], box[4 * s + 2], origin_x_, nx_);
    const auto [y0, y1] = cell_range(box[4 * s + 1], box[4 * s + 3], origin_y_, ny_);
    for (long cy = y0; cy <= y1; ++cy) {
      for (long cx = x0; cx <= x1; ++cx) {
        const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
        if (!(upper[c] <= reach)) continue;
        const double cx0 = origin_x_ + cx * cell_m_, cy0 = origin_y_ + cy * cell_m_;
        if (RectRectDistance(cx0, cy0, cx0 + cell_m_, cy0 + cell_m_, box[4 * s], box[4 * s + 1],
                             box[4 * s + 2], box[4 * s + 3]) <= upper[c] + kSlackM) {
          lists[c].push_back(static_cast<int>(s));
        }
      }
    }
  }
  inv_cell_m_ = 1.0 / cell_m_;
  cell_start_.assign(num_cells + 1, 0);
  cell_scan_.assign(num_cells, 0);
  for (std::size_t c = 0; c < num_cells; ++c) {
    cell_scan_[c] = !(upper[c] <= reach);
    cell_start_[c + 1] = cell_start_[c] + lists[c].size();
  }
  cell_segments_.reserve(cell_start_.back());
  for (const auto& l : lists)
    for (int s : l) cell_segments_.push_back(segments_[s]);
}

PolylineIndex::Nearest PolylineIndex::QueryBruteForce(const Point2& p) const {
  int best_index = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const auto& seg : segments_) {
    const double d2 = seg.DistanceSquared(p);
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
    const double d2 = seg.DistanceSquared(p);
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
