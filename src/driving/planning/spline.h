// Cubic Hermite stage trajectories of the tree planner (docs/method.md §2): one stage
// joins a start pose to an end state on the reference path (a lateral offset,
// a held acceleration, a heading change) by a cubic Hermite curve, sampled at
// the simulation rate so that the speed of every row matches the distance
// actually travelled along the curve.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "core/types.h"
#include "driving/map/lane_geometry.h"
#include "dynamics/dynamics.h"

namespace hindsight {

/// A planar cubic Hermite curve P(u), u in [0, 1]:
///   P(u) = h00(u)·p0 + h10(u)·d0 + h01(u)·p1 + h11(u)·d1,
/// with P(0) = p0, P(1) = p1, P'(0) = d0, P'(1) = d1. Arc length is
/// integrated by composite Gauss–Legendre quadrature (16 pieces × 5 nodes,
/// about 1e-12 relative on the curves the planner builds).
class HermiteCurve {
 public:
  /// From end points and end derivatives dP/du (m per unit u).
  HermiteCurve(const Point2& p0, const Point2& d0, const Point2& p1, const Point2& d1);
  /// The planner's curve between two poses: derivatives along the headings,
  /// each of magnitude the chord length ‖p1 − p0‖ (a straight segment when
  /// both headings point along the chord).
  static HermiteCurve BetweenPoses(const Point2& p0, double heading0_rad, const Point2& p1,
                                   double heading1_rad);

  /// P(u); u is not clamped (the cubic extends past [0, 1]).
  Point2 Position(double u) const;
  /// dP/du at u.
  Point2 Derivative(double u) const;
  /// Direction of dP/du (rad, (-pi, pi]); 0 where the derivative vanishes.
  double Heading(double u) const;
  /// Total arc length (m).
  double length_m() const { return cumulative_m_.back(); }
  /// Arc length from u = 0 to u, for u in [0, 1] (clamped).
  double ArcLength(double u) const;
  /// The parameter u in [0, 1] at which ArcLength(u) = arc_m; 0 for
  /// arc_m <= 0, 1 for arc_m >= length_m().
  double ParameterAt(double arc_m) const;

 private:
  static constexpr int kPieces = 16;
  double Speed(double u) const;                      // ‖dP/du‖
  double PieceIntegral(double u0, double u1) const;  // ∫ ‖dP/du‖ over [u0, u1]
  // Power basis: P(u) = c0 + c1·u + c2·u² + c3·u³.
  Point2 c0_, c1_, c2_, c3_;
  std::array<double, kPieces + 1> cumulative_m_{};  // arc length at u = i / kPieces
};

/// A node of the planning tree: an ego state with its Frenet coordinates on
/// the reference path (carried exactly from stage to stage, not re-projected).
struct PathPose {
  State state;
  double s_m = 0.0;        ///< arc length along the reference
  double lateral_m = 0.0;  ///< offset from the reference, + left
};

/// The end state a stage aims for.
struct StageTarget {
  double lateral_m = 0.0;           ///< lateral offset of the end from the reference (m, + left)
  double accel_mps2 = 0.0;          ///< acceleration held over the stage (m/s²)
  double heading_offset_rad = 0.0;  ///< end heading minus the path heading at the end
};

/// One sampled stage.
struct Stage {
  std::vector<State> rows;  ///< [steps]; row h is the state at start + (h + 1)·dt
  PathPose end;             ///< the last row with its Frenet coordinates
};

/// Builds one stage from `start` towards `target` over `steps` steps of
/// `dt_s`:
///  - speed profile v(t) = clamp(v0 + a·t, limits.min_speed_mps,
///    limits.max_speed_mps); D = ∫ v dt over the stage (exact for the
///    clamped linear profile);
///  - end point: the reference point at s_end with lateral offset
///    target.lateral_m, end heading = HeadingAt(s_end) + target.heading_offset_rad,
///    where s_end (≈ start.s_m + D) is solved so that the Hermite curve
///    BetweenPoses(start, end) is exactly D long;
///  - row h sits on the curve at arc length d(t_h) (the profile's distance),
///    heading along the curve's tangent, speed v(t_h). Once the speed reaches
///    0 the trajectory stays put (the curve's end, its heading kept).
/// When D = 0 (at a standstill, not accelerating; below 1e-9 m) every row is
/// the start pose at speed v(t_h) and `end` is `start` (whatever the
/// target); likewise when the start already is at the target (lateral within
/// 1e-9 m, no heading offset) and D is too short to build a curve.
/// Returns nullopt when no curve towards the target is D long (the lateral
/// move alone needs more than the stage's travel, e.g. a lane change from a
/// near standstill). Feasibility is NOT checked here (see CheckFeasibility).
/// Preconditions (HINDSIGHT_CHECK): steps >= 1, dt_s > 0, reference non-empty.
std::optional<Stage> BuildStage(const LaneCurve& reference, const PathPose& start,
                                const StageTarget& target, int steps, double dt_s,
                                const FeasibilityLimits& limits);

/// ∫ clamp(v0 + a·t, v_min, v_max) dt over [0, t_s] (m), exact: the
/// integrand is piecewise linear. Requires v_min <= v_max and t_s >= 0.
double ClampedLinearDistance(double v0_mps, double accel_mps2, double t_s, double v_min_mps,
                             double v_max_mps);

}  // namespace hindsight
