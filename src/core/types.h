// Plain value types shared by every module.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hindsight {

/// A position in the world frame, metres.
struct Point2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// A planar agent state in the world frame: centre of the agent's box (m),
/// heading (rad, counter-clockwise from +x), speed along the heading (m/s).
/// This is one row `[x, y, heading, speed]` of the deployment format.
struct State {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;

  Point2 position() const { return {x_m, y_m}; }
};

/// Footprint of an agent: `length_m` along its heading, `width_m` across.
struct BoxSize {
  double length_m = 0.0;
  double width_m = 0.0;
};

/// The number of steps of `dt_s` in `period_s` when the period is a whole
/// multiple of the step (within 1e-9 relative), else -1.
inline int WholeSteps(double period_s, double dt_s) {
  const double n = period_s / dt_s;
  const double rounded = std::round(n);
  return std::abs(n - rounded) < 1e-9 * std::max(1.0, n) ? static_cast<int>(rounded) : -1;
}

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double angle_rad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // fmod is the identity below 2pi: skip it in the common case (same bits).
  double a =
      std::abs(angle_rad) < kTwoPi ? angle_rad : std::fmod(angle_rad, kTwoPi);  // (-2pi, 2pi)
  if (a > std::numbers::pi) a -= kTwoPi;
  if (a <= -std::numbers::pi) a += kTwoPi;
  return a;
}

}  // namespace hindsight
