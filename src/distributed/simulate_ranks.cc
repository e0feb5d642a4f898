#include "distributed/simulate_ranks.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"
#include "distributed/wire.h"

namespace hindsight {
namespace {

// The two messages a rank sends rank 0: a finished scene, then its summary.
enum Kind : std::uint64_t { kScene = 1, kDone = 2 };

// Rank 0's received scenes, waiting for their turn: at most `capacity`.
class Inbox {
 public:
  explicit Inbox(std::size_t capacity) : capacity_(capacity) {}
  std::vector<char> expected;  ///< per scene: will another rank send it (set before use)

  /// Waits for room; false when stopped.
  bool Put(int index, std::string bytes) {
    std::unique_lock<std::mutex> lock(mutex_);
    room_.wait(lock, [&] { return stopped_ || ready_.size() < capacity_; });
    if (stopped_) return false;
    ready_.emplace_back(index, std::move(bytes));
    filled_.notify_one();
    return true;
  }
  /// The next scene received, in order; rethrows the receiver's error.
  std::pair<int, std::string> Take() {
    std::unique_lock<std::mutex> lock(mutex_);
    filled_.wait(lock, [&] { return error_ || !ready_.empty(); });
    if (ready_.empty()) std::rethrow_exception(error_);
    auto item = std::move(ready_.front());
    ready_.pop_front();
    room_.notify_one();
    return item;
  }
  void Fail(std::exception_ptr error) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::move(error);
    filled_.notify_all();
  }
  void Stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
    room_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable room_, filled_;
  std::deque<std::pair<int, std::string>> ready_;
  std::exception_ptr error_;
  bool stopped_ = false;
};

// The receiving thread. Left by an error on this rank, it may wait for a
// message for ever: it is stopped and let go (it owns what it uses but the
// communicator, which outlives the run's error: hindsight-mpi aborts every
// rank on an error).
struct Receiver {
  std::thread thread;
  std::shared_ptr<Inbox> inbox;
  ~Receiver() {
    if (!thread.joinable()) return;
    inbox->Stop();
    thread.detach();
  }
};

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

  // Rank 0. A thread receives the other ranks' scenes in suite order into a
  // bounded inbox while this rank's workers simulate, so that a rank that
  // finished a scene goes on with its next before rank 0 needs that one. It
  // is this rank's only MPI caller until it is joined: calls stay serialised.
  auto inbox = std::make_shared<Inbox>(static_cast<std::size_t>(std::min(64, 2 * ranks + 2)));
  inbox->expected.assign(static_cast<std::size_t>(suite.scenes), 0);
  for (int j = 0; j < suite.scenes; ++j)  // the others' scenes that are not skipped
    inbox->expected[j] = j % ranks != 0 && !(skip && skip(MakeScenario(suite, j).id));
  Receiver receiver{std::thread([inbox, &comm, ranks] {
                      const std::vector<char>& expected = inbox->expected;
                      for (int j = 0; j < static_cast<int>(expected.size()); ++j) {
                        if (!expected[j]) continue;
                        std::string bytes;
                        try {
                          bytes = comm.Receive(j % ranks);
                        } catch (...) {
                          return inbox->Fail(std::current_exception());
                        }
                        if (!inbox->Put(j, std::move(bytes))) return;  // stopped
                      }
                    }),
                    inbox};

  // Scene `next` is the next to hand to the sink: this rank's own come in
  // order from its runner, the others' from the inbox.
  int next = 0;
  double sink_seconds = 0.0, received_bytes = 0.0;
  using Clock = std::chrono::steady_clock;
  auto hand_over_until = [&](int stop) {
    for (; next < stop; ++next) {
      // A scene no other rank sends is skipped, or this rank's own that
      // never reached its sink below `stop`: skipped too.
      if (inbox->expected[next]) {
        auto [index, bytes] = inbox->Take();
        const auto t0 = Clock::now();  // the wait for the scene is not rank 0's work
        received_bytes += static_cast<double>(bytes.size());
        const int owner = next % ranks;
        WireReader in(bytes, fmt::format("simulate: scene {} from rank {}", next, owner));
        if (index != next || in.U64() != kScene)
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
  receiver.thread.join();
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
