// The LibTorch side of learned/planners/vqvae.h: the network, its training and the
// sampler.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "learned/planners/kmeans.h"
#include "learned/torch/genplan.h"
#include "learned/torch/genplan_nets.h"
#include "learned/torch/vqvae_sampler.h"

namespace hindsight::learned::planners {
namespace {

using internal::Gaussian;
using socialnav::SocialNavContext;
using socialnav::SocialNavRuleSampler;

// The dims of SocialNavRuleSampler, taken from it so they stay identical.
const SocialNavRuleSampler& RuleSampler() {
  static const SocialNavRuleSampler sampler;
  return sampler;
}

// The root-mean-square of the encoder's pre-tanh outputs at initialisation:
// inside tanh's near-linear range, so the outputs keep the data's clusters.
constexpr double kInitialLatentRms = 0.5;

// The conditioning features of the prior: (2δ − 1, 2g − 1) ∈ [−1, 1]².
std::vector<double> ContextFeatures(const SocialNavContext& c) {
  return {2.0 * c.behaviour_cue - 1.0, 2.0 * c.robot_goal - 1.0};
}

class VqVaeNetImpl : public torch::nn::Module {
 public:
  // With `init`, the weights are drawn from it (internal::Mlp).
  explicit VqVaeNetImpl(const VqVaeConfig& c, at::Generator* init = nullptr) {
    const int T2 = 2 * c.horizon;
    encoder = register_module("encoder", internal::Mlp(T2, c.hidden, c.latent_dim, init));
    codebook = register_parameter("codebook", torch::zeros({c.num_codes, c.latent_dim}));
    decoder = register_module("decoder", internal::Mlp(c.latent_dim, c.hidden, 2 * T2, init));
    prior = register_module("prior", internal::Mlp(2, c.hidden, c.num_codes, init));
  }
  // E(x): [B, 2T] offsets -> [B, d] in (-1, 1).
  torch::Tensor Encode(const torch::Tensor& x) { return torch::tanh(encoder->forward(x)); }
  // The nearest code of each row of z_e [B, d]: [B] int64 (ties to the lower index).
  torch::Tensor Nearest(const torch::Tensor& z_e) {
    return (z_e.unsqueeze(1) - codebook.unsqueeze(0)).pow(2).sum(2).argmin(1);
  }
  // P_β(x | z): [B, d] -> Gaussian over [B, 2T].
  Gaussian Decode(const torch::Tensor& z) { return internal::GaussianFrom(decoder->forward(z)); }
  // P_α logits: [B, 2] context features -> [B, K].
  torch::Tensor PriorLogits(const torch::Tensor& c) { return prior->forward(c); }

  torch::nn::Sequential encoder{nullptr}, decoder{nullptr}, prior{nullptr};
  torch::Tensor codebook;  // [K, d]
};
TORCH_MODULE(VqVaeNet);

// The training set as tensors.
struct TrainingSet {
  torch::Tensor x;            // [N, 2T] offsets, (robot, human) per step
  torch::Tensor context;      // [N, 2] prior features
  std::vector<int> outcomes;  // [N] demo.outcome()
};

TrainingSet Tensors(std::span<const socialnav::SocialNavDemo> demos, const VqVaeConfig& c) {
  const int T = c.horizon;
  std::vector<double> x, context;
  TrainingSet set;
  x.reserve(demos.size() * 2 * T);
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const socialnav::SocialNavDemo& d = demos[i];
    if (d.robot_headings_rad.size() != static_cast<std::size_t>(T) ||
        d.human_headings_rad.size() != static_cast<std::size_t>(T))
      ThrowInvalid(
          "TrainVqVae: demos[{}] has {} robot and {} human heading actions: expected the "
          "world's num_steps = {} each",
          i, d.robot_headings_rad.size(), d.human_headings_rad.size(), T);
    for (int t = 0; t < T; ++t) {
      x.push_back(HeadingOffset(d.robot_headings_rad[t], c.robot_start_heading_rad));
      x.push_back(HeadingOffset(d.human_headings_rad[t], c.human_start_heading_rad));
    }
    for (double f : ContextFeatures({d.behaviour_cue, d.primary_goal})) context.push_back(f);
    set.outcomes.push_back(d.outcome());
  }
  const auto n = static_cast<std::int64_t>(demos.size());
  set.x = internal::FloatTensor(x, {n, 2 * T});
  set.context = internal::FloatTensor(context, {n, 2});
  return set;
}

CodeOutcomeTable Codes(VqVaeNet& net, const TrainingSet& data, int num_codes) {
  torch::NoGradGuard no_grad;
  const auto codes = net->Nearest(net->Encode(data.x)).to(torch::kInt).contiguous();
  const int* p = codes.data_ptr<int>();
  const std::vector<int> assigned(p, p + codes.numel());
  return TabulateCodes(assigned, data.outcomes, num_codes);
}

double MinCodeDistance(VqVaeNet& net) {
  torch::NoGradGuard no_grad;
  const auto c = net->codebook;
  if (c.size(0) < 2) return std::numeric_limits<double>::infinity();
  const auto d = torch::cdist(c, c) + torch::eye(c.size(0)) * 1e9;
  return d.min().item<double>();
}

std::string Details(const CodeOutcomeTable& t, double min_code_distance) {
  std::string usage;
  for (double u : t.usage) usage += fmt::format("{}{:.3f}", usage.empty() ? "" : " ", u);
  return fmt::format("codes [{}]  purity {:.4f}  min code distance {:.3f}", usage, t.purity,
                     min_code_distance);
}

std::string Meta(const VqVaeTrainOptions& o, int num_demos, int epochs_done,
                 const CodeOutcomeTable& codes) {
  nlohmann::ordered_json j = MetaJson("TrainVqVae", num_demos, epochs_done, o.loop);
  j["codebook_weight"] = o.codebook_weight;
  j["commitment_weight"] = o.commitment_weight;
  j["prior_weight"] = o.prior_weight;
  j["encoder_lr_scale"] = o.encoder_lr_scale;
  j["warmup_epochs"] = o.warmup_epochs;
  j["kmeans_restarts"] = o.kmeans_restarts;
  j["purity"] = codes.purity;
  j["code_usage"] = codes.usage;
  j["code_outcome"] = codes.majority;
  return j.dump();
}

}  // namespace

namespace torch_impl {

VqVaeTrainReport TrainVqVae(std::span<const socialnav::SocialNavDemo> demos,
                            const socialnav::SocialNavWorld& world,
                            const VqVaeTrainOptions& options, const std::string& out_path,
                            const EpochCallback& on_epoch) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) ThrowInvalid("VqVaeTrainOptions.{}", e);
  VqVaeConfig config = options.model;
  config.horizon = world.num_steps();
  config.robot_start_heading_rad = world.options().robot_start.heading_rad;
  config.human_start_heading_rad = world.options().human_start.heading_rad;
  const int K = config.num_codes, d = config.latent_dim;
  if (static_cast<int>(demos.size()) < K)
    ThrowInvalid("TrainVqVae: {} demos: needs at least num_codes = {}", demos.size(), K);
  const TrainingSet data = Tensors(demos, config);
  const int N = static_cast<int>(demos.size());

  at::Generator gen = internal::BeginTraining(options.loop, "VqVaeTrainOptions");
  VqVaeNet net(config, &gen);
  {  // The codebook: k-means of the initial encoder's outputs, spread over
     // the latent by a data-dependent scale of the encoder's last layer.
    torch::NoGradGuard no_grad;
    internal::StandardiseOutputs(net->encoder, data.x, kInitialLatentRms);
    KMeansOptions km;
    km.num_clusters = K;
    km.restarts = options.kmeans_restarts;
    km.seed = DeriveSeed(options.loop.seed, 2);
    const KMeansResult clusters = KMeans(internal::ToDoubles(net->Encode(data.x)), d, km);
    net->codebook.copy_(internal::FloatTensor(clusters.centroids, {K, d}));
  }
  VqVaeTrainReport report;
  report.num_demos = N;
  report.parameters = internal::CountParameters(*net);
  report.initial_codes = Codes(net, data, K);
  report.codes = report.initial_codes;
  auto save = [&](int epochs_done) {
    internal::SaveModelFile(out_path, kVqVaeFormat, config.ToJson(),
                            Meta(options, N, epochs_done, report.codes), epochs_done, *net);
  };
  save(0);  // fails early on an unwritable path

  const double noise = config.code_noise_stddev;
  const std::int64_t warmup_steps = static_cast<std::int64_t>(options.warmup_epochs) *
                                    ((N + options.loop.batch_size - 1) / options.loop.batch_size);
  std::int64_t steps = 0;
  auto step = [&](const torch::Tensor& batch) {
    const bool warm = steps++ < warmup_steps;  // decoder and prior only, on fixed codes
    const auto x = data.x.index_select(0, batch);
    const auto z_e = warm ? net->Encode(x).detach() : net->Encode(x);
    const auto k = net->Nearest(z_e.detach());
    const auto z_q =
        warm ? net->codebook.index_select(0, k).detach() : net->codebook.index_select(0, k);
    const auto codebook = (z_q - z_e.detach()).pow(2).sum(1).mean();
    const auto commitment = (z_e - z_q.detach()).pow(2).sum(1).mean();
    auto z = z_e + (z_q - z_e).detach();
    if (noise > 0.0) z = z + noise * torch::randn(z.sizes(), gen, z.options());
    const auto nll = internal::GaussianNll(net->Decode(z), x).mean();
    const auto prior_ce = torch::nn::functional::cross_entropy(
        net->PriorLogits(data.context.index_select(0, batch)), k);
    internal::StepLoss loss;
    loss.total = nll + options.codebook_weight * codebook + options.commitment_weight * commitment +
                 options.prior_weight * prior_ce;
    loss.terms = {{"nll", nll.detach()},
                  {"codebook", codebook.detach()},
                  {"commitment", commitment.detach()},
                  {"prior_ce", prior_ce.detach()}};
    return loss;
  };
  auto end_epoch = [&](EpochSummary* e) {
    report.codes = Codes(net, data, K);
    e->details = Details(report.codes, MinCodeDistance(net));
    save(e->epoch);
  };
  std::vector<internal::ParamGroup> groups = {
      {net->encoder->parameters(), options.encoder_lr_scale},
      {{net->codebook}, 1.0},
      {net->decoder->parameters(), 1.0},
      {net->prior->parameters(), 1.0}};
  report.epochs = internal::RunTrainingLoop(*net, std::move(groups), N, options.loop, step,
                                            end_epoch, on_epoch);
  report.min_code_distance = MinCodeDistance(net);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace torch_impl

struct VqVaeSampler::Impl {
  VqVaeConfig config;
  CheckpointInfo checkpoint;
  VqVaeNet net{nullptr};
  std::vector<double> codebook;  // [K, d]

  SocialNavContext ContextOf(const SamplerContext& context) const {
    return ParseContextAs("vqvae", "socialnav_rules",
                          [&] { return SocialNavRuleSampler::ContextFrom(context); });
  }
  // P_α(k | context), [K] (call under inference mode).
  std::vector<double> Probabilities(const SocialNavContext& c) {
    const auto logits = net->PriorLogits(internal::FloatTensor(ContextFeatures(c), {1, 2}));
    return internal::ToDoubles(torch::softmax(logits.to(torch::kDouble), 1));
  }
  std::vector<double> StartHeadings() const {
    return {config.robot_start_heading_rad, config.human_start_heading_rad};
  }
};

VqVaeSampler::VqVaeSampler(const std::string& checkpoint_path) : impl_(std::make_shared<Impl>()) {
  internal::LoadSamplerModel(checkpoint_path, kVqVaeFormat, &impl_->config, &impl_->net,
                             &impl_->checkpoint);
  impl_->codebook = internal::ToDoubles(impl_->net->codebook);
}

int VqVaeSampler::horizon() const { return impl_->config.horizon; }
std::vector<ActionDim> VqVaeSampler::robot_dims() const { return RuleSampler().robot_dims(); }
std::vector<ActionDim> VqVaeSampler::human_dims() const { return RuleSampler().human_dims(); }
const VqVaeConfig& VqVaeSampler::config() const { return impl_->config; }
const CheckpointInfo& VqVaeSampler::checkpoint() const { return impl_->checkpoint; }

std::vector<double> VqVaeSampler::CodeProbabilities(const SamplerContext& context) const {
  const SocialNavContext c = impl_->ContextOf(context);
  c10::InferenceMode guard;
  return impl_->Probabilities(c);
}

std::vector<VqVaeMode> VqVaeSampler::Modes(const SamplerContext& context) const {
  const SocialNavContext c = impl_->ContextOf(context);
  c10::InferenceMode guard;
  const std::vector<double> p = impl_->Probabilities(c);
  const int K = impl_->config.num_codes, T = impl_->config.horizon;
  const Gaussian g = impl_->net->Decode(impl_->net->codebook);
  const std::vector<double> mean = internal::ToDoubles(g.mean);
  const std::vector<double> stddev = internal::ToDoubles(torch::exp(g.log_std));
  const std::vector<double> starts = impl_->StartHeadings();
  std::vector<VqVaeMode> modes(K);
  for (int k = 0; k < K; ++k) {
    VqVaeMode& m = modes[k];
    m.code = k;
    m.probability = p[k];
    m.mean = {T, 2, std::vector<double>(2 * T)};
    m.stddev = {T, 2, std::vector<double>(2 * T)};
    for (int i = 0; i < 2 * T; ++i) {
      m.mean.values[i] = HeadingFromOffset(mean[k * 2 * T + i], starts[i % 2]);
      m.stddev.values[i] = stddev[k * 2 * T + i];
    }
  }
  return modes;
}

JointActionSamples VqVaeSampler::DoSample(const SamplerContext& context, int num_samples,
                                          Rng& rng) const {
  const SocialNavContext c = impl_->ContextOf(context);
  c10::InferenceMode guard;
  const std::vector<double> p = impl_->Probabilities(c);
  const int K = impl_->config.num_codes, d = impl_->config.latent_dim, T = impl_->config.horizon;
  const double sigma = impl_->config.code_noise_stddev;
  std::vector<double> z(static_cast<std::size_t>(num_samples) * d);
  for (int s = 0; s < num_samples; ++s) {
    const double u = rng.Uniform();
    int k = K - 1;
    double cumulative = 0.0;
    for (int j = 0; j < K; ++j) {
      cumulative += p[j];
      if (u < cumulative) {
        k = j;
        break;
      }
    }
    while (k > 0 && p[k] == 0.0) --k;  // rounding past the last code with mass
    for (int j = 0; j < d; ++j)
      z[static_cast<std::size_t>(s) * d + j] = impl_->codebook[k * d + j] + sigma * rng.Normal();
  }
  const Gaussian g =
      internal::DecodeInPasses([&](const torch::Tensor& rows) { return impl_->net->Decode(rows); },
                               internal::FloatTensor(z, {num_samples, d}));
  return SamplesFromOffsets(internal::SampleGaussian(g, rng), num_samples, T, robot_dims(),
                            human_dims(), impl_->StartHeadings());
}

}  // namespace hindsight::learned::planners
