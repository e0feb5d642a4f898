#include "driving/planning/tree_planner.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "core/error.h"
#include "driving/planning/spline.h"

namespace hindsight {
namespace {

// A predicted human slower than this over a step keeps its previous heading
// (m/s): the direction of a near-zero displacement is noise.
constexpr double kMinHeadingSpeed_mps = 0.5;

bool Finite(const State& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.heading_rad) &&
         std::isfinite(s.speed_mps);
}

std::string CheckGrid(const char* name, const std::vector<double>& values, double max_abs) {
  if (values.empty()) return fmt::format("{} is empty: needs at least one value", name);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]) || std::abs(values[i]) >= max_abs) {
      return fmt::format("{}[{}] = {}: must be finite with |value| < {}", name, i, values[i],
                         max_abs);
    }
  }
  return "";
}

// The tree before prediction: B branch plans [B, H] and the leaves [K, H].
struct Tree {
  std::vector<State> plans;
  std::vector<State> leaves;
  std::vector<int> leaf_branch;
  int num_plans = 0;
  int num_leaves = 0;
};

class TreeBuilder {
 public:
  TreeBuilder(const TreePlannerOptions& options, const PlanningProblem& problem, int steps,
              double dt_s)
      : o_(options), p_(problem), steps_(steps), dt_s_(dt_s) {}

  // The children of `node` in the documented order: grid points lateral-major,
  // then acceleration, then heading; then the hard-brake child. The first
  // max_children that are reachable, feasible and within the speed limit.
  std::vector<Stage> Expand(const PathPose& node) const {
    const double lane = std::round(node.lateral_m / p_.lane_width_m);
    std::vector<Stage> children;
    const auto consider = [&](const StageTarget& target) {
      if (static_cast<int>(children.size()) >= o_.max_children) return;
      std::optional<Stage> stage =
          BuildStage(*p_.reference, node, target, steps_, dt_s_, o_.limits);
      if (!stage) return;
      if (stage->end.state.speed_mps > p_.speed_limit_mps + o_.speed_limit_margin_mps) return;
      if (o_.end_on_lane && !OnSomeLane(stage->end.state)) return;
      if (!CheckFeasibility(node.state, stage->rows, dt_s_, o_.limits).feasible) return;
      children.push_back(std::move(*stage));
    };
    for (const double lateral : o_.lateral_offsets_lanes) {
      for (const double accel : o_.accelerations_mps2) {
        for (const double heading : o_.heading_offsets_rad) {
          consider({(lane + lateral) * p_.lane_width_m, accel, heading});
        }
      }
    }
    if (o_.hard_brake_mps2) consider({lane * p_.lane_width_m, *o_.hard_brake_mps2, 0.0});
    return children;
  }

  // True when `end` lies in a lane driven its way (LaneOf: within half the
  // lane's width, direction within 60°), or the map has no lanes.
  bool OnSomeLane(const State& end) const {
    const LaneNetwork* lanes = p_.scene->lanes;
    if (lanes == nullptr || lanes->num_lanes() == 0) return true;
    return lanes->LaneOf(end, /*slack_m=*/1e-6) >= 0;
  }

  // The prediction plan's second half: keep the end's lateral offset, hold
  // its speed along the path (the keep / zero-acceleration child).
  std::vector<State> Continuation(const PathPose& node) const {
    std::optional<Stage> stage =
        BuildStage(*p_.reference, node, {node.lateral_m, 0.0, 0.0}, steps_, dt_s_, o_.limits);
    HINDSIGHT_CHECK(stage.has_value());  // no lateral move: always reachable
    return std::move(stage->rows);
  }

  Tree Build(const PathPose& root) const {
    Tree tree;
    for (const Stage& first : Expand(root)) {
      const std::vector<Stage> second = Expand(first.end);
      if (second.empty()) continue;
      const std::vector<State> rest = Continuation(first.end);
      tree.plans.insert(tree.plans.end(), first.rows.begin(), first.rows.end());
      tree.plans.insert(tree.plans.end(), rest.begin(), rest.end());
      for (const Stage& child : second) {
        tree.leaves.insert(tree.leaves.end(), first.rows.begin(), first.rows.end());
        tree.leaves.insert(tree.leaves.end(), child.rows.begin(), child.rows.end());
        tree.leaf_branch.push_back(tree.num_plans);
        ++tree.num_leaves;
      }
      ++tree.num_plans;
    }
    return tree;
  }

  // kNoFeasibleCandidate: maximum braking along the current heading, one
  // plan that is also the one leaf. The speed bound is raised to the current
  // speed so that braking starts from where the ego is.
  Tree Fallback(const State& ego) const {
    FeasibilityLimits limits = o_.limits;
    limits.max_speed_mps = std::max(limits.max_speed_mps, ego.speed_mps);
    Tree tree;
    State s = ego;
    for (int h = 0; h < 2 * steps_; ++h) {
      s = StepUnicycle(s, {limits.min_accel_mps2, 0.0}, dt_s_, limits);
      tree.plans.push_back(s);
    }
    tree.leaves = tree.plans;
    tree.leaf_branch = {0};
    tree.num_plans = tree.num_leaves = 1;
    return tree;
  }

 private:
  const TreePlannerOptions& o_;
  const PlanningProblem& p_;
  int steps_;
  double dt_s_;
};

// The predicted futures of plan b under joint mode k, as the reward sees
// them: positions as predicted; headings from consecutive positions (row −1
// is the human's current position), the previous heading kept where the
// human barely moves (the current heading before row 0); speeds from the
// displacements; sizes from the snapshot; every row observed.
void FillFutures(const SceneSnapshot& scene, const Prediction& prediction, int b, int k,
                 std::vector<AgentFuture>* futures) {
  const int H = prediction.horizon;
  const double min_step_m = kMinHeadingSpeed_mps * scene.dt_s;
  for (int a = 0; a < prediction.num_humans; ++a) {
    const AgentTrack& human = scene.humans[a];
    AgentFuture& f = (*futures)[a];
    f.size = human.size;
    f.states.resize(static_cast<std::size_t>(H));
    f.observed.assign(static_cast<std::size_t>(H), 1);
    Point2 prev = human.history.back().position();
    double heading = human.history.back().heading_rad;
    for (int h = 0; h < H; ++h) {
      const Point2& p = prediction.at(b, a, k, h);
      const double dx = p.x_m - prev.x_m, dy = p.y_m - prev.y_m;
      const double step_m = std::hypot(dx, dy);
      if (step_m > min_step_m) heading = std::atan2(dy, dx);
      f.states[h] = State{p.x_m, p.y_m, heading, step_m / scene.dt_s};
      prev = p;
    }
  }
}

}  // namespace

std::string TreePlannerOptions::Validate() const {
  if (!(std::isfinite(stage_duration_s) && stage_duration_s > 0.0)) {
    return fmt::format("stage_duration_s = {}: must be finite and > 0", stage_duration_s);
  }
  if (max_children < 1 || max_children > 10) {
    return fmt::format("max_children = {}: must be in [1, 10] (at most 100 leaves)", max_children);
  }
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  if (auto e = CheckGrid("lateral_offsets_lanes", lateral_offsets_lanes, kUnbounded); !e.empty()) {
    return e;
  }
  if (auto e = CheckGrid("accelerations_mps2", accelerations_mps2, kUnbounded); !e.empty()) {
    return e;
  }
  if (auto e = CheckGrid("heading_offsets_rad", heading_offsets_rad, 0.5 * std::numbers::pi);
      !e.empty()) {
    return e;
  }
  if (hard_brake_mps2 && !std::isfinite(*hard_brake_mps2)) {
    return fmt::format("hard_brake_mps2 = {}: must be finite (or nullopt for none)",
                       *hard_brake_mps2);
  }
  if (auto e = limits.Validate(); !e.empty()) return "limits." + e;
  if (!(std::isfinite(speed_limit_margin_mps) && speed_limit_margin_mps >= 0.0)) {
    return fmt::format("speed_limit_margin_mps = {}: must be finite and >= 0",
                       speed_limit_margin_mps);
  }
  for (const auto& [name, value] : cost.ToList()) {
    if (!std::isfinite(value)) return fmt::format("cost.{} = {}: must be finite", name, value);
  }
  if (cost.collision_sharpness < 0.0) {
    return fmt::format("cost.collision_sharpness = {}: must be >= 0", cost.collision_sharpness);
  }
  return "";
}

TreePlanner::TreePlanner(const TreePlannerOptions& options) : options_(options) {
  if (const std::string e = options_.Validate(); !e.empty()) {
    ThrowInvalid("TreePlannerOptions: {}", e);
  }
}

PlanResult TreePlanner::Plan(const PlanningProblem& problem, const Predictor& predictor) const {
  // --- the problem ---
  if (problem.scene == nullptr) ThrowInvalid("PlanningProblem.scene is null");
  if (problem.reference == nullptr || problem.reference->empty()) {
    ThrowInvalid("PlanningProblem.reference is null or empty");
  }
  if (!(std::isfinite(problem.lane_width_m) && problem.lane_width_m > 0.0)) {
    ThrowInvalid("PlanningProblem.lane_width_m = {}: must be finite and > 0", problem.lane_width_m);
  }
  if (!(std::isfinite(problem.speed_limit_mps) && problem.speed_limit_mps > 0.0)) {
    ThrowInvalid("PlanningProblem.speed_limit_mps = {}: must be finite and > 0",
                 problem.speed_limit_mps);
  }
  const SceneSnapshot& scene = *problem.scene;
  if (scene.ego.history.empty()) ThrowInvalid("PlanningProblem.scene: the ego history is empty");
  const State& ego = scene.ego.history.back();
  if (!Finite(ego)) {
    ThrowInvalid("PlanningProblem.scene: the ego state ({}, {}, {}, {}) is not finite", ego.x_m,
                 ego.y_m, ego.heading_rad, ego.speed_mps);
  }
  const double dt_s = scene.dt_s;
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    ThrowInvalid("PlanningProblem.scene.dt_s = {}: must be finite and > 0", dt_s);
  }
  const double steps_real = options_.stage_duration_s / dt_s;
  const int steps = static_cast<int>(std::llround(steps_real));
  if (steps < 1 || std::abs(steps_real - steps) > 1e-6) {
    ThrowInvalid(
        "TreePlannerOptions.stage_duration_s = {}: not a whole number of scene steps "
        "(dt_s = {})",
        options_.stage_duration_s, dt_s);
  }
  const int H = 2 * steps;

  // --- the tree (independent of the prediction) ---
  const TreeBuilder builder(options_, problem, steps, dt_s);
  const LaneCurve::Frenet frenet = problem.reference->Project(ego.position());
  Tree tree = builder.Build(PathPose{ego, frenet.s_m, frenet.lateral_m});
  PlanResult result;
  if (tree.num_leaves == 0) {
    result.status = PlanResult::Status::kNoFeasibleCandidate;
    tree = builder.Fallback(ego);
  }
  const int B = tree.num_plans, K = tree.num_leaves;

  // --- one batched, ego-conditioned prediction ---
  EgoPlans plans;
  plans.num_plans = B;
  plans.horizon = H;
  plans.states = std::move(tree.plans);
  const int A = static_cast<int>(scene.humans.size());
  result.prediction = predictor.Predict(scene, plans);
  ValidatePrediction(result.prediction, B, A, H, fmt::format("predictor \"{}\"", predictor.name()));
  const int M = A > 0 ? result.prediction.num_modes : 1;  // scenarios per branch
  const auto prob = [&](int b, int k) { return A > 0 ? result.prediction.prob(b, 0, k) : 1.0; };

  // --- cost of every leaf under every mode of its branch: L = −R_tpp ---
  const TppReward reward(options_.cost);
  std::vector<AgentFuture> futures(static_cast<std::size_t>(A));
  RewardContext ctx;
  ctx.ego_now = ego;
  ctx.ego_size = scene.ego.size;
  ctx.dt_s = dt_s;
  ctx.horizon = H;
  ctx.others = futures;
  ctx.lanes = scene.lanes != nullptr ? &scene.lanes->locator() : nullptr;
  std::vector<double> cost(static_cast<std::size_t>(K) * M);  // [K, M]
  std::vector<int> first_leaf(static_cast<std::size_t>(B) + 1, K);
  for (int leaf = K - 1; leaf >= 0; --leaf) first_leaf[tree.leaf_branch[leaf]] = leaf;
  std::vector<double> rewards;
  for (int b = 0; b < B; ++b) {
    const int begin = first_leaf[b], count = first_leaf[b + 1] - begin;
    HINDSIGHT_CHECK(count >= 1);
    rewards.resize(static_cast<std::size_t>(count));
    const std::span<const State> leaves(tree.leaves.data() + static_cast<std::size_t>(begin) * H,
                                        static_cast<std::size_t>(count) * H);
    for (int k = 0; k < M; ++k) {
      FillFutures(scene, result.prediction, b, k, &futures);
      reward.Evaluate(ctx, leaves, rewards);
      for (int j = 0; j < count; ++j)
        cost[static_cast<std::size_t>(begin + j) * M + k] = -rewards[j];
    }
  }

  // --- the tree policy: j*(i, k) = argmin_j L(i, j, k), V_i = Σ_k p_ik L(i, j*, k),
  // i* = argmin_i V_i; executed (i*, j*(i*, k_ml)). Ties to the lower index. ---
  const auto best_child = [&](int b, int k) {
    int best = first_leaf[b];
    for (int leaf = best + 1; leaf < first_leaf[b + 1]; ++leaf) {
      if (cost[static_cast<std::size_t>(leaf) * M + k] <
          cost[static_cast<std::size_t>(best) * M + k]) {
        best = leaf;
      }
    }
    return best;
  };
  int best_branch = 0;
  double best_value = 0.0;
  for (int b = 0; b < B; ++b) {
    double value = 0.0;
    for (int k = 0; k < M; ++k)
      value += prob(b, k) * cost[static_cast<std::size_t>(best_child(b, k)) * M + k];
    if (b == 0 || value < best_value) {
      best_branch = b;
      best_value = value;
    }
  }
  int k_ml = 0;
  for (int k = 1; k < M; ++k) {
    if (prob(best_branch, k) > prob(best_branch, k_ml)) k_ml = k;
  }

  result.num_candidates = K;
  result.horizon = H;
  result.candidates = std::move(tree.leaves);
  result.leaf_branch = std::move(tree.leaf_branch);
  result.executed_branch = best_branch;
  result.executed = best_child(best_branch, k_ml);
  result.expected_cost = best_value;
  result.executed_mode_rewards.resize(static_cast<std::size_t>(M));
  result.executed_mode_probs.resize(static_cast<std::size_t>(M));
  for (int k = 0; k < M; ++k) {
    result.executed_mode_rewards[k] = -cost[static_cast<std::size_t>(result.executed) * M + k];
    result.executed_mode_probs[k] = prob(best_branch, k);
  }
  return result;
}

}  // namespace hindsight
