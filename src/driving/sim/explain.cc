#include "driving/sim/explain.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "driving/prediction/registry.h"
#include "driving/scoring/replay.h"
#include "driving/scoring/scene_grm.h"

namespace hindsight {
namespace {

bool HasPredictions(const Deployment& d) {
  for (const Replan& r : d.replans)
    if (!r.predictions.empty()) return true;
  return false;
}

std::string Prefix(const std::string& origin, const Deployment& d) {
  return origin.empty() ? fmt::format("scene \"{}\"", d.scene)
                        : fmt::format("{}: scene \"{}\"", origin, d.scene);
}

std::size_t HighestGrm(const std::vector<ReplanReplay>& replay) {
  return TopGrmReplans(replay, 1).front();
}

std::string Id(const SceneExplanation& e, int agent) {
  return agent >= 0 && agent < static_cast<int>(e.agent_ids.size()) ? e.agent_ids[agent] : "-";
}

std::string Num(double v, int digits = 4) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.{}f}", v, digits);
}

std::string Percent(double v) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.1f}%", 100 * v);
}

nlohmann::json Value(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json AgentJson(const SceneExplanation& e, int agent) {
  return agent >= 0 ? nlohmann::json(Id(e, agent)) : nlohmann::json();
}

nlohmann::json Correction(const SceneExplanation& e, const AgentCorrectionResult& a) {
  nlohmann::json j;
  if (a.agent >= 0) j["agent"] = Id(e, a.agent), j["distance_m"] = Value(a.distance_m);
  j["executed"] = a.executed;
  j["changed"] = a.changed;
  j["rm"] = Value(a.rm);
  j["grm"] = Value(a.grm);
  j["rm_drop"] = Value(a.rm_drop);
  j["grm_drop"] = Value(a.grm_drop);
  return j;
}

}  // namespace

std::string SceneExplainOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  if (!(radius_m > 0 && std::isfinite(radius_m)))
    return fmt::format("radius_m = {}: must be finite and > 0", radius_m);
  return {};
}

SceneExplanation ExplainScene(const Deployment& d, std::optional<std::size_t> replan,
                              const SceneExplainOptions& options, const std::string& origin) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("explain options: {}", why);
  const std::string where = Prefix(origin, d);
  if (d.replans.empty()) ThrowInvalid("{} has no replans", where);
  if (!HasPredictions(d))
    ThrowInvalid(
        "{} has no predictions (explain sets each agent's share of the regret beside its "
        "prediction error, and re-plans with predictions corrected)",
        where);
  const std::unique_ptr<Reward> reward = CreateSceneReward(d, origin);
  if (!IsDecomposable(*reward))
    ThrowInvalid("{}: reward.name = \"{}\": not a sum over agents (explain splits \"tpp\")", where,
                 d.reward.name);
  if (replan && *replan >= d.replans.size())
    ThrowInvalid("{}: replan {} out of range ({} replans)", where, *replan, d.replans.size());
  const std::size_t chosen =
      replan ? *replan
             : HighestGrm(ReplayScene(d, ReplayOptions{options.beta, options.precision}, origin));
  SceneExplanation out;
  out.scene = d.scene;
  if (const std::string* t = FindProvenance(d, "template")) out.template_name = *t;
  if (const std::string* p = FindProvenance(d, "predictor")) out.predictor = *p;
  for (const Agent& a : d.agents) out.agent_ids.push_back(a.id);
  out.attribution = ExplainReplan(d, chosen, *reward, LaneLocator(d.map),
                                  ExplainOptions{options.beta, options.precision});
  if (!options.causal) {
    out.causal_skipped = "not asked for (--no-causal)";
    return out;
  }
  try {
    const LogSimulation sim = RecoverSimulation(d);
    const auto predictor = MakePredictorFactory(sim.predictor)();
    out.causal = ExplainCausally(sim, d, chosen, *predictor,
                                 CausalOptions{options.beta, options.precision, options.radius_m});
  } catch (const InvalidInput& e) {
    out.causal_skipped = e.what();
  } catch (const Unavailable& e) {  // e.g. a learned predictor without the plugin
    out.causal_skipped = e.what();
  } catch (const IoError& e) {  // e.g. a checkpoint that is not there any more
    out.causal_skipped = e.what();
  }
  return out;
}

std::vector<SceneExplanation> ExplainTopScenes(SceneSource& source, int count,
                                               const SceneExplainOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("explain options: {}", why);
  struct Ranked {
    double grm;
    std::string id;
    std::size_t index;
  };
  std::vector<Ranked> ranked;
  source.SetWorkers(1);
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Deployment d = source.Load(i, 0);
    if (d.replans.empty() || !HasPredictions(d)) continue;
    const auto replay =
        ReplayScene(d, ReplayOptions{options.beta, options.precision}, source.Origin(i));
    ranked.push_back({replay[HighestGrm(replay)].regret.grm, d.scene, i});
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) {
    if (a.grm != b.grm) return a.grm > b.grm;
    return a.id < b.id;
  });
  ranked.resize(std::min<std::size_t>(ranked.size(), static_cast<std::size_t>(std::max(0, count))));
  std::vector<SceneExplanation> out;
  for (const Ranked& r : ranked)
    out.push_back(
        ExplainScene(source.Load(r.index, 0), std::nullopt, options, source.Origin(r.index)));
  return out;
}

std::string FormatExplanation(const SceneExplanation& e, int max_agents) {
  const ReplanAttribution& a = e.attribution;
  const RegretResult& g = a.regret;
  std::string s =
      fmt::format("explain: scene {}, step {} (replan {})\n", e.scene, a.step, a.replan);
  s += fmt::format("  GRM {}  RM {}  (r_exec {}, r_best {}; executed {}, best {})\n", Num(g.grm),
                   Num(g.rm), Num(g.r_exec), Num(g.r_best), g.executed, g.best);
  s += fmt::format(
      "  RM split (best - executed, reward units; the terms sum to {}):\n"
      "    {:<12} {:>7} {:>9} {:>7} {:>7} {:>11} {:>14}\n",
      Num(a.rm_from_terms, 6), "agent", "share", "term", "ADE_m", "FDE_m", "GRM without",
      "p_exec without");
  // The rows shown: the max_agents largest |terms| (and the GRM-dominant
  // agent), in share order; the rest summed on one line.
  std::vector<std::size_t> order(a.agents.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::abs(a.agents[x].rm_term) > std::abs(a.agents[y].rm_term);
  });
  std::vector<bool> show(a.agents.size(), false);
  for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < max_agents; ++i)
    show[order[i]] = true;
  int hidden = 0;
  double hidden_term = 0.0;
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const AgentAttribution& x = a.agents[i];
    if (!show[i] && x.agent != a.grm_agent) {
      ++hidden;
      hidden_term += x.rm_term;
      continue;
    }
    s += fmt::format("    {:<12} {:>7} {:>9} {:>7} {:>7} {:>11} {:>14}\n", Id(e, x.agent),
                     Percent(x.share), Num(x.rm_term), x.ade_m ? Num(*x.ade_m, 2) : "-",
                     x.fde_m ? Num(*x.fde_m, 2) : "-", Num(x.grm_without), Num(x.p_exec_without));
  }
  if (hidden > 0)
    s += fmt::format("    ({} more agent{}, terms summing to {})\n", hidden, hidden == 1 ? "" : "s",
                     Num(hidden_term));
  const double rm = a.rm_from_terms > 0 ? a.rm_from_terms : std::nan("");
  s += fmt::format("    {:<12} {:>7} {:>9}\n", "ego lane", Percent(a.lane_term / rm),
                   Num(a.lane_term));
  s += fmt::format("    {:<12} {:>7} {:>9}\n", "ego progress", Percent(a.progress_term / rm),
                   Num(a.progress_term));
  s += fmt::format("    {:<12} {:>7} {:>9}\n", "ego control", Percent(a.control_term / rm),
                   Num(a.control_term));
  if (a.top_agent >= 0)
    s += fmt::format("  top contributor (log): {} ({} of RM)\n", Id(e, a.top_agent),
                     Percent(a.top_share));
  else
    s += "  top contributor (log): none (RM = 0 or no agent adds to it)\n";
  if (a.grm_agent >= 0)
    s += fmt::format(
        "  GRM-dominant contributor: {} (removing it moves GRM by {:+.4f}, p_exec {} -> {})\n",
        Id(e, a.grm_agent), -a.grm_delta, Num(g.p_exec), [&] {
          for (const auto& x : a.agents)
            if (x.agent == a.grm_agent) return Num(x.p_exec_without);
          return std::string("-");
        }());
  else
    s += "  GRM-dominant contributor: none (no agent's removal moves GRM)\n";
  if (!e.causal) {
    s += fmt::format("  causal re-plan: skipped ({})\n", e.causal_skipped);
    return s;
  }
  const CausalExplanation& c = *e.causal;
  s += fmt::format(
      "  causal re-plan ({}, each agent within the radius corrected to its observed future):\n",
      e.predictor);
  s += c.reproduced
           ? "    nothing corrected: the logged candidates and choice, exactly\n"
           : "    WARNING: nothing corrected does NOT reproduce the logged choice; the rows "
             "below are not trustworthy\n";
  s += fmt::format("    {:<12} {:>7} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}\n", "agent", "dist_m",
                   "executed", "changed", "RM after", "RM drop", "GRM after", "GRM drop");
  int shown = 0;
  for (const AgentCorrectionResult& x : c.agents) {
    if (shown++ >= max_agents) break;
    s += fmt::format("    {:<12} {:>7} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}\n", Id(e, x.agent),
                     Num(x.distance_m, 1), x.executed, x.changed ? "yes" : "no", Num(x.rm),
                     Num(x.rm_drop), Num(x.grm), Num(x.grm_drop));
  }
  if (static_cast<int>(c.agents.size()) > max_agents)
    s += fmt::format("    ({} more agents)\n", c.agents.size() - max_agents);
  s += fmt::format("    {:<12} {:>7} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}\n", "all", "",
                   c.all.executed, c.all.changed ? "yes" : "no", Num(c.all.rm), Num(c.all.rm_drop),
                   Num(c.all.grm), Num(c.all.grm_drop));
  if (c.top_agent >= 0)
    s += fmt::format("  responsible agent (causal): {}{}\n", Id(e, c.top_agent),
                     c.top_agent == a.top_agent
                         ? " (the log's top contributor too)"
                         : fmt::format(" (the log says {})", Id(e, a.top_agent)));
  else
    s += "  responsible agent (causal): none (no single correction lowers RM)\n";
  return s;
}

ExplainAgreement Agreement(const std::vector<SceneExplanation>& all) {
  ExplainAgreement out;
  for (const SceneExplanation& e : all) {
    if (!(e.attribution.regret.rm > 0) || !e.causal || !e.causal->reproduced) continue;
    ++out.replans;
    if (e.causal->top_agent < 0) continue;
    ++out.causal_top;
    if (e.causal->top_agent == e.attribution.top_agent) ++out.agree;
  }
  return out;
}

std::string ExplanationJson(const std::vector<SceneExplanation>& all,
                            const SceneExplainOptions& options, const std::string& store) {
  nlohmann::json doc;
  doc["format"] = kExplainFormat;
  doc["store"] = store;
  doc["beta"] = options.beta;
  doc["precision"] = RewardPrecisionName(options.precision);
  doc["radius_m"] = options.radius_m;
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneExplanation& e : all) {
    const ReplanAttribution& a = e.attribution;
    nlohmann::json j;
    j["scene"] = e.scene;
    j["template"] = e.template_name;
    j["replan"] = a.replan;
    j["step"] = a.step;
    j["grm"] = Value(a.regret.grm);
    j["rm"] = Value(a.regret.rm);
    j["r_exec"] = Value(a.regret.r_exec);
    j["r_best"] = Value(a.regret.r_best);
    j["executed"] = a.regret.executed;
    j["best"] = a.regret.best;
    j["rm_from_terms"] = Value(a.rm_from_terms);
    j["lane_term"] = Value(a.lane_term);
    j["progress_term"] = Value(a.progress_term);
    j["control_term"] = Value(a.control_term);
    j["top_agent"] = AgentJson(e, a.top_agent);
    j["top_share"] = Value(a.top_share);
    j["grm_agent"] = AgentJson(e, a.grm_agent);
    j["grm_delta"] = Value(a.grm_delta);
    nlohmann::json agents = nlohmann::json::array();
    for (const AgentAttribution& x : a.agents) {
      agents.push_back({{"agent", Id(e, x.agent)},
                        {"rm_term", Value(x.rm_term)},
                        {"share", Value(x.share)},
                        {"grm_without", Value(x.grm_without)},
                        {"p_exec_without", Value(x.p_exec_without)},
                        {"ade_m", x.ade_m ? Value(*x.ade_m) : nlohmann::json()},
                        {"fde_m", x.fde_m ? Value(*x.fde_m) : nlohmann::json()}});
    }
    j["agents"] = agents;
    if (e.causal) {
      const CausalExplanation& c = *e.causal;
      nlohmann::json cj;
      cj["predictor"] = e.predictor;
      cj["reproduced"] = c.reproduced;
      cj["top_agent"] = AgentJson(e, c.top_agent);
      nlohmann::json corrections = nlohmann::json::array();
      for (const AgentCorrectionResult& x : c.agents) corrections.push_back(Correction(e, x));
      cj["agents"] = corrections;
      cj["all"] = Correction(e, c.all);
      j["causal"] = cj;
    } else {
      j["causal"] = nullptr;
      j["causal_skipped"] = e.causal_skipped;
    }
    scenes.push_back(j);
  }
  doc["scenes"] = scenes;
  const ExplainAgreement g = Agreement(all);
  doc["agreement"] = {{"replans", g.replans}, {"causal_top", g.causal_top}, {"agree", g.agree}};
  return doc.dump(1) + "\n";
}

}  // namespace hindsight
