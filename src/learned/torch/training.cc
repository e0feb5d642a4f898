// The LibTorch side of learned/predictor/training.h: the losses, the epoch loop,
// training, fine-tuning and the parameter groups.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/random.h"
#include "learned/torch/learned.h"
#include "learned/torch/net.h"

namespace hindsight::learned {
namespace {

constexpr double kDiversitySigma_m = 2.0;
constexpr double kEgoRadius_m = 1.0;

// A sample as the network sees it, featurised once.
struct Prepared {
  SceneFeatures scene;
  std::vector<float> plan;      // [H, kPlanValues]
  std::vector<float> target;    // [A, H, 2] metres, agent frames
  std::vector<float> observed;  // [A, H]
};

std::vector<Prepared> Prepare(const Dataset& data, int horizon, int threads) {
  std::vector<Prepared> out(data.samples.size());
  ParallelFor(out.size(), ResolveThreadCount(threads), [&](std::size_t i, int) {
    const Sample& s = data.samples[i];
    if (s.ego_future.horizon != horizon)
      ThrowInvalid("scene \"{}\" step {}: the samples have a horizon of {} steps, the model {}",
                   s.scene, s.step, s.ego_future.horizon, horizon);
    Prepared& p = out[i];
    p.scene = FeaturizeScene(s.snapshot);
    p.plan = FeaturizePlans(s.snapshot.ego.history.back(), s.ego_future);
    const int A = p.scene.num_agents;
    p.target.assign(static_cast<std::size_t>(A) * horizon * 2, 0.0f);
    p.observed.assign(static_cast<std::size_t>(A) * horizon, 0.0f);
    for (int a = 0; a < A; ++a)
      for (int h = 0; h < horizon; ++h) {
        if (!s.future_observed[a][h]) continue;
        const Point2 local = p.scene.agent_frames[a].ToLocal(s.futures[a][h]);
        p.target[(a * horizon + h) * 2] = static_cast<float>(local.x_m);
        p.target[(a * horizon + h) * 2 + 1] = static_cast<float>(local.y_m);
        p.observed[a * horizon + h] = 1.0f;
      }
  });
  return out;
}

struct TargetBatch {
  Batch inputs;
  torch::Tensor target;    // [N, A, H, 2]
  torch::Tensor observed;  // [N, A, H]
};

TargetBatch MakeBatch(const std::vector<Prepared>& data, const std::vector<std::size_t>& order,
                      std::size_t begin, std::size_t end, int horizon) {
  std::vector<const SceneFeatures*> scenes;
  std::vector<const std::vector<float>*> plans;
  for (std::size_t i = begin; i < end; ++i) {
    scenes.push_back(&data[order[i]].scene);
    plans.push_back(&data[order[i]].plan);
  }
  TargetBatch b;
  b.inputs = Collate(scenes, plans, horizon);
  const auto N = static_cast<std::int64_t>(end - begin), A = b.inputs.agents.size(1);
  b.target = torch::zeros({N, A, horizon, 2});
  b.observed = torch::zeros({N, A, horizon});
  float* t = b.target.data_ptr<float>();
  float* o = b.observed.data_ptr<float>();
  for (std::int64_t n = 0; n < N; ++n) {
    const Prepared& p = data[order[begin + n]];
    std::copy(p.target.begin(), p.target.end(), t + n * A * horizon * 2);
    std::copy(p.observed.begin(), p.observed.end(), o + n * A * horizon);
  }
  return b;
}

struct LossTerms {
  torch::Tensor total, pred, ec, div;
};

// Euclidean norm over the last dimension, with a gradient at 0.
torch::Tensor SafeNorm(const torch::Tensor& v) { return (v.pow(2).sum(-1) + 1e-6).sqrt(); }

LossTerms ComputeLoss(const NetOutput& out, const TargetBatch& b, const LossWeights& w) {
  const auto& pos = out.positions;  // [N, A, K, H, 2]
  const auto K = pos.size(2), H = pos.size(3);
  const auto obs = b.observed.unsqueeze(2);                                 // [N, A, 1, H]
  const auto err = SafeNorm(pos - b.target.unsqueeze(2));                   // [N, A, K, H]
  const auto D = (err * obs).sum({1, 3}) / obs.sum({1, 3}).clamp_min(1.0);  // [N, K]
  const auto best = std::get<1>(D.min(1)).detach();
  LossTerms t;
  t.pred = D.gather(1, best.unsqueeze(1)).mean() +
           w.cls * torch::nn::functional::cross_entropy(out.logits, best);
  const auto agent = b.inputs.mask.to(torch::kFloat).unsqueeze(-1).unsqueeze(-1);  // [N, A, 1, 1]
  const auto denom = agent.sum().clamp_min(1.0);
  if (w.ec > 0.0) {
    const auto ego = PlanInAgentFrames(b.inputs.ego_plan, b.inputs.poses).slice(-1, 0, 2) *
                     kPlanScale_m;  // [N, A, H, 2]
    const auto d = SafeNorm(pos - ego.unsqueeze(2));
    const auto width =
        b.inputs.agents.select(-1, kHistoryRows * kHistoryValues + 1) * 5.0;  // [N, A]
    const auto r = (kEgoRadius_m + 0.5 * width).unsqueeze(-1).unsqueeze(-1);
    t.ec = (torch::relu(r - d).pow(2) * agent).sum() / (denom * static_cast<double>(K * H));
  } else {
    t.ec = torch::zeros({});
  }
  if (w.div > 0.0 && K > 1) {
    const auto y = pos.flatten(3);  // [N, A, K, 2H]
    const auto dkl = (y.unsqueeze(3) - y.unsqueeze(2)).pow(2).sum(-1) / static_cast<double>(H);
    const auto off = 1.0 - torch::eye(K).view({1, 1, K, K});
    t.div = (torch::exp(-dkl / (kDiversitySigma_m * kDiversitySigma_m)) * off * agent).sum() /
            (denom * static_cast<double>(K * (K - 1)));
  } else {
    t.div = torch::zeros({});
  }
  t.total = w.pred * t.pred + w.ec * t.ec + w.div * t.div;
  return t;
}

struct ValSums {
  double ade = 0, fde = 0, min_ade = 0, min_fde = 0;
  double n_ade = 0, n_fde = 0;
};

void Validate(PredictorNet& net, const std::vector<Prepared>& val, int batch_size, int horizon,
              EpochReport* r) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r->val_ade_m = r->val_fde_m = r->val_min_ade_m = r->val_min_fde_m = nan;
  if (val.empty()) return;
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<std::size_t> order(val.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  ValSums s;
  for (std::size_t b0 = 0; b0 < val.size(); b0 += batch_size) {
    const std::size_t b1 = std::min(val.size(), b0 + batch_size);
    const TargetBatch b = MakeBatch(val, order, b0, b1, horizon);
    const NetOutput out = net->forward(b.inputs);
    const auto N = b.target.size(0), A = b.target.size(1), K = out.positions.size(2);
    const auto err = (out.positions - b.target.unsqueeze(2)).pow(2).sum(-1).sqrt();  // [N, A, K, H]
    const auto obs = b.observed.unsqueeze(2);
    const auto ade = (err * obs).sum(-1) / obs.sum(-1).clamp_min(1.0);  // [N, A, K]
    const auto has = (b.observed.sum(-1) > 0).to(torch::kFloat);        // [N, A]
    const auto ml = out.logits.argmax(1).view({N, 1, 1}).expand({N, A, 1});
    s.ade += (ade.gather(2, ml).squeeze(2) * has).sum().item<double>();
    s.min_ade += (std::get<0>(ade.min(2)) * has).sum().item<double>();
    s.n_ade += has.sum().item<double>();
    const auto last = b.observed.select(-1, horizon - 1);  // [N, A]
    const auto fde = err.select(-1, horizon - 1);          // [N, A, K]
    s.fde += (fde.gather(2, ml).squeeze(2) * last).sum().item<double>();
    s.min_fde += (std::get<0>(fde.min(2)) * last).sum().item<double>();
    s.n_fde += last.sum().item<double>();
    (void)K;
  }
  if (s.n_ade > 0) {
    r->val_ade_m = s.ade / s.n_ade;
    r->val_min_ade_m = s.min_ade / s.n_ade;
  }
  if (s.n_fde > 0) {
    r->val_fde_m = s.fde / s.n_fde;
    r->val_min_fde_m = s.min_fde / s.n_fde;
  }
}

void SetLearningRate(torch::optim::Adam& opt, double lr) {
  for (auto& group : opt.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

nlohmann::json ToJson(const EpochReport& r) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {
      {"epoch", r.epoch},
      {"lr", r.lr},
      {"loss", num(r.loss)},
      {"pred", num(r.pred)},
      {"ec", num(r.ec)},
      {"div", num(r.div)},
      {"val_ade_m", num(r.val_ade_m)},
      {"val_fde_m", num(r.val_fde_m)},
      {"val_min_ade_m", num(r.val_min_ade_m)},
      {"val_min_fde_m", num(r.val_min_fde_m)}};  // no wall time: a checkpoint replays bit for bit
}

// What a training run needs besides the net and the data.
struct Loop {
  int first_epoch = 0;  // 0-based epoch to start at
  int epochs = 0;
  int batch_size = 32;
  double grad_clip = 0.0;
  std::uint64_t seed = 1;
  LossWeights loss;
  std::function<double(int)> lr;  // learning rate of 0-based epoch e
  nlohmann::json history = nlohmann::json::array();
  std::string meta;
  // Whether a checkpoint holds the optimiser state: training checkpoints
  // always (to continue with more epochs), fine-tuned ones until the last
  // epoch (to resume a killed run; the finished model is weights only).
  enum class OptimizerState {
    kAlways,
    kUntilTheLastEpoch
  } optimizer_state = OptimizerState::kAlways;
};

Loop LoopOf(const LoopOptions& o) {
  Loop loop;
  loop.epochs = o.epochs;
  loop.batch_size = o.batch_size;
  loop.grad_clip = o.grad_clip;
  loop.seed = o.seed;
  loop.loss = o.loss;
  return loop;
}

void RunEpochs(PredictorNet& net, torch::optim::Adam& opt, const std::vector<Prepared>& train,
               const std::vector<Prepared>& val, Loop& loop, const std::string& out_path,
               const EpochCallback& on_epoch, bool show_progress, TrainReport* report) {
  const int H = net->config().horizon;
  std::vector<torch::Tensor> params;
  for (const auto& p : net->parameters())
    if (p.requires_grad()) params.push_back(p);
  for (int e = loop.first_epoch; e < loop.epochs; ++e) {
    const auto t0 = std::chrono::steady_clock::now();
    EpochReport r;
    r.epoch = e + 1;
    r.epochs = loop.epochs;
    r.lr = loop.lr(e);
    SetLearningRate(opt, r.lr);
    std::vector<std::size_t> order(train.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    Rng rng(DeriveSeed(loop.seed, 1000 + static_cast<std::uint64_t>(e)));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.Below(i)]);
    net->train();
    const std::size_t batches = (train.size() + loop.batch_size - 1) / loop.batch_size;
    Progress progress(fmt::format("epoch {}/{}", e + 1, loop.epochs), batches, "batches",
                      show_progress ? -1 : 0);
    double n = 0;
    for (std::size_t b0 = 0; b0 < train.size(); b0 += loop.batch_size) {
      const std::size_t b1 = std::min(train.size(), b0 + loop.batch_size);
      const TargetBatch batch = MakeBatch(train, order, b0, b1, H);
      opt.zero_grad();
      const LossTerms t = ComputeLoss(net->forward(batch.inputs), batch, loop.loss);
      t.total.backward();
      if (loop.grad_clip > 0.0) torch::nn::utils::clip_grad_norm_(params, loop.grad_clip);
      opt.step();
      r.loss += t.total.item<double>();
      r.pred += t.pred.item<double>();
      r.ec += t.ec.item<double>();
      r.div += t.div.item<double>();
      n += 1;
      progress.Advance();
    }
    progress.Finish();
    r.loss /= n;
    r.pred /= n;
    r.ec /= n;
    r.div /= n;
    Validate(net, val, 64, H, &r);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loop.history.push_back(ToJson(r));
    const bool with_optimizer =
        loop.optimizer_state == Loop::OptimizerState::kAlways || e + 1 < loop.epochs;
    SaveCheckpoint(out_path, net, e + 1, loop.history.dump(), loop.meta,
                   with_optimizer ? &opt : nullptr);
    report->epochs.push_back(r);
    if (on_epoch) on_epoch(r);
  }
}

struct GroupRule {
  const char* name;
  std::function<bool(const std::string&, const ModelConfig&)> covers;
};

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The decoder's linear layer j sits at index 2j of its Sequential (ReLUs between).
int DecoderLayerOf(const std::string& name) {
  if (!StartsWith(name, "decoder.")) return -1;
  return std::stoi(name.substr(8)) / 2;
}

const std::vector<GroupRule>& GroupRules() {
  static const std::vector<GroupRule> rules = {
      {"decoder-last-half",
       [](const std::string& n, const ModelConfig& c) {
         return DecoderLayerOf(n) >= c.decoder_layers / 2;
       }},
      {"decoder-last",
       [](const std::string& n, const ModelConfig& c) {
         return DecoderLayerOf(n) == c.decoder_layers - 1;
       }},
      {"decoder", [](const std::string& n, const ModelConfig&) { return DecoderLayerOf(n) >= 0; }},
      {"mode-head",
       [](const std::string& n, const ModelConfig&) { return StartsWith(n, "mode_head."); }},
      {"interaction",
       [](const std::string& n, const ModelConfig&) {
         return StartsWith(n, "attn.") || StartsWith(n, "ffn.") || StartsWith(n, "norm1.") ||
                StartsWith(n, "norm2.");
       }},
      {"encoders",
       [](const std::string& n, const ModelConfig&) {
         return StartsWith(n, "agent_enc.") || StartsWith(n, "ego_enc.") ||
                StartsWith(n, "fuse.") || StartsWith(n, "ego_token.");
       }},
      {"all", [](const std::string&, const ModelConfig&) { return true; }},
  };
  return rules;
}

std::vector<const GroupRule*> ParseGroups(const std::string& list) {
  std::vector<const GroupRule*> groups;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string name =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const GroupRule* found = nullptr;
    for (const GroupRule& g : GroupRules())
      if (name == g.name) found = &g;
    if (found == nullptr) {
      std::string known;
      for (const GroupRule& g : GroupRules())
        known += (known.empty() ? "" : ", ") + std::string(g.name);
      ThrowInvalid("unfreeze: unknown parameter group \"{}\" (known: {})", name, known);
    }
    groups.push_back(found);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return groups;
}

// Freezes every parameter outside `groups`; returns (total, trainable).
std::pair<std::int64_t, std::int64_t> Freeze(PredictorNet& net, const std::string& groups) {
  const auto rules = ParseGroups(groups);
  std::int64_t total = 0, trainable = 0;
  for (auto& p : net->named_parameters()) {
    bool train = false;
    for (const GroupRule* g : rules) train = train || g->covers(p.key(), net->config());
    p.value().set_requires_grad(train);
    total += p.value().numel();
    if (train) trainable += p.value().numel();
  }
  return {total, trainable};
}

// Continues the checkpoint `c` (read from `path`): its weights into `net`,
// its optimiser state into `opt`, its history and epoch count into `loop`.
// A checkpoint without optimiser state must be finished (nothing to run).
void ContinueFrom(Checkpoint& c, const std::string& path, PredictorNet& net,
                  torch::optim::Adam& opt, Loop& loop) {
  loop.first_epoch = std::min(c.epochs_done, loop.epochs);
  loop.history = nlohmann::json::parse(c.history_json);
  {
    torch::NoGradGuard no_grad;
    auto src = c.net->named_parameters();
    for (auto& p : net->named_parameters()) p.value().copy_(src[p.key()]);
  }
  if (c.has_optimizer) {
    LoadAdamState(c.optimizer, &opt, path);
  } else if (loop.first_epoch < loop.epochs) {
    ThrowInvalid("--resume: {} holds no optimiser state (a fine-tuned model?)", path);
  }
}

std::int64_t CountAll(PredictorNet& net) {
  std::int64_t n = 0;
  for (const auto& p : net->parameters()) n += p.numel();
  return n;
}

}  // namespace

namespace torch_impl {

TrainReport TrainPredictor(const Dataset& train, const Dataset& val, const TrainOptions& options,
                           const std::string& out_path, const EpochCallback& on_epoch,
                           bool show_progress) {
  if (std::string e = options.Validate(); !e.empty()) ThrowInvalid("train options: {}", e);
  if (train.samples.empty()) ThrowInvalid("training data: no samples");
  UseOneTorchThread();
  const std::vector<Prepared> train_data = Prepare(train, options.model.horizon, options.threads);
  const std::vector<Prepared> val_data = Prepare(val, options.model.horizon, options.threads);

  at::Generator gen = SeededGenerator(options.seed);  // the initial weights; no other draw
  PredictorNet net(options.model, &gen);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(options.lr));
  Loop loop = LoopOf(options);
  const double lr = options.lr, f = options.final_lr_fraction;
  const int E = options.epochs;
  loop.lr = [=](int e) {
    return E <= 1 ? lr : lr * (f + (1.0 - f) * 0.5 * (1.0 + std::cos(M_PI * e / (E - 1))));
  };
  loop.meta = nlohmann::json{{"kind", "train"},
                             {"epochs", options.epochs},
                             {"batch_size", options.batch_size},
                             {"lr", options.lr},
                             {"final_lr_fraction", options.final_lr_fraction},
                             {"seed", options.seed},
                             {"loss", options.loss.ToString()},
                             {"train_scenes", train.scenes.size()},
                             {"train_samples", train.samples.size()},
                             {"val_scenes", val.scenes.size()},
                             {"val_samples", val.samples.size()}}
                  .dump();
  TrainReport report;
  std::error_code ec;
  if (options.resume && std::filesystem::exists(out_path, ec)) {
    Checkpoint c = LoadCheckpoint(out_path);
    if (c.config.ToJson() != options.model.ToJson())
      ThrowInvalid("--resume: {} has model config {}, the options give {}", out_path,
                   c.config.ToJson(), options.model.ToJson());
    if (!c.has_optimizer)
      ThrowInvalid("--resume: {} holds no optimiser state (a fine-tuned model?)", out_path);
    ContinueFrom(c, out_path, net, opt, loop);
    report.resumed_from = c.epochs_done;
  }
  report.parameters = report.trainable = CountAll(net);
  RunEpochs(net, opt, train_data, val_data, loop, out_path, on_epoch, show_progress, &report);
  return report;
}

TrainReport FineTune(const std::string& base_path, const Dataset& data, const Dataset& val,
                     const FineTuneOptions& options, const std::string& out_path,
                     const EpochCallback& on_epoch, bool show_progress) {
  if (std::string e = options.Validate(); !e.empty()) ThrowInvalid("finetune options: {}", e);
  if (data.samples.empty()) ThrowInvalid("fine-tuning data: no samples");
  UseOneTorchThread();
  Checkpoint base = LoadCheckpoint(base_path);
  PredictorNet net = base.net;
  const auto [total, trainable] = Freeze(net, options.unfreeze);
  if (trainable == 0) ThrowInvalid("unfreeze \"{}\": no parameter trains", options.unfreeze);
  const std::vector<Prepared> train_data = Prepare(data, base.config.horizon, options.threads);
  const std::vector<Prepared> val_data = Prepare(val, base.config.horizon, options.threads);
  std::vector<torch::Tensor> params;
  for (const auto& p : net->parameters())
    if (p.requires_grad()) params.push_back(p);
  torch::optim::Adam opt(params, torch::optim::AdamOptions(options.lr));
  Loop loop = LoopOf(options);
  loop.lr = [lr = options.lr](int) { return lr; };
  loop.optimizer_state = Loop::OptimizerState::kUntilTheLastEpoch;
  loop.meta = nlohmann::json{{"kind", "finetune"},
                             {"base", base_path},
                             {"base_meta", nlohmann::json::parse(base.meta_json, nullptr, false)},
                             {"unfreeze", options.unfreeze},
                             {"trainable_parameters", trainable},
                             {"epochs", options.epochs},
                             {"lr", options.lr},
                             {"seed", options.seed},
                             {"loss", options.loss.ToString()},
                             {"scenes", data.scenes},
                             {"samples", data.samples.size()}}
                  .dump();
  TrainReport report;
  report.parameters = total;
  report.trainable = trainable;
  std::error_code ec;
  if (options.resume && std::filesystem::exists(out_path, ec)) {
    // Only the same fine-tuning continues: same base, groups, options and
    // data (the meta says all of them).
    Checkpoint c = LoadCheckpoint(out_path);
    if (c.meta_json != loop.meta)
      ThrowInvalid(
          "--resume: {} is not a fine-tuning with these options and data (its meta: {}; now: "
          "{}): write to another --out",
          out_path, c.meta_json, loop.meta);
    ContinueFrom(c, out_path, net, opt, loop);
    report.resumed_from = c.epochs_done;
  }
  RunEpochs(net, opt, train_data, val_data, loop, out_path, on_epoch, show_progress, &report);
  return report;
}

std::vector<ParameterGroup> ParameterGroups(const ModelConfig& config) {
  PredictorNet net(config);
  std::vector<ParameterGroup> out;
  for (const GroupRule& g : GroupRules()) {
    ParameterGroup pg;
    pg.name = g.name;
    for (const auto& p : net->named_parameters())
      if (g.covers(p.key(), config)) pg.parameters += p.value().numel();
    out.push_back(pg);
  }
  return out;
}

std::pair<std::int64_t, std::int64_t> CountParameters(const std::string& path,
                                                      const std::string& unfreeze) {
  Checkpoint c = LoadCheckpoint(path);
  return Freeze(c.net, unfreeze);
}

}  // namespace torch_impl
}  // namespace hindsight::learned
