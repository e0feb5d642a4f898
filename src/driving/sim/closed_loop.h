// The closed loop (the simulate step): the tree planner drives the
// robot through a scenario while the reactive traffic reacts to it; every
// replan is logged in hindsight.deployment/1 (candidates, executed leaf, the
// predictions it used, its predicted rewards per mode), together with the
// scene's closed-loop measures.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/random.h"
#include "driving/log/deployment.h"
#include "driving/planning/tree_planner.h"
#include "driving/prediction/predictor.h"
#include "driving/scenarios/scenarios.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

/// One step of the Ornstein–Uhlenbeck process dX = −θ·X dt + σ dW, in its
/// exact discretisation over `dt_s`:
///   X(t + dt) = X(t)·e^{−θ·dt} + σ·sqrt((1 − e^{−2θ·dt}) / (2θ))·ξ,  ξ ~ N(0, 1)
/// (θ = 0 is Brownian motion: X + σ·sqrt(dt)·ξ). The stationary law is
/// N(0, σ²/(2θ)) whatever dt_s. `standard_normal` is the draw ξ, so the step is
/// a pure function. Preconditions (checked): θ >= 0, σ >= 0, dt_s >= 0.
double OrnsteinUhlenbeckStep(double value, double theta_per_s, double sigma_per_sqrt_s, double dt_s,
                             double standard_normal);

/// Perturbation of the ego's own driving for source data (docs/method.md §2: OU noise
/// on its plan, as tbsim does, so that a predictor trained on the data can
/// learn the ego-conditioning). Off by default (scale = 0: the run is
/// bit-identical to one without these options).
///
/// The model. Per axis an OU process (OrnsteinUhlenbeckStep, sigma times
/// `scale`) gives the offset the driver drifts towards, z_u for the speed and
/// z_y for the lateral velocity, and the offset itself follows it through a
/// first-order lag of time constant smoothing_time_s, τ (a vehicle does not
/// change speed or heading instantly):
///   z(t + dt) = OrnsteinUhlenbeckStep(z(t), θ, scale·σ, dt, ξ)
///   w(t + dt) = z(t + dt) + (w(t) − z(t + dt))·e^{−dt/τ}       (w = z when τ = 0)
/// for w = u (speed offset) and w = v_y (lateral velocity). Without the lag
/// (τ = 0) the acceleration would be white noise (σ/sqrt(dt) = 2.5 m/s² at
/// the defaults); with it the ego's speed and heading are smooth and its
/// acceleration continuous, ~σ/sqrt(2τ(1 + θτ)) (0.46 m/s² longitudinal,
/// 0.25 m/s² lateral at the defaults), while u and v_y keep a stationary
/// spread of σ/sqrt(2θ(1 + θτ)): 0.65 m/s and 0.25 m/s.
/// The ego's state at a step is the executed plan's row at that step,
/// displaced by x along the row's heading and y along its left normal, with
/// heading and speed to match:
///   along   = max(0, v + f(v)·(u − u_r))        v: the row's speed (m/s)
///   across  = f(along)·(v_y − v_y,r)
///   x' = along − v,  y' = across                (explicit Euler, one step dt)
///   heading = row heading + atan2(across, along)    (+0 when both are 0)
///   speed   = hypot(along, across)
///   f(s)    = min(1, s / fade_speed_mps)
/// so on a straight plan each step moves the ego by speed·dt along its heading.
/// x and y restart from 0 at every replan, and u_r, v_y,r are u and v_y at
/// that replan: the new plan starts from the perturbed state, so it already
/// carries the offsets of the past; only what the offsets did since the
/// replan is added on top of it (adding all of u and v_y again would count
/// them twice and make the speed jump at every replan). With a planner that
/// kept its start speed and heading the ego's speed would be the plan's + u
/// and its lateral velocity the plan's + v_y; the planner corrects part of it
/// at each replan, as a driver would. f fades the noise out below
/// fade_speed_mps (5 m/s, manoeuvring pace): a stopped ego does not creep or
/// slide sideways, and a slow one, often stopping ~1 m behind a queue or a
/// parked car, neither creeps into it nor swings its heading (at 1 m/s a
/// lateral velocity of 0.2 m/s would be 11°; with the fade it is 2°). In 1000
/// source scenes (seed 7, scale 1) the noise raised the frames in collision
/// from 64 to 89; fading out below 1 m/s instead, to 280, nearly all of the
/// extra ones low-speed bumps into a slow or stopped car ahead.
/// The noise comes from Rng(DeriveSeed(scenario.seed, kEgoNoiseStream)),
/// two normals per step (longitudinal, then lateral), so a scene replays bit
/// for bit whatever the thread count.
struct EgoNoiseOptions {
  double scale = 0.0;                              ///< multiplies both sigmas; 0 = off (>= 0)
  double lateral_theta_per_s = 1.0;                ///< mean reversion of z_y (1/s, >= 0)
  double lateral_sigma_mps_per_sqrt_s = 0.5;       ///< diffusion of z_y (m/s/sqrt(s), >= 0)
  double longitudinal_theta_per_s = 0.5;           ///< mean reversion of z_u (1/s, >= 0)
  double longitudinal_sigma_mps_per_sqrt_s = 0.8;  ///< diffusion of z_u (m/s/sqrt(s), >= 0)
  double smoothing_time_s = 1.0;  ///< τ of the lag from z to u and v_y (s, >= 0; 0 = none)
  double fade_speed_mps = 5.0;    ///< below this speed the noise fades linearly to 0 (m/s, > 0)
  bool enabled() const { return scale > 0.0; }
  /// Empty when valid, else "scale = -1: must be finite and >= 0".
  std::string Validate() const;
};

/// The stream of DeriveSeed(scenario.seed, ·) the ego noise draws from
/// (ASCII "EGONOISE"; the scenario generator uses small stream numbers).
inline constexpr std::uint64_t kEgoNoiseStream = 0x45474F4E4F495345ULL;

/// The ego perturbation of EgoNoiseOptions as a small state machine: call
/// Replan() whenever a new plan starts from the current (perturbed) state and
/// Apply() once per simulation step with the plan's row for that step.
class EgoNoise {
 public:
  /// Throws InvalidInput when `options` is invalid.
  EgoNoise(const EgoNoiseOptions& options, std::uint64_t seed);
  /// A new plan starts from the current state: x, y restart from 0 and the
  /// processes' current values become the reference (u_r, v_y,r).
  void Replan();
  /// Advances the processes by `dt_s` and returns `planned` (the plan's row
  /// at the new step) perturbed as the model says. With scale = 0 it draws
  /// nothing and returns `planned` unchanged.
  State Apply(const State& planned, double dt_s);
  double lateral_velocity_mps() const { return v_lat_; }  ///< v_y now (m/s)
  double speed_offset_mps() const { return u_lon_; }      ///< u now (m/s)
  double lateral_target_mps() const { return z_lat_; }    ///< z_y now (m/s)
  double speed_target_mps() const { return z_lon_; }      ///< z_u now (m/s)

 private:
  EgoNoiseOptions options_;
  Rng rng_;
  double z_lat_ = 0.0, z_lon_ = 0.0;          // the OU processes
  double v_lat_ = 0.0, u_lon_ = 0.0;          // the offsets, lagging behind them
  double v_lat_ref_ = 0.0, u_lon_ref_ = 0.0;  // the offsets at the last replan
  double x_m_ = 0.0, y_m_ = 0.0;              // offsets from the plan since then
};

/// Options of one closed-loop run. Defaults: docs/method.md §2.
struct SimulationOptions {
  double replan_period_s = 0.5;       ///< time between replans, a multiple of the scene's dt_s
  double history_s = 1.0;             ///< history given to the predictor (s)
  int predicted_reward_samples = 20;  ///< equally weighted TRFD samples per replan (>= 1)
  TreePlannerOptions planner;
  TrafficOptions traffic;
  EgoNoiseOptions ego_noise;  ///< perturbation of the ego's driving (off by default)
  /// false: the log keeps no replans (the format allows none), only the
  /// states, map, closed-loop measures and provenance: source data for
  /// training predictors, ~30 x smaller in a store (a replan stores ~100
  /// candidates of 30 states, and the predictions). The robot still replans
  /// as usual.
  bool log_replans = true;
  /// Empty when valid, else "replan_period_s = 0: must be > 0".
  std::string Validate() const;
  /// Validate() and, for scenes simulated at `dt_s`, that replan_period_s is a
  /// whole multiple of it.
  std::string ValidateFor(double dt_s) const;
};

/// Closed-loop measures of one scene, accumulated frame by frame (tbsim
/// style: Reset / AddFrame / Finalize). A frame is one simulation step
/// (rows 1..N: the initial row is not a driven frame).
///   frames_in_collision   frames where the ego box overlaps another's
///                         (separating-axis gap < 0)
///   total_collision_cost  Σ over frames Σ over overlapping agents σ(−κ·d):
///                         the planner's collision term (κ = collision_sharpness)
///                         on the pairs in contact; each contact frame adds > 0.5
///   collision_severity    total_collision_cost / frames_in_collision (0 when none)
///   off_road_frames       frames where the ego centre is outside every lane
///                         (distance to the nearest centreline > its half width)
///   progress_m            path length driven by the ego (m)
///   min_separation_m      smallest separating-axis gap to any other agent over
///                         the scene (m; negative = penetration; +inf when alone)
///   planner_fallbacks     replans where no candidate was feasible
class ClosedLoopMeasures {
 public:
  explicit ClosedLoopMeasures(double collision_sharpness = 4.0) : sharpness_(collision_sharpness) {}
  /// Adds one frame: the ego's state and every other agent's box at it.
  void AddFrame(const State& ego, const BoxSize& ego_size, const std::vector<State>& others,
                const std::vector<BoxSize>& other_sizes, const LaneLocator& lanes);
  void AddFallback() { ++planner_fallbacks_; }

  int frames_in_collision() const { return frames_in_collision_; }
  double total_collision_cost() const { return total_collision_cost_; }
  double collision_severity() const {
    return frames_in_collision_ > 0 ? total_collision_cost_ / frames_in_collision_ : 0.0;
  }
  int off_road_frames() const { return off_road_frames_; }
  double progress_m() const { return progress_m_; }
  double min_separation_m() const { return min_separation_m_; }
  int planner_fallbacks() const { return planner_fallbacks_; }
  /// The measures in the order above, as stored in Deployment::closed_loop
  /// (min_separation_m omitted when there was nobody else).
  std::vector<std::pair<std::string, double>> ToList() const;

 private:
  double sharpness_;
  int frames_in_collision_ = 0;
  double total_collision_cost_ = 0.0;
  int off_road_frames_ = 0;
  double progress_m_ = 0.0;
  double min_separation_m_ = 1e300;
  int planner_fallbacks_ = 0;
  bool has_last_ = false;
  Point2 last_;
};

/// What one closed-loop run produced.
struct SimulationResult {
  Deployment log;  ///< valid hindsight.deployment/1, closed_loop and provenance filled
  ClosedLoopMeasures measures;
  int replans = 0;        ///< logged replans (over the scene's duration; 0 without log_replans)
  int planner_calls = 0;  ///< every replan, the unlogged tail's included
  double planner_seconds = 0.0;  ///< wall time of all planner_calls (incl. prediction)
  int suite_index = -1;          ///< the scene's index in its suite (SimulateSuite sets it)
};

/// Runs `scenario` in closed loop with the tree planner and `predictor`.
/// Replans are logged every replan_period_s over the scene's duration_s; the
/// states run one planning horizon (2 x stage_duration_s) longer, the robot
/// still driving and replanning (unlogged), so that every logged replan is
/// scored against a complete observed future. Closed-loop measures cover the
/// scene's duration only. With options.ego_noise on, the ego drives its plan
/// perturbed (EgoNoiseOptions) and provenance gains "ego_noise" (the scale)
/// and "ego_noise_model"; without options.log_replans the log has no replans
/// and provenance says "replans": "not logged".
/// Deterministic: the same scenario, options and predictor give a
/// bit-identical log. Throws InvalidInput for invalid options.
SimulationResult SimulateScenario(const Scenario& scenario, const Predictor& predictor,
                                  const SimulationOptions& options = {});

/// The planner's call at logged replan `replan` of `log`, made again from the
/// log: `log` is what SimulateScenario(scenario, ·, options) wrote (or a store's
/// copy of it: float64 rows round-trip exactly). The snapshot comes from the
/// log's rows (options.history_s of history), the ego's route is replayed
/// through every earlier replan, and the problem is built by the closed loop's
/// own code; only the traffic is not re-run (the predictor sees nothing of
/// it). With the predictor of the run it returns the logged candidate set
/// and executed index bit for bit (tested); with another one (e.g. one that
/// replaces an agent's prediction by its observed future) it answers "what
/// would the planner have done". Throws InvalidInput when `replan` is out of
/// range, the options are invalid, or the log does not fit the scenario
/// (dt_s, a step off the replan period, an agent without a row at the step).
PlanResult ReplanFromLog(const Scenario& scenario, const Deployment& log, std::size_t replan,
                         const Predictor& predictor, const SimulationOptions& options = {});

}  // namespace hindsight
