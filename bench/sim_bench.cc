// Closed-loop simulation speed: simulated scene-seconds per wall-second with
// the tree planner and each predictor, one scene per template (20 s each),
// on one thread; and one tree-planner replan on its own.
//
//   build/default/bin/hindsight_sim_bench
//
// Counters: scene_s_per_wall_s (higher is better), ms_per_replan.
#include <benchmark/benchmark.h>

#include <string>

#include "prediction/registry.h"
#include "scenarios/scenarios.h"
#include "sim/closed_loop.h"

namespace hindsight {
namespace {

void BM_SimulateScene(benchmark::State& state, const std::string& predictor_spec) {
  const auto predictor = MakePredictorFactory(predictor_spec)();
  SuiteOptions suite;
  suite.scenes = 6;
  const int index = static_cast<int>(state.range(0));
  const Scenario scenario = MakeScenario(suite, index);
  double scene_s = 0.0, planner_s = 0.0;
  int replans = 0;
  for (auto _ : state) {
    const SimulationResult r = SimulateScenario(scenario, *predictor);
    benchmark::DoNotOptimize(r.log.replans.data());
    scene_s += scenario.duration_s;
    planner_s += r.planner_seconds;
    replans += r.planner_calls;
  }
  state.SetLabel(scenario.template_name);
  state.counters["scene_s_per_wall_s"] = benchmark::Counter(scene_s, benchmark::Counter::kIsRate);
  state.counters["ms_per_replan"] = 1e3 * planner_s / std::max(1, replans);
}

BENCHMARK_CAPTURE(BM_SimulateScene, cv, std::string("cv"))
    ->DenseRange(0, 5)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_SimulateScene, idm, std::string("idm"))
    ->DenseRange(0, 5)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace hindsight

BENCHMARK_MAIN();
