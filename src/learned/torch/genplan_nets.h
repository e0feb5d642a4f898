// The LibTorch pieces the VQ-VAE and the CVAE share (include only from the
// module's torch translation units: nets.cc, vqvae.cc, cvae.cc; the public
// headers vqvae.h / cvae.h are torch-free):
//  - the MLP of every network;
//  - the Gaussian head: a layer's [B, 2D] output read as D means and D
//    log-standard-deviations, its negative log-likelihood (training), its KL
//    to N(0, I) (the CVAE), and sampling it with hindsight::Rng normals
//    (inference: replay from the seed, never torch's generator);
//  - the training-loop skeleton: seeding, Adam over minibatches shuffled by
//    hindsight::Rng, gradient clipping, per-epoch means of the loss terms;
//  - the checkpoint file: format tag, config JSON, meta JSON, epochs done and
//    the weights, written atomically (learned/net.h), read back with every
//    entry and weight shape checked.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "learned/planners/common.h"

namespace hindsight::learned::planners::internal {

/// Hidden layers of every MLP of both models.
inline constexpr int kHiddenLayers = 2;
/// Bounds of every Gaussian head's log standard deviation (σ in [9e-4, 7.4]).
inline constexpr double kMinLogStd = -7.0, kMaxLogStd = 2.0;

/// in → hidden (kHiddenLayers linear + ReLU layers) → out (linear). With
/// `init` its weights are drawn from it (learned::InitializeFrom), else
/// LibTorch's default draws from the process-wide generator stay (a model
/// file's weights replace them).
torch::nn::Sequential Mlp(int in, int hidden, int out, at::Generator* init = nullptr);

/// Data-dependent initialisation of `mlp`'s last (linear) layer: shifts and
/// rescales it so that its outputs on `inputs` ([N, in], N >= 2) have zero
/// mean per output and root-mean-square `target_rms` over all outputs. One
/// scale for every output, so the geometry of the outputs (which k-means
/// clusters) is kept. No gradient.
void StandardiseOutputs(torch::nn::Sequential& mlp, const torch::Tensor& inputs, double target_rms);

/// A diagonal Gaussian over D values per row: mean and log-std, [B, D] each.
struct Gaussian {
  torch::Tensor mean;
  torch::Tensor log_std;
};

/// The Gaussian of a head's raw output [B, 2D]: columns [0, D) the means,
/// [D, 2D) the log-stds, clamped to [kMinLogStd, kMaxLogStd].
Gaussian GaussianFrom(const torch::Tensor& raw);

/// −log N(x; mean, diag(std²)) summed over the D values: [B].
torch::Tensor GaussianNll(const Gaussian& g, const torch::Tensor& x);

/// KL(N(mean, diag(std²)) ‖ N(0, I)) summed over the D values: [B].
torch::Tensor KlToStandardNormal(const Gaussian& g);

/// Rows per decoder pass when sampling. Measured: a decoder pass over 500
/// rows of 128 hidden units makes 256 KB activations, and glibc gave that
/// memory back to the system after every call (trimming the heap top), so
/// S = 500 cost 180 page faults per call and ran 4x slower per sample than S =
/// 250; passes of 128 rows keep the working set below the trim threshold.
inline constexpr std::int64_t kDecodeRows = 128;

/// `decode` (a Gaussian head over [B, in] rows) applied to `input` in passes
/// of kDecodeRows rows, concatenated: the same rows as one pass, bounded
/// temporaries. Call under inference mode.
Gaussian DecodeInPasses(const std::function<Gaussian(const torch::Tensor&)>& decode,
                        const torch::Tensor& input);

/// Draws from `g` ([B, D]) in double: value i (row-major) is mean_i +
/// std_i · rng.Normal(), drawn in row-major order. Returns [B · D].
std::vector<double> SampleGaussian(const Gaussian& g, Rng& rng);

/// The values of a tensor as doubles, row-major.
std::vector<double> ToDoubles(const torch::Tensor& t);

/// A float tensor of shape `sizes` holding `values` (copied; sizes must
/// multiply to values.size()).
torch::Tensor FloatTensor(const std::vector<double>& values, std::vector<std::int64_t> sizes);

/// The number of parameters of `model`.
std::int64_t CountParameters(const torch::nn::Module& model);

/// One intra-op torch thread and one OpenBLAS thread
/// (learned::UseOneTorchThread): the machine's rule, and what makes results
/// replay bit for bit.
void UseOneThread();

/// Validates `loop`, then uses one torch thread and returns the training's
/// own generator, learned::SeededGenerator(loop.seed): the model's initial
/// weights (Mlp with it) and every training draw come from it, never from
/// torch's process-wide generator. Throws InvalidInput
/// "<what>.loop.<field> ..." for bad options.
at::Generator BeginTraining(const TrainLoopOptions& loop, const std::string& what);

/// The losses of one minibatch: `total` is minimised; `terms` are logged
/// (per-example means; each reported as its mean over the epoch).
struct StepLoss {
  torch::Tensor total;
  std::vector<std::pair<std::string, torch::Tensor>> terms;
};

/// Computes the losses of one minibatch given its example indices ([B] int64).
using StepFunction = std::function<StepLoss(const torch::Tensor& batch)>;
/// Called after each epoch's last step: adds details, writes the checkpoint.
using EndEpochFunction = std::function<void(EpochSummary*)>;

/// Parameters that train at their own learning rate: lr_scale ·
/// loop.LearningRate(epoch).
struct ParamGroup {
  std::vector<torch::Tensor> params;
  double lr_scale = 1.0;
};

/// Trains the parameters of `groups` (empty: every parameter of `model` at
/// scale 1) with Adam (learning rate loop.LearningRate(epoch) per group
/// scale) for loop.epochs
/// passes over `num_examples` examples: per epoch a fresh order (Fisher–Yates
/// with rng.Below from Rng(DeriveSeed(loop.seed, 1)), one shuffle per epoch),
/// minibatches of loop.batch_size (the last one smaller), gradients clipped to
/// loop.grad_clip. `end_epoch` then fills in the details and the caller's
/// checkpoint, and `on_epoch` (may be empty) sees the summary. Returns the
/// summaries of every epoch.
std::vector<EpochSummary> RunTrainingLoop(torch::nn::Module& model, std::vector<ParamGroup> groups,
                                          int num_examples, const TrainLoopOptions& loop,
                                          const StepFunction& step,
                                          const EndEpochFunction& end_epoch,
                                          const EpochCallback& on_epoch);

/// Writes a checkpoint: entries "format" (`format`, e.g. "hindsight.vqvae/1"),
/// "config" and "meta" (JSON strings), "epochs_done" and the weights
/// "model"; atomically (temp file + rename). Throws IoError naming `path`.
void SaveModelFile(const std::string& path, const std::string& format,
                   const std::string& config_json, const std::string& meta_json, int epochs_done,
                   torch::nn::Module& model);

/// A checkpoint opened by OpenModelFile, before its weights are loaded.
struct ModelFile {
  std::string path;
  std::string config_json;
  std::string meta_json;
  int epochs_done = 0;
  torch::serialize::InputArchive archive;
};

/// Opens the checkpoint at `path` and checks that it is a `format` file.
/// Throws IoError "<path>: no such model file" when there is no file,
/// InvalidInput "<path>: not a <format> checkpoint (...)" for garbage, a
/// truncated or damaged file (learned::ReadModelFile) or a missing entry,
/// and InvalidInput "<path>: format \"<found>\": expected \"<format>\"" for
/// another kind of checkpoint.
void OpenModelFile(const std::string& path, const std::string& format, ModelFile* file);

/// The config of `file`, parsed by Config::FromJson; its InvalidInput is
/// rethrown prefixed by the path.
template <typename Config>
Config ConfigOf(const ModelFile& file) {
  try {
    return Config::FromJson(file.config_json);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {}", file.path, e.what());
  }
}

/// Loads the weights of `file` into `model` (built from its config), checks
/// every weight's shape and switches `model` to eval mode. Throws
/// InvalidInput naming the path and the weight.
void LoadWeights(ModelFile& file, torch::nn::Module& model);

/// A sampler's model from the `format` checkpoint at `path`: its config
/// (Config::FromJson), the network Net(config) (a TORCH_MODULE holder) with
/// the file's weights in eval mode, and what the file says of itself; one
/// torch thread from now on. Throws as OpenModelFile, ConfigOf, LoadWeights.
template <typename Config, typename Net>
void LoadSamplerModel(const std::string& path, const std::string& format, Config* config, Net* net,
                      CheckpointInfo* info) {
  ModelFile file;
  OpenModelFile(path, format, &file);
  *config = ConfigOf<Config>(file);
  *info = {file.path, file.meta_json, file.epochs_done};
  UseOneThread();
  *net = Net(*config);
  LoadWeights(file, **net);
}

}  // namespace hindsight::learned::planners::internal
