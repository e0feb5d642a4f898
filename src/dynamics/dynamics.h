// Vehicle dynamics (docs/method.md §2): a unicycle and a kinematic bicycle over the
// planar State (x, y, heading, speed), and the feasibility limits of the
// planner: speed 0-30 m/s, acceleration -6..4 m/s², |yaw rate| <= 0.5·v.
#pragma once

#include <span>
#include <string>

#include "core/types.h"

namespace hindsight {

/// Feasibility limits of a trajectory. Defaults: docs/method.md §2.
struct FeasibilityLimits {
  double min_speed_mps = 0.0;
  double max_speed_mps = 30.0;
  double min_accel_mps2 = -6.0;
  double max_accel_mps2 = 4.0;
  /// |yaw rate| <= yaw_rate_per_speed · |v| (rad/s per m/s = rad/m): a bound
  /// on curvature. Checked against the larger |speed| of the two rows of a step.
  double yaw_rate_per_speed = 0.5;
  /// Slack allowed on every bound when checking sampled trajectories (in the
  /// bound's own unit: m/s, m/s², rad/s).
  double tolerance = 1e-6;
  /// Empty when valid, else the first broken rule naming the field, e.g.
  /// "max_speed_mps = -1: must be finite and > min_speed_mps = 0". Rules:
  /// all finite; max_speed_mps > min_speed_mps; max_accel_mps2 >
  /// min_accel_mps2; yaw_rate_per_speed >= 0; tolerance >= 0.
  std::string Validate() const;
};

/// Unicycle control: longitudinal acceleration and yaw rate.
struct UnicycleControl {
  double accel_mps2 = 0.0;
  double yaw_rate_radps = 0.0;
};

/// One step of the unicycle ẋ = v cos ψ, ẏ = v sin ψ, ψ̇ = ω, v̇ = a, with the
/// speed clamped to [limits.min_speed_mps, limits.max_speed_mps]: the end
/// speed is v1 = clamp(v0 + a·dt) and the acceleration actually used over the
/// whole step is the constant (v1 − v0) / dt (so a start speed outside the
/// limits is brought back within one step). Integrated exactly for constant
/// (a, ω) over dt (the closed-form integrals of a constant-turn arc, with
/// their Taylor series for small ω·dt; straight when ω = 0), heading wrapped
/// to (-pi, pi]. Only the speed limits are used; the acceleration and yaw-rate
/// limits are CheckFeasibility's. Throws InvalidInput unless dt_s is finite
/// and > 0 and `limits` is valid.
State StepUnicycle(const State& s, const UnicycleControl& u, double dt_s,
                   const FeasibilityLimits& limits = {});

/// Kinematic bicycle about the rear axle projected to the box centre:
/// steering angle δ, wheelbase L: ψ̇ = v tan δ / L, with v̇ = a.
struct BicycleParams {
  double wheelbase_m = 2.8;    ///< > 0
  double max_steer_rad = 0.6;  ///< |δ| is clamped to this, in (0, pi/2)
  /// Empty when valid, else the broken rule naming the field.
  std::string Validate() const;
};
struct BicycleControl {
  double accel_mps2 = 0.0;
  double steer_rad = 0.0;
};
/// One bicycle step: the steering clamped to ±max_steer_rad, then a unicycle
/// step with ω = v̄ tan δ / L (v̄ = (v0 + v1) / 2 the mean of the start and
/// the clamped end speed, so the heading change over the step is exact).
/// Throws InvalidInput for a bad dt_s, `limits` or `params`.
State StepBicycle(const State& s, const BicycleControl& u, const BicycleParams& params, double dt_s,
                  const FeasibilityLimits& limits = {});

/// Why a trajectory is infeasible (for messages and tests).
struct FeasibilityReport {
  bool feasible = true;
  int row = -1;        ///< first offending row of `trajectory` (0-based), -1 when feasible
  std::string reason;  ///< e.g. "acceleration -7.1 m/s² < -6"
};

/// Checks `trajectory` (rows at start + dt, start + 2dt, ...) against
/// `limits`: every speed in range; acceleration (v_h - v_{h-1}) / dt in range;
/// |wrap(ψ_h - ψ_{h-1})| / dt <= yaw_rate_per_speed · max(|v_h|, |v_{h-1}|);
/// all with `limits.tolerance` of slack, in that order within a row; the
/// first failing row is reported. Row -1 is `start` (v_{-1}, ψ_{-1}); the
/// start's own speed is not checked (it is the observed state), only that it
/// is finite (else row -1). A non-finite row is infeasible. An empty
/// trajectory is feasible. Throws InvalidInput for a bad dt_s or `limits`.
FeasibilityReport CheckFeasibility(const State& start, std::span<const State> trajectory,
                                   double dt_s, const FeasibilityLimits& limits);

}  // namespace hindsight
