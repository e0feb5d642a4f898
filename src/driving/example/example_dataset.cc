#include "driving/example/example_dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "core/error.h"
#include "driving/reward/tpp.h"
#include "metrics/trfd.h"

namespace hindsight {
namespace {

constexpr double kLaneWidthM = 3.6;
constexpr const char* kTemplates[] = {"cruise", "braking-lead", "cut-in", "stopped-truck"};

// A gently curving road: centreline y = A·sin(2πx/λ), lane l at lateral offset
// l·w (offsets along y: the curvature is small enough for that to be exact
// to the centimetre the example needs).
struct Road {
  double amplitude_m = 0.0;
  double wavelength_m = 400.0;

  double CenterY(double s) const { return amplitude_m * std::sin(2 * M_PI * s / wavelength_m); }
  double Slope(double s) const {
    return amplitude_m * 2 * M_PI / wavelength_m * std::cos(2 * M_PI * s / wavelength_m);
  }
  // World state from road coordinates (s along x, d lateral) and their rates.
  State ToWorld(double s, double d, double s_dot, double d_dot) const {
    const double vx = s_dot, vy = Slope(s) * s_dot + d_dot;
    const double speed = std::hypot(vx, vy);
    const double heading = speed > 1e-6 ? std::atan2(vy, vx) : std::atan(Slope(s));
    return {s, CenterY(s) + d, heading, speed};
  }
};

enum class Manoeuvre { kCruise, kBrake, kLaneChange, kStopped };

// A scripted human: road coordinates as a closed-form function of time.
struct Human {
  double s0, v0, d0;
  Manoeuvre manoeuvre = Manoeuvre::kCruise;
  double t_start = 0;   // manoeuvre onset (s)
  double decel = 0;     // braking (m/s²)
  double d_target = 0;  // lane change target offset
  double change_s = 3;  // lane change duration
  BoxSize size{4.5, 1.9};
  std::string type = "vehicle";

  // (s, d, s_dot, d_dot) at time t.
  std::array<double, 4> At(double t) const {
    double s = s0 + v0 * t, v = v0, d = d0, d_dot = 0;
    if (manoeuvre == Manoeuvre::kBrake && t > t_start) {
      const double tb = t - t_start, t_stop = v0 / decel;
      const double tau = std::min(tb, t_stop);
      s = s0 + v0 * t_start + v0 * tau - 0.5 * decel * tau * tau;
      v = v0 - decel * tau;
    }
    if (manoeuvre == Manoeuvre::kLaneChange && t > t_start) {
      const double u = std::min(1.0, (t - t_start) / change_s);
      const double smooth = u * u * (3 - 2 * u);
      d = d0 + (d_target - d0) * smooth;
      d_dot = u < 1 ? (d_target - d0) * 6 * u * (1 - u) / change_s : 0.0;
    }
    return {s, d, v, d_dot};
  }
};

double LaneCenter(int lane) { return lane * kLaneWidthM; }

// Predicted positions of a human from its observed state, for three modes:
// keep speed and lane; brake at 4 m/s² to a stop; move one lane over in 3 s.
std::vector<std::vector<Point2>> PredictModes(const Road& road, double s, double d, double v,
                                              int lanes, int H, double dt_s) {
  const int lane = std::clamp(static_cast<int>(std::lround(d / kLaneWidthM)), 0, lanes - 1);
  const int other_lane = lane + 1 < lanes ? lane + 1 : lane - 1;
  std::vector<std::vector<Point2>> modes(3);
  for (int h = 1; h <= H; ++h) {
    const double t = h * dt_s;
    const double s_cv = s + v * t;
    const double t_stop = v / 4.0, tau = std::min(t, t_stop);
    const double s_brake = s + v * tau - 2.0 * tau * tau;
    const double u = std::min(1.0, t / 3.0), smooth = u * u * (3 - 2 * u);
    const double d_lc = d + (LaneCenter(other_lane) - d) * smooth;
    modes[0].push_back({s_cv, road.CenterY(s_cv) + d});
    modes[1].push_back({s_brake, road.CenterY(s_brake) + d});
    modes[2].push_back({s_cv, road.CenterY(s_cv) + d_lc});
  }
  return modes;
}

// Heading of a predicted path at row h, from its neighbouring positions.
double PathHeading(const std::vector<Point2>& path, int h, const Point2& start) {
  const Point2& a = h == 0 ? start : path[h - 1];
  const Point2& b = path[h];
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  return std::hypot(dx, dy) > 1e-9 ? std::atan2(dy, dx) : 0.0;
}

}  // namespace

std::string ExampleOptions::Validate() const {
  if (scenes < 1) return fmt::format("scenes = {}: must be >= 1", scenes);
  if (!(dt_s > 0)) return fmt::format("dt_s = {}: must be > 0", dt_s);
  if (!(duration_s >= dt_s)) return fmt::format("duration_s = {}: must be >= dt_s", duration_s);
  if (!(duration_s <= 3600.0))
    return fmt::format("duration_s = {}: must be at most 3600 (an hour a scene)", duration_s);
  if (replan_every_steps < 1)
    return fmt::format("replan_every_steps = {}: must be >= 1", replan_every_steps);
  if (candidates < 1) return fmt::format("candidates = {}: must be >= 1", candidates);
  if (horizon < 1) return fmt::format("horizon = {}: must be >= 1", horizon);
  if (humans < 0) return fmt::format("humans = {}: must be >= 0", humans);
  if (lanes < 1) return fmt::format("lanes = {}: must be >= 1", lanes);
  if (replan_every_steps > horizon)
    return fmt::format("replan_every_steps = {}: must be <= horizon = {}", replan_every_steps,
                       horizon);
  return {};
}

std::string ExampleSceneId(int index) {
  return fmt::format("{}-{:04d}", kTemplates[index % 4], index);
}

Deployment MakeExampleScene(const ExampleOptions& o, int index) {
  if (const std::string why = o.Validate(); !why.empty()) ThrowInvalid("example options: {}", why);
  std::mt19937_64 rng(o.seed + static_cast<std::uint64_t>(index));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const int num_steps = static_cast<int>(std::lround(o.duration_s / o.dt_s)) + 1;
  const double scene_t = (num_steps - 1) * o.dt_s;
  const std::string kind = kTemplates[index % 4];

  Road road{uniform(0.0, 6.0), uniform(300.0, 600.0)};
  const int ego_lane = o.lanes / 2;
  const double ego_v0 = uniform(11.0, 15.0);

  // Humans: one template-specific actor, then background traffic.
  std::vector<Human> humans;
  const double ego_d = LaneCenter(ego_lane);
  const int side_lane = ego_lane + 1 < o.lanes ? ego_lane + 1 : std::max(0, ego_lane - 1);
  if (o.humans > 0) {
    Human h{uniform(16.0, 24.0), ego_v0 + uniform(-1.0, 1.0), ego_d};
    if (kind == "braking-lead") {
      h.manoeuvre = Manoeuvre::kBrake;
      h.t_start = uniform(1.5, 0.5 * scene_t);
      h.decel = uniform(6.0, 8.0);
    } else if (kind == "cut-in") {
      h.s0 = uniform(6.0, 12.0);
      h.d0 = LaneCenter(side_lane);
      h.v0 = ego_v0 - uniform(1.0, 3.0);
      h.manoeuvre = Manoeuvre::kLaneChange;
      h.d_target = ego_d;
      h.t_start = uniform(1.0, 0.5 * scene_t);
      h.change_s = uniform(1.0, 1.6);
    } else if (kind == "stopped-truck") {
      h.s0 = uniform(60.0, 90.0);
      h.v0 = 0.0;
      h.manoeuvre = Manoeuvre::kStopped;
      h.size = {10.0, 2.5};
      h.type = "truck";
    }
    humans.push_back(h);
  }
  while (static_cast<int>(humans.size()) < o.humans) {
    const int lane = static_cast<int>(unit(rng) * o.lanes) % o.lanes;
    Human h{uniform(-40.0, 160.0), uniform(7.0, 15.0), LaneCenter(lane)};
    // Keep clear of the ego's start and of the template actor.
    if (std::abs(h.s0) < 12 && lane == ego_lane) continue;
    const double roll = unit(rng);
    if (roll < 0.15) {  // a harmless lane change somewhere (component-level error)
      const int to = lane + 1 < o.lanes ? lane + 1 : lane - 1;
      if (to >= 0 && to != lane) {
        h.manoeuvre = Manoeuvre::kLaneChange;
        h.d_target = LaneCenter(to);
        h.t_start = uniform(0.5, scene_t);
        h.change_s = uniform(2.0, 4.0);
      }
    } else if (roll < 0.25) {
      h.manoeuvre = Manoeuvre::kBrake;
      h.t_start = uniform(0.5, scene_t);
      h.decel = uniform(1.0, 3.0);
    }
    humans.push_back(h);
  }

  Deployment d;
  d.scene = ExampleSceneId(index);
  d.dt_s = o.dt_s;
  d.seed = static_cast<std::int64_t>(o.seed + static_cast<std::uint64_t>(index));
  d.reward = {"tpp", TppParams{}.ToList()};
  // Map: one polyline per lane, a point every 5 m over the whole road.
  for (int l = 0; l < o.lanes; ++l) {
    Lane lane;
    lane.id = fmt::format("l{}", l);
    for (double s = -60.0; s <= 420.0; s += 5.0)
      lane.centerline.push_back({s, road.CenterY(s) + LaneCenter(l)});
    lane.width_m = kLaneWidthM;
    if (l + 1 < o.lanes) lane.left = fmt::format("l{}", l + 1);
    if (l > 0) lane.right = fmt::format("l{}", l - 1);
    lane.speed_limit_mps = 16.7;
    d.map.lanes.push_back(std::move(lane));
  }
  Agent ego;
  ego.id = "ego";
  ego.size = {4.5, 1.9};
  ego.is_ego = true;
  ego.rows.assign(num_steps, State{});
  ego.observed.assign(num_steps, 0);
  d.agents.push_back(ego);
  for (std::size_t j = 0; j < humans.size(); ++j) {
    Agent a;
    a.id = fmt::format("a{}", j + 1);
    a.type = humans[j].type;
    a.size = humans[j].size;
    d.agents.push_back(a);
  }

  // Human truths; a human is observed while within 100 m of the ego (filled
  // in below as the ego moves).
  auto human_truth = [&](const Human& h, int step) {
    const auto [s, dd, s_dot, d_dot] = h.At(step * o.dt_s);
    return road.ToWorld(s, dd, s_dot, d_dot);
  };

  const TppReward reward{TppParams{}};
  const LaneLocator lanes(d.map);
  const int K = o.candidates, H = o.horizon;
  const int n_lat = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(K)))));
  const int n_acc = (K + n_lat - 1) / n_lat;

  double ego_s = 0.0, ego_lat = ego_d, ego_v = ego_v0;
  d.agents[0].rows[0] = road.ToWorld(ego_s, ego_lat, ego_v, 0);
  d.agents[0].observed[0] = 1;
  std::vector<double> ego_s_track(num_steps, 0.0), ego_lat_track(num_steps, ego_d);

  for (int step = 0; step < num_steps; step += o.replan_every_steps) {
    const State ego_now = d.agents[0].rows[step];
    // Candidates in road coordinates: lateral target x constant acceleration.
    std::vector<State> cands;
    std::vector<std::array<double, 2>> cand_road;  // (s, d) per row
    cands.reserve(static_cast<std::size_t>(K) * H);
    for (int k = 0; k < K; ++k) {
      const int il = k / n_acc, ia = k % n_acc;
      const double lat_target =
          n_lat == 1 ? ego_lat : ego_lat - kLaneWidthM + 2 * kLaneWidthM * il / (n_lat - 1);
      const double accel = n_acc == 1 ? 0.0 : -6.0 + 9.0 * ia / (n_acc - 1);
      double s = ego_s, v = ego_v;
      for (int h = 1; h <= H; ++h) {
        const double v_next = std::clamp(v + accel * o.dt_s, 0.0, 30.0);
        s += 0.5 * (v + v_next) * o.dt_s;
        v = v_next;
        const double u = std::min(1.0, h * o.dt_s / 3.0);
        const double lat = ego_lat + (lat_target - ego_lat) * u * u * (3 - 2 * u);
        const double lat_dot = u < 1 ? (lat_target - ego_lat) * 6 * u * (1 - u) / 3.0 : 0.0;
        cands.push_back(road.ToWorld(s, lat, v, lat_dot));
        cand_road.push_back({s, lat});
      }
    }

    // Observations and predictions of the humans near the ego.
    Replan r;
    r.step = step;
    r.num_candidates = K;
    r.horizon = H;
    std::vector<std::vector<std::vector<Point2>>> modes_of;  // per predicted human
    std::vector<std::vector<double>> probs_of;
    std::vector<int> predicted;
    for (std::size_t j = 0; j < humans.size(); ++j) {
      const auto now = humans[j].At(step * o.dt_s);
      if (std::abs(now[0] - ego_s) > 60.0) continue;
      // The predictor sees a manoeuvre only once it is well under way (a
      // speed drop of 2 m/s over the last second, a lateral speed of 0.5 m/s),
      // and gives it little probability before: the onset is where it errs.
      const auto before = humans[j].At(std::max(0, step - 10) * o.dt_s);
      const double v = now[2];
      const bool braking = before[2] - v > 2.0;
      const bool drifting = std::abs(now[3]) > 0.5;
      std::vector<double> probs{0.9, 0.05, 0.05};
      if (braking) probs = {0.2, 0.75, 0.05};
      if (drifting) probs = {0.2, 0.05, 0.75};
      modes_of.push_back(PredictModes(road, now[0], now[1], v, o.lanes, H, o.dt_s));
      probs_of.push_back(probs);
      predicted.push_back(static_cast<int>(j) + 1);  // agent index
    }
    // Expected reward of every candidate over the joint modes m = 0, 1, 2
    // (every predicted human in its mode m, weighted by their mean probability).
    std::vector<double> expected(K, 0.0);
    std::vector<std::vector<double>> per_mode(3, std::vector<double>(K, 0.0));
    std::vector<double> mode_weight(3, 0.0);
    for (int m = 0; m < 3; ++m) {
      std::vector<AgentFuture> futures;
      for (std::size_t i = 0; i < predicted.size(); ++i) {
        AgentFuture f;
        f.size = d.agents[predicted[i]].size;
        const auto& path = modes_of[i][m];
        const State start = human_truth(humans[predicted[i] - 1], step);
        for (int h = 0; h < H; ++h) {
          f.states.push_back({path[h].x_m, path[h].y_m, PathHeading(path, h, start.position()), 0});
          f.observed.push_back(1);
        }
        futures.push_back(std::move(f));
        mode_weight[m] += probs_of[i][m];
      }
      RewardContext ctx{ego_now, d.agents[0].size, o.dt_s, H, futures, &lanes};
      reward.Evaluate(ctx, cands, per_mode[m]);
    }
    const double total_weight = mode_weight[0] + mode_weight[1] + mode_weight[2];
    for (int m = 0; m < 3; ++m) {
      const double w = total_weight > 0 ? mode_weight[m] / total_weight : (m == 0 ? 1.0 : 0.0);
      for (int k = 0; k < K; ++k) expected[k] += w * per_mode[m][k];
    }
    r.executed =
        static_cast<int>(std::max_element(expected.begin(), expected.end()) - expected.begin());
    r.candidates = std::move(cands);
    for (std::size_t i = 0; i < predicted.size(); ++i) {
      HumanPrediction p;
      p.agent = predicted[i];
      p.num_modes = 3;
      p.horizon = H;
      p.probs = probs_of[i];
      for (const auto& path : modes_of[i]) p.modes.insert(p.modes.end(), path.begin(), path.end());
      r.predictions.push_back(std::move(p));
    }
    if (!predicted.empty()) {
      // predicted_rewards are equally weighted samples (docs/method.md §4.1): 20 joint
      // samples shared among the three joint modes in proportion to their weight.
      const std::array<double, 3> executed_rewards{per_mode[0][r.executed], per_mode[1][r.executed],
                                                   per_mode[2][r.executed]};
      r.predicted_rewards = EquallyWeightedSamples(executed_rewards, mode_weight, 20);
    }
    // Execute the chosen candidate until the next replan.
    for (int h = 1; h <= o.replan_every_steps && step + h < num_steps; ++h) {
      d.agents[0].rows[step + h] = r.candidate(r.executed, h - 1);
      d.agents[0].observed[step + h] = 1;
      ego_s_track[step + h] = cand_road[static_cast<std::size_t>(r.executed) * H + h - 1][0];
      ego_lat_track[step + h] = cand_road[static_cast<std::size_t>(r.executed) * H + h - 1][1];
    }
    const int last = std::min(num_steps - 1, step + o.replan_every_steps);
    ego_s = ego_s_track[last];
    ego_lat = ego_lat_track[last];
    ego_v = d.agents[0].rows[last].speed_mps;
    d.replans.push_back(std::move(r));
  }

  // Human rows, observed within 100 m of the ego.
  for (std::size_t j = 0; j < humans.size(); ++j) {
    Agent& a = d.agents[j + 1];
    a.rows.assign(num_steps, State{});
    a.observed.assign(num_steps, 0);
    for (int step = 0; step < num_steps; ++step) {
      const State truth = human_truth(humans[j], step);
      if (std::abs(truth.x_m - d.agents[0].rows[step].x_m) > 100.0) continue;
      a.rows[step] = truth;
      a.observed[step] = 1;
    }
  }
  return d;
}

}  // namespace hindsight
