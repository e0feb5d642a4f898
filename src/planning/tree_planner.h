// The sampling tree planner (DESIGN §2, the stand-in for the paper's
// tree-policy MPC): a two-stage tree of cubic-Hermite spline trajectories from
// a grid of end states (lateral offset in lane widths, acceleration, heading
// change), the feasibility filter, <= 100 leaves (the candidate set A_t);
// ego-conditioned predictions for every first-stage branch in one batched
// call; expected cost over the predicted joint modes through the tree, where
// the second stage is a contingency (a child per predicted scenario).
//
// Cost of a leaf under a scenario: L = −R_tpp, the same `tpp` reward that
// scores the log (collision by the separating-axis gap, lane, progress,
// control), evaluated against the predicted futures instead of observed ones.
//
// Tree policy: for first-stage node i and scenario k, child j*(i, k) =
// argmin_j L(i, j, k); V_i = Σ_k p_ik L(i, j*(i, k), k); i* = argmin_i V_i.
// The executed candidate is the leaf (i*, j*(i*, k_ml)), k_ml the most likely
// scenario of branch i*. Ties go to the lower index.
#pragma once

#include <string>
#include <vector>

#include "dynamics/dynamics.h"
#include "map/lane_geometry.h"
#include "prediction/predictor.h"
#include "reward/tpp.h"

namespace hindsight {

/// Options of the tree planner; the defaults are DESIGN §2's.
struct TreePlannerOptions {
  double stage_duration_s = 1.5;  ///< each of the two stages (H = 2 · 1.5 s / dt)
  int max_children = 10;          ///< per node (<= 10 keeps <= 100 leaves)
  /// End-state grid of one stage: lateral targets in lane widths from the
  /// reference path (0 = keep, ±1 = neighbour lane), accelerations (m/s²)
  /// held over the stage, and heading offsets (rad) of the end state from the
  /// path direction. Children are the first `max_children` feasible grid
  /// points in the order: lateral-major, then acceleration, then heading.
  std::vector<double> lateral_offsets_lanes = {0.0, -1.0, 1.0};
  std::vector<double> accelerations_mps2 = {0.0, -2.0, 1.5, -5.0};
  std::vector<double> heading_offsets_rad = {0.0};
  FeasibilityLimits limits;
  /// End speeds above the path's speed limit by more than this are dropped.
  double speed_limit_margin_mps = 1.0;
  TppParams cost;  ///< L = −R_tpp with these parameters
  std::string Validate() const;
};

/// What the planner needs besides the snapshot.
struct PlanningProblem {
  const SceneSnapshot* scene = nullptr;  ///< ego state = scene->ego.history.back()
  const LaneCurve* reference = nullptr;  ///< the ego's route centreline (its lane sequence)
  double lane_width_m = 3.6;             ///< width used for lateral targets
  double speed_limit_mps = 25.0;         ///< of the reference path
};

/// The planner's outcome (a status, not an exception: OMPL style).
struct PlanResult {
  enum class Status { kOk, kNoFeasibleCandidate };
  Status status = Status::kOk;
  int num_candidates = 0;          ///< K leaves (<= max_children²)
  int horizon = 0;                 ///< H rows per leaf
  std::vector<State> candidates;   ///< [K, H]; row h is the ego state at step + h + 1
  std::vector<int> leaf_branch;    ///< [K]: the first-stage node of each leaf
  int executed = 0;                ///< index of the executed leaf
  int executed_branch = 0;         ///< its first-stage node i*
  Prediction prediction;           ///< [B first-stage nodes, A, K_modes, H]
  /// The executed leaf's reward R = −L under each mode of its branch, and the
  /// branch's mode probabilities (for TRFD).
  std::vector<double> executed_mode_rewards;
  std::vector<double> executed_mode_probs;
  double expected_cost = 0.0;      ///< V_{i*}
};

class TreePlanner {
 public:
  /// Throws InvalidInput when options are invalid.
  explicit TreePlanner(const TreePlannerOptions& options = {});
  const TreePlannerOptions& options() const { return options_; }
  /// Plans one replanning step. Calls predictor.Predict exactly once, with the
  /// B first-stage branches (each extended to H rows by holding its end
  /// speed along the path), and evaluates every leaf under every mode. When no
  /// grid point is feasible returns kNoFeasibleCandidate with a single
  /// candidate: maximum braking along the current heading.
  PlanResult Plan(const PlanningProblem& problem, const Predictor& predictor) const;

 private:
  TreePlannerOptions options_;
};

}  // namespace hindsight
