// Training, fine-tuning and parameter accounting of the learned predictor
// (torch-free interface; the LibTorch code is in training.cc).
//
// Losses (the paper's, each weight configurable; docs/learned.md):
//   pred  scene-level best-of-K: D_k = mean over humans and observed rows of
//         ||y_k - y||, k* = argmin_k D_k; pred = D_k* + cls·CE(logits, k*)
//         (the modes are joint, so the winner is chosen per scene)
//   ec    ego collision: mean over modes, humans, rows of
//         relu(r - ||y_k,h - ego_h||)², r = 1 m + half the human's width:
//         predicted futures must not overlap the conditioning ego plan
//   div   diversity: mean over human and mode pairs of exp(-d_kl / σ²),
//         d_kl the mean squared distance between modes k and l, σ = 2 m
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "learned/predictor/dataset.h"
#include "learned/predictor/model_config.h"

namespace hindsight::learned {

/// Weights of the loss terms (0 = term off).
struct LossWeights {
  double pred = 1.0;  ///< best-of-K displacement
  double cls = 0.5;   ///< mode classification, part of `pred` (scaled by it)
  double ec = 0.2;    ///< ego collision
  double div = 0.05;  ///< diversity
  /// Empty when valid (every weight finite and >= 0, pred > 0).
  std::string Validate() const;
  /// From a list "pred[,div][,ec]": the listed terms at their default
  /// weights, the others off. "pred" must be listed. Throws InvalidInput
  /// naming an unknown or repeated term.
  static LossWeights Parse(const std::string& list);
  /// "pred=1,cls=0.5,ec=0.2,div=0.05" (for logs and checkpoints).
  std::string ToString() const;
};

/// What training and fine-tuning share: the optimisation loop.
struct LoopOptions {
  int epochs = 16;
  int batch_size = 32;     ///< scenes per batch
  double lr = 1e-3;        ///< Adam learning rate
  double grad_clip = 5.0;  ///< max gradient norm (0 = none)
  std::uint64_t seed = 1;  ///< initial weights (training) and shuffling
  LossWeights loss;
  int threads = 0;  ///< featurisation workers (training itself uses one torch thread)
  /// Empty when valid, else "epochs = 0: must be in [1, 100000]".
  std::string Validate() const;
};

/// Options of `hindsight train-predictor`: lr cosine-decayed per epoch to
/// lr·final_lr_fraction.
struct TrainOptions : LoopOptions {
  ModelConfig model;
  double final_lr_fraction = 0.1;  ///< in (0, 1]
  bool resume = false;             ///< continue from the checkpoint at the output path, if there
  std::string Validate() const;
};

/// Options of `hindsight finetune`: the paper's defaults (25 epochs, constant
/// lr 5e-5, prediction loss only).
struct FineTuneOptions : LoopOptions {
  FineTuneOptions() {
    epochs = 25;
    lr = 5e-5;
    loss = LossWeights::Parse("pred");
  }
  /// Parameter groups that train, comma-separated (the rest are frozen):
  /// decoder-last-half, decoder-last, decoder, mode-head, interaction,
  /// encoders, all. See ParameterGroups.
  std::string unfreeze = "decoder-last-half";
  /// Continue the checkpoint at the output path, if there, when it is the
  /// same fine-tuning (same base, groups, options and data): a killed run
  /// resumes after its last finished epoch and ends bit-identical.
  bool resume = false;
  std::string Validate() const;
};

/// What one epoch measured.
struct EpochReport {
  int epoch = 0;  ///< 1-based
  int epochs = 0;
  double lr = 0.0;
  double loss = 0.0, pred = 0.0, ec = 0.0, div = 0.0;  ///< training means (unweighted terms)
  /// Validation, most likely mode and min over the K modes (NaN when no
  /// validation samples), metres.
  double val_ade_m = 0.0, val_fde_m = 0.0, val_min_ade_m = 0.0, val_min_fde_m = 0.0;
  double seconds = 0.0;
};

struct TrainReport {
  std::int64_t parameters = 0;      ///< all of the model's
  std::int64_t trainable = 0;       ///< those that train
  int resumed_from = 0;             ///< epochs already done in the checkpoint resumed
  std::vector<EpochReport> epochs;  ///< the epochs run now
};

/// Called after each epoch (the checkpoint for it is already written).
using EpochCallback = std::function<void(const EpochReport&)>;

/// Trains a new model on `train` (validated on `val`, may be empty) and
/// writes a checkpoint to `out_path` after every epoch (atomically: temp
/// file + rename), with the optimiser state, so that --resume continues
/// exactly: a run resumed after epoch e ends bit-identical to an
/// uninterrupted one, in the weights and in the file's bytes (no wall time
/// is kept in it). Deterministic for a seed. `show_progress`: a progress
/// bar per epoch on a terminal. Throws InvalidInput for bad options, an
/// empty `train`, or a checkpoint to resume whose config differs; IoError
/// when the checkpoint cannot be written.
TrainReport TrainPredictor(const Dataset& train, const Dataset& val, const TrainOptions& options,
                           const std::string& out_path, const EpochCallback& on_epoch = {},
                           bool show_progress = false);

/// Fine-tunes the model at `base_path` on `data` with everything but the
/// `options.unfreeze` groups frozen (frozen weights stay bit-identical) and
/// writes the result to `out_path` after every epoch (atomically; with the
/// optimiser state until the last epoch, so that `options.resume` continues a
/// killed run exactly; the finished model holds the weights only). Throws as
/// TrainPredictor, and InvalidInput for an unknown group, a model file that
/// is not a checkpoint, or a checkpoint to resume of another fine-tuning.
TrainReport FineTune(const std::string& base_path, const Dataset& data, const Dataset& val,
                     const FineTuneOptions& options, const std::string& out_path,
                     const EpochCallback& on_epoch = {}, bool show_progress = false);

/// The parameter groups of a model: name, number of parameters, and the
/// parameter-name prefixes it covers. "decoder-last-half" is the second half
/// of the future decoder's linear layers (the paper unfroze the second half
/// of its future decoder, ~8 % of the weights).
struct ParameterGroup {
  std::string name;
  std::int64_t parameters = 0;
};
std::vector<ParameterGroup> ParameterGroups(const ModelConfig& config);

/// Counts of the model file at `path`: all parameters and those the
/// comma-separated `unfreeze` groups train. Throws as FineTune.
std::pair<std::int64_t, std::int64_t> CountParameters(const std::string& path,
                                                      const std::string& unfreeze);

}  // namespace hindsight::learned
