#include "sim/closed_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "geometry/box.h"
#include "metrics/trfd.h"
#include "reward/tpp.h"

namespace hindsight {
namespace {

// Steps per period, when `period_s` is a whole multiple of `dt_s` (within 1e-9).
int WholeSteps(double period_s, double dt_s) {
  const double n = period_s / dt_s;
  const double rounded = std::round(n);
  return std::abs(n - rounded) < 1e-9 * std::max(1.0, n) ? static_cast<int>(rounded) : -1;
}

// The ego's route as the planner's reference: the lanes from the one the ego
// is in onwards. The ego stays on its planned route while it is within its
// lanes; after a lane change it follows the new lane and its successors
// (RouteAlongSuccessors: the successor best aligned with its heading).
class EgoRoute {
 public:
  static constexpr double kRouteLength_m = 1000.0;
  EgoRoute(const LaneNetwork& network, std::vector<int> route)
      : network_(network), route_(std::move(route)) {}

  // Updates the route for the ego at `pose`; returns the reference curve and
  // the lane the ego is in (-1 when on none: the reference is kept).
  int Update(const State& pose) {
    const int on_route = FindOnRoute(pose);
    if (on_route >= 0) {
      if (on_route != position_ || reference_.empty()) {
        position_ = on_route;
        Rebuild();
      }
      return route_[position_];
    }
    const int lane = network_.LaneOf(pose);
    if (lane < 0) return -1;
    // Left the route (a lane change): continue along the new lane and the
    // successors best aligned with the ego's heading (the traffic's rule).
    route_ = RouteAlongSuccessors(network_, lane, pose.heading_rad, kRouteLength_m);
    position_ = 0;
    Rebuild();
    return lane;
  }
  const LaneCurve& reference() const { return reference_; }

 private:
  int FindOnRoute(const State& pose) const {
    const Point2 p = pose.position();
    for (int i = std::max(0, position_); i < static_cast<int>(route_.size()); ++i) {
      const int lane = route_[i];
      const LaneCurve& c = network_.curve(lane);
      const LaneCurve::Frenet f = c.Project(p);
      const bool last = i + 1 == static_cast<int>(route_.size());
      if (std::abs(f.lateral_m) <= 0.5 * network_.width_m(lane) + 0.25 && f.s_m >= -1.0 &&
          (f.s_m <= c.length_m() || last))
        return i;
    }
    return -1;
  }
  void Rebuild() {
    reference_ = network_.curve(route_[position_]);
    for (std::size_t i = position_ + 1; i < route_.size(); ++i)
      reference_ = reference_.Concatenated(network_.curve(route_[i]));
  }

  const LaneNetwork& network_;
  std::vector<int> route_;
  int position_ = 0;
  LaneCurve reference_;
};

AgentTrack Track(int agent, const std::string& id, const std::string& type, const BoxSize& size,
                 const std::vector<State>& rows, std::int64_t step, int history_steps) {
  AgentTrack t;
  t.agent = agent;
  t.id = id;
  t.type = type;
  t.size = size;
  const std::int64_t first = std::max<std::int64_t>(0, step - history_steps);
  for (std::int64_t r = first; r <= step; ++r) {
    t.history.push_back(rows[r]);
    t.observed.push_back(1);
  }
  return t;
}

}  // namespace

std::string SimulationOptions::Validate() const {
  if (!(replan_period_s > 0.0 && replan_period_s <= 3600.0))
    return fmt::format("replan_period_s = {}: must be in (0, 3600]", replan_period_s);
  if (!(history_s >= 0.0 && history_s <= 3600.0))
    return fmt::format("history_s = {}: must be in [0, 3600]", history_s);
  if (predicted_reward_samples < 1)
    return fmt::format("predicted_reward_samples = {}: must be >= 1", predicted_reward_samples);
  if (std::string e = planner.Validate(); !e.empty()) return "planner." + e;
  if (std::string e = traffic.Validate(); !e.empty()) return "traffic." + e;
  return "";
}

std::string SimulationOptions::ValidateFor(double dt_s) const {
  if (std::string e = Validate(); !e.empty()) return e;
  if (WholeSteps(replan_period_s, dt_s) < 1)
    return fmt::format("replan_period_s = {}: must be a whole multiple of dt_s = {}",
                       replan_period_s, dt_s);
  return "";
}

void ClosedLoopMeasures::AddFrame(const State& ego, const BoxSize& ego_size,
                                  const std::vector<State>& others,
                                  const std::vector<BoxSize>& other_sizes,
                                  const LaneLocator& lanes) {
  HINDSIGHT_CHECK(others.size() == other_sizes.size());
  const OrientedBox e = OrientedBox::FromState(ego, ego_size);
  bool in_collision = false;
  for (std::size_t j = 0; j < others.size(); ++j) {
    const double d = SeparatingAxisGap(e, OrientedBox::FromState(others[j], other_sizes[j]));
    min_separation_m_ = std::min(min_separation_m_, d);
    if (d < 0.0) {
      in_collision = true;
      total_collision_cost_ += 1.0 / (1.0 + std::exp(sharpness_ * d));  // σ(−κ·d)
    }
  }
  if (in_collision) ++frames_in_collision_;
  if (!lanes.empty()) {
    const LaneLocator::Nearest n = lanes.Query(ego.position());
    if (n.distance_m > 0.5 * n.width_m) ++off_road_frames_;
  }
  const Point2 p = ego.position();
  if (has_last_) progress_m_ += std::hypot(p.x_m - last_.x_m, p.y_m - last_.y_m);
  last_ = p;
  has_last_ = true;
}

std::vector<std::pair<std::string, double>> ClosedLoopMeasures::ToList() const {
  std::vector<std::pair<std::string, double>> list = {
      {"frames_in_collision", frames_in_collision_},
      {"total_collision_cost", total_collision_cost_},
      {"collision_severity", collision_severity()},
      {"off_road_frames", off_road_frames_},
      {"progress_m", progress_m_},
  };
  if (min_separation_m_ < 1e299) list.emplace_back("min_separation_m", min_separation_m_);
  list.emplace_back("planner_fallbacks", planner_fallbacks_);
  return list;
}

SimulationResult SimulateScenario(const Scenario& scenario, const Predictor& predictor,
                                  const SimulationOptions& options) {
  const double dt = scenario.dt_s;
  if (std::string e = options.ValidateFor(dt); !e.empty())
    ThrowInvalid("simulation options: {}", e);
  const int replan_every = WholeSteps(options.replan_period_s, dt);
  const int history_steps = static_cast<int>(std::llround(options.history_s / dt));
  if (!(scenario.duration_s / dt <= 1e7))
    ThrowInvalid("scenario \"{}\": duration_s = {} at dt_s = {}: more than 1e7 steps", scenario.id,
                 scenario.duration_s, dt);
  // The scene's replans cover duration_s; the log runs one planning horizon
  // longer (the robot keeps driving and replanning, unlogged), so that every
  // logged replan is scored against a complete observed future.
  const int num_steps = static_cast<int>(std::llround(scenario.duration_s / dt));
  const int horizon_steps =
      static_cast<int>(std::llround(2.0 * options.planner.stage_duration_s / dt));
  const int total_steps = num_steps + horizon_steps;
  const int num_rows = total_steps + 1;

  const LaneNetwork network(scenario.map);
  TrafficWorld traffic(&network, scenario.humans, options.traffic);
  const TreePlanner planner(options.planner);
  EgoRoute route(network, scenario.ego_route);

  const int num_humans = static_cast<int>(scenario.humans.size());
  SimulationResult result;
  result.measures = ClosedLoopMeasures(options.planner.cost.collision_sharpness);
  Deployment& log = result.log;
  log.scene = scenario.id;
  log.dt_s = dt;
  log.seed = static_cast<std::int64_t>(scenario.seed);
  log.map = scenario.map;
  log.reward.name = "tpp";
  log.reward.params = options.planner.cost.ToList();
  {
    Agent& ego = log.agents.emplace_back();
    ego.id = "ego";
    ego.type = "vehicle";
    ego.size = scenario.ego_size;
    ego.is_ego = true;
  }
  for (const Vehicle& v : scenario.humans) {
    Agent& a = log.agents.emplace_back();
    a.id = v.id;
    a.type = v.type;
    a.size = v.size;
  }
  std::vector<std::vector<State>> rows(log.agents.size());
  for (auto& r : rows) r.reserve(num_rows);

  std::vector<BoxSize> human_sizes;
  for (const Vehicle& v : scenario.humans) human_sizes.push_back(v.size);
  auto record = [&](const State& ego_state) {
    rows[0].push_back(ego_state);
    std::vector<State> poses(num_humans);
    for (int i = 0; i < num_humans; ++i) {
      poses[i] = traffic.Pose(i);
      rows[i + 1].push_back(poses[i]);
    }
    return poses;
  };

  State ego = scenario.ego_start;
  record(ego);
  std::vector<State> plan_rows;  // the executed candidate, consumed row by row
  std::size_t plan_next = 0;

  for (int step = 0; step < total_steps; ++step) {
    const bool in_scene = step < num_steps;
    if (step % replan_every == 0) {
      const int lane = route.Update(ego);
      SceneSnapshot snapshot;
      snapshot.dt_s = dt;
      snapshot.step = step;
      snapshot.lanes = &network;
      snapshot.ego = Track(0, "ego", "vehicle", scenario.ego_size, rows[0], step, history_steps);
      for (int i = 0; i < num_humans; ++i)
        snapshot.humans.push_back(Track(i + 1, log.agents[i + 1].id, log.agents[i + 1].type,
                                        human_sizes[i], rows[i + 1], step, history_steps));
      PlanningProblem problem;
      problem.scene = &snapshot;
      problem.reference = &route.reference();
      problem.lane_width_m = lane >= 0 ? network.width_m(lane) : 3.6;
      problem.speed_limit_mps = lane >= 0
                                    ? network.speed_limit_mps(lane, scenario.ego_speed_limit_mps)
                                    : scenario.ego_speed_limit_mps;

      const auto t0 = std::chrono::steady_clock::now();
      PlanResult plan = planner.Plan(problem, predictor);
      ++result.planner_calls;
      result.planner_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (in_scene && plan.status != PlanResult::Status::kOk) result.measures.AddFallback();

      Replan r;
      r.step = step;
      r.num_candidates = plan.num_candidates;
      r.horizon = plan.horizon;
      r.executed = plan.executed;
      r.candidates = plan.candidates;
      const Prediction& pred = plan.prediction;
      if (pred.num_humans > 0) {
        const int b = plan.executed_branch;
        for (int a = 0; a < pred.num_humans; ++a) {
          HumanPrediction& hp = r.predictions.emplace_back();
          hp.agent = snapshot.humans[a].agent;
          hp.num_modes = pred.num_modes;
          hp.horizon = pred.horizon;
          for (int k = 0; k < pred.num_modes; ++k) {
            hp.probs.push_back(pred.prob(b, a, k));
            for (int h = 0; h < pred.horizon; ++h) hp.modes.push_back(pred.at(b, a, k, h));
          }
        }
        r.predicted_rewards = EquallyWeightedSamples(
            plan.executed_mode_rewards, plan.executed_mode_probs, options.predicted_reward_samples);
      }
      if (in_scene) {
        log.replans.push_back(std::move(r));
        ++result.replans;
      }
      plan_rows.assign(
          plan.candidates.begin() + static_cast<std::ptrdiff_t>(plan.executed) * plan.horizon,
          plan.candidates.begin() + static_cast<std::ptrdiff_t>(plan.executed + 1) * plan.horizon);
      plan_next = 0;
    }
    // Humans react to the ego where it is now; then the ego moves along its plan.
    traffic.Step(EgoView{ego, scenario.ego_size, true}, dt, (step + 1) * dt);
    if (plan_next < plan_rows.size()) {
      ego = plan_rows[plan_next++];
    } else {  // the plan ran out (replan period > horizon): hold speed and heading
      ego = StepUnicycle(ego, UnicycleControl{}, dt, options.planner.limits);
    }
    const std::vector<State> poses = record(ego);
    if (in_scene)
      result.measures.AddFrame(ego, scenario.ego_size, poses, human_sizes, network.locator());
  }

  for (std::size_t i = 0; i < log.agents.size(); ++i) {
    log.agents[i].rows = std::move(rows[i]);
    log.agents[i].observed.assign(log.agents[i].rows.size(), 1);
  }
  log.closed_loop = result.measures.ToList();
  log.provenance = {
      {"simulator", "hindsight simulate 0.1.0"},
      {"template", scenario.template_name},
      {"behavior", scenario.behavior},
      {"predictor", predictor.name()},
      {"planner", fmt::format("tree: 2 stages x {} s, <= {} children, replan every {} s",
                              options.planner.stage_duration_s, options.planner.max_children,
                              options.replan_period_s)},
  };
  ValidateDeployment(log, scenario.id);
  return result;
}

}  // namespace hindsight
