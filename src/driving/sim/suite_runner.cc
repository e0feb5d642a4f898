#include "driving/sim/suite_runner.h"

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"

namespace hindsight {

SuiteSummary SimulateSuite(const SuiteOptions& suite, const SimulationOptions& options,
                           const PredictorFactory& factory, int threads,
                           const std::function<bool(const std::string& id)>& skip,
                           const std::function<void(SimulationResult&& result)>& sink,
                           Progress* progress, int part, int parts) {
  if (std::string e = suite.Validate(); !e.empty()) ThrowInvalid("suite options: {}", e);
  if (parts < 1 || part < 0 || part >= parts)
    ThrowInvalid("part {} of {}: must have 0 <= part < parts", part, parts);
  if (std::string e = options.ValidateFor(suite.dt_s); !e.empty())
    ThrowInvalid("simulation options: {}", e);
  const auto start = std::chrono::steady_clock::now();
  SuiteSummary summary;
  // This part's scenes: part, part + parts, ... (all of them for one part).
  const int count = suite.scenes > part ? (suite.scenes - part + parts - 1) / parts : 0;
  summary.scenes = count;
  summary.threads = ResolveThreadCount(threads);
  if (summary.threads > count) summary.threads = std::max(1, count);

  std::vector<std::unique_ptr<Predictor>> predictors(summary.threads);
  for (auto& p : predictors) p = factory();

  // Finished scenes wait here until every earlier one has been handed over.
  std::mutex mutex;
  std::map<int, std::optional<SimulationResult>> done;  // by k; nullopt: skipped or failed
  int next_to_sink = 0;
  bool sink_failed = false;
  auto flush = [&](std::unique_lock<std::mutex>& lock) {
    while (!sink_failed && !done.empty() && done.begin()->first == next_to_sink) {
      auto node = done.extract(done.begin());
      ++next_to_sink;
      if (node.mapped()) {
        try {
          sink(std::move(*node.mapped()));
        } catch (...) {
          sink_failed = true;
          throw;
        }
      }
    }
    (void)lock;
  };

  ParallelFor(static_cast<std::size_t>(count), summary.threads, [&](std::size_t index, int worker) {
    const int k = static_cast<int>(index);  // k-th of this part's scenes
    const int i = part + k * parts;         // its index in the suite
    std::optional<SimulationResult> result;
    bool skipped = false;
    try {
      const Scenario scenario = MakeScenario(suite, i);
      skipped = skip && skip(scenario.id);
      if (!skipped) {
        result = SimulateScenario(scenario, *predictors[worker], options);
        result->suite_index = i;
      }
    } catch (...) {
      std::unique_lock<std::mutex> lock(mutex);
      sink_failed = true;  // later scenes must not land after a gap
      throw;
    }
    std::unique_lock<std::mutex> lock(mutex);
    if (skipped) {
      ++summary.skipped;
    } else {
      ++summary.simulated;
      summary.simulated_seconds += suite.duration_s;
      summary.planner_seconds += result->planner_seconds;
    }
    done.emplace(k, std::move(result));
    flush(lock);
    if (progress != nullptr) progress->Advance();
  });
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hindsight
