// The learned predictor's network and its checkpoint file (LibTorch; include
// only from the module's torch translation units). The rest of hindsight sees
// learned_predictor.h and training.h, which hide every torch type.
//
// Architecture (docs/learned.md): a per-agent history+map encoder; an
// ego-conditioning encoder of the candidate ego plan seen from each agent's
// frame; one token per human plus one ego token; `layers` pre-norm
// transformer layers of self-attention over the tokens (interaction); a
// scene-level mode head (K joint modes: the interface's contract) and a
// per-agent future decoder predicting K x H residuals around constant
// velocity in the agent's frame.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "learned/predictor/features.h"
#include "learned/predictor/model_config.h"

namespace hindsight::learned {

/// One padded batch of N scenes with up to A humans each.
struct Batch {
  torch::Tensor agents;       ///< [N, A, kAgentFeatures]
  torch::Tensor poses;        ///< [N, A, kPoseValues]
  torch::Tensor mask;         ///< [N, A] bool, true for a real human
  torch::Tensor ego_plan;     ///< [N, H, kPlanValues]
  torch::Tensor ego_history;  ///< [N, kHistoryRows * kHistoryValues]
};

/// What the network returns.
struct NetOutput {
  torch::Tensor logits;     ///< [N, K] joint-mode logits
  torch::Tensor positions;  ///< [N, A, K, H, 2] metres, each agent's own frame
};

/// A random generator of its own for one training: seeded with `seed`, it
/// draws exactly what the process-wide generator draws after
/// torch::manual_seed(seed), but nothing else in the process (another
/// training, a user's torch code, a test) can move it.
at::Generator SeededGenerator(std::uint64_t seed);

/// LibTorch's default initialisation of a layer, drawn from `gen` instead of
/// the process-wide generator, value for value and in LibTorch's order:
/// Linear = weight kaiming_uniform_(a = √5), then bias U(±1/√fan_in);
/// MultiheadAttention = its out_proj as a Linear (the draws LibTorch's
/// constructor makes), then in_proj_weight xavier_uniform_, both biases 0;
/// a Sequential = each of its Linear layers in order. A layer constructed
/// right before and initialised with a generator seeded with s ends
/// bit-identical to one constructed after torch::manual_seed(s) (tested).
void InitializeFrom(at::Generator& gen, torch::nn::LinearImpl& layer);
void InitializeFrom(at::Generator& gen, torch::nn::MultiheadAttentionImpl& layer);
void InitializeFrom(at::Generator& gen, torch::nn::SequentialImpl& layers);

class PredictorNetImpl : public torch::nn::Module {
 public:
  /// With `init`, the weights are drawn from it (InitializeFrom, in the order
  /// of construction); without, they keep LibTorch's draws from the
  /// process-wide generator (a checkpoint's weights replace them anyway).
  explicit PredictorNetImpl(const ModelConfig& config, at::Generator* init = nullptr);
  NetOutput forward(const Batch& batch);
  const ModelConfig& config() const { return config_; }

 private:
  ModelConfig config_;
  torch::nn::Sequential agent_enc{nullptr}, ego_enc{nullptr}, fuse{nullptr}, ego_token{nullptr};
  torch::nn::ModuleList attn{nullptr}, ffn{nullptr}, norm1{nullptr}, norm2{nullptr};
  torch::nn::Sequential mode_head{nullptr}, decoder{nullptr};
};
TORCH_MODULE(PredictorNet);

/// The ego plan [N, H, kPlanValues] (ego frame) seen from each agent's frame
/// given its pose [N, A, kPoseValues]: [N, A, H, 5] = x/10, y/10, cos, sin of
/// the relative heading, speed/10. Exposed for the ego-collision loss.
torch::Tensor PlanInAgentFrames(const torch::Tensor& ego_plan, const torch::Tensor& poses);

/// A checkpoint: the config, the weights, and (training checkpoints) the
/// optimiser state and the training history so far.
struct Checkpoint {
  ModelConfig config;
  PredictorNet net{nullptr};
  int epochs_done = 0;
  std::string history_json = "[]";  ///< per-epoch metrics, a JSON array
  std::string meta_json = "{}";     ///< training options, data, provenance
  bool has_optimizer = false;
  torch::serialize::InputArchive optimizer;  ///< valid when has_optimizer
};

/// Writes `net` (+ optimiser state when given) to `path` atomically: a
/// temporary file in the same directory, then rename. Equal arguments give
/// equal bytes (the optimiser state is written by parameter position, see
/// SaveAdamState). Throws IoError.
void SaveCheckpoint(const std::string& path, PredictorNet& net, int epochs_done,
                    const std::string& history_json, const std::string& meta_json,
                    const torch::optim::Adam* optimizer);

/// Writes the state of `optimizer` to `archive` by position: parameter i of
/// group g under "group<g>/<i>" (absent while it has no state), in that
/// order. LibTorch's own Optimizer::save keys each state by the address of
/// its parameter's TensorImpl and writes them in hash-map order, so two runs
/// that end in the same state wrote different files (and a resumed training
/// never ended byte-identical to an uninterrupted one). The learning rate and
/// the other options are not written: the training loop sets them.
void SaveAdamState(const torch::optim::Adam& optimizer, torch::serialize::OutputArchive* archive);

/// Restores into `optimizer` (built over the same parameters, in the same
/// order) a state SaveAdamState wrote, or one of LibTorch's Optimizer::save
/// (checkpoints written before SaveAdamState). Throws InvalidInput naming
/// `path` when the state does not fit the optimiser's parameters.
void LoadAdamState(torch::serialize::InputArchive& archive, torch::optim::Adam* optimizer,
                   const std::string& path);

/// What messages call a predictor checkpoint: "<path>: not a hindsight
/// predictor checkpoint (...)".
inline constexpr const char* kCheckpointWhat = "hindsight predictor checkpoint";

/// Reads a checkpoint written by SaveCheckpoint (ReadModelFile, then
/// ParseCheckpoint). Throws IoError when the file cannot be read,
/// InvalidInput when it is not a hindsight predictor checkpoint (a damaged
/// file, wrong format tag, missing entries, weights that do not fit its
/// config).
Checkpoint LoadCheckpoint(const std::string& path);

/// The checkpoint in `bytes`, the content of `path` as ReadModelFile(path,
/// kCheckpointWhat) returned it (so that a caller who keeps the bytes reads
/// the file once). Throws InvalidInput naming `path` like LoadCheckpoint.
Checkpoint ParseCheckpoint(const std::string& bytes, const std::string& path);

/// Stacks per-sample features into a padded batch (A = the largest sample).
/// `plans[i]` is sample i's [H, kPlanValues] ego plan.
Batch Collate(const std::vector<const SceneFeatures*>& scenes,
              const std::vector<const std::vector<float>*>& plans, int horizon);

/// Calls torch::set_num_threads(1) and limits OpenBLAS to one thread (the
/// machine's rule: parallelise across scenes, not inside one).
void UseOneTorchThread();

// Generic checkpoint helpers (any torch::nn::Module; also used by learned/planners/'s
// VQ-VAE and CVAE planners). `what` names the kind of file in messages, e.g.
// "hindsight predictor checkpoint".

/// Writes `archive` to `path` atomically: to the temporary file
/// "<path>.tmp.<pid>" in the same directory, then renamed over `path` (the
/// temporary is removed on failure; one a killed writer left is removed
/// first, RemoveStaleTemporaries). The bytes depend only on the archive's
/// content (not on the path or the process), so equal models give equal
/// files. Throws IoError "<path>: cannot write the checkpoint (<reason>)".
void SaveArchiveAtomically(torch::serialize::OutputArchive& archive, const std::string& path);

/// The most bytes a model file may have: the loaders read it whole, and
/// check it, before torch sees any of it.
inline constexpr std::uint64_t kMaxModelFileBytes = std::uint64_t{2} << 30;  // 2 GiB

/// The bytes of the model file at `path` (a checkpoint or a TorchScript
/// module), read whole and checked by CheckStoredZip (core/zip_check.h): no
/// byte of a truncated or damaged file reaches torch, whose zip and pickle
/// readers are not hardened against them (issue 14). Throws IoError "<path>:
/// no such model file" when `path` is not a regular file, "<path>: cannot
/// read the model file (<reason>)"; InvalidInput "<path>: <N> bytes, more
/// than the 2 GiB a model file may have" and "<path>: not a <what> (damaged:
/// <reason>)".
std::string ReadModelFile(const std::string& path, const std::string& what);

/// The message of an exception torch threw, on one line (runs of white space,
/// line breaks included, become one space; at most 300 characters), without
/// c10's backtrace.
std::string TorchReason(const std::exception& e);

/// Reads the torch archive in `bytes` (from ReadModelFile(path, what)) into
/// `*archive`. Throws InvalidInput "<path>: not a <what> (<torch's reason>)"
/// when torch cannot read it.
void LoadArchiveFromBytes(const std::string& bytes, const std::string& path,
                          const std::string& what, torch::serialize::InputArchive* archive);

/// Reads the torch archive at `path` into `*archive`: ReadModelFile, then
/// LoadArchiveFromBytes (and throws as they do: IoError "<path>: no such
/// model file", InvalidInput "<path>: not a <what> (...)" for garbage, a
/// truncated or damaged file).
void LoadArchive(const std::string& path, const std::string& what,
                 torch::serialize::InputArchive* archive);

/// The string entry `key` of `archive`. Throws InvalidInput "<path>: not a
/// <what> (no "<key>" entry)" when it is absent or not a string.
std::string ReadArchiveString(torch::serialize::InputArchive& archive, const std::string& key,
                              const std::string& path, const std::string& what);

/// The integer entry `key` of `archive` (throws like ReadArchiveString).
std::int64_t ReadArchiveInt(torch::serialize::InputArchive& archive, const std::string& key,
                            const std::string& path, const std::string& what);

/// Loads `module`'s weights from the sub-archive `key` of `archive` and checks
/// that every parameter kept the shape `module` was built with (torch's load
/// would silently take the file's shapes). Throws InvalidInput "<path>: no
/// "<key>" weights", "<path>: the weights do not fit its config (...)" or
/// "<path>: weight "<name>" has shape AxB, its config needs CxD".
void LoadModuleWeights(torch::serialize::InputArchive& archive, const std::string& key,
                       torch::nn::Module& module, const std::string& path);

}  // namespace hindsight::learned
