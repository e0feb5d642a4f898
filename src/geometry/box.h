// Oriented boxes and their signed separating-axis gap (docs/method.md §4.2).
#pragma once

#include <array>

#include "core/types.h"

namespace hindsight {

/// A rectangle in the world frame: centre, heading (rad) of its length axis,
/// and half extents along (half_length_m) and across (half_width_m) it.
struct OrientedBox {
  Point2 center;
  double heading_rad = 0.0;
  double half_length_m = 0.0;
  double half_width_m = 0.0;

  static OrientedBox FromState(const State& s, const BoxSize& size) {
    return {s.position(), s.heading_rad, 0.5 * size.length_m, 0.5 * size.width_m};
  }
  /// Corners counter-clockwise, starting front-left.
  std::array<Point2, 4> Corners() const;
};

/// Signed separating-axis gap of two oriented boxes, metres:
///   d = max over the four box axes u of ( |(c_b - c_a)·u| - r_a(u) - r_b(u) ),
/// r(u) a box's half-extent projected on u. Positive when the boxes are apart
/// (a lower bound of the Euclidean distance: corner to corner it is smaller),
/// minus the smallest penetration depth over the four axes when they overlap.
/// Symmetric in its arguments.
double SeparatingAxisGap(const OrientedBox& a, const OrientedBox& b);

/// The same gap when the cosine and sine of box a's heading are already known
/// and |cos|, |sin| of the relative heading (b - a) are given; the inner loop
/// of the reward uses this form to avoid recomputing trigonometry.
inline double SeparatingAxisGap(double ax, double ay, double a_cos, double a_sin, double a_hl,
                                double a_hw, double bx, double by, double b_cos, double b_sin,
                                double b_hl, double b_hw, double rel_abs_cos, double rel_abs_sin) {
  const double dx = bx - ax;
  const double dy = by - ay;
  auto abs = [](double v) { return v < 0 ? -v : v; };
  const double d1 = abs(dx * a_cos + dy * a_sin) - a_hl - (b_hl * rel_abs_cos + b_hw * rel_abs_sin);
  const double d2 =
      abs(-dx * a_sin + dy * a_cos) - a_hw - (b_hl * rel_abs_sin + b_hw * rel_abs_cos);
  const double d3 = abs(dx * b_cos + dy * b_sin) - b_hl - (a_hl * rel_abs_cos + a_hw * rel_abs_sin);
  const double d4 =
      abs(-dx * b_sin + dy * b_cos) - b_hw - (a_hl * rel_abs_sin + a_hw * rel_abs_cos);
  const double m12 = d1 > d2 ? d1 : d2;
  const double m34 = d3 > d4 ? d3 : d4;
  return m12 > m34 ? m12 : m34;
}

}  // namespace hindsight
