#include "learned/torch/genplan_nets.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

#include "learned/torch/net.h"

namespace hindsight::learned::planners::internal {

torch::nn::Sequential Mlp(int in, int hidden, int out, at::Generator* init) {
  torch::nn::Sequential s;
  int width = in;
  for (int l = 0; l < kHiddenLayers; ++l) {
    s->push_back(torch::nn::Linear(width, hidden));
    s->push_back(torch::nn::ReLU());
    width = hidden;
  }
  s->push_back(torch::nn::Linear(width, out));
  if (init != nullptr) learned::InitializeFrom(*init, *s);
  return s;
}

void StandardiseOutputs(torch::nn::Sequential& mlp, const torch::Tensor& inputs,
                        double target_rms) {
  torch::NoGradGuard no_grad;
  auto last = mlp[mlp->size() - 1]->as<torch::nn::Linear>();
  HINDSIGHT_CHECK(last != nullptr && inputs.size(0) >= 2);
  const auto out = mlp->forward(inputs);
  const auto mean = out.mean(0);
  const double rms = (out - mean).pow(2).mean().sqrt().item<double>();
  const double scale = rms > 1e-12 ? target_rms / rms : 1.0;
  last->weight.mul_(scale);
  last->bias.sub_(mean).mul_(scale);
}

Gaussian GaussianFrom(const torch::Tensor& raw) {
  HINDSIGHT_CHECK(raw.dim() == 2 && raw.size(1) % 2 == 0);
  const auto halves = raw.chunk(2, 1);
  return {halves[0], halves[1].clamp(kMinLogStd, kMaxLogStd)};
}

torch::Tensor GaussianNll(const Gaussian& g, const torch::Tensor& x) {
  const double half_log_two_pi = 0.5 * std::log(2.0 * std::numbers::pi);
  const auto z = (x - g.mean) * torch::exp(-g.log_std);
  return (0.5 * z.pow(2) + g.log_std + half_log_two_pi).sum(1);
}

torch::Tensor KlToStandardNormal(const Gaussian& g) {
  return (0.5 * (g.mean.pow(2) + torch::exp(2.0 * g.log_std) - 1.0) - g.log_std).sum(1);
}

Gaussian DecodeInPasses(const std::function<Gaussian(const torch::Tensor&)>& decode,
                        const torch::Tensor& input) {
  const std::int64_t rows = input.size(0);
  if (rows <= kDecodeRows) return decode(input);
  std::vector<torch::Tensor> means, log_stds;
  for (std::int64_t first = 0; first < rows; first += kDecodeRows) {
    const Gaussian g = decode(input.slice(0, first, std::min(rows, first + kDecodeRows)));
    means.push_back(g.mean);
    log_stds.push_back(g.log_std);
  }
  return {torch::cat(means, 0), torch::cat(log_stds, 0)};
}

std::vector<double> SampleGaussian(const Gaussian& g, Rng& rng) {
  const std::vector<double> mean = ToDoubles(g.mean), log_std = ToDoubles(g.log_std);
  std::vector<double> out(mean.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = mean[i] + std::exp(log_std[i]) * rng.Normal();
  return out;
}

std::vector<double> ToDoubles(const torch::Tensor& t) {
  const auto d = t.to(torch::kDouble).contiguous();
  const double* p = d.data_ptr<double>();
  return {p, p + d.numel()};
}

torch::Tensor FloatTensor(const std::vector<double>& values, std::vector<std::int64_t> sizes) {
  const std::int64_t n =
      std::accumulate(sizes.begin(), sizes.end(), std::int64_t{1}, std::multiplies<>());
  HINDSIGHT_CHECK(n == static_cast<std::int64_t>(values.size()));
  return torch::from_blob(const_cast<double*>(values.data()), sizes, torch::kDouble)
      .to(torch::kFloat);
}

std::int64_t CountParameters(const torch::nn::Module& model) {
  std::int64_t n = 0;
  for (const auto& p : model.parameters()) n += p.numel();
  return n;
}

void UseOneThread() { learned::UseOneTorchThread(); }

at::Generator BeginTraining(const TrainLoopOptions& loop, const std::string& what) {
  if (const std::string e = loop.Validate(); !e.empty()) ThrowInvalid("{}.loop.{}", what, e);
  UseOneThread();
  return learned::SeededGenerator(loop.seed);
}

std::vector<EpochSummary> RunTrainingLoop(torch::nn::Module& model, std::vector<ParamGroup> groups,
                                          int num_examples, const TrainLoopOptions& loop,
                                          const StepFunction& step,
                                          const EndEpochFunction& end_epoch,
                                          const EpochCallback& on_epoch) {
  HINDSIGHT_CHECK(num_examples >= 1);
  using Clock = std::chrono::steady_clock;
  if (groups.empty()) groups.push_back({model.parameters(), 1.0});
  std::vector<torch::optim::OptimizerParamGroup> adam_groups;
  for (const ParamGroup& g : groups)
    adam_groups.emplace_back(g.params, std::make_unique<torch::optim::AdamOptions>(loop.lr));
  torch::optim::Adam adam(std::move(adam_groups), torch::optim::AdamOptions(loop.lr));
  Rng shuffle(DeriveSeed(loop.seed, 1));
  std::vector<std::int64_t> order(num_examples);
  std::iota(order.begin(), order.end(), std::int64_t{0});
  std::vector<EpochSummary> history;
  for (int epoch = 1; epoch <= loop.epochs; ++epoch) {
    const auto start = Clock::now();
    model.train();
    for (std::size_t g = 0; g < groups.size(); ++g)
      static_cast<torch::optim::AdamOptions&>(adam.param_groups()[g].options())
          .lr(groups[g].lr_scale * loop.LearningRate(epoch));
    for (int i = num_examples - 1; i > 0; --i)
      std::swap(order[i], order[shuffle.Below(static_cast<std::uint64_t>(i) + 1)]);
    std::vector<std::pair<std::string, double>> sums;
    for (int first = 0; first < num_examples; first += loop.batch_size) {
      const int count = std::min(loop.batch_size, num_examples - first);
      const auto batch = torch::from_blob(order.data() + first, {count}, torch::kInt64).clone();
      const StepLoss loss = step(batch);
      adam.zero_grad();
      loss.total.backward();
      if (loop.grad_clip > 0.0)
        torch::nn::utils::clip_grad_norm_(model.parameters(), loop.grad_clip);
      adam.step();
      if (sums.empty()) {
        sums.emplace_back("loss", 0.0);
        for (const auto& [name, value] : loss.terms) sums.emplace_back(name, 0.0);
      }
      HINDSIGHT_CHECK(sums.size() == loss.terms.size() + 1);
      sums[0].second += loss.total.item<double>() * count;
      for (std::size_t t = 0; t < loss.terms.size(); ++t)
        sums[t + 1].second += loss.terms[t].second.item<double>() * count;
    }
    EpochSummary summary;
    summary.epoch = epoch;
    summary.epochs = loop.epochs;
    for (auto& [name, sum] : sums) summary.losses.emplace_back(name, sum / num_examples);
    model.eval();
    end_epoch(&summary);
    summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (on_epoch) on_epoch(summary);
    history.push_back(std::move(summary));
  }
  return history;
}

void SaveModelFile(const std::string& path, const std::string& format,
                   const std::string& config_json, const std::string& meta_json, int epochs_done,
                   torch::nn::Module& model) {
  torch::serialize::OutputArchive archive;
  try {
    archive.write("format", c10::IValue(format));
    archive.write("config", c10::IValue(config_json));
    archive.write("meta", c10::IValue(meta_json));
    archive.write("epochs_done", c10::IValue(static_cast<std::int64_t>(epochs_done)));
    torch::serialize::OutputArchive weights;
    model.save(weights);
    archive.write("model", weights);
  } catch (const c10::Error& e) {
    ThrowIo("{}: cannot write the checkpoint ({})", path, e.what_without_backtrace());
  }
  learned::SaveArchiveAtomically(archive, path);
}

void OpenModelFile(const std::string& path, const std::string& format, ModelFile* file) {
  const std::string what = format + " checkpoint";
  learned::LoadArchive(path, what, &file->archive);
  file->path = path;
  if (const std::string found = learned::ReadArchiveString(file->archive, "format", path, what);
      found != format)
    ThrowInvalid("{}: format \"{}\": expected \"{}\"", path, found, format);
  file->config_json = learned::ReadArchiveString(file->archive, "config", path, what);
  file->meta_json = learned::ReadArchiveString(file->archive, "meta", path, what);
  file->epochs_done =
      static_cast<int>(learned::ReadArchiveInt(file->archive, "epochs_done", path, what));
}

void LoadWeights(ModelFile& file, torch::nn::Module& model) {
  learned::LoadModuleWeights(file.archive, "model", model, file.path);
  model.eval();
}

}  // namespace hindsight::learned::planners::internal
