// The trained CVAE as a JointSampler (learned/planners/cvae.h has the model, its
// sampling order and its checkpoint format). Inside the LibTorch plugin; the
// rest of hindsight reaches it through learned::planners::OpenCvaeSampler or the
// "cvae:<checkpoint>" sampler spec.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "generative/sampler.h"
#include "learned/planners/common.h"
#include "learned/planners/cvae.h"

namespace hindsight::learned::planners {

/// The trained CVAE as a generative planner (generative/sampler.h).
///
/// Context: "sensor_bit" (exactly 0 or 1, read by
/// perception::PerceptionRuleSampler::SensorBitFrom). Samples: T =
/// config().horizon, robot dim "robot_heading_rad" (an angle, rad), no human
/// dims: PerceptionRuleSampler's dims. Draw order: the file comment.
/// Immutable and thread-safe.
class CvaeSampler final : public JointSampler {
 public:
  /// Loads the checkpoint at `checkpoint_path`. Throws IoError when the file
  /// is missing, InvalidInput naming the path when it is not a
  /// hindsight.cvae/1 checkpoint.
  explicit CvaeSampler(const std::string& checkpoint_path);

  std::string name() const override { return "cvae"; }
  int horizon() const override;
  std::vector<ActionDim> robot_dims() const override;
  std::vector<ActionDim> human_dims() const override { return {}; }

  const CvaeConfig& config() const;
  /// The file it was loaded from: path, meta JSON, epochs trained.
  const CheckpointInfo& checkpoint() const;

  /// The decoder's mean headings at z = 0 (the prior's mode) under
  /// `sensor_bit`, [T, 1], rad.
  ActionTrajectory MeanPath(bool sensor_bit) const;

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace hindsight::learned::planners
