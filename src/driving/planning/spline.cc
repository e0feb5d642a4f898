#include "driving/planning/spline.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace hindsight {
namespace {

// Gauss–Legendre, 5 nodes on [-1, 1].
constexpr std::array<double, 5> kGaussNodes = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                               0.5384693101056831, 0.9061798459386640};
constexpr std::array<double, 5> kGaussWeights = {0.2369268850561891, 0.4786286704993665,
                                                 0.5688888888888889, 0.4786286704993665,
                                                 0.2369268850561891};

// Below this profile distance (m) a stage is a standstill: it stays put.
constexpr double kStandstillDistance_m = 1e-9;

Point2 Add(const Point2& a, const Point2& b) { return {a.x_m + b.x_m, a.y_m + b.y_m}; }
Point2 Scale(const Point2& a, double k) { return {a.x_m * k, a.y_m * k}; }

}  // namespace

HermiteCurve::HermiteCurve(const Point2& p0, const Point2& d0, const Point2& p1, const Point2& d1)
    : c0_(p0),
      c1_(d0),
      c2_{-3.0 * p0.x_m - 2.0 * d0.x_m + 3.0 * p1.x_m - d1.x_m,
          -3.0 * p0.y_m - 2.0 * d0.y_m + 3.0 * p1.y_m - d1.y_m},
      c3_{2.0 * p0.x_m + d0.x_m - 2.0 * p1.x_m + d1.x_m,
          2.0 * p0.y_m + d0.y_m - 2.0 * p1.y_m + d1.y_m} {
  cumulative_m_[0] = 0.0;
  for (int i = 0; i < kPieces; ++i) {
    cumulative_m_[i + 1] = cumulative_m_[i] + PieceIntegral(static_cast<double>(i) / kPieces,
                                                            static_cast<double>(i + 1) / kPieces);
  }
}

HermiteCurve HermiteCurve::BetweenPoses(const Point2& p0, double heading0_rad, const Point2& p1,
                                        double heading1_rad) {
  const double chord_m = std::hypot(p1.x_m - p0.x_m, p1.y_m - p0.y_m);
  return HermiteCurve(p0, {chord_m * std::cos(heading0_rad), chord_m * std::sin(heading0_rad)}, p1,
                      {chord_m * std::cos(heading1_rad), chord_m * std::sin(heading1_rad)});
}

Point2 HermiteCurve::Position(double u) const {
  return Add(c0_, Scale(Add(c1_, Scale(Add(c2_, Scale(c3_, u)), u)), u));
}

Point2 HermiteCurve::Derivative(double u) const {
  return Add(c1_, Scale(Add(Scale(c2_, 2.0), Scale(c3_, 3.0 * u)), u));
}

double HermiteCurve::Heading(double u) const {
  const Point2 d = Derivative(u);
  if (d.x_m == 0.0 && d.y_m == 0.0) return 0.0;
  return std::atan2(d.y_m, d.x_m);
}

double HermiteCurve::Speed(double u) const {
  const Point2 d = Derivative(u);
  return std::sqrt(d.x_m * d.x_m + d.y_m * d.y_m);  // not hypot: this is the hot loop
}

double HermiteCurve::PieceIntegral(double u0, double u1) const {
  const double half = 0.5 * (u1 - u0), mid = 0.5 * (u0 + u1);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) sum += kGaussWeights[i] * Speed(mid + half * kGaussNodes[i]);
  return half * sum;
}

double HermiteCurve::ArcLength(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  const int piece = std::min(static_cast<int>(u * kPieces), kPieces - 1);
  return cumulative_m_[piece] + PieceIntegral(static_cast<double>(piece) / kPieces, u);
}

double HermiteCurve::ParameterAt(double arc_m) const {
  if (arc_m <= 0.0) return 0.0;
  if (arc_m >= length_m()) return 1.0;
  // The piece holding arc_m: cumulative_m_[piece] <= arc_m < cumulative_m_[piece + 1].
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), arc_m);
  const int piece = std::clamp(static_cast<int>(it - cumulative_m_.begin()) - 1, 0, kPieces - 1);
  double lo = static_cast<double>(piece) / kPieces, hi = static_cast<double>(piece + 1) / kPieces;
  const double piece_m = cumulative_m_[piece + 1] - cumulative_m_[piece];
  if (piece_m <= 0.0) return lo;
  const double base_u = lo;
  const double target_m = arc_m - cumulative_m_[piece];
  double u = lo + (hi - lo) * (target_m / piece_m);
  const double tol_m = 1e-12 * std::max(1.0, length_m());
  // Safeguarded Newton: the arc length is increasing in u.
  for (int iter = 0; iter < 60; ++iter) {
    const double f = PieceIntegral(base_u, u) - target_m;
    if (std::abs(f) <= tol_m) break;
    if (f > 0) {
      hi = u;
    } else {
      lo = u;
    }
    const double speed = Speed(u);
    double next = speed > 0.0 ? u - f / speed : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo <= 1e-15) break;
    u = next;
  }
  return u;
}

double ClampedLinearDistance(double v0_mps, double accel_mps2, double t_s, double v_min_mps,
                             double v_max_mps) {
  HINDSIGHT_CHECK(v_min_mps <= v_max_mps && t_s >= 0.0);
  const auto speed = [&](double t) {
    return std::clamp(v0_mps + accel_mps2 * t, v_min_mps, v_max_mps);
  };
  // Breakpoints where the unclamped line crosses a bound; between them the
  // clamped speed is linear, so the trapezoid rule is exact.
  std::array<double, 4> knots{};
  int n = 0;
  knots[n++] = 0.0;
  if (accel_mps2 != 0.0) {
    for (const double bound : {v_min_mps, v_max_mps}) {
      const double t = (bound - v0_mps) / accel_mps2;
      if (t > 0.0 && t < t_s) knots[n++] = t;
    }
  }
  if (n == 3 && knots[2] < knots[1]) std::swap(knots[1], knots[2]);
  knots[n++] = t_s;
  double distance_m = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    distance_m += 0.5 * (speed(knots[i]) + speed(knots[i + 1])) * (knots[i + 1] - knots[i]);
  }
  return distance_m;
}

std::optional<Stage> BuildStage(const LaneCurve& reference, const PathPose& start,
                                const StageTarget& target, int steps, double dt_s,
                                const FeasibilityLimits& limits) {
  HINDSIGHT_CHECK(steps >= 1 && dt_s > 0.0 && !reference.empty());
  const double v0 = start.state.speed_mps, a = target.accel_mps2;
  const double v_min = limits.min_speed_mps, v_max = limits.max_speed_mps;
  const auto time_at = [&](int row) { return (row + 1) * dt_s; };
  const auto distance_at = [&](double t) { return ClampedLinearDistance(v0, a, t, v_min, v_max); };
  const double total_m = distance_at(time_at(steps - 1));

  Stage stage;
  stage.rows.resize(static_cast<std::size_t>(steps));
  const auto stay_put = [&]() {
    for (int h = 0; h < steps; ++h) {
      stage.rows[h] = start.state;
      stage.rows[h].speed_mps = std::clamp(v0 + a * time_at(h), v_min, v_max);
    }
    stage.end = start;
    stage.end.state = stage.rows.back();
    return stage;
  };
  if (total_m < kStandstillDistance_m) return stay_put();

  // Solve s_end so that the curve towards the target is exactly total_m long:
  // g(s) = length(s) − D, regula falsi with the Illinois modification.
  const Point2 p0 = start.state.position();
  const auto curve_to = [&](double s_end) {
    return HermiteCurve::BetweenPoses(p0, start.state.heading_rad,
                                      reference.PointAt(s_end, target.lateral_m),
                                      reference.HeadingAt(s_end) + target.heading_offset_rad);
  };
  const auto excess = [&](double s_end) { return curve_to(s_end).length_m() - total_m; };
  double s_lo = start.s_m, g_lo = excess(s_lo);
  if (g_lo >= 0.0) {
    // Already at the target (up to rounding) and hardly moving: stay put.
    // Otherwise the lateral move alone is longer than D: unreachable.
    const bool at_target = std::abs(target.lateral_m - start.lateral_m) <= kStandstillDistance_m &&
                           target.heading_offset_rad == 0.0;
    if (at_target) return stay_put();
    return std::nullopt;
  }
  double reach_m = total_m + std::abs(target.lateral_m - start.lateral_m) + 1.0;
  double s_hi = start.s_m + reach_m, g_hi = excess(s_hi);
  for (int grow = 0; g_hi <= 0.0 && grow < 30; ++grow) {
    reach_m *= 2.0;
    s_hi = start.s_m + reach_m;
    g_hi = excess(s_hi);
  }
  if (g_hi <= 0.0) return std::nullopt;
  const double tol_m = 1e-10 * std::max(1.0, total_m);
  double s_end = s_hi, g = g_hi;
  int side = 0;
  for (int iter = 0; iter < 200 && std::abs(g) > tol_m; ++iter) {
    s_end = s_hi - g_hi * (s_hi - s_lo) / (g_hi - g_lo);
    g = excess(s_end);
    if (g > 0.0) {
      s_hi = s_end;
      g_hi = g;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    } else {
      s_lo = s_end;
      g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    }
    if (s_hi - s_lo <= 1e-12 * std::max(1.0, std::abs(s_end))) break;
  }

  const HermiteCurve curve = curve_to(s_end);
  for (int h = 0; h < steps; ++h) {
    const double t = time_at(h);
    const double d_m = distance_at(t);
    const double u = d_m >= total_m ? 1.0 : curve.ParameterAt(d_m);
    const Point2 p = curve.Position(u);
    stage.rows[h] = State{p.x_m, p.y_m, curve.Heading(u), std::clamp(v0 + a * t, v_min, v_max)};
  }
  stage.end = PathPose{stage.rows.back(), s_end, target.lateral_m};
  return stage;
}

}  // namespace hindsight
