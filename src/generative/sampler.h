// The contract of a generative (reward-free) planner (docs/method.md §4): it samples
// joint (robot, human) action trajectories given its context, and its
// likelihoods come from those samples (generative/kde.h), so any sampler — the
// VQ-VAE and CVAE planners, a rule-based generator, a user's TorchScript model —
// plugs into generalized regret (generative/generalized_regret.h).
//
// Shapes. A batch of joint samples is [S, T, D], row-major (sample-major, then
// timestep, then dimension), D = D_R + D_H: the D_R robot dimensions first,
// then the D_H human dimensions. One action trajectory is [T, D'] row-major.
// Values are float64 in the units of each dimension (documented by the
// sampler: e.g. a turn rate in rad/s, a heading in rad). Dimensions marked
// `is_angle` hold angles in radians; any finite value is accepted and the
// likelihoods wrap differences to (-pi, pi].
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/random.h"

namespace hindsight {

/// Metadata of one action dimension.
struct ActionDim {
  std::string name;       ///< e.g. "turn_rate_radps", "heading_rad"; non-empty
  bool is_angle = false;  ///< radians on the circle: differences wrap to (-pi, pi]
};

/// A batch of S joint (robot, human) action trajectories of T steps:
/// `values` is [S, T, D], D = robot_dims.size() + human_dims.size(), robot
/// dimensions first. Sample s at step t is the D contiguous values starting at
/// ((s * T) + t) * D.
struct JointActionSamples {
  int num_samples = 0;                ///< S >= 1
  int horizon = 0;                    ///< T >= 1
  std::vector<ActionDim> robot_dims;  ///< D_R >= 1 entries
  std::vector<ActionDim> human_dims;  ///< D_H >= 0 entries (0: no human, e.g. perception case)
  std::vector<double> values;         ///< [S, T, D], finite

  /// D = D_R + D_H.
  int dims() const { return static_cast<int>(robot_dims.size() + human_dims.size()); }
  int num_robot_dims() const { return static_cast<int>(robot_dims.size()); }
  int num_human_dims() const { return static_cast<int>(human_dims.size()); }
  /// Metadata of joint dimension d in [0, D) (robot dims first).
  const ActionDim& dim(int d) const;
  /// values[s, t, d]; no bounds check beyond HINDSIGHT_CHECK.
  double at(int s, int t, int d) const;
  /// The D joint values of sample s at step t.
  std::span<const double> row(int s, int t) const;
  /// Empty when valid, else a message naming the field, its value and the
  /// rule, e.g. "values.size() = 10: expected num_samples * horizon * dims =
  /// 2 * 3 * 2 = 12" or "values[s=1, t=0, d=1 'heading_rad'] = nan: must be
  /// finite". Checks: S >= 1, T >= 1, D_R >= 1, dimension names non-empty and
  /// unique across robot and human, the size of `values`, every value finite.
  std::string Validate() const;
};

/// An action trajectory of T steps and D' dimensions: `values` is [T, D'].
/// Used for a robot trajectory (D' = D_R: candidates, the executed one) and for
/// the observed human trajectory (D' = D_H).
struct ActionTrajectory {
  int horizon = 0;             ///< T
  int dims = 0;                ///< D'
  std::vector<double> values;  ///< [T, D']

  /// values[t, d].
  double at(int t, int d) const;
  /// The D' values of step t.
  std::span<const double> step(int t) const;
  /// Empty when the trajectory is [horizon, dims] with finite values, else a
  /// message that starts with `field` (e.g. "candidates[2]") and names the
  /// offending value: "candidates[2].horizon = 5: expected 6".
  std::string Validate(std::string_view field, int expected_horizon, int expected_dims) const;
};

/// The conditioning of a sampler: a small list of named doubles, e.g.
/// {"behaviour_cue", 0.4}, {"robot_goal", 1}, {"sensor_bit", 0}. Integer-valued
/// conditions (goal ids, bits) are stored as exact doubles. Each sampler
/// documents the names it reads; a missing name is a user error (Get throws).
struct SamplerContext {
  std::vector<std::pair<std::string, double>> values;  ///< names unique, non-empty; values finite

  /// Sets `name` to `value`, replacing an existing entry (keeps insertion order).
  SamplerContext& Set(std::string_view name, double value);
  /// The value of `name`, or nullopt when absent.
  std::optional<double> Find(std::string_view name) const;
  /// The value of `name`. Throws InvalidInput naming the missing key and the
  /// keys present, e.g. "SamplerContext: no value 'sensor_bit' (has:
  /// behaviour_cue, robot_goal)".
  double Get(std::string_view name) const;
  /// Empty when names are non-empty and unique and values finite, else a
  /// message naming the entry.
  std::string Validate() const;
};

/// A generative planner's sampler of joint (robot, human) action trajectories
/// (docs/method.md §4). Implementations override DoSample; callers use Sample, which
/// checks the request and the shape of what the implementation returned, so
/// every sampler's output reaches the likelihood code validated.
///
/// Lifecycle and threading: a sampler is immutable after construction. Sample
/// is const and must be safe to call concurrently from several threads, each
/// with its own Rng (scoring parallelises over scenes). Results depend only on
/// (context, num_samples, rng state): the same seed replays bit for bit.
/// An implementation wrapping LibTorch keeps its module behind a pointer member
/// (std::shared_ptr<...>) and runs it under inference mode with one intra-op
/// thread; it draws all of its noise from `rng` (not torch's global generator)
/// so replay holds.
class JointSampler {
 public:
  virtual ~JointSampler() = default;

  /// A short identifier, e.g. "vqvae", "cvae", "socialnav_rules".
  virtual std::string name() const = 0;
  /// T, the number of action steps of every sample.
  virtual int horizon() const = 0;
  /// The D_R robot dimensions (non-empty) of every sample.
  virtual std::vector<ActionDim> robot_dims() const = 0;
  /// The D_H human dimensions (possibly empty) of every sample.
  virtual std::vector<ActionDim> human_dims() const = 0;

  /// Draws `num_samples` joint trajectories given `context`: [S, T, D] with
  /// S = num_samples, T = horizon(), the dims above. Throws InvalidInput when
  /// num_samples < 1, when `context` fails Validate, when the implementation
  /// rejects the context (a missing or out-of-range condition), or when the
  /// implementation returned samples of the wrong shape or with non-finite
  /// values (a broken model; the message starts with the sampler's name).
  JointActionSamples Sample(const SamplerContext& context, int num_samples, Rng& rng) const;

 protected:
  /// The implementation: `context` is valid and num_samples >= 1. Must return
  /// exactly num_samples samples of horizon() steps with robot_dims() and
  /// human_dims(); throws InvalidInput for a context it cannot serve.
  virtual JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                                      Rng& rng) const = 0;
};

/// The robot part of every sample, [S] trajectories of [T, D_R]: the planner's
/// own samples as the prespecified candidate set of generalized regret (the max
/// of P(a^R | a^H) over what the planner itself proposes). `samples` must be
/// valid (throws InvalidInput otherwise).
std::vector<ActionTrajectory> RobotTrajectories(const JointActionSamples& samples);

/// The per-step mean robot action of the samples, [T, D_R]: the arithmetic mean
/// for linear dimensions, the circular mean atan2(sum sin, sum cos) for angular
/// ones (0 when the sines and cosines cancel exactly). docs/method.md §3's perception
/// case executes this trajectory. Throws InvalidInput when `samples` is invalid.
ActionTrajectory MeanRobotTrajectory(const JointActionSamples& samples);

/// A grid of constant-action robot trajectories: the Cartesian product of
/// `values_per_dim` (one list per robot dimension, D_R lists, each non-empty
/// and finite), each action held over all `horizon` steps; the last dimension
/// varies fastest. Because generalized regret maximises per step, this is a
/// grid of per-step actions. Throws InvalidInput for horizon < 1, no lists, an
/// empty list, a non-finite value, or more than 1e6 trajectories.
std::vector<ActionTrajectory> ConstantActionGrid(
    const std::vector<std::vector<double>>& values_per_dim, int horizon);

}  // namespace hindsight
