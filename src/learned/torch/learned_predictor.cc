// The LibTorch side of learned/predictor/learned_predictor.h: the learned and
// TorchScript predictors.
#include <fmt/format.h>
#include <torch/script.h>

#include <memory>
#include <sstream>

#include "core/error.h"
#include "learned/torch/learned.h"
#include "learned/torch/net.h"

namespace hindsight::learned {
namespace {

// What messages call a TorchScript file: "<path>: not a TorchScript module (...)".
constexpr const char* kTorchScriptWhat = "TorchScript module";

// Runs a model on a batch: mode logits [N, K], positions [N, A, K, H, 2].
using Runner = std::function<std::pair<torch::Tensor, torch::Tensor>(const Batch&)>;

// Featurise -> one forward pass -> world positions; shared by both kinds.
class TensorPredictor final : public Predictor {
 public:
  TensorPredictor(std::string name, Runner run, int horizon, double dt_s)
      : name_(std::move(name)), run_(std::move(run)), horizon_(horizon), dt_s_(dt_s) {}
  std::string name() const override { return name_; }

  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override {
    ValidatePredictInputs(scene, plans, name_);
    const int B = plans.num_plans, H = plans.horizon;
    const int A = static_cast<int>(scene.humans.size());
    Prediction p;
    if (A == 0) {
      p.Resize(B, 0, 1, H);
      return p;
    }
    if (horizon_ > 0 && H != horizon_)
      ThrowInvalid("predictor \"{}\": plans have {} steps, the model predicts {}", name_, H,
                   horizon_);
    if (dt_s_ > 0 && std::abs(scene.dt_s - dt_s_) > 1e-9)
      ThrowInvalid("predictor \"{}\": the scene's dt_s = {}, the model was trained at {}", name_,
                   scene.dt_s, dt_s_);
    const SceneFeatures f = FeaturizeScene(scene);
    const std::vector<float> plan = FeaturizePlans(scene.ego.history.back(), plans);
    c10::InferenceMode guard;
    Batch b;
    b.agents = torch::from_blob(const_cast<float*>(f.agents.data()), {1, A, kAgentFeatures})
                   .expand({B, A, kAgentFeatures});
    b.poses = torch::from_blob(const_cast<float*>(f.poses.data()), {1, A, kPoseValues})
                  .expand({B, A, kPoseValues});
    b.mask = torch::ones({B, A}, torch::kBool);
    b.ego_plan = torch::from_blob(const_cast<float*>(plan.data()), {B, H, kPlanValues});
    b.ego_history = torch::from_blob(const_cast<float*>(f.ego_history.data()),
                                     {1, kHistoryRows * kHistoryValues})
                        .expand({B, kHistoryRows * kHistoryValues});
    auto [logits, positions] = run_(b);
    if (logits.dim() != 2 || logits.size(0) != B || logits.size(1) < 1)
      ThrowInvalid("predictor \"{}\": mode logits have shape [{}], expected [{}, K]", name_,
                   fmt::join(logits.sizes().vec(), ", "), B);
    const auto K = logits.size(1);
    if (positions.dim() != 5 || positions.size(0) != B || positions.size(1) != A ||
        positions.size(2) != K || positions.size(3) != H || positions.size(4) != 2)
      ThrowInvalid("predictor \"{}\": positions have shape [{}], expected [{}, {}, {}, {}, 2]",
                   name_, fmt::join(positions.sizes().vec(), ", "), B, A, K, H);
    const auto probs = torch::softmax(logits.to(torch::kDouble), 1).contiguous();
    const auto pos = positions.to(torch::kDouble).contiguous();
    const double* pr = probs.data_ptr<double>();
    const double* xy = pos.data_ptr<double>();
    p.Resize(B, A, static_cast<int>(K), H);
    for (int bi = 0; bi < B; ++bi)
      for (int a = 0; a < A; ++a) {
        const Frame& frame = f.agent_frames[a];
        for (int k = 0; k < K; ++k) {
          p.probs[(static_cast<std::size_t>(bi) * A + a) * K + k] = pr[bi * K + k];
          for (int h = 0; h < H; ++h) {
            const double* q = xy + (((static_cast<std::size_t>(bi) * A + a) * K + k) * H + h) * 2;
            p.positions[((static_cast<std::size_t>(bi) * A + a) * K + k) * H + h] =
                frame.ToWorld({q[0], q[1]});
          }
        }
      }
    ValidatePrediction(p, B, A, H, fmt::format("predictor \"{}\"", name_));
    return p;
  }

 private:
  std::string name_;
  Runner run_;
  int horizon_;
  double dt_s_;
};

}  // namespace

namespace torch_impl {

PredictorFactory MakeLearnedPredictorFactory(const std::string& path) {
  // Read and checked once (ReadModelFile); each predictor loads these bytes.
  auto bytes = std::make_shared<const std::string>(ReadModelFile(path, kCheckpointWhat));
  const ModelConfig config = ParseCheckpoint(*bytes, path).config;
  const std::string name = "learned:" + path;
  return [bytes, config, name]() -> std::unique_ptr<Predictor> {
    UseOneTorchThread();
    torch::serialize::InputArchive ar;
    ar.load_from(bytes->data(), bytes->size());
    torch::serialize::InputArchive model;
    ar.read("model", model);
    PredictorNet net(config);
    net->load(model);
    net->eval();
    Runner run = [net](const Batch& b) mutable {
      NetOutput o = net->forward(b);
      return std::make_pair(o.logits, o.positions);
    };
    return std::make_unique<TensorPredictor>(name, std::move(run), config.horizon, config.dt_s);
  };
}

PredictorFactory MakeTorchScriptPredictorFactory(const std::string& path) {
  auto bytes = std::make_shared<const std::string>(ReadModelFile(path, kTorchScriptWhat));
  auto load = [bytes, path]() {
    std::istringstream in(*bytes);
    try {
      return torch::jit::load(in);
    } catch (const std::exception& e) {  // c10::Error, and the TorchScript parser's errors
      ThrowInvalid("{}: not a {} ({})", path, kTorchScriptWhat, TorchReason(e));
    }
  };
  {
    torch::jit::Module m = load();
    const auto method = m.find_method("forward");
    if (!method) ThrowInvalid("{}: the TorchScript module has no forward method", path);
    const auto& args = method->function().getSchema().arguments();
    if (args.size() != 6)  // self + 5 tensors
      ThrowInvalid(
          "{}: forward takes {} arguments, expected 5 (agents, poses, mask, ego_plan, "
          "ego_history; docs/learned.md)",
          path, args.empty() ? 0 : args.size() - 1);
  }
  const std::string name = "torchscript:" + path;
  return [load, name]() -> std::unique_ptr<Predictor> {
    UseOneTorchThread();
    auto module = std::make_shared<torch::jit::Module>(load());
    module->eval();
    Runner run = [module, name](const Batch& b) {
      c10::IValue out;
      try {
        out = module->forward({b.agents.contiguous(), b.poses.contiguous(), b.mask.contiguous(),
                               b.ego_plan.contiguous(), b.ego_history.contiguous()});
      } catch (const c10::Error& e) {
        ThrowInvalid("predictor \"{}\": forward failed ({})", name, e.what_without_backtrace());
      }
      if (!out.isTuple() || out.toTupleRef().elements().size() != 2 ||
          !out.toTupleRef().elements()[0].isTensor() || !out.toTupleRef().elements()[1].isTensor())
        ThrowInvalid(
            "predictor \"{}\": forward must return a tuple of 2 tensors (mode logits, "
            "positions)",
            name);
      const auto& e = out.toTupleRef().elements();
      return std::make_pair(e[0].toTensor(), e[1].toTensor());
    };
    return std::make_unique<TensorPredictor>(name, std::move(run), -1, -1.0);
  };
}

}  // namespace torch_impl
}  // namespace hindsight::learned
