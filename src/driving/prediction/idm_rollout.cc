#include "driving/prediction/idm_rollout.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "driving/prediction/constant_velocity.h"

namespace hindsight {
namespace {

/// Index in Prediction::positions of row 0 of (b, a, k).
std::size_t FirstRow(const Prediction& p, int b, int a, int k) {
  return ((static_cast<std::size_t>(b) * p.num_humans + a) * p.num_modes + k) * p.horizon;
}

bool FinitePositive(double v) { return std::isfinite(v) && v > 0; }
bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0; }

const IdmRolloutOptions& Checked(const IdmRolloutOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("idm options: {}", why);
  return options;
}

/// The mode's change applied to one driver.
DriverParams ApplyMode(DriverParams p, const IdmRolloutMode& mode) {
  p.idm.time_gap_s *= mode.time_gap_scale;
  p.idm.max_accel_mps2 *= mode.max_accel_scale;
  p.critical_gap_s = std::max(0.0, p.critical_gap_s + mode.critical_gap_add_s);
  if (!mode.reacts_to_ego) p.reacts_to_ego = false;
  return p;
}

/// Whether another road user is on `lane` ahead of `me` within range_m:
/// its centre projects ahead on the lane's centreline and within half the
/// lane's width of it.
// True when `pose` is within `zone_m` of the end of `lane` and the lane has
// successors (a give-way line: the vehicle waits there, it is not parked).
bool NearLaneEnd(const LaneNetwork& lanes, int lane, const State& pose, double zone_m) {
  if (lanes.successors(lane).empty()) return false;
  const LaneCurve& curve = lanes.curve(lane);
  return curve.length_m() - curve.Project(pose.position()).s_m <= zone_m;
}

bool HasUserAhead(const LaneNetwork& lanes, int lane, const State& me,
                  const std::vector<const State*>& others, double range_m) {
  const LaneCurve& curve = lanes.curve(lane);
  const double s_me = curve.Project(me.position()).s_m;
  const double half_width = 0.5 * lanes.width_m(lane);
  for (const State* other : others) {
    if (other == &me) continue;
    const LaneCurve::Frenet f = curve.Project(other->position());
    if (f.s_m > s_me && f.s_m - s_me <= range_m && std::abs(f.lateral_m) <= half_width) return true;
  }
  return false;
}

/// Whether every observed row of the last `window_s` of `track` is at most
/// `speed_mps` (the last row always counts).
bool Stationary(const AgentTrack& track, double dt_s, double window_s, double speed_mps) {
  const int n = static_cast<int>(track.history.size());
  const int rows = 1 + static_cast<int>(std::floor(window_s / dt_s + 1e-9));
  for (int r = std::max(0, n - rows); r < n; ++r) {
    const bool observed = track.observed.empty() || track.observed[r] != 0 || r == n - 1;
    if (observed && !(std::abs(track.history[r].speed_mps) <= speed_mps)) return false;
  }
  return true;
}

/// Rolls `world` forward plans.horizon steps with the ego following plan b
/// (at scene.step + h during step h) and writes the positions of the placed
/// humans into `out` for (b, k). `placed[i]` is the human index of world
/// vehicle i.
void Rollout(TrafficWorld world, const SceneSnapshot& scene, const EgoPlans& plans, int b, int k,
             const std::vector<int>& placed, Prediction* out) {
  const State& ego_now = scene.ego.history.back();
  for (int h = 0; h < plans.horizon; ++h) {
    const State& ego = h == 0 ? ego_now : plans.at(b, h - 1);
    world.Step(EgoView{ego, scene.ego.size, true}, scene.dt_s,
               static_cast<double>(scene.step + h + 1) * scene.dt_s);
    for (std::size_t i = 0; i < placed.size(); ++i) {
      const State pose = world.Pose(static_cast<int>(i));
      out->positions[FirstRow(*out, b, placed[i], k) + h] = pose.position();
    }
  }
}

}  // namespace

std::string IdmRolloutOptions::Validate() const {
  const std::vector<std::string> names = BehaviorDistribution::Names();
  if (std::find(names.begin(), names.end(), behavior) == names.end())
    return fmt::format("behavior = \"{}\": unknown (known: {})", behavior, fmt::join(names, ", "));
  if (modes.empty()) return "modes: must hold at least one mode";
  double sum = 0.0;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    const IdmRolloutMode& m = modes[k];
    if (m.name.empty()) return fmt::format("modes[{}].name: must not be empty", k);
    for (std::size_t j = 0; j < k; ++j) {
      if (modes[j].name == m.name)
        return fmt::format("modes[{}].name = \"{}\": also the name of modes[{}]", k, m.name, j);
    }
    if (!FiniteNonNegative(m.probability))
      return fmt::format("modes[{}].probability = {}: must be finite and >= 0", k, m.probability);
    if (!FinitePositive(m.time_gap_scale))
      return fmt::format("modes[{}].time_gap_scale = {}: must be finite and > 0", k,
                         m.time_gap_scale);
    if (!FinitePositive(m.max_accel_scale))
      return fmt::format("modes[{}].max_accel_scale = {}: must be finite and > 0", k,
                         m.max_accel_scale);
    if (!std::isfinite(m.critical_gap_add_s))
      return fmt::format("modes[{}].critical_gap_add_s = {}: must be finite", k,
                         m.critical_gap_add_s);
    sum += m.probability;
  }
  if (std::abs(sum - 1.0) > 1e-9)
    return fmt::format("modes: probabilities sum to {:.12g}: must sum to 1 (within 1e-9)", sum);
  if (!FinitePositive(fallback_speed_limit_mps))
    return fmt::format("fallback_speed_limit_mps = {}: must be finite and > 0",
                       fallback_speed_limit_mps);
  if (!FiniteNonNegative(stationary_speed_mps))
    return fmt::format("stationary_speed_mps = {}: must be finite and >= 0", stationary_speed_mps);
  if (!FiniteNonNegative(stationary_window_s))
    return fmt::format("stationary_window_s = {}: must be finite and >= 0", stationary_window_s);
  if (!FiniteNonNegative(stationary_waiting_zone_m))
    return fmt::format("stationary_waiting_zone_m = {}: must be finite and >= 0",
                       stationary_waiting_zone_m);
  if (!FiniteNonNegative(stationary_leader_range_m))
    return fmt::format("stationary_leader_range_m = {}: must be finite and >= 0",
                       stationary_leader_range_m);
  if (const std::string why = traffic.Validate(); !why.empty())
    return fmt::format("traffic.{}", why);
  return {};
}

IdmRolloutPredictor::IdmRolloutPredictor(const IdmRolloutOptions& options)
    : options_(Checked(options)), behavior_(BehaviorDistribution::Named(options.behavior)) {}

Prediction IdmRolloutPredictor::Predict(const SceneSnapshot& scene, const EgoPlans& plans) const {
  ValidatePredictInputs(scene, plans, name());
  if (scene.lanes == nullptr)
    ThrowInvalid("{}: scene.lanes is null: the rollout needs the map", name());
  if (scene.ego.history.empty()) ThrowInvalid("{}: scene.ego.history is empty", name());
  {
    const State& e = scene.ego.history.back();
    if (!std::isfinite(e.x_m) || !std::isfinite(e.y_m) || !std::isfinite(e.heading_rad) ||
        !std::isfinite(e.speed_mps))
      ThrowInvalid("{}: scene.ego.history.back() is not finite", name());
  }
  const int humans = static_cast<int>(scene.humans.size());
  const int modes = static_cast<int>(options_.modes.size());
  Prediction p;
  if (humans == 0) {
    p.Resize(plans.num_plans, 0, 1, plans.horizon);
    return p;
  }
  p.Resize(plans.num_plans, humans, modes, plans.horizon);
  for (std::size_t i = 0; i < p.probs.size(); ++i)
    p.probs[i] = options_.modes[i % modes].probability;

  // The assumed drivers: the Nominal one at each human's lane speed limit,
  // standing still when the human looks parked.
  const LaneNetwork& lanes = *scene.lanes;
  std::vector<State> poses(humans);
  std::vector<BoxSize> sizes(humans);
  std::vector<DriverParams> params(humans);
  std::vector<const State*> users;
  users.push_back(&scene.ego.history.back());
  for (int a = 0; a < humans; ++a) {
    poses[a] = scene.humans[a].history.back();
    sizes[a] = scene.humans[a].size;
  }
  for (const State& pose : poses) users.push_back(&pose);
  for (int a = 0; a < humans; ++a) {
    const int lane = lanes.LaneOf(poses[a]);
    const double limit = lane >= 0 ? lanes.speed_limit_mps(lane, options_.fallback_speed_limit_mps)
                                   : options_.fallback_speed_limit_mps;
    params[a] = behavior_.Nominal(limit);
    if (options_.hold_stationary && lane >= 0 &&
        Stationary(scene.humans[a], scene.dt_s, options_.stationary_window_s,
                   options_.stationary_speed_mps) &&
        !HasUserAhead(lanes, lane, poses[a], users, options_.stationary_leader_range_m) &&
        !NearLaneEnd(lanes, lane, poses[a], options_.stationary_waiting_zone_m)) {
      params[a].stopped = true;
    }
  }
  std::vector<int> unplaced;
  const TrafficWorld world =
      TrafficWorld::FromPoses(&lanes, poses, sizes, params, &unplaced, options_.traffic);

  // World vehicle i is the i-th placed human.
  std::vector<int> placed;
  std::vector<bool> is_unplaced(humans, false);
  for (int a : unplaced) is_unplaced[a] = true;
  for (int a = 0; a < humans; ++a) {
    if (!is_unplaced[a]) placed.push_back(a);
  }
  HINDSIGHT_CHECK(placed.size() == world.vehicles().size());

  // Unplaced humans: constant velocity, the same in every plan and mode.
  for (int a : unplaced) {
    Point2* first = &p.positions[FirstRow(p, 0, a, 0)];
    ConstantVelocityPath(poses[a], scene.dt_s, plans.horizon, first);
    for (int b = 0; b < plans.num_plans; ++b) {
      for (int k = 0; k < modes; ++k) {
        if (b == 0 && k == 0) continue;
        std::copy_n(first, plans.horizon, &p.positions[FirstRow(p, b, a, k)]);
      }
    }
  }
  if (placed.empty()) return p;

  for (int k = 0; k < modes; ++k) {
    TrafficWorld mode_world = world;
    bool reacts = false;
    for (Vehicle& v : mode_world.mutable_vehicles()) {
      v.params = ApplyMode(v.params, options_.modes[k]);
      reacts = reacts || (v.params.reacts_to_ego && !v.params.stopped);
    }
    if (reacts) {
      for (int b = 0; b < plans.num_plans; ++b) Rollout(mode_world, scene, plans, b, k, placed, &p);
      continue;
    }
    // Nobody reacts to the robot: one rollout serves every plan.
    Rollout(mode_world, scene, plans, 0, k, placed, &p);
    for (int b = 1; b < plans.num_plans; ++b) {
      for (int a : placed) {
        std::copy_n(&p.positions[FirstRow(p, 0, a, k)], plans.horizon,
                    &p.positions[FirstRow(p, b, a, k)]);
      }
    }
  }
  return p;
}

}  // namespace hindsight
