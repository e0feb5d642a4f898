// The drivers over N in-process ranks: the same tables and the same scenes,
// in the same order, as one process, for every N (uneven splits included).
#include <gtest/gtest.h>

#include <mutex>
#include <set>

#include "distributed/score_ranks.h"
#include "distributed/simulate_ranks.h"
#include "distributed/test/thread_communicator.h"
#include "driving/prediction/registry.h"

namespace hindsight {
namespace {

using testing::RunRanks;

SuiteOptions SmallSuite(int scenes) {
  SuiteOptions suite;
  suite.scenes = scenes;
  suite.duration_s = 2.0;
  return suite;
}

// The logs of a suite, simulated by one process.
std::vector<Deployment> SimulateOnOneProcess(const SuiteOptions& suite,
                                             const std::function<bool(const std::string&)>& skip) {
  std::vector<Deployment> logs;
  SimulateSuite(
      suite, SimulationOptions{}, MakePredictorFactory("cv"), 2, skip,
      [&](SimulationResult&& r) { logs.push_back(std::move(r.log)); }, nullptr);
  return logs;
}

class MemorySource final : public SceneSource {
 public:
  explicit MemorySource(std::vector<Deployment> scenes, bool with_costs)
      : scenes_(std::move(scenes)), with_costs_(with_costs) {}
  std::size_t size() const override { return scenes_.size(); }
  std::string name() const override { return "memory"; }
  Deployment Load(std::size_t i, int) override { return scenes_[i]; }
  std::vector<double> Costs() const override {
    if (!with_costs_) return {};
    std::vector<double> c;
    for (std::size_t i = 0; i < scenes_.size(); ++i) c.push_back(1.0 + static_cast<double>(i % 3));
    return c;
  }

 private:
  std::vector<Deployment> scenes_;
  bool with_costs_;
};

TEST(SimulateAcrossRanksTest, RankZeroGetsEveryScene_InSuiteOrder_BitIdentical) {
  const SuiteOptions suite = SmallSuite(7);
  const std::vector<Deployment> expected = SimulateOnOneProcess(suite, {});
  ASSERT_EQ(expected.size(), 7u);
  for (const int ranks : {1, 2, 3}) {
    std::vector<Deployment> got;
    SuiteSummary summary;
    RunRanks(ranks, [&](Communicator& comm) {
      Progress none("simulate", 7, "scenes", 0);
      const SuiteSummary s = SimulateSuiteAcrossRanks(
          suite, SimulationOptions{}, MakePredictorFactory("cv"), 1, {},
          [&](Deployment&& d) { got.push_back(std::move(d)); }, comm,
          comm.rank() == 0 ? &none : nullptr);
      if (comm.rank() == 0) summary = s;
    });
    ASSERT_EQ(got.size(), expected.size()) << ranks << " ranks";
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_EQ(got[i], expected[i]) << ranks << " " << i;
    EXPECT_EQ(summary.scenes, 7);
    EXPECT_EQ(summary.simulated, 7);
    EXPECT_EQ(summary.skipped, 0);
    EXPECT_DOUBLE_EQ(summary.simulated_seconds, 7 * suite.duration_s);
  }
}

TEST(SimulateAcrossRanksTest, SkippedScenesOnAnyRankAreNotWaitedFor) {
  const SuiteOptions suite = SmallSuite(8);
  // Scenes 1 (rank 1 of 2 and 3), 3 and 6 (rank 0 of 2 and 3) are "stored".
  std::set<std::string> stored{MakeScenario(suite, 1).id, MakeScenario(suite, 3).id,
                               MakeScenario(suite, 6).id};
  auto skip = [&](const std::string& id) { return stored.count(id) > 0; };
  const std::vector<Deployment> expected = SimulateOnOneProcess(suite, skip);
  ASSERT_EQ(expected.size(), 5u);
  for (const int ranks : {2, 3}) {
    std::vector<Deployment> got;
    int skipped = -1;
    RunRanks(ranks, [&](Communicator& comm) {
      const SuiteSummary s = SimulateSuiteAcrossRanks(
          suite, SimulationOptions{}, MakePredictorFactory("cv"), 1, skip,
          [&](Deployment&& d) { got.push_back(std::move(d)); }, comm, nullptr);
      if (comm.rank() == 0) skipped = s.skipped;
    });
    ASSERT_EQ(got.size(), expected.size()) << ranks;
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_EQ(got[i], expected[i]) << ranks << " " << i;
    EXPECT_EQ(skipped, 3);
  }
}

TEST(ScoreAcrossRanksTest, TablesAreBitIdenticalForEveryRankCount) {
  const std::vector<Deployment> scenes = SimulateOnOneProcess(SmallSuite(5), {});
  ScoreOptions options;
  options.keep_steps = true;
  options.threads = 1;
  MemorySource one(scenes, true);
  ScoreTable expected;
  StepTable expected_steps;
  const ScoreSummary single = ScoreScenes(one, options, &expected, &expected_steps, nullptr);
  ASSERT_EQ(expected.scenes.size(), 5u);
  ASSERT_FALSE(expected_steps.scenes.empty());
  for (const bool with_costs : {true, false}) {
    for (const int ranks : {1, 2, 3, 7}) {  // 7 ranks: some score nothing
      ScoreTable table;
      StepTable steps;
      ScoreSummary summary;
      RunRanks(ranks, [&](Communicator& comm) {
        MemorySource source(scenes, with_costs);
        ScoreTable t;
        StepTable st;
        const ScoreSummary s = ScoreScenesAcrossRanks(source, options, comm, &t, &st, false);
        if (comm.rank() == 0) {
          table = std::move(t);
          steps = std::move(st);
          summary = s;
        } else {
          EXPECT_TRUE(t.scenes.empty());
        }
      });
      EXPECT_TRUE(table == expected) << ranks << " ranks";  // NaN == NaN, bits otherwise
      EXPECT_EQ(steps.scenes, expected_steps.scenes);
      EXPECT_EQ(steps.replan, expected_steps.replan);
      EXPECT_EQ(steps.step, expected_steps.step);
      ASSERT_EQ(steps.values.size(), expected_steps.values.size());
      for (std::size_t i = 0; i < steps.values.size(); ++i) {
        const double a = steps.values[i], b = expected_steps.values[i];
        EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << i;
      }
      EXPECT_EQ(summary.evaluations, single.evaluations);
      EXPECT_EQ(summary.scenes, 5u);
    }
  }
}

}  // namespace
}  // namespace hindsight
