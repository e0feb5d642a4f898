// The causal check of an explanation (docs/explain.md): the planner run
// again at a logged replan with one agent's prediction replaced by what it
// really did (the others as predicted), for every agent near the robot, and
// how the executed choice and its regret in hindsight change. Works on logs
// `hindsight simulate` wrote: the scene is regenerated from its template and
// seed (provenance), the predictor re-created from its recorded name, and the
// planner's input rebuilt from the log (ReplanFromLog).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/prediction/predictor.h"
#include "driving/reward/reward.h"
#include "driving/scenarios/scenarios.h"
#include "driving/sim/closed_loop.h"

namespace hindsight {

/// The value of provenance key `key` of `log`, or null.
const std::string* FindProvenance(const Deployment& log, const std::string& key);

/// What re-planning a simulated log needs, recovered from the log itself.
struct LogSimulation {
  Scenario
      scenario;  ///< MakeScenarioFromSeed(scene, seed) with the log's behavior, replicate, duration
  SimulationOptions options;  ///< the planner settings the provenance records (others default)
  std::string predictor;      ///< the provenance's predictor spec ("idm", "cv", ...)
};

/// Recovers LogSimulation from `log`'s provenance (template, behavior,
/// predictor, planner, replicate) and seed, and checks that the regenerated
/// scene's map is the log's. Throws InvalidInput "scene "x": not a log of
/// hindsight simulate (no provenance template)" and the like.
LogSimulation RecoverSimulation(const Deployment& log);

/// A predictor that answers as `base` except for the snapshot's human
/// `human` (an index into SceneSnapshot::humans), whose every mode, for every
/// plan, is `future` (positions at step + 1 .. step + H; rows past its end or
/// where `observed` is 0 keep the prediction). Probabilities are unchanged.
class CorrectedPredictor final : public Predictor {
 public:
  struct Correction {
    int agent = -1;  ///< index into the log's agents (AgentTrack::agent)
    std::vector<Point2> future;
    std::vector<std::uint8_t> observed;
  };
  CorrectedPredictor(const Predictor& base, std::vector<Correction> corrections)
      : base_(base), corrections_(std::move(corrections)) {}
  std::string name() const override { return base_.name() + "+observed"; }
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override;

 private:
  const Predictor& base_;
  std::vector<Correction> corrections_;
};

/// Options of ExplainCausally.
struct CausalOptions {
  double beta = 1.0;  ///< Luce-Shepard rationality of GRM (finite, >= 0)
  /// Precision of the hindsight rewards (as `score --precision`).
  RewardPrecision precision = RewardPrecision::kFloat32;
  /// Agents whose box centre is within this of the ego's at the replan are
  /// corrected one at a time (m, > 0).
  double radius_m = 30.0;
  std::string Validate() const;
};

/// One agent's correction.
struct AgentCorrectionResult {
  int agent = -1;              ///< index into Deployment::agents
  double distance_m = 0.0;     ///< centre distance to the ego at the replan
  int executed = 0;            ///< the candidate the planner picks with this agent corrected
  bool changed = false;        ///< executed differs from the logged choice
  double rm = 0.0, grm = 0.0;  ///< regret in hindsight of that choice
  double rm_drop = 0.0, grm_drop = 0.0;  ///< logged RM / GRM minus these
};

/// The causal check of one replan.
struct CausalExplanation {
  std::size_t replan = 0;
  std::int64_t step = 0;
  /// The re-plan with nothing replaced gives the logged candidate set and
  /// executed index exactly (false: the log cannot be re-planned faithfully
  /// and the corrections below are not trustworthy).
  bool reproduced = false;
  int logged_executed = 0;
  int best = 0;                ///< hindsight-best candidate
  double rm = 0.0, grm = 0.0;  ///< the logged choice's regret
  /// Every agent within radius_m, by rm_drop descending (then grm_drop, then index).
  std::vector<AgentCorrectionResult> agents;
  /// Every agent within radius_m corrected at once.
  AgentCorrectionResult all;
  /// The agent whose correction lowers RM most (rm_drop > 0; ties to the
  /// larger grm_drop, then the lower index); -1 when no single correction
  /// lowers it.
  int top_agent = -1;
};

/// Re-plans replan `replan` of the simulated `log` (RecoverSimulation)
/// with `predictor` (the log's predictor; see RecoverSimulation) and each
/// nearby agent corrected. Throws InvalidInput as RecoverSimulation and
/// ReplanFromLog do, for invalid options, and when the log has no such replan.
CausalExplanation ExplainCausally(const LogSimulation& sim, const Deployment& log,
                                  std::size_t replan, const Predictor& predictor,
                                  const CausalOptions& options);

}  // namespace hindsight
