#include "learned/torch/net.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/zip_check.h"
#include "storage/atomic_file.h"

// OpenBLAS's thread control, when the system BLAS is OpenBLAS (weak: absent
// with another BLAS).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace hindsight::learned {
namespace {

constexpr const char* kCheckpointFormat = "hindsight.predictor/1";

torch::nn::Sequential Mlp(const std::vector<int>& widths, bool relu_last) {
  torch::nn::Sequential s;
  for (std::size_t i = 0; i + 1 < widths.size(); ++i) {
    s->push_back(torch::nn::Linear(widths[i], widths[i + 1]));
    if (i + 2 < widths.size() || relu_last) s->push_back(torch::nn::ReLU());
  }
  return s;
}

// LibTorch's kaiming_uniform_(w, a) with fan_in mode and leaky_relu gain,
// the same arithmetic (torch/csrc/api/src/nn/init.cpp).
void KaimingUniform(at::Generator& gen, torch::Tensor& w, double a) {
  const double gain = std::sqrt(2.0 / (1 + std::pow(a, 2)));
  const double std = gain / std::sqrt(static_cast<double>(w.size(1)));
  const double bound = std::sqrt(3.0) * std;
  w.uniform_(-bound, bound, gen);
}

}  // namespace

at::Generator SeededGenerator(std::uint64_t seed) {
  return at::make_generator<at::CPUGeneratorImpl>(seed);
}

void InitializeFrom(at::Generator& gen, torch::nn::LinearImpl& layer) {
  torch::NoGradGuard no_grad;
  KaimingUniform(gen, layer.weight, std::sqrt(5));
  if (layer.bias.defined()) {
    const double bound = 1 / std::sqrt(static_cast<double>(layer.weight.size(1)));
    layer.bias.uniform_(-bound, bound, gen);
  }
}

void InitializeFrom(at::Generator& gen, torch::nn::MultiheadAttentionImpl& layer) {
  torch::NoGradGuard no_grad;
  HINDSIGHT_CHECK(layer.in_proj_weight.defined());  // one embedding size for q, k and v
  InitializeFrom(gen, *layer.out_proj);
  torch::Tensor& w = layer.in_proj_weight;  // [3 E, E]: fan_in E, fan_out 3 E
  const double std = std::sqrt(2.0 / static_cast<double>(w.size(0) + w.size(1)));
  const double a = std::sqrt(3.0) * std;
  w.uniform_(-a, a, gen);
  if (layer.in_proj_bias.defined()) {
    layer.in_proj_bias.zero_();
    layer.out_proj->bias.zero_();
  }
}

void InitializeFrom(at::Generator& gen, torch::nn::SequentialImpl& layers) {
  for (const auto& child : layers.children())
    if (auto* linear = child->as<torch::nn::Linear>()) InitializeFrom(gen, *linear);
}

PredictorNetImpl::PredictorNetImpl(const ModelConfig& config, at::Generator* init)
    : config_(config) {
  if (std::string e = config.Validate(); !e.empty()) ThrowInvalid("model config: {}", e);
  const int d = config.d_model, h = config.hidden, H = config.horizon;
  const int plan = H * kPlanValues;
  // Every layer drawn from `init` right after it is built: LibTorch's order.
  auto drawn = [init](auto layer) {
    if (init != nullptr) InitializeFrom(*init, *layer);
    return layer;
  };
  agent_enc = register_module("agent_enc", drawn(Mlp({kAgentFeatures, h, d}, true)));
  ego_enc = register_module("ego_enc", drawn(Mlp({plan, h, d}, true)));
  fuse = register_module("fuse", drawn(Mlp({2 * d + kPoseValues, d, d}, false)));
  ego_token =
      register_module("ego_token", drawn(Mlp({kHistoryRows * kHistoryValues + plan, h, d}, false)));
  attn = register_module("attn", torch::nn::ModuleList());
  ffn = register_module("ffn", torch::nn::ModuleList());
  norm1 = register_module("norm1", torch::nn::ModuleList());
  norm2 = register_module("norm2", torch::nn::ModuleList());
  for (int l = 0; l < config.layers; ++l) {
    attn->push_back(drawn(
        torch::nn::MultiheadAttention(torch::nn::MultiheadAttentionOptions(d, config.heads))));
    ffn->push_back(drawn(Mlp({d, 2 * d, d}, false)));
    norm1->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
    norm2->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  }
  mode_head = register_module("mode_head", drawn(Mlp({2 * d, d, config.modes}, false)));
  std::vector<int> widths = {2 * d};
  for (int i = 0; i + 1 < config.decoder_layers; ++i) widths.push_back(h);
  widths.push_back(config.modes * H * 2);
  decoder = register_module("decoder", drawn(Mlp(widths, false)));
}

torch::Tensor PlanInAgentFrames(const torch::Tensor& ego_plan, const torch::Tensor& poses) {
  const auto N = ego_plan.size(0), H = ego_plan.size(1), A = poses.size(1);
  const auto px = (ego_plan.select(-1, 0) * kPlanScale_m).unsqueeze(1);  // [N, 1, H]
  const auto py = (ego_plan.select(-1, 1) * kPlanScale_m).unsqueeze(1);
  const auto ax = (poses.select(-1, 0) * kPoseScale_m).unsqueeze(-1);  // [N, A, 1]
  const auto ay = (poses.select(-1, 1) * kPoseScale_m).unsqueeze(-1);
  const auto c = poses.select(-1, 2).unsqueeze(-1), s = poses.select(-1, 3).unsqueeze(-1);
  const auto dx = px - ax, dy = py - ay;  // [N, A, H]
  const auto lx = (c * dx + s * dy) / kPlanScale_m;
  const auto ly = (c * dy - s * dx) / kPlanScale_m;
  const auto cp = ego_plan.select(-1, 2).unsqueeze(1), sp = ego_plan.select(-1, 3).unsqueeze(1);
  const auto cos_rel = cp * c + sp * s, sin_rel = sp * c - cp * s;
  const auto v = ego_plan.select(-1, 4).unsqueeze(1).expand({N, A, H});
  return torch::stack({lx, ly, cos_rel, sin_rel, v}, -1);
}

NetOutput PredictorNetImpl::forward(const Batch& b) {
  const auto N = b.agents.size(0), A = b.agents.size(1);
  const int H = config_.horizon, K = config_.modes;
  HINDSIGHT_CHECK(b.ego_plan.size(1) == H);
  const auto agent_emb = agent_enc->forward(b.agents);  // [N, A, d]
  const auto ego_emb = ego_enc->forward(PlanInAgentFrames(b.ego_plan, b.poses).reshape({N, A, -1}));
  const auto tokens = fuse->forward(torch::cat({agent_emb, ego_emb, b.poses}, -1));
  const auto ego = ego_token->forward(torch::cat({b.ego_history, b.ego_plan.reshape({N, -1})}, -1));
  auto x = torch::cat({ego.unsqueeze(1), tokens}, 1);  // [N, A + 1, d]
  const auto ignore =
      torch::cat({torch::zeros({N, 1}, torch::kBool), b.mask.logical_not()}, 1);  // [N, A + 1]
  for (int l = 0; l < config_.layers; ++l) {
    const auto y = norm1[l]->as<torch::nn::LayerNorm>()->forward(x).transpose(0, 1);
    const auto out = attn[l]->as<torch::nn::MultiheadAttention>()->forward(y, y, y, ignore,
                                                                           /*need_weights=*/false);
    x = x + std::get<0>(out).transpose(0, 1);
    x = x + ffn[l]->as<torch::nn::Sequential>()->forward(
                norm2[l]->as<torch::nn::LayerNorm>()->forward(x));
  }
  const auto agents_out = x.slice(1, 1);
  const auto m = b.mask.unsqueeze(-1).to(torch::kFloat);
  const auto pooled = (agents_out * m).sum(1) / m.sum(1).clamp_min(1.0);
  NetOutput o;
  o.logits = mode_head->forward(torch::cat({x.select(1, 0), pooled}, -1));
  const auto residual =
      decoder->forward(torch::cat({agents_out, agent_emb}, -1)).view({N, A, K, H, 2}).cumsum(3);
  // Constant velocity along the agent's heading (its frame's x axis).
  const auto speed =
      b.agents.select(-1, (kHistoryRows - 1) * kHistoryValues + 4) * kHistoryScale_m;  // [N, A]
  const auto t = torch::arange(1, H + 1, torch::kFloat) * static_cast<float>(config_.dt_s);
  const auto cv_x = speed.unsqueeze(-1) * t;  // [N, A, H]
  const auto cv =
      torch::stack({cv_x, torch::zeros_like(cv_x)}, -1).unsqueeze(2);  // [N, A, 1, H, 2]
  o.positions = cv + residual;
  return o;
}

void SaveArchiveAtomically(torch::serialize::OutputArchive& archive, const std::string& path) {
  RemoveStaleTemporaries(path);  // what a killed writer of `path` left
  const std::string tmp = fmt::format("{}.tmp.{}", path, ::getpid());
  // Serialised to memory first: saved to a file name, torch names the zip's
  // records after it (and the pid would make equal models differ in bytes).
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw IoError(
        fmt::format("{}: cannot write the checkpoint ({})", path, e.what_without_backtrace()));
  }
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const std::string data = bytes.str();
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw IoError(fmt::format("{}: cannot write the checkpoint ({})", path,
                                std::strerror(errno != 0 ? errno : EIO)));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw IoError(fmt::format("{}: cannot write the checkpoint ({})", path, ec.message()));
  }
}

std::string ReadModelFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(fmt::format("{}: no such model file", path));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(fmt::format("{}: cannot read the model file ({})", path, ec.message()));
  if (size > kMaxModelFileBytes)
    ThrowInvalid("{}: {} bytes, more than the 2 GiB a model file may have", path, size);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  // One more byte must not be there (the file grew while read: refused as
  // damaged below if it shrank).
  if (!in || in.gcount() != static_cast<std::streamsize>(size) || in.peek() != EOF)
    throw IoError(fmt::format(
        "{}: cannot read the model file ({})", path,
        in.bad() ? std::strerror(errno != 0 ? errno : EIO) : "it changed while being read"));
  CheckStoredZip(bytes, path, what);
  return bytes;
}

std::string TorchReason(const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  const std::string text = c10_error != nullptr ? c10_error->what_without_backtrace() : e.what();
  constexpr std::size_t kMaxChars = 300;
  std::string out;
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
    if (out.size() > kMaxChars) return out.substr(0, kMaxChars) + "...";
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

void LoadArchiveFromBytes(const std::string& bytes, const std::string& path,
                          const std::string& what, torch::serialize::InputArchive* archive) {
  try {
    archive->load_from(bytes.data(), bytes.size());
  } catch (const std::exception& e) {  // c10::Error, and the TorchScript parser's errors
    ThrowInvalid("{}: not a {} ({})", path, what, TorchReason(e));
  }
}

void LoadArchive(const std::string& path, const std::string& what,
                 torch::serialize::InputArchive* archive) {
  LoadArchiveFromBytes(ReadModelFile(path, what), path, what, archive);
}

std::string ReadArchiveString(torch::serialize::InputArchive& archive, const std::string& key,
                              const std::string& path, const std::string& what) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isString())
    ThrowInvalid("{}: not a {} (no \"{}\" entry)", path, what, key);
  return v.toStringRef();
}

std::int64_t ReadArchiveInt(torch::serialize::InputArchive& archive, const std::string& key,
                            const std::string& path, const std::string& what) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isInt())
    ThrowInvalid("{}: not a {} (no \"{}\" entry)", path, what, key);
  return v.toInt();
}

void LoadModuleWeights(torch::serialize::InputArchive& archive, const std::string& key,
                       torch::nn::Module& module, const std::string& path) {
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& p : module.named_parameters()) shapes[p.key()] = p.value().sizes().vec();
  torch::serialize::InputArchive weights;
  if (!archive.try_read(key, weights)) ThrowInvalid("{}: no \"{}\" weights", path, key);
  try {
    module.load(weights);
  } catch (const c10::Error& e) {
    ThrowInvalid("{}: the weights do not fit its config ({})", path, TorchReason(e));
  }
  for (const auto& p : module.named_parameters())
    if (p.value().sizes().vec() != shapes[p.key()])
      ThrowInvalid("{}: weight \"{}\" has shape {}, its config needs {}", path, p.key(),
                   fmt::join(p.value().sizes().vec(), "x"), fmt::join(shapes[p.key()], "x"));
}

void SaveCheckpoint(const std::string& path, PredictorNet& net, int epochs_done,
                    const std::string& history_json, const std::string& meta_json,
                    const torch::optim::Adam* optimizer) {
  torch::serialize::OutputArchive ar;
  try {
    ar.write("format", c10::IValue(std::string(kCheckpointFormat)));
    ar.write("config", c10::IValue(net->config().ToJson()));
    ar.write("epochs_done", c10::IValue(static_cast<std::int64_t>(epochs_done)));
    ar.write("history", c10::IValue(history_json));
    ar.write("meta", c10::IValue(meta_json));
    torch::serialize::OutputArchive model;
    net->save(model);
    ar.write("model", model);
    if (optimizer != nullptr) {
      torch::serialize::OutputArchive opt;
      SaveAdamState(*optimizer, &opt);
      ar.write("optimizer", opt);
    }
  } catch (const c10::Error& e) {
    throw IoError(
        fmt::format("{}: cannot write the checkpoint ({})", path, e.what_without_backtrace()));
  }
  SaveArchiveAtomically(ar, path);
}

namespace {
constexpr const char* kAdamStateLayout = "hindsight.adam-by-position/1";
}  // namespace

void SaveAdamState(const torch::optim::Adam& optimizer, torch::serialize::OutputArchive* archive) {
  archive->write("layout", c10::IValue(std::string(kAdamStateLayout)));
  const auto& groups = optimizer.param_groups();
  archive->write("groups", c10::IValue(static_cast<std::int64_t>(groups.size())));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<torch::Tensor>& params = groups[g].params();
    archive->write(fmt::format("group{}/size", g),
                   c10::IValue(static_cast<std::int64_t>(params.size())));
    for (std::size_t i = 0; i < params.size(); ++i) {
      const auto it = optimizer.state().find(c10::guts::to_string(params[i].unsafeGetTensorImpl()));
      if (it == optimizer.state().end()) continue;  // not stepped yet
      torch::serialize::OutputArchive state;
      static_cast<const torch::optim::AdamParamState&>(*it->second).serialize(state);
      archive->write(fmt::format("group{}/{}", g, i), state);
    }
  }
}

void LoadAdamState(torch::serialize::InputArchive& archive, torch::optim::Adam* optimizer,
                   const std::string& path) {
  c10::IValue layout;
  try {
    if (!archive.try_read("layout", layout)) {  // LibTorch's own layout
      optimizer->load(archive);
      return;
    }
    if (!layout.isString() || layout.toStringRef() != kAdamStateLayout)
      ThrowInvalid("{}: optimiser state of an unknown layout", path);
    auto& groups = optimizer->param_groups();
    c10::IValue n;
    archive.read("groups", n);
    if (!n.isInt() || n.toInt() != static_cast<std::int64_t>(groups.size()))
      ThrowInvalid("{}: the optimiser state has {} parameter groups, the optimiser {}", path,
                   n.isInt() ? n.toInt() : -1, groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const std::vector<torch::Tensor>& params = groups[g].params();
      archive.read(fmt::format("group{}/size", g), n);
      if (!n.isInt() || n.toInt() != static_cast<std::int64_t>(params.size()))
        ThrowInvalid("{}: the optimiser state's group {} has {} parameters, the optimiser's {}",
                     path, g, n.isInt() ? n.toInt() : -1, params.size());
      for (std::size_t i = 0; i < params.size(); ++i) {
        torch::serialize::InputArchive saved;
        if (!archive.try_read(fmt::format("group{}/{}", g, i), saved)) continue;
        auto state = std::make_unique<torch::optim::AdamParamState>();
        state->serialize(saved);
        if (!state->exp_avg().sizes().equals(params[i].sizes()))
          ThrowInvalid("{}: the optimiser state of parameter {} has shape {}, the parameter {}",
                       path, i, fmt::join(state->exp_avg().sizes().vec(), "x"),
                       fmt::join(params[i].sizes().vec(), "x"));
        optimizer->state()[c10::guts::to_string(params[i].unsafeGetTensorImpl())] =
            std::move(state);
      }
    }
  } catch (const c10::Error& e) {
    ThrowInvalid("{}: cannot read the optimiser state ({})", path, TorchReason(e));
  }
}

Checkpoint LoadCheckpoint(const std::string& path) {
  return ParseCheckpoint(ReadModelFile(path, kCheckpointWhat), path);
}

Checkpoint ParseCheckpoint(const std::string& bytes, const std::string& path) {
  constexpr const char* kWhat = kCheckpointWhat;
  torch::serialize::InputArchive ar;
  LoadArchiveFromBytes(bytes, path, kWhat, &ar);
  if (const std::string format = ReadArchiveString(ar, "format", path, kWhat);
      format != kCheckpointFormat)
    ThrowInvalid("{}: format \"{}\": expected \"{}\"", path, format, kCheckpointFormat);
  Checkpoint c;
  try {
    c.config = ModelConfig::FromJson(ReadArchiveString(ar, "config", path, kWhat));
  } catch (const InvalidInput& e) {
    if (std::string(e.what()).rfind(path, 0) == 0) throw;
    ThrowInvalid("{}: {}", path, e.what());
  }
  c.history_json = ReadArchiveString(ar, "history", path, kWhat);
  c.meta_json = ReadArchiveString(ar, "meta", path, kWhat);
  c.epochs_done = static_cast<int>(ReadArchiveInt(ar, "epochs_done", path, kWhat));
  c.net = PredictorNet(c.config);
  LoadModuleWeights(ar, "model", *c.net, path);
  c.has_optimizer = ar.try_read("optimizer", c.optimizer);
  return c;
}

Batch Collate(const std::vector<const SceneFeatures*>& scenes,
              const std::vector<const std::vector<float>*>& plans, int horizon) {
  HINDSIGHT_CHECK(scenes.size() == plans.size() && !scenes.empty());
  const auto N = static_cast<std::int64_t>(scenes.size());
  std::int64_t A = 1;
  for (const SceneFeatures* s : scenes) A = std::max<std::int64_t>(A, s->num_agents);
  Batch b;
  b.agents = torch::zeros({N, A, kAgentFeatures});
  b.poses = torch::zeros({N, A, kPoseValues});
  b.mask = torch::zeros({N, A}, torch::kBool);
  b.ego_plan = torch::zeros({N, horizon, kPlanValues});
  b.ego_history = torch::zeros({N, kHistoryRows * kHistoryValues});
  float* agents = b.agents.data_ptr<float>();
  float* poses = b.poses.data_ptr<float>();
  bool* mask = b.mask.data_ptr<bool>();
  float* plan = b.ego_plan.data_ptr<float>();
  float* hist = b.ego_history.data_ptr<float>();
  for (std::int64_t n = 0; n < N; ++n) {
    const SceneFeatures& s = *scenes[n];
    HINDSIGHT_CHECK(plans[n]->size() == static_cast<std::size_t>(horizon) * kPlanValues);
    std::copy(s.agents.begin(), s.agents.end(), agents + n * A * kAgentFeatures);
    std::copy(s.poses.begin(), s.poses.end(), poses + n * A * kPoseValues);
    std::fill(mask + n * A, mask + n * A + s.num_agents, true);
    std::copy(plans[n]->begin(), plans[n]->end(), plan + n * horizon * kPlanValues);
    std::copy(s.ego_history.begin(), s.ego_history.end(), hist + n * kHistoryRows * kHistoryValues);
  }
  return b;
}

void UseOneTorchThread() {
  torch::set_num_threads(1);
  if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
}

}  // namespace hindsight::learned
