// Scoring throughput: evaluations (one candidate against one human at one
// step) per second, on one thread and on all, over a synthetic store of the
// issue's size: 96 scenes x 40 replans x 100 candidates x 30 steps x 12
// humans (1.38e8 evaluations). The store is generated once with the example
// generator (HINDSIGHT_BENCH_STORE names it; default /tmp/hindsight_bench.db)
// and reused. Reported counters: evals/s, evals/s/thread, peak RSS (MiB).
//
//   build/default/bin/hindsight_score_bench --benchmark_min_time=1
//
// Also: the tpp reward on one replan and the lane query, the inner loops.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "driving/example/example_dataset.h"
#include "driving/io/scene_sources.h"
#include "driving/io/store.h"
#include "driving/reward/simd.h"
#include "driving/reward/tpp.h"
#include "driving/scoring/scorer.h"

namespace hindsight {
namespace {

ExampleOptions BenchOptions() {
  ExampleOptions o;
  o.scenes = 96;
  o.duration_s = 19.9;  // 200 steps: 40 replans at 0.5 s
  o.candidates = 100;
  o.horizon = 30;
  o.humans = 12;
  return o;
}

const std::string& BenchStore() {
  static const std::string path = [] {
    const char* env = std::getenv("HINDSIGHT_BENCH_STORE");
    const std::string p = env ? env : "/tmp/hindsight_bench.db";
    auto store = DeploymentStore::Open(p, DeploymentStore::Mode::kCreate);
    const ExampleOptions o = BenchOptions();
    for (int i = 0; i < o.scenes; ++i)
      if (!store.Has(ExampleSceneId(i))) store.Put(MakeExampleScene(o, i));
    return p;
  }();
  return path;
}

double PeakRssMiB() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// Whole store: open, load every scene, score, build the table.
void BM_ScoreStore(benchmark::State& state) {
  const std::string& path = BenchStore();
  ScoreOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  std::uint64_t evaluations = 0;
  for (auto _ : state) {
    auto source = OpenSceneSource({path});
    ScoreTable table;
    const ScoreSummary s = ScoreScenes(*source, opt, &table, nullptr, nullptr);
    evaluations += s.evaluations;
    benchmark::DoNotOptimize(table.values.data());
  }
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
  state.counters["evals/s/thread"] =
      benchmark::Counter(static_cast<double>(evaluations) / static_cast<double>(opt.threads),
                         benchmark::Counter::kIsRate);
  state.counters["peak_rss_MiB"] = PeakRssMiB();
}
BENCHMARK(BM_ScoreStore)
    ->Arg(1)
    ->Arg(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The tpp reward of one replan (100 candidates, 12 humans, 30 steps) at each
// precision: /precision:0 float32 (/isa: 0 scalar, 1 AVX2, 2 AVX-512),
// 1 float64, 2 the reference (docs/method.md §4.2).
void BM_TppReplan(benchmark::State& state) {
  static const Deployment d = MakeExampleScene(BenchOptions(), 1);
  const Replan& r = d.replans[10];
  const LaneLocator lanes(d.map);
  std::vector<AgentFuture> others;
  for (std::size_t j = 1; j < d.agents.size(); ++j) {
    AgentFuture& f = others.emplace_back();
    f.size = d.agents[j].size;
    d.agents[j].Window(r.step + 1, r.horizon, &f.states, &f.observed);
  }
  const RewardContext ctx{
      d.agents[0].rows[r.step], d.agents[0].size, d.dt_s, r.horizon, others, &lanes};
  TppReward reward{TppParams{}};
  std::vector<double> out(r.num_candidates);
  const auto precision = static_cast<RewardPrecision>(state.range(0));
  const auto isa = static_cast<SimdIsa>(state.range(1));
  if (!SimdIsaAvailable(isa)) {
    state.SkipWithError("this CPU cannot run that instruction set");
    return;
  }
  ForceSimdIsa(isa);
  for (auto _ : state) {
    reward.EvaluateAt(precision, ctx, r.candidates, out);
    benchmark::DoNotOptimize(out.data());
  }
  ForceSimdIsa(std::nullopt);
  state.counters["evals/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * r.num_candidates * r.horizon * others.size(),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TppReplan)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 0})
    ->Args({2, 0})
    ->ArgNames({"precision", "isa"});

}  // namespace
}  // namespace hindsight

BENCHMARK_MAIN();
