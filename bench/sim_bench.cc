// Closed-loop simulation speed: simulated scene-seconds per wall-second with
// the tree planner and each predictor, one scene per template (20 s each),
// on one thread; and one tree-planner replan on its own.
//
//   build/default/bin/hindsight_sim_bench
//
// Counters: scene_s_per_wall_s (higher is better), ms_per_replan.
#include <benchmark/benchmark.h>

#include <string>

#include "bench/closed_loop_bench.h"
#include "driving/prediction/registry.h"

namespace hindsight {
namespace {

void BM_SimulateScene(benchmark::State& state, const std::string& predictor_spec) {
  bench::SimulateScene(state, *MakePredictorFactory(predictor_spec)());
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
