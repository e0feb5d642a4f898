#include "distributed/simulate_ranks.h"

#include <fmt/format.h>

#include <chrono>
#include <utility>

#include "core/error.h"
#include "distributed/wire.h"

namespace hindsight {
namespace {

// The two messages a rank sends rank 0: a finished scene, then its summary.
enum Kind : std::uint64_t { kScene = 1, kDone = 2 };

}  // namespace

SuiteSummary SimulateSuiteAcrossRanks(const SuiteOptions& suite, const SimulationOptions& options,
                                      const PredictorFactory& factory, int threads,
                                      const std::function<bool(const std::string& id)>& skip,
                                      const std::function<void(Deployment&& log)>& sink,
                                      Communicator& comm, Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const int me = comm.rank(), ranks = comm.size();
  if (me != 0) {
    const SuiteSummary mine = SimulateSuite(
        suite, options, factory, threads, skip,
        [&](SimulationResult&& r) {
          WireWriter out;
          out.U64(kScene);
          WriteDeployment(r.log, &out);
          comm.Send(0, out.bytes());
        },
        nullptr, me, ranks);
    WireWriter out;
    out.U64(kDone);
    out.I64(mine.simulated), out.I64(mine.skipped);
    out.F64(mine.simulated_seconds), out.F64(mine.planner_seconds);
    comm.Send(0, out.bytes());
    return mine;
  }

  // Rank 0: scene `next` is the next to hand to the sink. Its own scenes come
  // in order from its own runner; the others' are received, in order, from
  // their ranks (messages between two ranks keep their order).
  int next = 0;
  double sink_seconds = 0.0, received_bytes = 0.0;
  using Clock = std::chrono::steady_clock;
  auto hand_over_until = [&](int stop) {
    for (; next < stop; ++next) {
      const int owner = next % ranks;
      // Rank 0's own scenes below `stop` that never reached the sink were skipped.
      const bool skipped = owner == 0 || (skip && skip(MakeScenario(suite, next).id));
      if (!skipped) {
        const std::string bytes = comm.Receive(owner);
        const auto t0 = Clock::now();  // the wait for the scene is not rank 0's work
        received_bytes += static_cast<double>(bytes.size());
        WireReader in(bytes, fmt::format("simulate: scene {} from rank {}", next, owner));
        if (in.U64() != kScene)
          ThrowInvalid("simulate: rank {} sent no scene where scene {} was due", owner, next);
        Deployment log = ReadDeployment(&in);
        in.Finish();
        sink(std::move(log));
        sink_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      }
      if (progress != nullptr) progress->Advance();
    }
  };
  SuiteSummary total = SimulateSuite(
      suite, options, factory, threads, skip,
      [&](SimulationResult&& r) {
        hand_over_until(r.suite_index);
        const auto t0 = Clock::now();
        sink(std::move(r.log));
        sink_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        if (progress != nullptr) progress->Advance();
        next = r.suite_index + 1;
      },
      nullptr, 0, ranks);
  hand_over_until(suite.scenes);
  total.scenes = suite.scenes;
  for (int r = 1; r < ranks; ++r) {
    const std::string bytes = comm.Receive(r);
    WireReader in(bytes, fmt::format("simulate: the summary of rank {}", r));
    if (in.U64() != kDone) ThrowInvalid("simulate: rank {} sent a scene no one expected", r);
    total.simulated += static_cast<int>(in.I64());
    total.skipped += static_cast<int>(in.I64());
    total.simulated_seconds += in.F64();
    total.planner_seconds += in.F64();
    in.Finish();
  }
  total.sink_seconds = sink_seconds;
  total.received_bytes = received_bytes;
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return total;
}

}  // namespace hindsight
