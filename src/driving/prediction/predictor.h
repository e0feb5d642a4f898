// The ego-conditioned, batched predictor interface (docs/method.md §4): given the
// scene history and a batch of B candidate ego trajectories, K modes with
// probabilities per human per candidate. Every predictor (constant velocity,
// the IDM rollout, a learned model, a user's TorchScript model) implements it;
// the tree planner and the closed loop see nothing else.
//
// Modes are JOINT: mode k of every human of one candidate is one consistent
// scenario of the scene (as AgentFormer's joint samples are), so
// probs[b, a, k] is the same for every human a of candidate b: it is the
// scenario's probability. That makes the planner's expected cost through the
// tree well defined; the per-human copy keeps the log's per-human contract.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "driving/map/lane_geometry.h"

namespace hindsight {

/// One agent's recent past, oldest row first; the last row is "now".
struct AgentTrack {
  int agent = -1;  ///< index in the scene's agent list (the log's agents)
  std::string id;
  std::string type = "vehicle";
  BoxSize size;
  std::vector<State> history;          ///< [T], world frame; history.back() is at `step`
  std::vector<std::uint8_t> observed;  ///< [T]; history.back() is always observed
};

/// What a predictor may see at a replanning step.
struct SceneSnapshot {
  double dt_s = 0.1;
  std::int64_t step = 0;               ///< simulation step of "now"
  const LaneNetwork* lanes = nullptr;  ///< the scene's map; never null in the closed loop
  AgentTrack ego;
  std::vector<AgentTrack> humans;  ///< every non-ego agent observed at `step`
};

/// A batch of B candidate ego futures: row h of plan b is the ego state at
/// step + h + 1 (the log's candidate convention).
struct EgoPlans {
  int num_plans = 0;          ///< B >= 1
  int horizon = 0;            ///< H >= 1
  std::vector<State> states;  ///< [B, H] row-major
  const State& at(int b, int h) const { return states[static_cast<std::size_t>(b) * horizon + h]; }
};

/// Predicted futures: K joint modes per candidate plan.
struct Prediction {
  int num_plans = 0;              ///< B
  int num_humans = 0;             ///< A = SceneSnapshot::humans.size(), same order
  int num_modes = 0;              ///< K >= 1
  int horizon = 0;                ///< H
  std::vector<double> probs;      ///< [B, A, K]; for each (b, a) sums to 1
  std::vector<Point2> positions;  ///< [B, A, K, H]; row h is the position at step + h + 1

  double prob(int b, int a, int k) const {
    return probs[(static_cast<std::size_t>(b) * num_humans + a) * num_modes + k];
  }
  const Point2& at(int b, int a, int k, int h) const {
    return positions[((static_cast<std::size_t>(b) * num_humans + a) * num_modes + k) * horizon +
                     h];
  }
  /// Allocates zeroed arrays of the given shape.
  void Resize(int plans, int humans, int modes, int steps);
};

/// Throws InvalidInput naming `who` and the field when `scene` and `plans`
/// are not inputs a predictor can use: dt_s not finite and > 0, num_plans or
/// horizon < 1, states.size() != num_plans * horizon, a non-finite plan
/// state, a human whose history is empty, whose non-empty observed differs
/// in size from its history, or whose last row is non-finite. Every predictor calls it
/// first (one check for all of them).
void ValidatePredictInputs(const SceneSnapshot& scene, const EgoPlans& plans,
                           const std::string& who);

/// Throws InvalidInput naming `who` when `p` is not a prediction for
/// `plans` x `humans` x H = `horizon`: wrong shape, a non-finite position or
/// probability, a negative probability, probabilities of a (b, a) that do not
/// sum to 1 within 1e-6, or (joint modes) differ between humans of one plan.
void ValidatePrediction(const Prediction& p, int plans, int humans, int horizon,
                        const std::string& who);

/// An ego-conditioned trajectory predictor. Predict is const and may be
/// called from one thread at a time per instance; the closed loop makes one
/// instance per worker through a PredictorFactory.
class Predictor {
 public:
  virtual ~Predictor() = default;
  /// Short name recorded with deployments ("cv", "idm", "learned:base.pt").
  virtual std::string name() const = 0;
  /// Predicts every human of `scene` for each plan of `plans`. The result has
  /// num_plans = plans.num_plans, num_humans = scene.humans.size() and
  /// horizon = plans.horizon. With no humans it is an empty prediction of
  /// that shape (K = 1).
  virtual Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const = 0;
};

/// Makes one predictor (one per worker thread).
using PredictorFactory = std::function<std::unique_ptr<Predictor>()>;

}  // namespace hindsight
