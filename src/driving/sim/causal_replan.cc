#include "driving/sim/causal_replan.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "driving/scoring/replay.h"
#include "metrics/regret.h"

namespace hindsight {
const std::string* FindProvenance(const Deployment& log, const std::string& key) {
  for (const auto& [k, v] : log.provenance)
    if (k == key) return &v;
  return nullptr;
}

LogSimulation RecoverSimulation(const Deployment& log) {
  auto need = [&](const char* key) -> const std::string& {
    const std::string* v = FindProvenance(log, key);
    if (v == nullptr)
      ThrowInvalid(
          "scene \"{}\": not a log of hindsight simulate (no provenance {}): the causal re-plan "
          "regenerates the scene from its template and seed",
          log.scene, key);
    return *v;
  };
  LogSimulation out;
  const std::string& template_name = need("template");
  out.predictor = need("predictor");
  const std::string& planner = need("planner");
  double stage_s = 0.0, period_s = 0.0;
  int children = 0;
  if (std::sscanf(planner.c_str(), "tree: 2 stages x %lf s, <= %d children, replan every %lf s",
                  &stage_s, &children, &period_s) != 3)
    ThrowInvalid("scene \"{}\": provenance planner = \"{}\": not the tree planner's record",
                 log.scene, planner);
  out.options.planner.stage_duration_s = stage_s;
  out.options.planner.max_children = children;
  out.options.replan_period_s = period_s;
  TppParams cost;
  if (log.reward.name == "tpp") cost = TppParams::FromList(log.reward.params, log.scene);
  out.options.planner.cost = cost;
  if (const std::string e = out.options.Validate(); !e.empty())
    ThrowInvalid("scene \"{}\": provenance planner = \"{}\": {}", log.scene, planner, e);

  SuiteOptions suite;
  suite.behavior = need("behavior");
  if (const std::string* r = FindProvenance(log, "replicate")) {
    const auto [end, ec] = std::from_chars(r->data(), r->data() + r->size(), suite.replicate);
    if (ec != std::errc() || end != r->data() + r->size())
      ThrowInvalid("scene \"{}\": provenance replicate = \"{}\": not an integer", log.scene, *r);
  }
  suite.dt_s = log.dt_s;
  const int ego = log.ego_index();
  // The log runs one planning horizon past the scene's duration (SimulateScenario).
  const std::int64_t horizon_steps = std::llround(2.0 * stage_s / log.dt_s);
  suite.duration_s = static_cast<double>(static_cast<std::int64_t>(log.agents[ego].rows.size()) -
                                         1 - horizon_steps) *
                     log.dt_s;
  out.scenario = MakeScenarioFromSeed(log.scene, static_cast<std::uint64_t>(log.seed), suite);
  if (out.scenario.template_name != template_name)
    ThrowInvalid("scene \"{}\": provenance template = \"{}\", the id names \"{}\"", log.scene,
                 template_name, out.scenario.template_name);
  if (!(out.scenario.map == log.map))
    ThrowInvalid(
        "scene \"{}\": the scene regenerated from its seed has another map than the log's (a log "
        "of another version of the templates?)",
        log.scene);
  return out;
}

Prediction CorrectedPredictor::Predict(const SceneSnapshot& scene, const EgoPlans& plans) const {
  Prediction p = base_.Predict(scene, plans);
  for (const Correction& c : corrections_) {
    int a = -1;
    for (std::size_t i = 0; i < scene.humans.size(); ++i)
      if (scene.humans[i].agent == c.agent) a = static_cast<int>(i);
    if (a < 0) continue;
    const int rows = std::min<int>(p.horizon, static_cast<int>(c.future.size()));
    for (int b = 0; b < p.num_plans; ++b)
      for (int k = 0; k < p.num_modes; ++k)
        for (int h = 0; h < rows; ++h)
          if (c.observed[h])
            p.positions[((static_cast<std::size_t>(b) * p.num_humans + a) * p.num_modes + k) *
                            p.horizon +
                        h] = c.future[h];
  }
  return p;
}

std::string CausalOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  if (!(radius_m > 0)) return fmt::format("radius_m = {}: must be > 0", radius_m);
  return {};
}

CausalExplanation ExplainCausally(const LogSimulation& sim, const Deployment& log,
                                  std::size_t replan, const Predictor& predictor,
                                  const CausalOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("causal options: {}", why);
  if (replan >= log.replans.size())
    ThrowInvalid("scene \"{}\": replan {} out of range ({} replans)", log.scene, replan,
                 log.replans.size());
  const Replan& r = log.replans[replan];
  const ReplanReplay replay = ReplayReplan(log, r, *CreateSceneReward(log), LaneLocator(log.map),
                                           ReplayOptions{options.beta, options.precision});
  CausalExplanation out;
  out.replan = replan;
  out.step = r.step;
  out.logged_executed = r.executed;
  out.best = replay.regret.best;
  out.rm = replay.regret.rm;
  out.grm = replay.regret.grm;

  const PlanResult again = ReplanFromLog(sim.scenario, log, replan, predictor, sim.options);
  out.reproduced = again.num_candidates == r.num_candidates && again.horizon == r.horizon &&
                   again.candidates == r.candidates && again.executed == r.executed;

  const int ego = log.ego_index();
  const State& e = log.agents[ego].rows[r.step];
  auto regret_of = [&](int executed, AgentCorrectionResult* a) {
    a->executed = executed;
    a->changed = executed != r.executed;
    const RegretResult g = ComputeRegret(replay.rewards, executed, options.beta);
    a->rm = g.rm;
    a->grm = g.grm;
    a->rm_drop = out.rm - g.rm;
    a->grm_drop = out.grm - g.grm;
  };
  std::vector<CorrectedPredictor::Correction> everyone;
  for (int j = 0; j < static_cast<int>(log.agents.size()); ++j) {
    const Agent& agent = log.agents[j];
    if (j == ego || !agent.ObservedAt(r.step)) continue;
    const State& o = agent.rows[r.step];
    const double distance = std::hypot(o.x_m - e.x_m, o.y_m - e.y_m);
    if (!(distance <= options.radius_m)) continue;
    CorrectedPredictor::Correction c;
    c.agent = j;
    std::vector<State> states;
    agent.Window(r.step + 1, r.horizon, &states, &c.observed);
    for (const State& s : states) c.future.push_back(s.position());
    const PlanResult plan =
        ReplanFromLog(sim.scenario, log, replan, CorrectedPredictor(predictor, {c}), sim.options);
    AgentCorrectionResult a;
    a.agent = j;
    a.distance_m = distance;
    regret_of(plan.executed, &a);
    out.agents.push_back(a);
    everyone.push_back(std::move(c));
  }
  const PlanResult all = ReplanFromLog(sim.scenario, log, replan,
                                       CorrectedPredictor(predictor, everyone), sim.options);
  regret_of(all.executed, &out.all);
  std::stable_sort(out.agents.begin(), out.agents.end(),
                   [](const AgentCorrectionResult& a, const AgentCorrectionResult& b) {
                     if (a.rm_drop != b.rm_drop) return a.rm_drop > b.rm_drop;
                     return a.grm_drop > b.grm_drop;
                   });
  if (!out.agents.empty() && out.agents.front().rm_drop > 0)
    out.top_agent = out.agents.front().agent;
  return out;
}

}  // namespace hindsight
