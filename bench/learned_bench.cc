// The learned predictor's speed on one thread: one batched Predict (B
// candidate plans in one forward pass, as the tree planner calls it), a
// closed-loop scene with it, and training throughput.
//
//   build/default/bin/hindsight_learned_bench
//
// The weights are untrained unless HINDSIGHT_MODEL names a checkpoint (speed
// does not depend on them). Time = one Predict call; counters: humans,
// ms_per_replan, scene_s_per_wall_s, samples_per_s.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/closed_loop_bench.h"
#include "driving/prediction/constant_velocity.h"
#include "driving/scenarios/scenarios.h"
#include "driving/sim/closed_loop.h"
#include "learned/predictor/dataset.h"
#include "learned/predictor/learned_predictor.h"
#include "learned/predictor/training.h"
#include "learned/torch/net.h"

namespace hindsight::learned {
namespace {

std::string ModelPath() {
  if (const char* m = std::getenv("HINDSIGHT_MODEL")) return m;
  static const std::string path = [] {
    const std::string p = (std::filesystem::temp_directory_path() /
                           ("hindsight_bench_model." + std::to_string(::getpid()) + ".pt"))
                              .string();
    torch::manual_seed(1);
    PredictorNet net(ModelConfig{});
    SaveCheckpoint(p, net, 0, "[]", "{}", nullptr);
    return p;
  }();
  return path;
}

// Samples of one 20 s deployment scene of `template_index` (cv-driven).
Dataset SceneSamples(int template_index) {
  SuiteOptions suite;
  suite.scenes = 6;
  ConstantVelocityPredictor cv;
  SimulationOptions sim;
  sim.log_replans = false;
  const Deployment log = SimulateScenario(MakeScenario(suite, template_index), cv, sim).log;
  Dataset d;
  d.scenes = {log.scene};
  d.samples = BuildSamples(log, DatasetOptions{});
  return d;
}

void BM_LearnedPredict(benchmark::State& state) {
  const auto predictor = MakeLearnedPredictorFactory(ModelPath())();
  const Dataset data = SceneSamples(5);  // stop_and_go: the densest template
  const Sample& s = data.samples[data.samples.size() / 2];
  const int B = static_cast<int>(state.range(0));
  EgoPlans plans;
  plans.num_plans = B;
  plans.horizon = s.ego_future.horizon;
  for (int b = 0; b < B; ++b)
    plans.states.insert(plans.states.end(), s.ego_future.states.begin(), s.ego_future.states.end());
  for (auto _ : state)
    benchmark::DoNotOptimize(predictor->Predict(s.snapshot, plans).positions.data());
  state.counters["humans"] = static_cast<double>(s.snapshot.humans.size());
}
BENCHMARK(BM_LearnedPredict)->Arg(1)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

void BM_SimulateSceneLearned(benchmark::State& state) {
  bench::SimulateScene(state, *MakeLearnedPredictorFactory(ModelPath())());
}
BENCHMARK(BM_SimulateSceneLearned)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_TrainEpoch(benchmark::State& state) {
  const Dataset data = SceneSamples(5);
  TrainOptions o;
  o.epochs = 1;
  o.threads = 1;
  const std::string out = ModelPath() + ".train.pt";
  for (auto _ : state)
    benchmark::DoNotOptimize(TrainPredictor(data, Dataset{}, o, out).epochs.size());
  std::filesystem::remove(out);
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(data.samples.size() * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainEpoch)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace hindsight::learned

BENCHMARK_MAIN();
