#include "driving/sim/closed_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/types.h"
#include "driving/reward/tpp.h"
#include "geometry/box.h"
#include "metrics/trfd.h"

namespace hindsight {
namespace {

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

// The planner's problem at a replan: the snapshot, the route's reference and
// the lane the ego is in (-1: none). One function for the closed loop and
// ReplanFromLog, so that both make the same call.
PlanningProblem Problem(const Scenario& scenario, const LaneNetwork& network, const EgoRoute& route,
                        int lane, const SceneSnapshot& snapshot) {
  PlanningProblem problem;
  problem.scene = &snapshot;
  problem.reference = &route.reference();
  problem.lane_width_m = lane >= 0 ? network.width_m(lane) : 3.6;
  problem.speed_limit_mps = lane >= 0 ? network.speed_limit_mps(lane, scenario.ego_speed_limit_mps)
                                      : scenario.ego_speed_limit_mps;
  return problem;
}

// The log's record of one replan: the candidate set, the executed leaf, the
// predictions of its branch and its predicted rewards.
Replan LoggedReplan(const PlanResult& plan, const SceneSnapshot& snapshot, int step,
                    int predicted_reward_samples) {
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
        plan.executed_mode_rewards, plan.executed_mode_probs, predicted_reward_samples);
  }
  return r;
}

}  // namespace

double OrnsteinUhlenbeckStep(double value, double theta_per_s, double sigma_per_sqrt_s, double dt_s,
                             double standard_normal) {
  if (!(theta_per_s >= 0.0 && std::isfinite(theta_per_s) && sigma_per_sqrt_s >= 0.0 &&
        std::isfinite(sigma_per_sqrt_s) && dt_s >= 0.0 && std::isfinite(dt_s)))
    ThrowInvalid(
        "OrnsteinUhlenbeckStep: theta_per_s = {}, sigma_per_sqrt_s = {}, dt_s = {}: each must be "
        "finite and >= 0",
        theta_per_s, sigma_per_sqrt_s, dt_s);
  if (theta_per_s == 0.0) return value + sigma_per_sqrt_s * std::sqrt(dt_s) * standard_normal;
  // (1 − e^{−2θdt}) / (2θ) through expm1: exact to rounding also for θ·dt ≪ 1.
  const double variance_factor = -std::expm1(-2.0 * theta_per_s * dt_s) / (2.0 * theta_per_s);
  return value * std::exp(-theta_per_s * dt_s) +
         sigma_per_sqrt_s * std::sqrt(variance_factor) * standard_normal;
}

std::string EgoNoiseOptions::Validate() const {
  auto non_negative = [](const char* name, double v) -> std::string {
    if (v >= 0.0 && std::isfinite(v)) return "";
    return fmt::format("{} = {}: must be finite and >= 0", name, v);
  };
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"scale", scale},
        {"lateral_theta_per_s", lateral_theta_per_s},
        {"lateral_sigma_mps_per_sqrt_s", lateral_sigma_mps_per_sqrt_s},
        {"longitudinal_theta_per_s", longitudinal_theta_per_s},
        {"longitudinal_sigma_mps_per_sqrt_s", longitudinal_sigma_mps_per_sqrt_s}})
    if (std::string e = non_negative(name, value); !e.empty()) return e;
  if (std::string e = non_negative("smoothing_time_s", smoothing_time_s); !e.empty()) return e;
  if (!(fade_speed_mps > 0.0 && std::isfinite(fade_speed_mps)))
    return fmt::format("fade_speed_mps = {}: must be finite and > 0", fade_speed_mps);
  return "";
}

EgoNoise::EgoNoise(const EgoNoiseOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {
  if (std::string e = options_.Validate(); !e.empty()) ThrowInvalid("ego noise options: {}", e);
}

void EgoNoise::Replan() {
  x_m_ = 0.0;
  y_m_ = 0.0;
  u_lon_ref_ = u_lon_;
  v_lat_ref_ = v_lat_;
}

State EgoNoise::Apply(const State& planned, double dt_s) {
  if (!options_.enabled()) return planned;
  const double xi_lon = rng_.Normal();
  const double xi_lat = rng_.Normal();
  z_lon_ = OrnsteinUhlenbeckStep(z_lon_, options_.longitudinal_theta_per_s,
                                 options_.scale * options_.longitudinal_sigma_mps_per_sqrt_s, dt_s,
                                 xi_lon);
  z_lat_ =
      OrnsteinUhlenbeckStep(z_lat_, options_.lateral_theta_per_s,
                            options_.scale * options_.lateral_sigma_mps_per_sqrt_s, dt_s, xi_lat);
  // The first-order lag, exact for z held at its new value over the step.
  const double keep =
      options_.smoothing_time_s > 0.0 ? std::exp(-dt_s / options_.smoothing_time_s) : 0.0;
  u_lon_ = z_lon_ + (u_lon_ - z_lon_) * keep;
  v_lat_ = z_lat_ + (v_lat_ - z_lat_) * keep;
  auto fade = [&](double speed_mps) { return std::min(1.0, speed_mps / options_.fade_speed_mps); };
  const double v = std::max(0.0, planned.speed_mps);
  const double along = std::max(0.0, v + fade(v) * (u_lon_ - u_lon_ref_));  // along the plan
  const double across = fade(along) * (v_lat_ - v_lat_ref_);                // to its left
  x_m_ += dt_s * (along - v);
  y_m_ += dt_s * across;
  const double c = std::cos(planned.heading_rad), s = std::sin(planned.heading_rad);
  State out;
  out.x_m = planned.x_m + x_m_ * c - y_m_ * s;
  out.y_m = planned.y_m + x_m_ * s + y_m_ * c;
  // The velocity (along, across) in the plan's frame, as heading and speed.
  out.heading_rad = planned.heading_rad + std::atan2(across, along);  // offset in [−π/2, π/2]
  out.speed_mps = std::hypot(along, across);
  return out;
}

std::string SimulationOptions::Validate() const {
  if (!(replan_period_s > 0.0 && replan_period_s <= 3600.0))
    return fmt::format("replan_period_s = {}: must be in (0, 3600]", replan_period_s);
  if (!(history_s >= 0.0 && history_s <= 3600.0))
    return fmt::format("history_s = {}: must be in [0, 3600]", history_s);
  if (predicted_reward_samples < 1)
    return fmt::format("predicted_reward_samples = {}: must be >= 1", predicted_reward_samples);
  if (std::string e = planner.Validate(); !e.empty()) return "planner." + e;
  if (std::string e = traffic.Validate(); !e.empty()) return "traffic." + e;
  if (std::string e = ego_noise.Validate(); !e.empty()) return "ego_noise." + e;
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
  State nominal = ego;  // where the plan puts the ego (= ego without noise)
  record(ego);
  std::vector<State> plan_rows;  // the executed candidate, consumed row by row
  std::size_t plan_next = 0;
  EgoNoise noise(options.ego_noise, DeriveSeed(scenario.seed, kEgoNoiseStream));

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
      const PlanningProblem problem = Problem(scenario, network, route, lane, snapshot);

      const auto t0 = std::chrono::steady_clock::now();
      PlanResult plan = planner.Plan(problem, predictor);
      ++result.planner_calls;
      result.planner_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (in_scene && plan.status != PlanResult::Status::kOk) result.measures.AddFallback();

      if (in_scene && options.log_replans) {
        log.replans.push_back(LoggedReplan(plan, snapshot, step, options.predicted_reward_samples));
        ++result.replans;
      }
      plan_rows.assign(
          plan.candidates.begin() + static_cast<std::ptrdiff_t>(plan.executed) * plan.horizon,
          plan.candidates.begin() + static_cast<std::ptrdiff_t>(plan.executed + 1) * plan.horizon);
      plan_next = 0;
      noise.Replan();
    }
    // Humans react to the ego where it is now; then the ego moves along its
    // plan (perturbed when ego noise is on).
    traffic.Step(EgoView{ego, scenario.ego_size, true}, dt, (step + 1) * dt);
    if (plan_next < plan_rows.size()) {
      nominal = plan_rows[plan_next++];
    } else {  // the plan ran out (replan period > horizon): hold speed and heading
      nominal = StepUnicycle(nominal, UnicycleControl{}, dt, options.planner.limits);
    }
    ego = noise.Apply(nominal, dt);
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
  // Only when departing from the defaults, so that a default run's log is
  // what it was before these options existed.
  if (scenario.replicate > 0)
    log.provenance.emplace_back("replicate", fmt::format("{}", scenario.replicate));
  if (options.ego_noise.enabled()) {
    const EgoNoiseOptions& n = options.ego_noise;
    log.provenance.emplace_back("ego_noise", fmt::format("{}", n.scale));
    log.provenance.emplace_back(
        "ego_noise_model",
        fmt::format("OU on the executed plan: lateral velocity theta {} 1/s sigma {} m/s/sqrt(s), "
                    "speed offset theta {} 1/s sigma {} m/s/sqrt(s), both x scale, lag {} s, faded "
                    "below {} m/s",
                    n.lateral_theta_per_s, n.lateral_sigma_mps_per_sqrt_s,
                    n.longitudinal_theta_per_s, n.longitudinal_sigma_mps_per_sqrt_s,
                    n.smoothing_time_s, n.fade_speed_mps));
  }
  if (!options.log_replans) log.provenance.emplace_back("replans", "not logged");
  ValidateDeployment(log, scenario.id);
  return result;
}

PlanResult ReplanFromLog(const Scenario& scenario, const Deployment& log, std::size_t replan,
                         const Predictor& predictor, const SimulationOptions& options) {
  const double dt = scenario.dt_s;
  if (std::string e = options.ValidateFor(dt); !e.empty())
    ThrowInvalid("simulation options: {}", e);
  if (replan >= log.replans.size())
    ThrowInvalid("scene \"{}\": replan {} out of range ({} replans)", log.scene, replan,
                 log.replans.size());
  const int ego_index = log.ego_index();
  if (ego_index != 0 || log.dt_s != dt)
    ThrowInvalid("scene \"{}\": not a log of this scenario (ego first, dt_s = {})", log.scene, dt);
  const std::int64_t step = log.replans[replan].step;
  const int replan_every = WholeSteps(options.replan_period_s, dt);
  if (step % replan_every != 0)
    ThrowInvalid(
        "scene \"{}\": replan at step {} is not a multiple of the replan period ({} steps)",
        log.scene, step, replan_every);
  const int history_steps = static_cast<int>(std::llround(options.history_s / dt));
  const LaneNetwork network(scenario.map);
  const TreePlanner planner(options.planner);
  EgoRoute route(network, scenario.ego_route);
  // The route is path dependent: replay its updates at every earlier replan.
  const std::vector<State>& ego_rows = log.agents[ego_index].rows;
  int lane = -1;
  for (std::int64_t s = 0; s <= step; s += replan_every) lane = route.Update(ego_rows[s]);
  SceneSnapshot snapshot;
  snapshot.dt_s = dt;
  snapshot.step = step;
  snapshot.lanes = &network;
  snapshot.ego = Track(0, "ego", "vehicle", scenario.ego_size, ego_rows, step, history_steps);
  for (int i = 1; i < static_cast<int>(log.agents.size()); ++i) {
    const Agent& a = log.agents[i];
    if (static_cast<std::size_t>(step) >= a.rows.size())
      ThrowInvalid("scene \"{}\": agent \"{}\" has no row at step {}", log.scene, a.id, step);
    snapshot.humans.push_back(Track(i, a.id, a.type, a.size, a.rows, step, history_steps));
  }
  return planner.Plan(Problem(scenario, network, route, lane, snapshot), predictor);
}

}  // namespace hindsight
