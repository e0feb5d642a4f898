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

PolylineIndex::PolylineIndex(std::vector<std::vector<Point2>> polylines, double cell_m)
    : polylines_(std::move(polylines)), cell_m_(cell_m) {
  HINDSIGHT_CHECK(cell_m_ > 0);
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  for (int i = 0; i < static_cast<int>(polylines_.size()); ++i) {
    const auto& pl = polylines_[i];
    HINDSIGHT_CHECK(!pl.empty());
    if (pl.size() == 1) segments_.push_back({pl[0], pl[0], i});
    for (std::size_t k = 0; k + 1 < pl.size(); ++k) segments_.push_back({pl[k], pl[k + 1], i});
    for (const auto& q : pl) {
      min_x = std::min(min_x, q.x_m), max_x = std::max(max_x, q.x_m);
      min_y = std::min(min_y, q.y_m), max_y = std::max(max_y, q.y_m);
    }
  }
  if (segments_.empty()) return;
  origin_x_ = min_x;
  origin_y_ = min_y;
  nx_ = static_cast<long>(std::floor((max_x - min_x) / cell_m_)) + 1;
  ny_ = static_cast<long>(std::floor((max_y - min_y) / cell_m_)) + 1;
  // A very spread-out map would need a huge grid: coarsen until it is modest.
  while (nx_ * ny_ > 4'000'000) {
    cell_m_ *= 2;
    nx_ = static_cast<long>(std::floor((max_x - min_x) / cell_m_)) + 1;
    ny_ = static_cast<long>(std::floor((max_y - min_y) / cell_m_)) + 1;
  }
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx_ * ny_));
  auto cell_of = [&](double v, double origin, long n) {
    return std::clamp(static_cast<long>(std::floor((v - origin) / cell_m_)), 0L, n - 1);
  };
  for (int s = 0; s < static_cast<int>(segments_.size()); ++s) {
    const auto& seg = segments_[s];
    const long x0 = cell_of(std::min(seg.a.x_m, seg.b.x_m), origin_x_, nx_);
    const long x1 = cell_of(std::max(seg.a.x_m, seg.b.x_m), origin_x_, nx_);
    const long y0 = cell_of(std::min(seg.a.y_m, seg.b.y_m), origin_y_, ny_);
    const long y1 = cell_of(std::max(seg.a.y_m, seg.b.y_m), origin_y_, ny_);
    for (long y = y0; y <= y1; ++y)
      for (long x = x0; x <= x1; ++x) cells[static_cast<std::size_t>(y * nx_ + x)].push_back(s);
  }
  cell_start_.resize(cells.size() + 1, 0);
  for (std::size_t c = 0; c < cells.size(); ++c) cell_start_[c + 1] = cell_start_[c] + cells[c].size();
  cell_segments_.reserve(cell_start_.back());
  for (const auto& c : cells) cell_segments_.insert(cell_segments_.end(), c.begin(), c.end());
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
  // Cell of p, possibly outside the grid.
  const double fx = std::floor((p.x_m - origin_x_) / cell_m_);
  const double fy = std::floor((p.y_m - origin_y_) / cell_m_);
  // Far outside the grid (or non-finite): the scan is as good as anything.
  if (!(std::abs(fx) < 1e7 && std::abs(fy) < 1e7)) return QueryBruteForce(p);
  const long cx = static_cast<long>(fx), cy = static_cast<long>(fy);
  // Rings closer than the grid hold nothing: start at the first that touches it.
  const long gap_x = cx < 0 ? -cx : (cx >= nx_ ? cx - (nx_ - 1) : 0);
  const long gap_y = cy < 0 ? -cy : (cy >= ny_ ? cy - (ny_ - 1) : 0);
  const long first_ring = std::max(gap_x, gap_y);
  const long last_ring = std::max({cx, nx_ - 1 - cx, cy, ny_ - 1 - cy});
  Nearest best{-1, std::numeric_limits<double>::infinity()};
  auto visit_cell = [&](long x, long y) {
    if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return;
    const std::size_t c = static_cast<std::size_t>(y * nx_ + x);
    for (std::size_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const auto& seg = segments_[cell_segments_[k]];
      const double d = ProjectOnSegment(p, seg.a, seg.b).distance_m;
      if (d < best.distance_m || (d == best.distance_m && seg.polyline < best.index)) {
        best = {seg.polyline, d};
      }
    }
  };
  for (long r = first_ring; r <= last_ring; ++r) {
    // Rings 0..r-1 are done: every segment not yet seen lies wholly outside
    // the block of cells of Chebyshev radius r - 1 around p's cell, so at
    // least (r - 1) * cell_m from p. Stop once nothing unseen can win or tie.
    if (best.index >= 0 && best.distance_m < static_cast<double>(r - 1) * cell_m_) break;
    if (r == 0) {
      visit_cell(cx, cy);
      continue;
    }
    for (long x = cx - r; x <= cx + r; ++x) {
      visit_cell(x, cy - r);
      visit_cell(x, cy + r);
    }
    for (long y = cy - r + 1; y <= cy + r - 1; ++y) {
      visit_cell(cx - r, y);
      visit_cell(cx + r, y);
    }
  }
  return best;
}

}  // namespace hindsight
