// The learned generative planners' sampling speed on one thread: S joint
// samples per call (S = 250, the paper's social-navigation KDE, and 500, its
// perception case), as generalized regret draws them.
//
//   build/default/bin/hindsight_genplan_bench
//
// The weights are a one-epoch model of the default architecture unless
// HINDSIGHT_VQVAE / HINDSIGHT_CVAE name checkpoints (speed does not depend on
// them). Time = one Sample call; counter samples_per_s.
//
// S = 500 first ran 4x slower per sample than 250 (glibc trimmed the heap of
// the decoder's 256 KB activations after every call: 180 page faults per
// call); the samplers now decode in passes of 128 rows (nets.h kDecodeRows).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "learned/torch/cvae_sampler.h"
#include "learned/torch/vqvae_sampler.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners {
namespace {

std::string TempModel(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("hindsight_genplan_bench." + std::to_string(::getpid()) + "." + name))
      .string();
}

const VqVaeSampler& VqVae() {
  static const VqVaeSampler sampler = [] {
    if (const char* m = std::getenv("HINDSIGHT_VQVAE")) return VqVaeSampler(m);
    const std::string path = TempModel("vqvae.pt");
    VqVaeTrainOptions o;
    o.loop.epochs = 1;
    o.warmup_epochs = 0;
    const socialnav::RuleBasedGenerator generator;
    TrainVqVae(generator.Generate(200, 0), generator.world(), o, path);
    VqVaeSampler s(path);
    std::filesystem::remove(path);
    return s;
  }();
  return sampler;
}

const CvaeSampler& Cvae() {
  static const CvaeSampler sampler = [] {
    if (const char* m = std::getenv("HINDSIGHT_CVAE")) return CvaeSampler(m);
    const std::string path = TempModel("cvae.pt");
    CvaeTrainOptions o;
    o.loop.epochs = 1;
    const perception::PerceptionWorld world;
    TrainCvae(world.Generate(200, 0), world, o, path);
    CvaeSampler s(path);
    std::filesystem::remove(path);
    return s;
  }();
  return sampler;
}

void Run(benchmark::State& state, const JointSampler& sampler, const SamplerContext& context) {
  const int S = static_cast<int>(state.range(0));
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(sampler.Sample(context, S, rng));
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(S) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_VqVaeSample(benchmark::State& state) {
  Run(state, VqVae(), socialnav::SocialNavRuleSampler::ToSamplerContext({0.5, 0}));
}
BENCHMARK(BM_VqVaeSample)->Arg(250)->Arg(500)->Unit(benchmark::kMicrosecond);

void BM_CvaeSample(benchmark::State& state) {
  Run(state, Cvae(), perception::PerceptionRuleSampler::ToSamplerContext(true));
}
BENCHMARK(BM_CvaeSample)->Arg(250)->Arg(500)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hindsight::learned::planners

BENCHMARK_MAIN();
