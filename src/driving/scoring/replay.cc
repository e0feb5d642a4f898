#include "driving/scoring/replay.h"

#include <fmt/format.h>

#include <cmath>

#include "core/error.h"

namespace hindsight {

std::string ReplayOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  return {};
}

void ObservedFutures(const Deployment& d, const Replan& r, int ego,
                     std::vector<AgentFuture>* futures) {
  futures->resize(d.agents.size());  // at most; trimmed below
  std::size_t i = 0;
  for (int j = 0; j < static_cast<int>(d.agents.size()); ++j) {
    if (j == ego) continue;
    AgentFuture& f = (*futures)[i++];
    f.size = d.agents[j].size;
    d.agents[j].Window(r.step + 1, r.horizon, &f.states, &f.observed);
  }
  futures->resize(i);
}

std::vector<AgentFuture> ObservedFutures(const Deployment& d, const Replan& r, int ego) {
  std::vector<AgentFuture> futures;
  ObservedFutures(d, r, ego, &futures);
  return futures;
}

std::unique_ptr<Reward> CreateSceneReward(const Deployment& d, const std::string& origin) {
  const std::string where = origin.empty() ? fmt::format("scene \"{}\"", d.scene)
                                           : fmt::format("{}: scene \"{}\"", origin, d.scene);
  return CreateReward(d.reward.name, d.reward.params, where);
}

ReplanReplay ReplayReplan(const Deployment& d, const Replan& r, const Reward& reward,
                          const LaneLocator& lanes, const ReplayOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("replay options: {}", why);
  const int ego = d.ego_index();
  thread_local std::vector<AgentFuture> futures;  // reused: no allocation per replan
  ObservedFutures(d, r, ego, &futures);
  const RewardContext ctx{
      d.agents[ego].rows[r.step], d.agents[ego].size, d.dt_s, r.horizon, futures, &lanes};
  ReplanReplay out;
  out.rewards.assign(r.num_candidates, 0.0);
  reward.EvaluateAt(options.precision, ctx, r.candidates, out.rewards);
  if (options.executed_in_float64) {
    if (options.precision == RewardPrecision::kFloat32) {
      const std::size_t H = static_cast<std::size_t>(r.horizon);
      double value = 0.0;
      reward.Evaluate(ctx, std::span(r.candidates).subspan(r.executed * H, H),
                      std::span(&value, 1));
      out.executed_reward_float64 = value;
    } else {
      out.executed_reward_float64 = out.rewards[r.executed];
    }
  }
  out.probabilities.assign(r.num_candidates, 0.0);
  ChoiceProbabilities(out.rewards, options.beta, out.probabilities);
  out.regret = ComputeRegret(out.rewards, r.executed, options.beta);
  return out;
}

std::vector<ReplanReplay> ReplayScene(const Deployment& d, const ReplayOptions& options,
                                      const std::string& origin) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("replay options: {}", why);
  const std::unique_ptr<Reward> reward = CreateSceneReward(d, origin);
  const LaneLocator lanes(d.map);
  std::vector<ReplanReplay> out;
  out.reserve(d.replans.size());
  for (const Replan& r : d.replans) out.push_back(ReplayReplan(d, r, *reward, lanes, options));
  return out;
}

std::vector<HumanReplanDisplacement> HumanDisplacements(const Deployment& d, const Replan& r,
                                                        int k) {
  if (k < 1) ThrowInvalid("HumanDisplacements: expected k >= 1, got k = {}", k);
  std::vector<HumanReplanDisplacement> out;
  std::vector<State> states;
  std::vector<std::uint8_t> mask;
  std::vector<Point2> observed(r.horizon);
  for (const HumanPrediction& p : r.predictions) {
    d.agents[p.agent].Window(r.step + 1, r.horizon, &states, &mask);
    for (int h = 0; h < r.horizon; ++h) observed[h] = states[h].position();
    if (const auto e = ComputeDisplacement(p.modes, p.probs, observed, mask, k))
      out.push_back({p.agent, *e});
  }
  return out;
}

std::optional<DisplacementErrors> ReplanDisplacement(const Deployment& d, const Replan& r, int k) {
  std::vector<DisplacementErrors> per_human;
  for (const HumanReplanDisplacement& h : HumanDisplacements(d, r, k))
    per_human.push_back(h.displacement.errors);
  return MeanOverHumans(per_human);
}

}  // namespace hindsight
