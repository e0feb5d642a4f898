// `hindsight explain` on the library side: whose error was it at a replan
// (docs/explain.md). The log-based split of the regret by agent
// (driving/scoring/attribution.h) and, for logs `hindsight simulate` wrote,
// the causal re-plan with each nearby agent's prediction corrected
// (causal_replan.h); the choice of replans (one given step, a scene's
// highest-GRM replan, the top scenes of a store), the text the command
// prints and its JSON file (format hindsight.explain/1).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/log/scene_source.h"
#include "driving/scoring/attribution.h"
#include "driving/sim/causal_replan.h"

namespace hindsight {

/// The format name of explain's JSON file.
inline constexpr const char* kExplainFormat = "hindsight.explain/1";

struct SceneExplainOptions {
  double beta = 1.0;  ///< Luce-Shepard rationality (finite, >= 0)
  RewardPrecision precision = RewardPrecision::kFloat32;  ///< as `score --precision`
  bool causal = true;      ///< also the causal re-plan (simulated logs; skipped otherwise)
  double radius_m = 30.0;  ///< agents corrected in the causal re-plan: within this of the ego (m)
  std::string Validate() const;
};

/// One explained replan.
struct SceneExplanation {
  std::string scene;
  std::string template_name;           ///< the provenance's template ("" when none)
  std::string predictor;               ///< the provenance's predictor ("" when none)
  std::vector<std::string> agent_ids;  ///< the log's agent ids (index -> id)
  ReplanAttribution attribution;
  std::optional<CausalExplanation> causal;
  std::string causal_skipped;  ///< why there is no causal part ("" when there is)
};

/// Explains replan `replan` of `d` (an index into d.replans), or without
/// one the highest-GRM replan (TopGrmReplans: ties to the earlier). `origin`
/// (the store) prefixes errors. Throws InvalidInput: "<origin>: scene "x"
/// has no replans", "... has no predictions (explain sets each agent's share
/// beside its prediction error ...)", a replan out of range, an unregistered
/// or non-`tpp` reward, bad options. The causal part is skipped
/// (causal_skipped says why) for a log that is not a simulated one or whose
/// predictor cannot be made here.
SceneExplanation ExplainScene(const Deployment& d, std::optional<std::size_t> replan,
                              const SceneExplainOptions& options, const std::string& origin = "");

/// The `count` scenes of `source` whose highest-GRM replan ranks highest
/// (GRM descending, ties to the scene id ascending), each explained at that
/// replan; scenes without predictions or replans are left out.
std::vector<SceneExplanation> ExplainTopScenes(SceneSource& source, int count,
                                               const SceneExplainOptions& options);

/// The text `hindsight explain` prints for one explained replan: the regret,
/// the RM split per agent (up to `max_agents` rows, by share) beside each
/// agent's ADE / FDE and GRM without it, the ego-only terms, the
/// GRM-dominant agent, and the causal re-plan's table.
std::string FormatExplanation(const SceneExplanation& e, int max_agents = 8);

/// Agreement of the log-based and the causal top contributor over `all`:
/// replans with RM > 0 whose causal re-plan reproduced the log, how many of
/// them have a causal top agent, and in how many it is the log-based one.
struct ExplainAgreement {
  int replans = 0;     ///< RM > 0, causal part present and reproduced
  int causal_top = 0;  ///< of those, a single correction lowers RM
  int agree = 0;       ///< of those, the same agent as the log's top contributor
};
ExplainAgreement Agreement(const std::vector<SceneExplanation>& all);

/// explain's JSON document (kExplainFormat): options, one entry per explained
/// replan (agents by id), and the agreement summary. NaN is written as null.
std::string ExplanationJson(const std::vector<SceneExplanation>& all,
                            const SceneExplainOptions& options, const std::string& store);

}  // namespace hindsight
