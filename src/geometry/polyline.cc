#include "geometry/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
    if (pl.size() == 1) segments_.push_back({pl[0], pl[0], i});
    for (std::size_t k = 0; k + 1 < pl.size(); ++k) segments_.push_back({pl[k], pl[k + 1], i});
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
  // Keep the precomputation (cells x segments) modest: coarser cells only make
  // the per-cell lists longer, never the answer wrong.
  while (static_cast<double>(nx_) * ny_ * segments_.size() > 2e7 && nx_ * ny_ > 1) {
    cell_m_ *= 2;
    nx_ = cells_along(span_x);
    ny_ = cells_along(span_y);
  }
  const std::size_t num_segments = segments_.size();
  std::vector<double> box(4 * num_segments);  // segment bounding boxes
  for (std::size_t s = 0; s < num_segments; ++s) {
    const auto& seg = segments_[s];
    box[4 * s + 0] = std::min(seg.a.x_m, seg.b.x_m);
    box[4 * s + 1] = std::min(seg.a.y_m, seg.b.y_m);
    box[4 * s + 2] = std::max(seg.a.x_m, seg.b.x_m);
    box[4 * s + 3] = std::max(seg.a.y_m, seg.b.y_m);
  }
  cell_start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
  for (long cy = 0; cy < ny_; ++cy) {
    for (long cx = 0; cx < nx_; ++cx) {
      const double x0 = origin_x_ + cx * cell_m_, x1 = x0 + cell_m_;
      const double y0 = origin_y_ + cy * cell_m_, y1 = y0 + cell_m_;
      // U: for every point of the cell some segment is at most this far (the
      // distance to a segment is convex, so its maximum over the cell is at a corner).
      double upper = std::numeric_limits<double>::infinity();
      for (const auto& seg : segments_) {
        double worst = 0.0;
        for (const Point2 corner : {Point2{x0, y0}, Point2{x1, y0}, Point2{x0, y1}, Point2{x1, y1}})
          worst = std::max(worst, ProjectOnSegment(corner, seg.a, seg.b).distance_m);
        upper = std::min(upper, worst);
      }
      // A segment whose bounding box is farther than U from the cell can be
      // nearest to no point of it (its true distance is at least as large).
      for (std::size_t s = 0; s < num_segments; ++s) {
        if (RectRectDistance(x0, y0, x1, y1, box[4 * s], box[4 * s + 1], box[4 * s + 2],
                             box[4 * s + 3]) <= upper) {
          cell_segments_.push_back(static_cast<int>(s));
        }
      }
      cell_start_[static_cast<std::size_t>(cy * nx_ + cx) + 1] = cell_segments_.size();
    }
  }
}

PolylineIndex::Nearest PolylineIndex::QueryBruteForce(const Point2& p) const {
  Nearest best{-1, std::numeric_limits<double>::infinity()};
  for (const auto& seg : segments_) {
    const double d = ProjectOnSegment(p, seg.a, seg.b).distance_m;
    if (d < best.distance_m || (d == best.distance_m && seg.polyline < best.index)) {
      best = {seg.polyline, d};
    }
  }
  if (best.index < 0) best.distance_m = 0.0;
  return best;
}

PolylineIndex::Nearest PolylineIndex::Query(const Point2& p) const {
  if (segments_.empty()) return {};
  const double fx = std::floor((p.x_m - origin_x_) / cell_m_);
  const double fy = std::floor((p.y_m - origin_y_) / cell_m_);
  if (!(fx >= 0 && fy >= 0 && fx < static_cast<double>(nx_) && fy < static_cast<double>(ny_))) {
    return QueryBruteForce(p);  // outside the grid (or not finite)
  }
  const std::size_t c = static_cast<std::size_t>(static_cast<long>(fy) * nx_ + static_cast<long>(fx));
  Nearest best{-1, std::numeric_limits<double>::infinity()};
  for (std::size_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const auto& seg = segments_[cell_segments_[k]];
    const double d = ProjectOnSegment(p, seg.a, seg.b).distance_m;
    if (d < best.distance_m || (d == best.distance_m && seg.polyline < best.index)) {
      best = {seg.polyline, d};
    }
  }
  HINDSIGHT_CHECK(best.index >= 0);
  return best;
}

}  // namespace hindsight
