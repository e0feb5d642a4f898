// Kinematics shared by the social-navigation and perception-failure worlds
// (docs/method.md §3): a Dubins robot and a single-integrator pedestrian, both driven
// by one heading action per step, and the noisy proportional heading
// controller that generates their demonstrations.
//
// Action convention (both agents): the action of step t (t = 1..T) is the
// agent's heading at the end of the step, rad counter-clockwise from +x in the
// world frame, wrapped to (-pi, pi]. Positions are sampled at the step times
// t·dt, t = 0..T (position 0 is the start).
//
//  - Dubins robot, ẋ = v cos θ, ẏ = v sin θ, θ̇ = u, v constant: over step t it
//    turns at the constant rate u_t = wrap(θ_t − θ_{t−1}) / dt, so it drives
//    the exact circular arc from heading θ_{t−1} to θ_t (a heading action
//    encodes the turn rate one to one while |u| dt < pi).
//  - Pedestrian (single integrator, constant speed v): over step t it walks
//    the straight segment p_t = p_{t−1} + v dt (cos φ_t, sin φ_t); this is the
//    heading "between consecutive positions" of the hardware log (tracks/).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/random.h"
#include "core/types.h"

namespace hindsight::socialnav {

/// A planar pose in the world frame: position (m) and heading (rad,
/// counter-clockwise from +x).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;

  Point2 position() const { return {x_m, y_m}; }
};

/// How an agent moves under its heading actions.
enum class Motion {
  kDubins,  ///< constant-speed Dubins car: a circular arc per step, bounded turn rate
  kWalker,  ///< constant-speed single integrator: a straight segment per step, any turn
};

/// An agent's kinematic model.
struct AgentModel {
  Motion motion = Motion::kDubins;
  /// Constant speed along the heading, m/s; finite and > 0.
  double speed_mps = 1.0;
  /// |u| bound of the Dubins car, rad/s; finite, > 0 and with
  /// max_turn_rate_radps · dt_s < pi (so a heading action encodes its turn
  /// unambiguously). Ignored for kWalker (a pedestrian turns at will).
  double max_turn_rate_radps = 1.0;

  /// The largest heading change of one step, rad: max_turn_rate_radps · dt_s
  /// for kDubins, pi for kWalker.
  double MaxTurnPerStep(double dt_s) const;
  /// Empty when valid for steps of dt_s, else the first broken rule naming the
  /// field and value, e.g. "speed_mps = 0: must be finite and > 0".
  std::string Validate(double dt_s) const;
};

/// The noisy proportional heading controller of the demonstrations
/// (docs/method.md §3): at step t, with bearing β_t from the agent's position
/// p_{t−1} to its goal,
///   turn_t = clamp(gain · wrap(β_t − θ_{t−1}) + noise_stddev_rad · n_t,
///                  ±model.MaxTurnPerStep(dt)),   n_t ~ N(0, 1),
///   θ_t    = wrap(θ_{t−1} + turn_t).
/// For the Dubins robot this is a proportional turn-rate command
/// u_t = turn_t / dt with gain/dt in 1/s and the noise a turn-rate noise of
/// noise_stddev_rad/dt rad/s, saturated at the turn-rate bound.
struct HeadingController {
  /// Fraction of the heading error corrected per step; in (0, 1].
  double gain = 1.0;
  /// Standard deviation of the heading noise added per step, rad; finite, >= 0.
  double noise_stddev_rad = 0.0;

  /// Empty when valid, else the first broken rule naming the field and value.
  std::string Validate() const;
};

/// The next heading of the controller above (rad, wrapped to (-pi, pi]) from
/// `heading_rad` at `position` towards `goal`, given the standard-normal draw
/// `standard_normal` (0 for the noise-free, nominal controller). The bearing
/// to a goal at the agent's own position is taken as the current heading (no
/// turn). Preconditions (unchecked): finite inputs, a valid controller.
double ControlledHeading(double heading_rad, Point2 position, Point2 goal,
                         const HeadingController& controller, double max_turn_per_step_rad,
                         double standard_normal);

/// The agent's pose after one step of dt_s that ends at heading
/// `next_heading_rad` (see the file comment: an arc for kDubins, a segment for
/// kWalker). The turn-rate bound is not applied here (MaxTurnRate checks it).
/// Preconditions (unchecked): a model valid for dt_s, finite inputs.
Pose2 Advance(const AgentModel& model, const Pose2& pose, double next_heading_rad, double dt_s);

/// Positions at t = 0..T of an agent starting at `start` and executing the T
/// heading actions `headings_rad` (T + 1 points, the first the start; an
/// empty action list gives the start only). Throws InvalidInput when dt_s is
/// not finite and > 0, the model is invalid for dt_s, or `start` or an action
/// is not finite (naming the action's index).
std::vector<Point2> Positions(const AgentModel& model, const Pose2& start,
                              std::span<const double> headings_rad, double dt_s);

/// The largest |wrap(θ_t − θ_{t−1})| / dt_s over the T steps (θ_0 =
/// start_heading_rad), rad/s; 0 for no actions. A Dubins trajectory is
/// feasible when this is <= the model's max_turn_rate_radps. Throws
/// InvalidInput for a bad dt_s or a non-finite heading.
double MaxTurnRate(double start_heading_rad, std::span<const double> headings_rad, double dt_s);

/// The T heading actions of the controller driving `model` from `start`
/// towards `goal` for num_steps steps of dt_s. With `rng` null the controller
/// is noise-free (the nominal trajectory, no draws); otherwise one
/// rng->Normal() is drawn per step, in step order. Throws InvalidInput for
/// num_steps < 0, a bad dt_s, model or controller, or non-finite start/goal.
std::vector<double> RolloutHeadings(const AgentModel& model, const Pose2& start, Point2 goal,
                                    const HeadingController& controller, int num_steps, double dt_s,
                                    Rng* rng);

/// The minimum distance, m, between two agents whose positions at the same
/// step times are `a` and `b`, each moving linearly between consecutive step
/// times (closed form per step: the minimum of a quadratic in time). Sizes
/// must be equal and >= 1 (throws InvalidInput otherwise). For a Dubins arc
/// the chord stands in for the arc (at 1 m/s, 1 rad/s, dt 0.5 s the arc's
/// sagitta is 3 cm).
double MinDistance(std::span<const Point2> a, std::span<const Point2> b);

/// Where MinDistance is reached: `distance_m` is MinDistance(a, b), at the
/// fraction `fraction` in [0, 1] of the way from step `step` to step + 1
/// (fraction 0 at step 0 when the agents are nearest at the start); the
/// first such place on ties. Throws as MinDistance.
struct NearestApproach {
  double distance_m = 0.0;
  std::size_t step = 0;
  double fraction = 0.0;
};
NearestApproach FindNearestApproach(std::span<const Point2> a, std::span<const Point2> b);

/// The minimum distance, m, from the polyline `path` (size >= 1; throws
/// InvalidInput when empty) to the fixed point `p`.
double MinDistanceTo(std::span<const Point2> path, Point2 p);

/// Empty when the goals are finite, pairwise more than 1e-6 m apart and more
/// than 1e-6 m from `start`; else the first broken rule, naming
/// `field`[index] and its value (for the options' Validate of both worlds).
std::string ValidateGoalSet(std::string_view field, std::span<const Point2> goals, Point2 start);

/// atan2 of b − a, rad in (-pi, pi]; 0 when a == b.
double Bearing(Point2 a, Point2 b);

/// The circular mean atan2(Σ sin, Σ cos) of `angles_rad`, rad in (-pi, pi];
/// 0 when empty or when the sines and cosines cancel exactly.
double CircularMean(std::span<const double> angles_rad);

}  // namespace hindsight::socialnav
