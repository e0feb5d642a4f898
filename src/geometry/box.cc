#include "geometry/box.h"

#include <cmath>

namespace hindsight {

std::array<Point2, 4> OrientedBox::Corners() const {
  const double c = std::cos(heading_rad);
  const double s = std::sin(heading_rad);
  const double lx = half_length_m * c, ly = half_length_m * s;
  const double wx = -half_width_m * s, wy = half_width_m * c;
  return {Point2{center.x_m + lx + wx, center.y_m + ly + wy},
          Point2{center.x_m - lx + wx, center.y_m - ly + wy},
          Point2{center.x_m - lx - wx, center.y_m - ly - wy},
          Point2{center.x_m + lx - wx, center.y_m + ly - wy}};
}

double SeparatingAxisGap(const OrientedBox& a, const OrientedBox& b) {
  const double ac = std::cos(a.heading_rad), as = std::sin(a.heading_rad);
  const double bc = std::cos(b.heading_rad), bs = std::sin(b.heading_rad);
  // cos and sin of (b - a) without another call to trigonometry.
  const double rel_cos = bc * ac + bs * as;
  const double rel_sin = bs * ac - bc * as;
  return SeparatingAxisGap(a.center.x_m, a.center.y_m, ac, as, a.half_length_m, a.half_width_m,
                           b.center.x_m, b.center.y_m, bc, bs, b.half_length_m, b.half_width_m,
                           std::abs(rel_cos), std::abs(rel_sin));
}

}  // namespace hindsight
