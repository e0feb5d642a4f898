// Rewards: R(a_k, â^H, ŝ, C) of docs/method.md §1, registered by name so that a log's
// `reward.name` selects one and the scorer never needs to know which.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/types.h"
#include "driving/map/road_map.h"

namespace hindsight {

/// One other agent over the horizon of a replan: row h (0-based) is its state
/// at step + h + 1; observed[h] == 0 where it was not observed (the row's
/// values are then meaningless). Observed futures for scoring, predicted ones
/// for a planner's own expected reward: the reward does not care which.
struct AgentFuture {
  BoxSize size;
  std::vector<State> states;           ///< [H]
  std::vector<std::uint8_t> observed;  ///< [H]
};

/// Everything a reward sees of one replanning step except the candidates.
struct RewardContext {
  State ego_now;                        ///< observed ego state at the replan step (e_0)
  BoxSize ego_size;                     ///< ego box
  double dt_s = 0.1;                    ///< simulation step
  int horizon = 0;                      ///< H, rows per candidate
  std::span<const AgentFuture> others;  ///< every non-ego agent, each with H rows
  const LaneLocator* lanes = nullptr;   ///< null or empty: no lane term
};

/// How rewards are computed when a log is scored (docs/method.md §4.2):
///   kFloat32    the default: a float32 SIMD kernel where the reward has one
///               (within 1e-5 relative to max(1, |r|) of the reference),
///               the same bits on every CPU
///   kFloat64    float64 with the proven far-agent skip (within 1e-18)
///   kReference  the slow float64 reference evaluation (the oracle)
enum class RewardPrecision { kFloat32, kFloat64, kReference };

/// "float32", "float64", "reference".
const char* RewardPrecisionName(RewardPrecision p);

/// A reward function over candidate ego trajectories.
class Reward {
 public:
  virtual ~Reward() = default;
  /// The registered name (what `reward.name` says in a log).
  virtual const std::string& name() const = 0;
  /// Rewards of K candidates: `candidates` is [K, H] row-major (row h is the
  /// planned state at step + h + 1), `rewards` has K slots.
  /// Preconditions (checked, abort): sizes agree with ctx.horizon.
  virtual void Evaluate(const RewardContext& ctx, std::span<const State> candidates,
                        std::span<double> rewards) const = 0;
  /// The same rewards by the slow, exact reference evaluation (float64, no
  /// shortcuts): the oracle Evaluate is tested against.
  virtual void EvaluateExact(const RewardContext& ctx, std::span<const State> candidates,
                             std::span<double> rewards) const = 0;
  /// The same rewards by a float32 kernel, within 1e-5 relative to
  /// max(1, |r|) of EvaluateExact and bit-identical on every CPU; a reward
  /// without one evaluates in float64 (this default).
  virtual void EvaluateFloat32(const RewardContext& ctx, std::span<const State> candidates,
                               std::span<double> rewards) const {
    Evaluate(ctx, candidates, rewards);
  }
  /// Evaluate, EvaluateFloat32 or EvaluateExact as `precision` says.
  void EvaluateAt(RewardPrecision precision, const RewardContext& ctx,
                  std::span<const State> candidates, std::span<double> rewards) const;
};

/// Builds a reward from its parameters (name -> value, file order); throws
/// InvalidInput naming `source` and the parameter when one is unknown or bad.
using RewardFactory = std::function<std::unique_ptr<Reward>(
    const std::vector<std::pair<std::string, double>>& params, const std::string& source)>;

/// Registers a reward under `name` (replacing any earlier one of that name).
/// The built-in rewards ("tpp") are always registered.
void RegisterReward(const std::string& name, RewardFactory factory);

/// Creates the reward `name` with `params`; throws InvalidInput
/// "<source>: reward.name = "x": not a registered reward (registered: tpp)".
std::unique_ptr<Reward> CreateReward(const std::string& name,
                                     const std::vector<std::pair<std::string, double>>& params,
                                     const std::string& source);

/// Names of every registered reward, sorted.
std::vector<std::string> RegisteredRewards();

}  // namespace hindsight
