#include "driving/monitor/features.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "driving/scoring/replay.h"
#include "geometry/box.h"
#include "metrics/displacement.h"
#include "metrics/regret.h"
#include "metrics/trfd.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Below this speed (m/s) a predicted human keeps its previous heading (the
// planner's own rule for headings from predicted positions).
constexpr double kMinHeadingSpeedMps = 0.5;

enum Feature : int {
  kCandRewardStd,
  kPredRegret,
  kPredPExec,
  kPredGrm,
  kModeEntropy,
  kEndpointSpread,
  kMinGap,
  kMinGapLikely,
  kTtc,
  kPredictedRewardStd,
  kPredictedRewardMean,
  kRuntimeAde,
  kRecentAde,
  kEgoSpeed,
  kHumans,
  kFeatureCount
};

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double StdDev(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

// Mode probabilities normalised to sum 1 (uniform when they sum to 0).
std::vector<double> Normalised(const std::vector<double>& probs) {
  const double total = std::accumulate(probs.begin(), probs.end(), 0.0);
  std::vector<double> out(probs.size(), 1.0 / static_cast<double>(probs.size()));
  if (total > 0)
    for (std::size_t m = 0; m < probs.size(); ++m) out[m] = probs[m] / total;
  return out;
}

// The latest observed state of `agent` at or before `t`, or null.
const State* LatestState(const Agent& agent, std::int64_t t) {
  for (std::int64_t s = std::min<std::int64_t>(t, static_cast<std::int64_t>(agent.rows.size()) - 1);
       s >= 0; --s)
    if (agent.ObservedAt(s)) return &agent.rows[s];
  return nullptr;
}

// Mode `mode` of human prediction `p` as the reward sees a future: the
// predicted positions; headings from consecutive positions (row -1 is the
// human's latest state at or before t), kept where it barely moves; speeds
// from the displacements; every row observed.
void ModeFuture(const Deployment& d, const HumanPrediction& p, int mode, std::int64_t t,
                AgentFuture* f) {
  const Agent& human = d.agents[p.agent];
  f->size = human.size;
  f->states.resize(static_cast<std::size_t>(p.horizon));
  f->observed.assign(static_cast<std::size_t>(p.horizon), 1);
  const State* now = LatestState(human, t);
  Point2 prev = now != nullptr ? now->position() : p.at(mode, 0);
  double heading = now != nullptr ? now->heading_rad : 0.0;
  if (now == nullptr && p.horizon > 1)
    heading = std::atan2(p.at(mode, 1).y_m - prev.y_m, p.at(mode, 1).x_m - prev.x_m);
  const double min_step_m = kMinHeadingSpeedMps * d.dt_s;
  for (int h = 0; h < p.horizon; ++h) {
    const Point2& q = p.at(mode, h);
    const double step_m = std::hypot(q.x_m - prev.x_m, q.y_m - prev.y_m);
    if (step_m > min_step_m) heading = std::atan2(q.y_m - prev.y_m, q.x_m - prev.x_m);
    f->states[h] = State{q.x_m, q.y_m, heading, step_m / d.dt_s};
    prev = q;
  }
}

// Most-likely-mode ADE of replan `r`'s predictions over the rows observed
// at or before `t` (mean over the humans with such a row); NaN when none.
double AdeKnownAt(const Deployment& d, const Replan& r, std::int64_t t) {
  std::vector<State> states;
  std::vector<std::uint8_t> mask;
  std::vector<Point2> observed(r.horizon);
  std::vector<DisplacementErrors> per_human;
  for (const HumanPrediction& p : r.predictions) {
    d.agents[p.agent].Window(r.step + 1, r.horizon, &states, &mask);
    for (int h = 0; h < r.horizon; ++h) {
      observed[h] = states[h].position();
      if (r.step + 1 + h > t) mask[h] = 0;  // not yet happened at t
    }
    if (const auto e = ComputeDisplacement(p.modes, p.probs, observed, mask, 1))
      per_human.push_back(e->errors);
  }
  const auto mean = MeanOverHumans(per_human);
  return mean ? mean->ade_m : kNaN;
}

// Smallest SAT gap, and the first row with gap <= 0 (or -1), of the ego
// candidate `k` of `r` against the futures.
std::pair<double, int> GapAndContact(const Deployment& d, const Replan& r, int k,
                                     const std::vector<AgentFuture>& futures) {
  const BoxSize& ego = d.agents[d.ego_index()].size;
  double min_gap = std::numeric_limits<double>::infinity();
  int contact = -1;
  for (int h = 0; h < r.horizon; ++h) {
    const OrientedBox e = OrientedBox::FromState(r.candidate(k, h), ego);
    for (const AgentFuture& f : futures) {
      const double gap = SeparatingAxisGap(e, OrientedBox::FromState(f.states[h], f.size));
      min_gap = std::min(min_gap, gap);
      if (gap <= 0 && contact < 0) contact = h;
    }
  }
  return {min_gap, contact};
}

}  // namespace

const std::vector<std::string>& MonitorFeatureNames() {
  static const std::vector<std::string> names{"cand_reward_std",
                                              "pred_regret",
                                              "pred_p_exec",
                                              "pred_grm",
                                              "mode_entropy",
                                              "endpoint_spread_m",
                                              "min_gap_m",
                                              "min_gap_likely_m",
                                              "ttc_s",
                                              "predicted_reward_std",
                                              "predicted_reward_mean",
                                              "runtime_ade_m",
                                              "recent_ade_m",
                                              "ego_speed_mps",
                                              "humans"};
  return names;
}

int MonitorFeatureIndex(const std::string& name) {
  const auto& names = MonitorFeatureNames();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

std::string FeatureOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  if (threads < 0) return fmt::format("threads = {}: must be >= 0", threads);
  return {};
}

std::vector<double> ReplanFeatures(const Deployment& d, std::size_t replan, const Reward& reward,
                                   const LaneLocator& lanes, const FeatureOptions& options) {
  const Replan& r = d.replans[replan];
  const std::int64_t t = r.step;
  const int ego = d.ego_index();
  const int K = r.num_candidates;
  std::vector<double> f(kFeatureCount, kNaN);
  f[kEgoSpeed] = d.agents[ego].rows[t].speed_mps;
  f[kHumans] = static_cast<double>(r.predictions.size());

  // Joint mode j: mode min(j, n_a - 1) of every human a; its weight the mean
  // of those modes' normalised probabilities (the probability of mode j when
  // every human has the same modes, as the simulator's joint modes do).
  int joint_modes = 1;
  std::vector<std::vector<double>> probs;
  for (const HumanPrediction& p : r.predictions) {
    joint_modes = std::max(joint_modes, p.num_modes);
    probs.push_back(Normalised(p.probs));
  }
  std::vector<double> weights(joint_modes, 1.0);
  if (!r.predictions.empty()) {
    for (int j = 0; j < joint_modes; ++j) {
      double w = 0.0;
      for (const auto& pa : probs) w += pa[std::min<std::size_t>(j, pa.size() - 1)];
      weights[j] = w / static_cast<double>(probs.size());
    }
  }
  weights = Normalised(weights);

  // Every candidate's reward under each joint mode (the executed candidate's
  // predictions stand in for every candidate's: the log holds only those).
  std::vector<double> expected(K, 0.0), rewards(K, 0.0);
  std::vector<AgentFuture> futures(r.predictions.size());
  double min_gap = std::numeric_limits<double>::infinity();
  int first_contact = -1;
  for (int j = 0; j < joint_modes; ++j) {
    for (std::size_t a = 0; a < r.predictions.size(); ++a) {
      const HumanPrediction& p = r.predictions[a];
      ModeFuture(d, p, std::min(j, p.num_modes - 1), t, &futures[a]);
    }
    const RewardContext ctx{
        d.agents[ego].rows[t], d.agents[ego].size, d.dt_s, r.horizon, futures, &lanes};
    reward.EvaluateAt(options.precision, ctx, r.candidates, rewards);
    for (int k = 0; k < K; ++k) expected[k] += weights[j] * rewards[k];
    if (!futures.empty()) {
      const auto [gap, contact] = GapAndContact(d, r, r.executed, futures);
      min_gap = std::min(min_gap, gap);
      if (contact >= 0 && (first_contact < 0 || contact < first_contact)) first_contact = contact;
    }
  }
  f[kCandRewardStd] = StdDev(expected);
  const double best = *std::max_element(expected.begin(), expected.end());
  f[kPredRegret] = best - expected[r.executed];
  std::vector<double> p(K);
  ChoiceProbabilities(expected, options.beta, p);
  f[kPredPExec] = p[r.executed];
  f[kPredGrm] = *std::max_element(p.begin(), p.end()) - p[r.executed];
  f[kTtc] = (first_contact < 0 ? r.horizon : first_contact + 1) * d.dt_s;

  if (!r.predictions.empty()) {
    f[kMinGap] = min_gap;
    double entropy = 0.0, spread = 0.0;
    for (std::size_t a = 0; a < r.predictions.size(); ++a) {
      const HumanPrediction& hp = r.predictions[a];
      const std::vector<double>& pa = probs[a];
      Point2 mean{0.0, 0.0};
      for (int m = 0; m < hp.num_modes; ++m) {
        if (pa[m] > 0) entropy -= pa[m] * std::log(pa[m]);
        mean.x_m += pa[m] * hp.at(m, hp.horizon - 1).x_m;
        mean.y_m += pa[m] * hp.at(m, hp.horizon - 1).y_m;
      }
      double var = 0.0;
      for (int m = 0; m < hp.num_modes; ++m) {
        const Point2& e = hp.at(m, hp.horizon - 1);
        var += pa[m] *
               ((e.x_m - mean.x_m) * (e.x_m - mean.x_m) + (e.y_m - mean.y_m) * (e.y_m - mean.y_m));
      }
      spread += std::sqrt(var);
      const int likely = static_cast<int>(std::max_element(pa.begin(), pa.end()) - pa.begin());
      ModeFuture(d, hp, likely, t, &futures[a]);
    }
    const double humans = static_cast<double>(r.predictions.size());
    f[kModeEntropy] = entropy / humans;
    f[kEndpointSpread] = spread / humans;
    f[kMinGapLikely] = GapAndContact(d, r, r.executed, futures).first;
  }
  if (r.predicted_rewards && !r.predicted_rewards->empty()) {
    f[kPredictedRewardStd] = StdDev(*r.predicted_rewards);
    f[kPredictedRewardMean] = Mean(*r.predicted_rewards);
  }
  // ADE at runtime: only predictions of earlier replans, against rows up to t.
  for (std::size_t i = replan; i-- > 0;) {
    const Replan& earlier = d.replans[i];
    if (earlier.step + earlier.horizon <= t && !earlier.predictions.empty()) {
      f[kRuntimeAde] = AdeKnownAt(d, earlier, t);
      break;
    }
  }
  if (replan > 0 && d.replans[replan - 1].step < t)
    f[kRecentAde] = AdeKnownAt(d, d.replans[replan - 1], t);
  return f;
}

std::int64_t FirstCollisionStep(const Deployment& d) {
  const int ego = d.ego_index();
  const Agent& e = d.agents[ego];
  for (std::int64_t s = 0; s < static_cast<std::int64_t>(e.rows.size()); ++s) {
    if (!e.ObservedAt(s)) continue;
    const OrientedBox eb = OrientedBox::FromState(e.rows[s], e.size);
    for (int a = 0; a < static_cast<int>(d.agents.size()); ++a) {
      if (a == ego || !d.agents[a].ObservedAt(s)) continue;
      if (SeparatingAxisGap(eb, OrientedBox::FromState(d.agents[a].rows[s], d.agents[a].size)) < 0)
        return s;
    }
  }
  return -1;
}

MonitorDataset BuildMonitorDataset(SceneSource& source, const FeatureOptions& options,
                                   Progress* progress) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("monitor feature options: {}", why);
  const std::size_t n = source.size();
  const int threads = ResolveThreadCount(options.threads);
  source.SetWorkers(threads);
  std::vector<MonitorScene> scenes(n);
  std::vector<std::vector<MonitorRow>> rows(n);
  std::vector<std::size_t> without(n, 0);
  ParallelFor(n, threads, [&](std::size_t i, int worker) {
    const Deployment d = source.Load(i, worker);
    const std::string origin = source.Origin(i);
    scenes[i] = {d.scene, d.dt_s, FirstCollisionStep(d)};
    const std::unique_ptr<Reward> reward = CreateSceneReward(d, origin);
    const LaneLocator lanes(d.map);
    ReplayOptions replay_options;
    replay_options.beta = options.beta;
    replay_options.precision = options.precision;
    for (std::size_t k = 0; k < d.replans.size(); ++k) {
      const Replan& r = d.replans[k];
      replay_options.executed_in_float64 = r.predicted_rewards.has_value();
      const ReplanReplay replay = ReplayReplan(d, r, *reward, lanes, replay_options);
      MonitorRow row;
      row.scene = i;
      row.step = r.step;
      row.features = ReplanFeatures(d, k, *reward, lanes, options);
      row.grm = replay.regret.grm;
      if (r.predicted_rewards)
        if (const auto q = ComputeTrfd(*r.predicted_rewards, replay.executed_reward_float64))
          row.trfd_q = q->q;
      if (const auto e = ReplanDisplacement(d, r, 1)) row.hindsight_ade_m = e->ade_m;
      if (r.predictions.empty()) ++without[i];
      rows[i].push_back(std::move(row));
    }
    if (progress != nullptr) progress->Advance();
  });
  MonitorDataset out;
  out.feature_names = MonitorFeatureNames();
  out.scenes = std::move(scenes);
  for (std::size_t i = 0; i < n; ++i) {
    out.replans_without_predictions += without[i];
    for (MonitorRow& row : rows[i]) out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace hindsight
