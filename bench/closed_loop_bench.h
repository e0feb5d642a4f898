// The closed-loop scene benchmark shared by sim_bench (cv, idm) and
// learned_bench (the learned predictor): one 20 s scene of the default suite
// per iteration. Counters: scene_s_per_wall_s, ms_per_replan.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>

#include "driving/prediction/predictor.h"
#include "driving/scenarios/scenarios.h"
#include "driving/sim/closed_loop.h"

namespace hindsight::bench {

/// Simulates scene state.range(0) of the default suite with `predictor`.
inline void SimulateScene(benchmark::State& state, const Predictor& predictor) {
  SuiteOptions suite;
  suite.scenes = 6;
  const Scenario scenario = MakeScenario(suite, static_cast<int>(state.range(0)));
  double scene_s = 0.0, planner_s = 0.0;
  int replans = 0;
  for (auto _ : state) {
    const SimulationResult r = SimulateScenario(scenario, predictor);
    benchmark::DoNotOptimize(r.log.replans.data());
    scene_s += scenario.duration_s;
    planner_s += r.planner_seconds;
    replans += r.planner_calls;
  }
  state.SetLabel(scenario.template_name);
  state.counters["scene_s_per_wall_s"] = benchmark::Counter(scene_s, benchmark::Counter::kIsRate);
  state.counters["ms_per_replan"] = 1e3 * planner_s / std::max(1, replans);
}

}  // namespace hindsight::bench
