// The CVAE perception planner of docs/method.md §3 (second case): a conditional VAE
// over the robot's T = 8 heading actions given the sensor bit, trained on
// perception::PerceptionWorld's demonstrations and served as a JointSampler
// (torch-free header; the LibTorch code is in the plugin, src/learned/torch/cvae.cc).
//
// Actions: headings (rad), seen by the model as offsets wrap(θ_t − θ_start) from the
// start heading; samples map back to (−π, π].
// Draw order: every sampling draw comes from the caller's Rng, in the order of
// docs/genplan.md, "The CVAE (`cvae.h`)"; torch runs under inference mode on one thread.
// Reference (model, loss, why a fixed prior, checkpoint "hindsight.cvae/1"):
// docs/genplan.md, "The CVAE (`cvae.h`)" and "Checkpoints".
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "generative/sampler.h"
#include "learned/planners/common.h"
#include "perception/world.h"

namespace hindsight::learned::planners {

/// The checkpoint format tag.
inline constexpr const char* kCvaeFormat = "hindsight.cvae/1";

/// What a CVAE checkpoint stores besides its weights.
struct CvaeConfig {
  /// T, steps; in [1, 1000]. TrainCvae sets it from the world.
  int horizon = 8;
  /// The start heading the offsets are taken from, rad; finite. TrainCvae
  /// sets it from the world.
  double start_heading_rad = 0.0;
  /// L, the latent dimension; in [1, 64].
  int latent_dim = 2;
  /// Width of every hidden layer; in [4, 4096].
  int hidden = 64;

  /// Empty when valid, else "latent_dim = 0: must be in [1, 64]".
  std::string Validate() const;
  /// The config as a JSON object (every field).
  std::string ToJson() const;
  /// Parses ToJson's output; throws InvalidInput "CvaeConfig: ..." naming a
  /// missing or bad field.
  static CvaeConfig FromJson(const std::string& json);
};

/// Options of TrainCvae.
struct CvaeTrainOptions {
  CvaeConfig model;
  /// Defaults: 20 epochs of 128 demonstrations, lr 2e-3 decayed to 2e-4.
  TrainLoopOptions loop = {20, 128, 2e-3, 0.1, 5.0, 0};
  /// Weight of the KL term (1 = the ELBO); finite, >= 0.
  double kl_weight = 1.0;

  /// Empty when valid, else the first broken rule ("loop.lr = 0: ...").
  std::string Validate() const;
};

/// What TrainCvae did.
struct CvaeTrainReport {
  int num_demos = 0;
  std::int64_t parameters = 0;
  /// Every epoch's losses ("loss", "nll", "kl") and details (the goal the
  /// decoder's mean path at z = 0 reaches under each bit).
  std::vector<EpochSummary> epochs;
  /// Wall time of the whole training, s.
  double seconds = 0.0;
};

/// Trains a CVAE on `demos` (PerceptionWorld::Generate) of `world` and writes
/// the checkpoint to `out_path` after the initialisation and after every
/// epoch (atomically). options.model's horizon and start heading are replaced
/// by the world's. Deterministic for a seed (one torch thread). Throws
/// InvalidInput for bad options, no demos or a demo without T headings;
/// IoError when the checkpoint cannot be written (before any training).
CvaeTrainReport TrainCvae(std::span<const perception::PerceptionDemo> demos,
                          const perception::PerceptionWorld& world, const CvaeTrainOptions& options,
                          const std::string& out_path, const EpochCallback& on_epoch = {});

/// The trained CVAE at `checkpoint_path` as a generative planner
/// (generative/sampler.h; the "cvae:<checkpoint>" spec of learned/planners/register.h).
///
/// Context: "sensor_bit" (exactly 0 or 1, read by
/// perception::PerceptionRuleSampler::SensorBitFrom). Samples: T = horizon(),
/// robot dim "robot_heading_rad" (an angle, rad), no human dims:
/// PerceptionRuleSampler's dims. Draw order: the file comment. Immutable and
/// thread-safe. Throws IoError when the file is missing, InvalidInput naming
/// the path when it is not a hindsight.cvae/1 checkpoint, Unavailable
/// without the LibTorch plugin (core/plugin.h).
std::shared_ptr<const JointSampler> OpenCvaeSampler(const std::string& checkpoint_path);

}  // namespace hindsight::learned::planners
