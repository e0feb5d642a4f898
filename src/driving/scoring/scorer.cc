#include "driving/scoring/scorer.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/parallel.h"
#include "driving/reward/reward.h"
#include "driving/scoring/attribution.h"
#include "driving/scoring/replay.h"
#include "metrics/aggregate.h"
#include "metrics/displacement.h"
#include "metrics/regret.h"
#include "metrics/trfd.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Per-replan values of one scene, NaN where a metric has nothing to measure.
struct StepValues {
  double grm = kNaN, rm = kNaN, r_exec = kNaN, r_best = kNaN, best = kNaN;
  double ade = kNaN, minade = kNaN, fde = kNaN, minfde = kNaN;
  double trfd_q = kNaN, trfd_flag = kNaN;
  double top_agent = kNaN, top_share = kNaN;
};

}  // namespace

MetricSet MetricSet::Parse(const std::string& list) {
  MetricSet m{false, false, false, false, false};
  std::stringstream ss(list);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) continue;
    any = true;
    if (item == "all")
      m = MetricSet{};
    else if (item == "grm")
      m.grm = true;
    else if (item == "rm")
      m.rm = true;
    else if (item == "ade")
      m.ade = true;
    else if (item == "fde")
      m.fde = true;
    else if (item == "trfd")
      m.trfd = true;
    else
      ThrowInvalid("--metrics: \"{}\" is not a metric (known: grm, rm, ade, fde, trfd, all)", item);
  }
  if (!any) ThrowInvalid("--metrics = \"{}\": names no metric", list);
  return m;
}

std::string MetricSet::ToString() const {
  std::vector<std::string> names;
  if (grm) names.push_back("grm");
  if (rm) names.push_back("rm");
  if (ade) names.push_back("ade");
  if (fde) names.push_back("fde");
  if (trfd) names.push_back("trfd");
  return fmt::format("{}", fmt::join(names, ","));
}

std::string ScoreOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  if (min_k < 1) return fmt::format("min_k = {}: must be >= 1", min_k);
  if (!(trfd_p > 0 && trfd_p < 1)) return fmt::format("trfd_p = {}: must be in (0, 1)", trfd_p);
  if (threads < 0) return fmt::format("threads = {}: must be >= 0", threads);
  return {};
}

std::vector<std::string> SceneColumns(const MetricSet& m) {
  namespace c = columns;
  std::vector<std::string> cols{c::kReplans};
  if (m.grm) cols.insert(cols.end(), {c::kGrmAvg, c::kGrmWst});
  if (m.rm) cols.insert(cols.end(), {c::kRmAvg, c::kRmWst});
  if (m.ade) cols.insert(cols.end(), {c::kAdeAvg, c::kAdeWst, c::kMinAdeAvg, c::kMinAdeWst});
  if (m.fde) cols.insert(cols.end(), {c::kFdeAvg, c::kFdeWst, c::kMinFdeAvg, c::kMinFdeWst});
  if (m.trfd) cols.insert(cols.end(), {c::kTrfdMaxQ, c::kTrfdFlag});
  return cols;
}

std::vector<std::string> ClosedLoopColumns() {
  namespace c = columns;
  return {c::kCollisionCost, c::kFramesInCollision, c::kCollisionSeverity,
          c::kOffRoadFrames, c::kProgressM,         c::kMinSeparationM};
}

std::vector<double> ClosedLoopValues(const Deployment& d) {
  // The names ClosedLoopMeasures::ToList stores, in ClosedLoopColumns() order.
  static constexpr const char* kStored[] = {"total_collision_cost", "frames_in_collision",
                                            "collision_severity",   "off_road_frames",
                                            "progress_m",           "min_separation_m"};
  std::vector<double> values;
  for (const char* name : kStored) {
    double v = kNaN;
    for (const auto& [stored, value] : d.closed_loop)
      if (stored == name) v = value;
    values.push_back(v);
  }
  return values;
}

std::vector<std::string> SceneColumns(const ScoreOptions& options) {
  std::vector<std::string> cols = SceneColumns(options.metrics);
  if (options.closed_loop) {
    const std::vector<std::string> more = ClosedLoopColumns();
    cols.insert(cols.end(), more.begin(), more.end());
  }
  return cols;
}

std::vector<std::string> StepColumns(const MetricSet& m) {
  std::vector<std::string> cols;
  if (m.grm) cols.push_back("grm");
  if (m.rm) cols.push_back("rm");
  if (m.NeedsRewards()) cols.insert(cols.end(), {"r_exec", "r_best", "best"});
  if (m.ade) cols.insert(cols.end(), {"ade", "minade"});
  if (m.fde) cols.insert(cols.end(), {"fde", "minfde"});
  if (m.trfd) cols.insert(cols.end(), {"trfd_q", "trfd_flag"});
  // Last, so that the columns before keep their positions.
  if (m.rm) cols.insert(cols.end(), {"top_agent", "top_share"});
  return cols;
}

SceneScores ScoreDeployment(const Deployment& d, const ScoreOptions& options,
                            const std::string& origin) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("score options: {}", why);
  const MetricSet& m = options.metrics;
  SceneScores out;
  out.scene = d.scene;
  std::unique_ptr<Reward> reward;
  if (m.NeedsRewards()) reward = CreateSceneReward(d, origin);
  const LaneLocator lanes = m.NeedsRewards() ? LaneLocator(d.map) : LaneLocator();
  ReplayOptions replay_options{options.beta, options.precision};

  std::vector<StepValues> steps(d.replans.size());
  std::vector<TrfdResult> trfd_steps;
  auto score_replan = [&](std::size_t t) {
    const Replan& r = d.replans[t];
    StepValues& v = steps[t];
    out.evaluations +=
        static_cast<std::uint64_t>(r.num_candidates) * r.horizon * (d.agents.size() - 1);
    if (m.NeedsRewards()) {
      replay_options.executed_in_float64 = m.trfd && r.predicted_rewards.has_value();
      const ReplanReplay replay = ReplayReplan(d, r, *reward, lanes, replay_options);
      const RegretResult& regret = replay.regret;
      v.grm = regret.grm;
      v.rm = regret.rm;
      v.r_exec = regret.r_exec;
      v.r_best = regret.r_best;
      v.best = regret.best;
      if (m.rm && options.keep_steps && IsDecomposable(*reward) && regret.rm > 0.0) {
        const auto [agent, share] = TopContributor(d, r, *reward, lanes, regret);
        if (agent >= 0) v.top_agent = agent, v.top_share = share;
      }
      if (m.trfd && r.predicted_rewards) {
        // Against the float64 reward: the logged rewards are float64 (ReplayOptions).
        if (const auto q =
                ComputeTrfd(*r.predicted_rewards, replay.executed_reward_float64, options.trfd_p)) {
          v.trfd_q = q->q;
          v.trfd_flag = q->flagged ? 1.0 : 0.0;
          trfd_steps.push_back(*q);
        }
      }
    }
    if (m.ade || m.fde) {
      if (const auto e = ReplanDisplacement(d, r, options.min_k)) {
        v.ade = e->ade_m, v.minade = e->min_ade_m, v.fde = e->fde_m, v.minfde = e->min_fde_m;
      }
    }
  };
  for (std::size_t t = 0; t < d.replans.size(); ++t) {
    try {
      score_replan(t);
    } catch (const InvalidInput& e) {
      // A metric refusing this replan's numbers (validation bounds a log so
      // that it should not): say where, like every other error.
      throw InvalidInput(fmt::format("{}scene \"{}\": replans[{}]: {}",
                                     origin.empty() ? "" : origin + ": ", d.scene, t, e.what()));
    }
  }

  // Scene aggregates.
  auto column = [&](double StepValues::*field) {
    std::vector<double> values(steps.size());
    for (std::size_t t = 0; t < steps.size(); ++t) values[t] = steps[t].*field;
    return AggregateSteps(values);
  };
  out.values.push_back(static_cast<double>(d.replans.size()));
  auto push = [&](double StepValues::*field) {
    const StepAggregate a = column(field);
    out.values.push_back(a.avg);
    out.values.push_back(a.wst);
  };
  if (m.grm) push(&StepValues::grm);
  if (m.rm) push(&StepValues::rm);
  if (m.ade) push(&StepValues::ade), push(&StepValues::minade);
  if (m.fde) push(&StepValues::fde), push(&StepValues::minfde);
  if (m.trfd) {
    const auto scene = AggregateTrfd(trfd_steps);
    out.values.push_back(scene ? scene->max_q : kNaN);
    out.values.push_back(scene ? (scene->flagged ? 1.0 : 0.0) : kNaN);
  }
  if (options.closed_loop) {
    const std::vector<double> measures = ClosedLoopValues(d);
    out.values.insert(out.values.end(), measures.begin(), measures.end());
  }

  if (options.keep_steps) {
    for (std::size_t t = 0; t < steps.size(); ++t) {
      const StepValues& v = steps[t];
      out.steps.push_back(d.replans[t].step);
      if (m.grm) out.step_values.push_back(v.grm);
      if (m.rm) out.step_values.push_back(v.rm);
      if (m.NeedsRewards())
        out.step_values.insert(out.step_values.end(), {v.r_exec, v.r_best, v.best});
      if (m.ade) out.step_values.insert(out.step_values.end(), {v.ade, v.minade});
      if (m.fde) out.step_values.insert(out.step_values.end(), {v.fde, v.minfde});
      if (m.trfd) out.step_values.insert(out.step_values.end(), {v.trfd_q, v.trfd_flag});
      if (m.rm) out.step_values.insert(out.step_values.end(), {v.top_agent, v.top_share});
    }
  }
  return out;
}

ScoreSummary ScoreScenes(SceneSource& source, const ScoreOptions& options, ScoreTable* table,
                         StepTable* steps, Progress* progress) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("score options: {}", why);
  const auto start = std::chrono::steady_clock::now();
  ScoreSummary summary;
  summary.scenes = source.size();
  summary.threads =
      std::max(1, std::min<int>(ResolveThreadCount(options.threads),
                                static_cast<int>(std::max<std::size_t>(1, source.size()))));
  source.SetWorkers(summary.threads);
  std::vector<SceneScores> results(source.size());
  ParallelFor(source.size(), summary.threads, [&](std::size_t i, int worker) {
    const Deployment d = source.Load(i, worker);
    results[i] = ScoreDeployment(d, options, source.Origin(i));
    if (!options.keep_steps) results[i].step_values.clear();
    if (progress != nullptr) progress->Advance();
  });
  if (progress != nullptr) progress->Finish();

  table->params = {options.beta, options.min_k, options.trfd_p, options.metrics.ToString(),
                   source.name()};
  table->columns = SceneColumns(options);
  table->scenes.clear();
  table->values.clear();
  if (steps != nullptr) {
    *steps = StepTable{};
    steps->columns = StepColumns(options.metrics);
  }
  for (auto& r : results) {
    table->scenes.push_back(r.scene);
    table->values.insert(table->values.end(), r.values.begin(), r.values.end());
    summary.evaluations += r.evaluations;
    if (steps != nullptr && options.keep_steps) {
      for (std::size_t t = 0; t < r.steps.size(); ++t) {
        steps->scenes.push_back(r.scene);
        steps->replan.push_back(static_cast<int>(t));
        steps->step.push_back(r.steps[t]);
      }
      steps->values.insert(steps->values.end(), r.step_values.begin(), r.step_values.end());
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hindsight
