// The sampling tree planner (docs/method.md §2, the stand-in for the paper's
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
//
// Stages are BuildStage (driving/planning/spline.h) from a node towards each grid
// point. Predicted humans enter the cost at their snapshot sizes, every row
// observed, with headings from consecutive predicted positions (row −1 is
// the current position; below 0.5 m/s the previous heading is kept, the
// snapshot heading before row 0).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "driving/map/lane_geometry.h"
#include "driving/prediction/predictor.h"
#include "driving/reward/tpp.h"
#include "dynamics/dynamics.h"

namespace hindsight {

/// Options of the tree planner; the defaults are docs/method.md §2's.
struct TreePlannerOptions {
  double stage_duration_s = 1.5;  ///< each of the two stages (H = 2 · 1.5 s / dt), > 0
  int max_children = 10;          ///< per node, in [1, 10] (<= 10 keeps <= 100 leaves)
  /// End-state grid of one stage: lateral targets in lane widths (0 = keep
  /// the node's lane, +1 = the lane to its LEFT, −1 = to its right; the
  /// node's lane is round(lateral / lane_width) of the reference path),
  /// accelerations (m/s²) held over the stage, and heading offsets (rad) of
  /// the end state from the path direction. A node's children are the first
  /// `max_children` feasible points of the grid, in the order lateral-major,
  /// then acceleration, then heading, followed by the hard-brake child.
  /// Defaults (10 children): 0 (0,0) 1 (0,−2) 2 (0,+1.5) 3 (−1,0) 4 (−1,−2)
  /// 5 (−1,+1.5) 6 (+1,0) 7 (+1,−2) 8 (+1,+1.5) 9 hard brake, as (lateral,
  /// acceleration).
  std::vector<double> lateral_offsets_lanes = {0.0, -1.0, 1.0};
  std::vector<double> accelerations_mps2 = {0.0, -2.0, 1.5};
  std::vector<double> heading_offsets_rad = {0.0};
  /// The extra child after the grid: keep lane, heading offset 0, this
  /// acceleration (m/s²); nullopt for none.
  std::optional<double> hard_brake_mps2 = -5.0;
  FeasibilityLimits limits;
  /// End speeds above the path's speed limit by more than this are dropped.
  double speed_limit_margin_mps = 1.0;
  /// Drop children whose end state lies in no lane driven its way (farther
  /// than half a width from every centreline whose direction is within 60°
  /// of the end heading: LaneNetwork::LaneOf): the robot changes only into
  /// lanes that exist and go its way, never onto the shoulder or into
  /// oncoming traffic. Ignored when the scene's map has no lanes.
  bool end_on_lane = true;
  TppParams cost;  ///< L = −R_tpp with these parameters
  /// Empty when valid, else a message naming the field and its value, e.g.
  /// "max_children = 11: must be in [1, 10]".
  std::string Validate() const;
};

/// What the planner needs besides the snapshot.
struct PlanningProblem {
  const SceneSnapshot* scene = nullptr;  ///< ego state = scene->ego.history.back()
  const LaneCurve* reference = nullptr;  ///< the ego's route centreline (its lane sequence)
  double lane_width_m = 3.6;             ///< width used for lateral targets, > 0
  double speed_limit_mps = 25.0;         ///< of the reference path, > 0
};

/// The planner's outcome (a status, not an exception: OMPL style).
struct PlanResult {
  enum class Status { kOk, kNoFeasibleCandidate };
  Status status = Status::kOk;
  int num_candidates = 0;  ///< K leaves (<= max_children²)
  int horizon = 0;         ///< H rows per leaf
  /// [K, H]; row h is the ego state at step + h + 1. Leaves are ordered by
  /// branch, then by child (grid order), so leaf_branch is non-decreasing.
  std::vector<State> candidates;
  std::vector<int> leaf_branch;  ///< [K]: the first-stage node (plan index b) of each leaf
  int executed = 0;              ///< index of the executed leaf
  int executed_branch = 0;       ///< its first-stage node i*
  /// [B first-stage nodes, A, K_modes, H], as the predictor returned it for
  /// the B branch plans (first stage + its hold-speed continuation).
  Prediction prediction;
  /// The executed leaf's reward R = −L under each mode of its branch, and the
  /// branch's mode probabilities (for TRFD). With no humans: one mode, prob 1.
  std::vector<double> executed_mode_rewards;
  std::vector<double> executed_mode_probs;
  double expected_cost = 0.0;  ///< V_{i*} = Σ_k p_{i*k} L(i*, j*(i*, k), k)
};

class TreePlanner {
 public:
  /// Throws InvalidInput when options are invalid.
  explicit TreePlanner(const TreePlannerOptions& options = {});
  const TreePlannerOptions& options() const { return options_; }
  /// Plans one replanning step. Builds the tree (first-stage nodes without
  /// a feasible child are dropped), calls predictor.Predict exactly once with
  /// the B surviving first-stage branches (each extended to H rows by its
  /// keep-lane, zero-acceleration continuation: the end speed held along the
  /// path at the end's lateral offset) and evaluates every leaf under every
  /// mode of its branch. When no leaf is feasible returns
  /// kNoFeasibleCandidate with a single candidate, maximum braking
  /// (limits.min_accel_mps2) along the current heading, predicted as the one
  /// plan of the Predict call and scored like a leaf.
  /// Throws InvalidInput when the problem is malformed (null scene or
  /// reference, an empty reference or ego history, lane_width_m or
  /// speed_limit_mps not > 0, a stage that is not a whole number of dt_s
  /// steps) or the predictor's output fails ValidatePrediction.
  PlanResult Plan(const PlanningProblem& problem, const Predictor& predictor) const;

 private:
  TreePlannerOptions options_;
};

}  // namespace hindsight
