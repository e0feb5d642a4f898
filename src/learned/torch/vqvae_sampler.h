// The trained VQ-VAE as a JointSampler (learned/planners/vqvae.h has the model, its
// sampling order and its checkpoint format). Inside the LibTorch plugin; the
// rest of hindsight reaches it through learned::planners::OpenVqVaeSampler or the
// "vqvae:<checkpoint>" sampler spec.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "generative/sampler.h"
#include "learned/planners/common.h"
#include "learned/planners/vqvae.h"

namespace hindsight::learned::planners {

/// One code of the VQ-VAE for a context: the mode table of the planner.
struct VqVaeMode {
  int code = 0;
  double probability = 0.0;  ///< P_α(code | δ, g^R)
  /// The decoder's mean at the noise-free code, as headings [T, 2] (robot,
  /// human), rad.
  ActionTrajectory mean;
  /// The decoder's standard deviation of each offset there, [T, 2], rad.
  ActionTrajectory stddev;
};

/// The trained VQ-VAE as a generative planner (generative/sampler.h).
///
/// Context: "behaviour_cue" (δ ∈ [0, 1]) and "robot_goal" (g^R, exactly 0 or
/// 1), read by socialnav::SocialNavRuleSampler::ContextFrom. Samples: T =
/// config().horizon, robot dim "robot_heading_rad" and human dim
/// "human_heading_rad", both angles (rad): the dims of SocialNavRuleSampler.
/// Draw order: the file comment. Immutable and thread-safe.
class VqVaeSampler final : public JointSampler {
 public:
  /// Loads the checkpoint at `checkpoint_path`. Throws IoError when the file
  /// is missing, InvalidInput naming the path when it is not a
  /// hindsight.vqvae/1 checkpoint (garbage, truncated, another format, a bad
  /// config, weights of the wrong shape).
  explicit VqVaeSampler(const std::string& checkpoint_path);

  std::string name() const override { return "vqvae"; }
  int horizon() const override;
  std::vector<ActionDim> robot_dims() const override;
  std::vector<ActionDim> human_dims() const override;

  const VqVaeConfig& config() const;
  /// The file it was loaded from: path, meta JSON, epochs trained.
  const CheckpointInfo& checkpoint() const;

  /// P_α(k | δ, g^R), [K]. Throws InvalidInput for a bad context.
  std::vector<double> CodeProbabilities(const SamplerContext& context) const;
  /// The K modes for `context`, in code order (figures, debugging). Throws
  /// InvalidInput for a bad context.
  std::vector<VqVaeMode> Modes(const SamplerContext& context) const;

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace hindsight::learned::planners
