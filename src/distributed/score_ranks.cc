#include "distributed/score_ranks.h"

#include <fmt/format.h>

#include <chrono>
#include <memory>

#include "core/error.h"
#include "distributed/partition.h"
#include "distributed/wire.h"

namespace hindsight {
namespace {

// Scenes [begin, end) of another source, under its name (the table's
// params.source stays the name of everything that was scored).
class BlockSource final : public SceneSource {
 public:
  BlockSource(SceneSource& all, std::size_t begin, std::size_t end)
      : all_(all), begin_(begin), end_(end) {}
  std::size_t size() const override { return end_ - begin_; }
  std::string name() const override { return all_.name(); }
  Deployment Load(std::size_t index, int worker) override {
    return all_.Load(begin_ + index, worker);
  }
  std::string Origin(std::size_t index) const override { return all_.Origin(begin_ + index); }
  void SetWorkers(int workers) override { all_.SetWorkers(workers); }

 private:
  SceneSource& all_;
  std::size_t begin_, end_;
};

void WriteRows(const ScoreTable& table, const StepTable& steps, std::uint64_t evaluations,
               WireWriter* out) {
  out->U64(evaluations);
  out->U64(table.scenes.size());
  for (const std::string& s : table.scenes) out->Text(s);
  out->F64s(table.values);
  out->U64(steps.scenes.size());
  for (std::size_t i = 0; i < steps.scenes.size(); ++i) {
    out->Text(steps.scenes[i]);
    out->I64(steps.replan[i]);
    out->I64(steps.step[i]);
  }
  out->F64s(steps.values);
}

// Appends the rows rank `from` sent to `table` / `steps`; returns its evaluations.
std::uint64_t AppendRows(const std::string& bytes, int from, ScoreTable* table, StepTable* steps) {
  WireReader in(bytes, fmt::format("score: the rows of rank {}", from));
  const std::uint64_t evaluations = in.U64();
  const std::size_t scenes = in.Count(8);
  for (std::size_t i = 0; i < scenes; ++i) table->scenes.push_back(in.Text());
  const std::vector<double> values = in.F64s();
  if (values.size() != scenes * table->columns.size())
    ThrowInvalid("score: rank {} sent {} values for {} scenes of {} columns", from, values.size(),
                 scenes, table->columns.size());
  table->values.insert(table->values.end(), values.begin(), values.end());
  const std::size_t rows = in.Count(24);
  for (std::size_t i = 0; i < rows; ++i) {
    std::string scene = in.Text();
    const std::int64_t replan = in.I64();
    const std::int64_t step = in.I64();
    if (steps != nullptr) {
      steps->scenes.push_back(std::move(scene));
      steps->replan.push_back(static_cast<int>(replan));
      steps->step.push_back(step);
    }
  }
  const std::vector<double> step_values = in.F64s();
  if (steps != nullptr) {
    if (step_values.size() != rows * steps->columns.size())
      ThrowInvalid("score: rank {} sent {} step values for {} replans of {} columns", from,
                   step_values.size(), rows, steps->columns.size());
    steps->values.insert(steps->values.end(), step_values.begin(), step_values.end());
  }
  in.Finish();
  return evaluations;
}

}  // namespace

ScoreSummary ScoreScenesAcrossRanks(SceneSource& source, const ScoreOptions& options,
                                    Communicator& comm, ScoreTable* table, StepTable* steps,
                                    bool progress) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> costs = source.Costs();
  if (costs.size() != source.size()) costs.assign(source.size(), 1.0);
  const std::vector<std::size_t> bounds = SplitByCost(costs, comm.size());
  const int me = comm.rank();
  BlockSource block(source, bounds[me], bounds[me + 1]);
  std::unique_ptr<Progress> shown;
  if (progress && me == 0)
    shown = std::make_unique<Progress>(
        comm.size() > 1 ? fmt::format("score (rank 0 of {})", comm.size()) : "score", block.size(),
        "scenes");
  ScoreTable mine;
  StepTable my_steps;
  ScoreSummary summary = ScoreScenes(block, options, &mine, &my_steps, shown.get());
  if (me != 0) {
    WireWriter out;
    WriteRows(mine, my_steps, summary.evaluations, &out);
    comm.Send(0, out.bytes());
    return summary;
  }
  *table = std::move(mine);
  const bool keep_steps = options.keep_steps && steps != nullptr;
  if (keep_steps) *steps = std::move(my_steps);
  for (int r = 1; r < comm.size(); ++r)
    summary.evaluations += AppendRows(comm.Receive(r), r, table, keep_steps ? steps : nullptr);
  summary.scenes = table->scenes.size();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hindsight
