// What the learned generative planners (vqvae.h, cvae.h) share, torch-free:
// the options of the optimisation loop, the per-epoch summary and its log
// line, heading offsets (the models' action representation), and reading a
// model config back from a checkpoint's JSON.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "generative/sampler.h"

namespace hindsight::learned::planners {

/// The optimisation loop of both trainers: Adam over shuffled minibatches.
/// Each model's trainer sets its own defaults (VqVaeTrainOptions,
/// CvaeTrainOptions).
struct TrainLoopOptions {
  /// Passes over the training data; in [1, 100000].
  int epochs = 30;
  /// Examples per Adam step; in [1, 1000000].
  int batch_size = 128;
  /// Adam learning rate of the first epoch; finite, in (0, 1].
  double lr = 2e-3;
  /// The learning rate decays by a cosine over the epochs from lr to
  /// lr · final_lr_fraction at the last epoch (less minibatch noise at the
  /// end: at a constant 2e-3 the VQ-VAE's NLL jumped by up to ±1.5 between
  /// late epochs and its outcome frequencies ended up to 0.033 off, 0.007
  /// with the decay, seed 0); in (0, 1] (1 = constant).
  double final_lr_fraction = 0.1;
  /// Largest global gradient norm (clipped above it); 0 = no clipping; finite, >= 0.
  double grad_clip = 5.0;
  /// Seeds the training's own torch generator (the initial weights and the
  /// training noise; never torch's process-wide generator) and the k-means
  /// initialisation; the minibatch order comes from
  /// hindsight::Rng(DeriveSeed(seed, 1)). Same seed, same data, one thread:
  /// a bit-identical model.
  std::uint64_t seed = 0;

  /// Empty when valid, else the first broken rule naming the field and its
  /// value, e.g. "epochs = 0: must be in [1, 100000]".
  std::string Validate() const;
  /// The learning rate of epoch `epoch` (1-based): lr · (f + (1 − f) · (1 +
  /// cos(π (epoch − 1) / (epochs − 1))) / 2), f = final_lr_fraction (lr for a
  /// single epoch).
  double LearningRate(int epoch) const;
};

/// The start of a checkpoint's meta entry: {"trainer", "num_demos",
/// "epochs_done", "loop": {every field of `loop`}}; the trainer adds its own
/// options and figures. No wall times, so equal runs write equal files.
nlohmann::ordered_json MetaJson(const std::string& trainer, int num_demos, int epochs_done,
                                const TrainLoopOptions& loop);

/// What one training epoch measured.
struct EpochSummary {
  int epoch = 0;   ///< 1-based
  int epochs = 0;  ///< of the run
  /// The loss terms, each the mean per example over the epoch's minibatches
  /// (unweighted), in the trainer's order; the first is "loss", the weighted
  /// total that was minimised.
  std::vector<std::pair<std::string, double>> losses;
  /// A model-specific note, e.g. the VQ-VAE's code usage and purity.
  std::string details;
  /// Wall time of the epoch (training plus the end-of-epoch evaluation), s.
  double seconds = 0.0;

  /// The value of loss term `name`; NaN when there is none.
  double Loss(const std::string& name) const;
};

/// Called after each epoch, once its checkpoint is written.
using EpochCallback = std::function<void(const EpochSummary&)>;

/// One log line: "epoch 3/30  loss -21.40 (nll -22.10, codebook 0.0031, ...)
/// <details>  0.41 s".
std::string FormatEpoch(const EpochSummary& epoch);

/// The models' action representation: a heading as its offset from the
/// agent's start heading, wrap(heading − start) in (−π, π], so a pedestrian
/// starting at π (whose raw headings sit near ±π and would wrap) is seen
/// around 0, like the robot.
double HeadingOffset(double heading_rad, double start_heading_rad);
/// The inverse: wrap(offset + start) in (−π, π].
double HeadingFromOffset(double offset_rad, double start_heading_rad);

/// What a sampler loaded from a checkpoint knows of its file.
struct CheckpointInfo {
  std::string path;       ///< as given to the sampler
  std::string meta_json;  ///< the trainer's options and figures (JSON object)
  int epochs_done = 0;    ///< epochs trained
};

/// Joint samples [S, T, D] from heading offsets: `offsets` is [S, T, D]
/// row-major with D = robot_dims.size() + human_dims.size() =
/// start_headings_rad.size(), and value (s, t, d) becomes
/// HeadingFromOffset(offset, start_headings_rad[d]).
JointActionSamples SamplesFromOffsets(std::vector<double> offsets, int num_samples, int horizon,
                                      std::vector<ActionDim> robot_dims,
                                      std::vector<ActionDim> human_dims,
                                      const std::vector<double>& start_headings_rad);

/// Runs `parse` (a rule sampler's context parser, e.g.
/// SocialNavRuleSampler::ContextFrom) for sampler `name`: its InvalidInput is
/// rethrown with the parser's leading "<from>: " replaced by "<name>: ", so
/// the message names the sampler the user asked for.
template <typename F>
auto ParseContextAs(std::string_view name, std::string_view from, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const InvalidInput& e) {
    std::string_view message = e.what();
    if (message.substr(0, from.size()) == from && message.substr(from.size(), 2) == ": ")
      message.remove_prefix(from.size() + 2);
    ThrowInvalid("{}: {}", name, message);
  }
}

/// Reads the fields of a model config written as a JSON object (a
/// checkpoint's "config" entry). Every failure throws InvalidInput starting
/// with `what`, e.g. "VqVaeConfig: \"hidden\" missing or not an integer".
class ConfigReader {
 public:
  /// Throws InvalidInput when `json_text` is not a JSON object.
  ConfigReader(const std::string& json_text, std::string what);
  /// The integer field `key`.
  int Int(const char* key) const;
  /// The numeric field `key`.
  double Number(const char* key) const;

 private:
  nlohmann::json json_;
  std::string what_;
};

}  // namespace hindsight::learned::planners
