#include "driving/scoring/attribution.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "core/error.h"
#include "driving/reward/tpp.h"
#include "metrics/regret.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const TppReward& AsTpp(const Reward& reward) {
  const auto* tpp = dynamic_cast<const TppReward*>(&reward);
  if (tpp == nullptr)
    ThrowInvalid("explain: the reward \"{}\" is not a sum over agents (only \"tpp\" is decomposed)",
                 reward.name());
  return *tpp;
}

// Index into Deployment::agents of ObservedFutures' entry i.
int AgentOfFuture(std::size_t i, int ego) {
  const int j = static_cast<int>(i);
  return j < ego ? j : j + 1;
}

// What the per-agent split needs of one replan: the observed futures, the
// context over all of them, and c_{k,j} for the candidates asked for.
struct Split {
  std::vector<AgentFuture> futures;
  RewardContext ctx;
  const TppReward* tpp = nullptr;

  Split(const Deployment& d, const Replan& r, const Reward& reward, const LaneLocator* lanes)
      : futures(ObservedFutures(d, r, d.ego_index())), tpp(&AsTpp(reward)) {
    const int ego = d.ego_index();
    ctx = RewardContext{
        d.agents[ego].rows[r.step], d.agents[ego].size, d.dt_s, r.horizon, futures, lanes};
  }
  std::span<const State> Candidate(const Replan& r, int k) const {
    const std::size_t H = static_cast<std::size_t>(r.horizon);
    return std::span(r.candidates).subspan(static_cast<std::size_t>(k) * H, H);
  }
  // c_{k,j} = −w_collision · (1/H) Σ_h σ(−κ·d), by the reward's own exact terms
  // over agent j alone.
  double Interaction(const Replan& r, int k, std::size_t j) const {
    RewardContext one = ctx;
    one.others = std::span(&futures[j], 1);
    one.lanes = nullptr;
    return -tpp->params().w_collision * tpp->Terms(one, Candidate(r, k)).collision;
  }
  TppTerms Terms(const Replan& r, int k) const { return tpp->Terms(ctx, Candidate(r, k)); }
};

// RM from the exact terms of the best and executed candidates, its ego-only
// parts and the per-agent terms (in futures order).
struct RmSplit {
  double lane = 0.0, progress = 0.0, control = 0.0, total = 0.0;
  std::vector<double> agents;
};

RmSplit SplitRm(const Split& s, const Replan& r, int best, int exec) {
  RmSplit out;
  out.agents.assign(s.futures.size(), 0.0);
  if (best == exec) return out;
  const TppParams& p = s.tpp->params();
  const TppTerms b = s.Terms(r, best), e = s.Terms(r, exec);
  out.lane = -p.w_lane * (b.lane - e.lane);
  out.progress = p.w_progress * (b.progress - e.progress);
  out.control = -p.w_control * (b.control - e.control);
  out.total = out.lane + out.progress + out.control;
  for (std::size_t j = 0; j < s.futures.size(); ++j) {
    out.agents[j] = s.Interaction(r, best, j) - s.Interaction(r, exec, j);
    out.total += out.agents[j];
  }
  return out;
}

// The largest positive agent term: (futures index, share), or (-1, NaN).
std::pair<int, double> Top(const RmSplit& split, double rm) {
  if (!(rm > 0.0) || !(split.total > 0.0)) return {-1, kNaN};
  int top = -1;
  for (std::size_t j = 0; j < split.agents.size(); ++j)
    if (split.agents[j] > 0.0 && (top < 0 || split.agents[j] > split.agents[top]))
      top = static_cast<int>(j);
  if (top < 0) return {-1, kNaN};
  return {top, split.agents[top] / split.total};
}

}  // namespace

bool IsDecomposable(const Reward& reward) {
  return dynamic_cast<const TppReward*>(&reward) != nullptr;
}

std::string ExplainOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  return {};
}

ReplanAttribution ExplainReplan(const Deployment& d, std::size_t replan, const Reward& reward,
                                const LaneLocator& lanes, const ExplainOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("explain options: {}", why);
  if (replan >= d.replans.size())
    ThrowInvalid("explain: scene \"{}\": replan {} out of range ({} replans)", d.scene, replan,
                 d.replans.size());
  const Replan& r = d.replans[replan];
  const Split s(d, r, reward, &lanes);
  const ReplanReplay replay =
      ReplayReplan(d, r, reward, lanes, ReplayOptions{options.beta, options.precision});
  ReplanAttribution out;
  out.replan = replan;
  out.step = r.step;
  out.regret = replay.regret;
  const RmSplit split = SplitRm(s, r, replay.regret.best, replay.regret.executed);
  out.lane_term = split.lane;
  out.progress_term = split.progress;
  out.control_term = split.control;
  out.rm_from_terms = split.total;
  const bool has_rm = replay.regret.rm > 0.0 && split.total > 0.0;

  std::vector<std::optional<HumanDisplacement>> displacement(d.agents.size());
  for (const HumanReplanDisplacement& h : HumanDisplacements(d, r, 1))
    displacement[h.agent] = h.displacement;

  const int ego = d.ego_index();
  const int K = r.num_candidates;
  std::vector<double> without(K);
  for (std::size_t j = 0; j < s.futures.size(); ++j) {
    AgentAttribution a;
    a.agent = AgentOfFuture(j, ego);
    a.rm_term = split.agents[j];
    a.share = has_rm ? split.agents[j] / split.total : kNaN;
    for (int k = 0; k < K; ++k) without[k] = replay.rewards[k] - s.Interaction(r, k, j);
    const RegretResult g = ComputeRegret(without, r.executed, options.beta);
    a.grm_without = g.grm;
    a.p_exec_without = g.p_exec;
    if (const auto& h = displacement[a.agent]) {
      a.ade_m = h->errors.ade_m;
      a.fde_m = h->errors.fde_m;
    }
    const double delta = replay.regret.grm - g.grm;
    if (std::abs(delta) > 0.0 && (out.grm_agent < 0 || std::abs(delta) > std::abs(out.grm_delta))) {
      out.grm_agent = a.agent;
      out.grm_delta = delta;
    }
    out.agents.push_back(a);
  }
  const auto [top, share] = Top(split, replay.regret.rm);
  out.top_agent = top < 0 ? -1 : AgentOfFuture(static_cast<std::size_t>(top), ego);
  out.top_share = share;
  std::stable_sort(
      out.agents.begin(), out.agents.end(),
      [](const AgentAttribution& a, const AgentAttribution& b) { return a.rm_term > b.rm_term; });
  return out;
}

std::pair<int, double> TopContributor(const Deployment& d, const Replan& r, const Reward& reward,
                                      const LaneLocator& lanes, const RegretResult& regret) {
  const Split s(d, r, reward, &lanes);
  const RmSplit split = SplitRm(s, r, regret.best, regret.executed);
  const auto [top, share] = Top(split, regret.rm);
  if (top < 0) return {-1, kNaN};
  return {AgentOfFuture(static_cast<std::size_t>(top), d.ego_index()), share};
}

}  // namespace hindsight
