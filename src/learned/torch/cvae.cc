// The LibTorch side of learned/planners/cvae.h: the network, its training and the
// sampler.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "learned/torch/cvae_sampler.h"
#include "learned/torch/genplan.h"
#include "learned/torch/genplan_nets.h"

namespace hindsight::learned::planners {
namespace {

using internal::Gaussian;
using perception::PerceptionRuleSampler;

double Condition(bool sensor_bit) { return sensor_bit ? 1.0 : -1.0; }

class CvaeNetImpl : public torch::nn::Module {
 public:
  // With `init`, the weights are drawn from it (internal::Mlp).
  explicit CvaeNetImpl(const CvaeConfig& c, at::Generator* init = nullptr) {
    encoder =
        register_module("encoder", internal::Mlp(c.horizon + 1, c.hidden, 2 * c.latent_dim, init));
    decoder =
        register_module("decoder", internal::Mlp(c.latent_dim + 1, c.hidden, 2 * c.horizon, init));
  }
  // q(z | x, c): x [B, T], c [B, 1] -> Gaussian over [B, L].
  Gaussian Posterior(const torch::Tensor& x, const torch::Tensor& c) {
    return internal::GaussianFrom(encoder->forward(torch::cat({x, c}, 1)));
  }
  // p(x | z, c): z [B, L], c [B, 1] -> Gaussian over [B, T].
  Gaussian Decode(const torch::Tensor& z, const torch::Tensor& c) {
    return Decode(torch::cat({z, c}, 1));
  }
  // The same from the rows [z, c]: [B, L + 1].
  Gaussian Decode(const torch::Tensor& zc) { return internal::GaussianFrom(decoder->forward(zc)); }

  torch::nn::Sequential encoder{nullptr}, decoder{nullptr};
};
TORCH_MODULE(CvaeNet);

// The decoder's mean headings at z = 0 under `bit`: [T] rad.
std::vector<double> MeanHeadings(CvaeNet& net, const CvaeConfig& config, bool bit) {
  torch::NoGradGuard no_grad;
  const auto z = torch::zeros({1, config.latent_dim});
  const auto c = torch::full({1, 1}, Condition(bit));
  std::vector<double> mean = internal::ToDoubles(net->Decode(z, c).mean);
  for (double& v : mean) v = HeadingFromOffset(v, config.start_heading_rad);
  return mean;
}

std::string GoalName(int goal) {
  return goal == perception::kClearGoal      ? "g_1"
         : goal == perception::kObstacleGoal ? "g_2"
                                             : "none";
}

}  // namespace

namespace torch_impl {

CvaeTrainReport TrainCvae(std::span<const perception::PerceptionDemo> demos,
                          const perception::PerceptionWorld& world, const CvaeTrainOptions& options,
                          const std::string& out_path, const EpochCallback& on_epoch) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) ThrowInvalid("CvaeTrainOptions.{}", e);
  if (demos.empty()) ThrowInvalid("TrainCvae: no demos: needs at least one");
  CvaeConfig config = options.model;
  config.horizon = world.num_steps();
  config.start_heading_rad = world.options().start.heading_rad;
  const int T = config.horizon, N = static_cast<int>(demos.size());
  std::vector<double> x, c;
  x.reserve(static_cast<std::size_t>(N) * T);
  for (int i = 0; i < N; ++i) {
    if (demos[i].headings_rad.size() != static_cast<std::size_t>(T))
      ThrowInvalid(
          "TrainCvae: demos[{}] has {} heading actions: expected the world's num_steps = {}", i,
          demos[i].headings_rad.size(), T);
    for (double h : demos[i].headings_rad) x.push_back(HeadingOffset(h, config.start_heading_rad));
    c.push_back(Condition(demos[i].sensor_bit));
  }
  const auto X = internal::FloatTensor(x, {N, T}), C = internal::FloatTensor(c, {N, 1});

  at::Generator gen = internal::BeginTraining(options.loop, "CvaeTrainOptions");
  CvaeNet net(config, &gen);
  CvaeTrainReport report;
  report.num_demos = N;
  report.parameters = internal::CountParameters(*net);
  auto save = [&](int epochs_done) {
    nlohmann::ordered_json meta = MetaJson("TrainCvae", N, epochs_done, options.loop);
    meta["kl_weight"] = options.kl_weight;
    internal::SaveModelFile(out_path, kCvaeFormat, config.ToJson(), meta.dump(), epochs_done, *net);
  };
  save(0);  // fails early on an unwritable path

  auto step = [&](const torch::Tensor& batch) {
    const auto xb = X.index_select(0, batch), cb = C.index_select(0, batch);
    const Gaussian q = net->Posterior(xb, cb);
    const auto z =
        q.mean + torch::exp(q.log_std) * torch::randn(q.mean.sizes(), gen, q.mean.options());
    const auto nll = internal::GaussianNll(net->Decode(z, cb), xb).mean();
    const auto kl = internal::KlToStandardNormal(q).mean();
    internal::StepLoss loss;
    loss.total = nll + options.kl_weight * kl;
    loss.terms = {{"nll", nll.detach()}, {"kl", kl.detach()}};
    return loss;
  };
  auto end_epoch = [&](EpochSummary* e) {
    e->details = fmt::format("mean paths: bit 0 -> {}, bit 1 -> {}",
                             GoalName(world.ReachedGoal(MeanHeadings(net, config, false))),
                             GoalName(world.ReachedGoal(MeanHeadings(net, config, true))));
    save(e->epoch);
  };
  report.epochs = internal::RunTrainingLoop(*net, {}, N, options.loop, step, end_epoch, on_epoch);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace torch_impl

struct CvaeSampler::Impl {
  CvaeConfig config;
  CheckpointInfo checkpoint;
  CvaeNet net{nullptr};
};

CvaeSampler::CvaeSampler(const std::string& checkpoint_path) : impl_(std::make_shared<Impl>()) {
  internal::LoadSamplerModel(checkpoint_path, kCvaeFormat, &impl_->config, &impl_->net,
                             &impl_->checkpoint);
}

int CvaeSampler::horizon() const { return impl_->config.horizon; }
std::vector<ActionDim> CvaeSampler::robot_dims() const {
  static const PerceptionRuleSampler rules;
  return rules.robot_dims();
}
const CvaeConfig& CvaeSampler::config() const { return impl_->config; }
const CheckpointInfo& CvaeSampler::checkpoint() const { return impl_->checkpoint; }

ActionTrajectory CvaeSampler::MeanPath(bool sensor_bit) const {
  c10::InferenceMode guard;
  return {impl_->config.horizon, 1, MeanHeadings(impl_->net, impl_->config, sensor_bit)};
}

JointActionSamples CvaeSampler::DoSample(const SamplerContext& context, int num_samples,
                                         Rng& rng) const {
  const bool bit = ParseContextAs("cvae", "perception_rules",
                                  [&] { return PerceptionRuleSampler::SensorBitFrom(context); });
  c10::InferenceMode guard;
  const int L = impl_->config.latent_dim, T = impl_->config.horizon;
  std::vector<double> z(static_cast<std::size_t>(num_samples) * L);
  for (double& v : z) v = rng.Normal();
  const auto zc = torch::cat(
      {internal::FloatTensor(z, {num_samples, L}), torch::full({num_samples, 1}, Condition(bit))},
      1);
  const Gaussian g = internal::DecodeInPasses(
      [&](const torch::Tensor& rows) { return impl_->net->Decode(rows); }, zc);
  return SamplesFromOffsets(internal::SampleGaussian(g, rng), num_samples, T, robot_dims(), {},
                            {impl_->config.start_heading_rad});
}

}  // namespace hindsight::learned::planners
