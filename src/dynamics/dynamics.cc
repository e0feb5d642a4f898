#include "dynamics/dynamics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace hindsight {

namespace {

bool Finite(const State& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.heading_rad) &&
         std::isfinite(s.speed_mps);
}

void CheckStepInputs(const char* what, double dt_s, const FeasibilityLimits& limits) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    ThrowInvalid("{}: dt_s = {}: must be finite and > 0", what, dt_s);
  if (const std::string why = limits.Validate(); !why.empty())
    ThrowInvalid("{}: limits.{}", what, why);
}

// The integrals of a constant-turn arc over the unit interval, for
// θ = ω·dt:  c0 = ∫ cos(θu) du,  s0 = ∫ sin(θu) du,  c1 = ∫ u cos(θu) du,
// s1 = ∫ u sin(θu) du  (u from 0 to 1). Closed forms lose digits to
// cancellation for small θ; there their Taylor series (alternating, with
// terms falling faster than θ²/((2k+1)(2k+2))) are summed to double precision.
struct ArcIntegrals {
  double c0, s0, c1, s1;
};

// Taylor coefficients in θ² of the four integrals (θ^{2k} terms; s0 and s1
// carry one more factor θ):
//   c0: (-1)^k / (2k+1)!           s0: (-1)^k / ((2k+1)! (2k+2))
//   c1: (-1)^k / ((2k)! (2k+2))    s1: (-1)^k / ((2k+1)! (2k+3))
constexpr int kSeriesTerms = 10;  // for |θ| < 0.5 the first omitted term is < 1e-23
struct SeriesCoefficients {
  double c0[kSeriesTerms], s0[kSeriesTerms], c1[kSeriesTerms], s1[kSeriesTerms];
};
constexpr SeriesCoefficients MakeSeriesCoefficients() {
  SeriesCoefficients t{};
  double even = 1.0;  // (-1)^k / (2k)!
  for (int k = 0; k < kSeriesTerms; ++k) {
    const double odd = even / (2 * k + 1);  // (-1)^k / (2k+1)!
    t.c0[k] = odd;
    t.c1[k] = even / (2 * k + 2);
    t.s0[k] = odd / (2 * k + 2);
    t.s1[k] = odd / (2 * k + 3);
    even = -even / ((2 * k + 1) * (2 * k + 2));
  }
  return t;
}
constexpr SeriesCoefficients kSeries = MakeSeriesCoefficients();

double Horner(const double (&coefficients)[kSeriesTerms], double x) {
  double r = coefficients[kSeriesTerms - 1];
  for (int k = kSeriesTerms - 2; k >= 0; --k) r = r * x + coefficients[k];
  return r;
}

ArcIntegrals ComputeArcIntegrals(double theta) {
  if (std::abs(theta) < 0.5) {
    const double t2 = theta * theta;
    return {Horner(kSeries.c0, t2), theta * Horner(kSeries.s0, t2), Horner(kSeries.c1, t2),
            theta * Horner(kSeries.s1, t2)};
  }
  const double s = std::sin(theta), c = std::cos(theta);
  const double half = std::sin(0.5 * theta);
  const double one_minus_cos = 2.0 * half * half;
  return {s / theta, one_minus_cos / theta, (theta * s - one_minus_cos) / (theta * theta),
          (s - theta * c) / (theta * theta)};
}

}  // namespace

std::string FeasibilityLimits::Validate() const {
  if (!std::isfinite(min_speed_mps))
    return fmt::format("min_speed_mps = {}: must be finite", min_speed_mps);
  if (!std::isfinite(max_speed_mps) || !(max_speed_mps > min_speed_mps))
    return fmt::format("max_speed_mps = {}: must be finite and > min_speed_mps = {}", max_speed_mps,
                       min_speed_mps);
  if (!std::isfinite(min_accel_mps2))
    return fmt::format("min_accel_mps2 = {}: must be finite", min_accel_mps2);
  if (!std::isfinite(max_accel_mps2) || !(max_accel_mps2 > min_accel_mps2))
    return fmt::format("max_accel_mps2 = {}: must be finite and > min_accel_mps2 = {}",
                       max_accel_mps2, min_accel_mps2);
  if (!std::isfinite(yaw_rate_per_speed) || !(yaw_rate_per_speed >= 0))
    return fmt::format("yaw_rate_per_speed = {}: must be finite and >= 0", yaw_rate_per_speed);
  if (!std::isfinite(tolerance) || !(tolerance >= 0))
    return fmt::format("tolerance = {}: must be finite and >= 0", tolerance);
  return {};
}

std::string BicycleParams::Validate() const {
  if (!std::isfinite(wheelbase_m) || !(wheelbase_m > 0))
    return fmt::format("wheelbase_m = {}: must be finite and > 0", wheelbase_m);
  if (!(max_steer_rad > 0 && max_steer_rad < 0.5 * std::numbers::pi))
    return fmt::format("max_steer_rad = {}: must be in (0, pi/2)", max_steer_rad);
  return {};
}

namespace {

// StepUnicycle without the input checks (callers have done them).
State UnicycleStep(const State& s, const UnicycleControl& u, double dt_s,
                   const FeasibilityLimits& limits) {
  const double v0 = s.speed_mps;
  const double v1 =
      std::clamp(v0 + u.accel_mps2 * dt_s, limits.min_speed_mps, limits.max_speed_mps);
  const double a = (v1 - v0) / dt_s;  // the acceleration actually used
  const ArcIntegrals k = ComputeArcIntegrals(u.yaw_rate_radps * dt_s);
  // Displacement in the frame of the initial heading:
  //   ∫0^dt (v0 + a t) (cos ωt, sin ωt) dt = dt (v0 (c0, s0) + a dt (c1, s1)).
  const double forward = dt_s * (v0 * k.c0 + a * dt_s * k.c1);
  const double left = dt_s * (v0 * k.s0 + a * dt_s * k.s1);
  const double ch = std::cos(s.heading_rad), sh = std::sin(s.heading_rad);
  return {s.x_m + ch * forward - sh * left, s.y_m + sh * forward + ch * left,
          WrapAngle(s.heading_rad + u.yaw_rate_radps * dt_s), v1};
}

}  // namespace

State StepUnicycle(const State& s, const UnicycleControl& u, double dt_s,
                   const FeasibilityLimits& limits) {
  CheckStepInputs("StepUnicycle", dt_s, limits);
  return UnicycleStep(s, u, dt_s, limits);
}

State StepBicycle(const State& s, const BicycleControl& u, const BicycleParams& params, double dt_s,
                  const FeasibilityLimits& limits) {
  CheckStepInputs("StepBicycle", dt_s, limits);
  if (const std::string why = params.Validate(); !why.empty())
    ThrowInvalid("StepBicycle: params.{}", why);
  const double steer_rad = std::clamp(u.steer_rad, -params.max_steer_rad, params.max_steer_rad);
  const double v0 = s.speed_mps;
  const double v1 =
      std::clamp(v0 + u.accel_mps2 * dt_s, limits.min_speed_mps, limits.max_speed_mps);
  const double mean_speed_mps = 0.5 * (v0 + v1);
  const double yaw_rate_radps = mean_speed_mps * std::tan(steer_rad) / params.wheelbase_m;
  return UnicycleStep(s, {u.accel_mps2, yaw_rate_radps}, dt_s, limits);
}

FeasibilityReport CheckFeasibility(const State& start, std::span<const State> trajectory,
                                   double dt_s, const FeasibilityLimits& limits) {
  CheckStepInputs("CheckFeasibility", dt_s, limits);
  const double tol = limits.tolerance;
  auto fail = [](int row, std::string reason) {
    return FeasibilityReport{false, row, std::move(reason)};
  };
  if (!Finite(start)) return fail(-1, "start state is not finite");
  const State* prev = &start;
  for (int h = 0; h < static_cast<int>(trajectory.size()); ++h) {
    const State& cur = trajectory[h];
    if (!Finite(cur)) return fail(h, "state is not finite");
    const double v = cur.speed_mps;
    if (v < limits.min_speed_mps - tol)
      return fail(h, fmt::format("speed {} m/s < {}", v, limits.min_speed_mps));
    if (v > limits.max_speed_mps + tol)
      return fail(h, fmt::format("speed {} m/s > {}", v, limits.max_speed_mps));
    const double accel = (v - prev->speed_mps) / dt_s;
    if (accel < limits.min_accel_mps2 - tol)
      return fail(h, fmt::format("acceleration {} m/s² < {}", accel, limits.min_accel_mps2));
    if (accel > limits.max_accel_mps2 + tol)
      return fail(h, fmt::format("acceleration {} m/s² > {}", accel, limits.max_accel_mps2));
    const double yaw_rate = std::abs(WrapAngle(cur.heading_rad - prev->heading_rad)) / dt_s;
    const double speed = std::max(std::abs(v), std::abs(prev->speed_mps));
    const double bound = limits.yaw_rate_per_speed * speed;
    if (yaw_rate > bound + tol)
      return fail(h, fmt::format("|yaw rate| {} rad/s > {} (= {} rad/m x {} m/s)", yaw_rate, bound,
                                 limits.yaw_rate_per_speed, speed));
    prev = &cur;
  }
  return {};
}

}  // namespace hindsight
