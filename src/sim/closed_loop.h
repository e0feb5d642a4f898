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

#include "log/deployment.h"
#include "planning/tree_planner.h"
#include "prediction/predictor.h"
#include "scenarios/scenarios.h"
#include "traffic/traffic.h"

namespace hindsight {

/// Options of one closed-loop run. Defaults: DESIGN §2.
struct SimulationOptions {
  double replan_period_s = 0.5;       ///< time between replans, a multiple of the scene's dt_s
  double history_s = 1.0;             ///< history given to the predictor (s)
  int predicted_reward_samples = 20;  ///< equally weighted TRFD samples per replan (>= 1)
  TreePlannerOptions planner;
  TrafficOptions traffic;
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
  int replans = 0;               ///< logged replans (over the scene's duration)
  int planner_calls = 0;         ///< every replan, the unlogged tail's included
  double planner_seconds = 0.0;  ///< wall time of all planner_calls (incl. prediction)
};

/// Runs `scenario` in closed loop with the tree planner and `predictor`.
/// Replans are logged every replan_period_s over the scene's duration_s; the
/// states run one planning horizon (2 x stage_duration_s) longer, the robot
/// still driving and replanning (unlogged), so that every logged replan is
/// scored against a complete observed future. Closed-loop measures cover the
/// scene's duration only.
/// Deterministic: the same scenario, options and predictor give a
/// bit-identical log. Throws InvalidInput for invalid options.
SimulationResult SimulateScenario(const Scenario& scenario, const Predictor& predictor,
                                  const SimulationOptions& options = {});

}  // namespace hindsight
