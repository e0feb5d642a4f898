// The VQ-VAE social-navigation planner of docs/method.md §3 (the paper's generative
// planner), trained on the rule-based generator's joint trajectories
// (socialnav/world/rule_based.h) and served as a JointSampler (torch-free header;
// the LibTorch code is in the plugin, src/learned/torch/vqvae.cc).
//
// Actions: T = 6 robot and T pedestrian headings (rad), seen by the model as offsets
// wrap(θ_t − θ_start) from each agent's start heading; samples map back to (−π, π].
// Draw order: every draw comes from the caller's Rng (never torch's generator), in the
// order of docs/genplan.md, "The VQ-VAE (`vqvae.h`)", Sampling: the same seed and S
// replay bit for bit. Torch runs under inference mode on one thread.
// Reference (model, losses, initialisation, defaults and why, checkpoint
// "hindsight.vqvae/1", figures): docs/genplan.md, "Actions" to "Measured figures".
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "generative/sampler.h"
#include "learned/planners/common.h"
#include "learned/planners/evaluation.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners {

/// The checkpoint format tag.
inline constexpr const char* kVqVaeFormat = "hindsight.vqvae/1";

/// What a VQ-VAE checkpoint stores besides its weights.
struct VqVaeConfig {
  /// T, steps per agent; in [1, 1000]. TrainVqVae sets it from the world.
  int horizon = 6;
  /// Start headings the offsets are taken from, rad; finite. TrainVqVae sets
  /// them from the world (defaults: the default SocialNavWorld's).
  double robot_start_heading_rad = 0.0;
  double human_start_heading_rad = 3.141592653589793;
  /// K, codebook size: one code per joint outcome; in [1, 64].
  int num_codes = 6;
  /// d, the latent (code) dimension; in [1, 256].
  int latent_dim = 8;
  /// Width of every hidden layer; in [4, 4096].
  int hidden = 128;
  /// σ_z, standard deviation of the Gaussian noise on the quantised code, in
  /// training and sampling (latent units; the latent lies in (−1, 1)^d);
  /// finite, in [0, 1].
  double code_noise_stddev = 0.1;

  /// Empty when valid, else "num_codes = 0: must be in [1, 64]".
  std::string Validate() const;
  /// The config as a JSON object (every field).
  std::string ToJson() const;
  /// Parses ToJson's output; throws InvalidInput "VqVaeConfig: ..." naming a
  /// missing or bad field.
  static VqVaeConfig FromJson(const std::string& json);
};

/// Options of TrainVqVae.
struct VqVaeTrainOptions {
  VqVaeConfig model;
  /// Defaults: 30 epochs of 128 demos, lr 2e-3 decayed to 2e-4
  /// (docs/genplan.md: under 10 s for 10 000 demos on one core).
  TrainLoopOptions loop;
  double codebook_weight = 1.0;  ///< finite, >= 0
  /// β of the commitment loss; finite, >= 0. Larger than van den Oord et
  /// al.'s 0.25, which balances a squared error: ours is a Gaussian NLL whose
  /// gradient scales with 1/σ² (σ ≈ 0.05 rad), so the straight-through
  /// gradient pulls the encoder outputs further from their code (measured,
  /// 10 000 demos: 0.2-0.3 latent units at β = 0.25, ~0.1 at β = 16, codes
  /// 1.2-1.6 apart; both kept every code pure with the slow encoder below,
  /// the tighter margin is kept).
  double commitment_weight = 16.0;
  double prior_weight = 1.0;  ///< finite, > 0
  /// The encoder's learning rate relative to the rest; finite, in [0, 1].
  /// Adam moves every encoder weight by about the learning rate per step
  /// along the straight-through gradient, so at full rate the encoder outputs
  /// jumped away from their codes and a rare outcome's code was absorbed by
  /// a neighbour (measured, 10 000 demos, seeds 0-2: purity 0.965, 1.000,
  /// 0.968); at 0.1 every seed stayed at 1.000.
  double encoder_lr_scale = 0.1;
  /// Epochs at the start that train the decoder and the prior only, on the
  /// k-means codes (encoder and codebook frozen), so that the first
  /// straight-through gradients come from a decoder that already knows the
  /// codes. A safeguard: with the full-rate encoder it raised the purity
  /// (seeds 0-2: 0.965, 0.966, 0.834 without it); with the slow encoder both
  /// give 1.000. In [0, 100000].
  int warmup_epochs = 2;
  /// k-means++ restarts of the codebook initialisation; in [1, 1000].
  int kmeans_restarts = 8;

  /// Empty when valid, else the first broken rule, e.g. "loop.epochs = 0:
  /// must be in [1, 100000]" or "model.hidden = 2: must be in [4, 4096]".
  std::string Validate() const;
};

/// What TrainVqVae did.
struct VqVaeTrainReport {
  int num_demos = 0;
  std::int64_t parameters = 0;
  /// Every epoch's losses ("loss", "nll", "codebook", "commitment",
  /// "prior_ce") and details (code usage, purity).
  std::vector<EpochSummary> epochs;
  /// Codes (nearest to the encoder output) against demo.outcome() over the
  /// training set, after the k-means initialisation and after training.
  CodeOutcomeTable initial_codes;
  CodeOutcomeTable codes;
  /// The smallest distance between two codebook vectors after training
  /// (latent units; compare with code_noise_stddev).
  double min_code_distance = 0.0;
  /// Wall time of the whole training, s.
  double seconds = 0.0;
};

/// Trains a VQ-VAE on `demos` (RuleBasedGenerator::Generate) of `world` and
/// writes the checkpoint to `out_path` after the initialisation and after
/// every epoch (atomically). options.model's horizon and start headings are
/// replaced by the world's. Deterministic for a seed (one torch thread): the
/// same demos and options write a bit-identical file. `on_epoch` sees every
/// epoch. Throws InvalidInput for bad options, fewer demos than codes, or a
/// demo without T headings per agent; IoError when the checkpoint cannot be
/// written (before any training).
VqVaeTrainReport TrainVqVae(std::span<const socialnav::SocialNavDemo> demos,
                            const socialnav::SocialNavWorld& world,
                            const VqVaeTrainOptions& options, const std::string& out_path,
                            const EpochCallback& on_epoch = {});

/// The trained VQ-VAE at `checkpoint_path` as a generative planner
/// (generative/sampler.h; the "vqvae:<checkpoint>" spec of learned/planners/register.h).
///
/// Context: "behaviour_cue" (δ ∈ [0, 1]) and "robot_goal" (g^R, exactly 0 or
/// 1), read by socialnav::SocialNavRuleSampler::ContextFrom. Samples: T =
/// horizon(), robot dim "robot_heading_rad" and human dim
/// "human_heading_rad", both angles (rad): the dims of SocialNavRuleSampler.
/// Draw order: the file comment. Immutable and thread-safe. Throws IoError
/// when the file is missing, InvalidInput naming the path when it is not a
/// hindsight.vqvae/1 checkpoint (garbage, truncated, another format, a bad
/// config, weights of the wrong shape), Unavailable without the LibTorch
/// plugin (core/plugin.h).
std::shared_ptr<const JointSampler> OpenVqVaeSampler(const std::string& checkpoint_path);

}  // namespace hindsight::learned::planners
