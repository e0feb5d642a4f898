// `hindsight score`, `mine`, `compare`: the metrics over logs, and their failure sets.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "apps/hindsight/cli.h"
#include "apps/hindsight/run.h"
#include "core/error.h"
#include "core/progress.h"
#include "distributed/score_ranks.h"
#include "driving/io/scene_sources.h"
#include "driving/io/score_files.h"
#include "driving/reward/simd.h"
#include "driving/scoring/scorer.h"
#include "metrics/failure_sets.h"
#include "metrics/score_table.h"
#include "storage/failure_list.h"

namespace hindsight::cli {
namespace {

// Runs `f` on the score table read from `path`; its InvalidInput errors
// (e.g. a missing column) name the file.
template <typename F>
auto OnTable(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", path, e.what()));
  }
}

// The options `mine` and `compare` share: the score table, --top, --aggregate.
void AddScoresInput(CLI::App* cmd, std::string* scores, std::string* top, std::string* aggregate) {
  cmd->add_option("scores", *scores, "Score table from `hindsight score --out`")->required();
  cmd->add_option("--top", *top, "Fraction in (0, 1) or count >= 1")->capture_default_str();
  cmd->add_option("--aggregate", *aggregate, "mean (AvgReg) or worst (WstReg)")
      ->check(CLI::IsMember({"mean", "worst"}))
      ->capture_default_str();
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> inputs;
    std::string metrics = "grm,rm,ade,fde,trfd";
    ScoreOptions options;
    std::string out, steps;
    bool quiet = false;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "score",
      "Score every scene: for each replan, the candidates' rewards against what the humans\n"
      "really did give canonical regret (RM) and generalized regret (GRM, Luce-Shepard with\n"
      "rationality beta); ADE/FDE (most-likely mode and min over the k most probable) and TRFD\n"
      "as baselines. Per-scene aggregates: _avg = mean over replans (AvgReg), _wst = worst.");
  cmd->add_option("inputs", args->inputs, "Stores (.db) and/or JSON / JSON Lines files")
      ->required();
  cmd->add_option("--metrics", args->metrics,
                  "Subset of grm,rm,ade,fde,trfd (or all); ade also gives minADE_k, fde minFDE_k")
      ->capture_default_str();
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags.Bind("--beta", &args->options.beta, "beta", "GRM rationality beta (>= 0)")
      ->capture_default_str();
  flags.Bind("--min-k", &args->options.min_k, "min_k", "k of minADE_k / minFDE_k")
      ->capture_default_str();
  flags.Bind("--trfd-p", &args->options.trfd_p, "trfd_p", "TRFD quantile p: flag when q > 1 - p")
      ->capture_default_str();
  flags.Bind("--threads", &args->options.threads, "threads", "Worker threads (0 = all cores)")
      ->capture_default_str();
  AddPrecisionFlags(cmd, &args->options.precision);
  cmd->add_flag("--closed-loop", args->options.closed_loop,
                "Also the scene's closed-loop measures as columns: collision_cost,\n"
                "frames_in_collision, collision_severity, off_road_frames, progress_m,\n"
                "min_separation_m (empty / NaN where the log has none)");
  cmd->add_option("--out", args->out, "Write the per-scene table: scores.csv or scores.json");
  cmd->add_option("--steps", args->steps, "Also write the per-replan table: steps.csv or .json");
  cmd->add_flag("--quiet", args->quiet, "Do not print the table");
  cmd->callback([args] {
    ScoreOptions opt = args->options;
    opt.metrics = ParseOption([&] { return MetricSet::Parse(args->metrics); });
    opt.keep_steps = !args->steps.empty();
    args->flags.Check("score: ", opt.Validate());
    std::string rewards = RewardPrecisionName(opt.precision);
    if (opt.precision == RewardPrecision::kFloat32)  // HINDSIGHT_SIMD checked before any work
      rewards += fmt::format(" {}", SimdIsaName(ParseOption([] { return ActiveSimdIsa(); })));
    CheckOutputExtension("--out", args->out, {".csv", ".json"});
    CheckOutputExtension("--steps", args->steps, {".csv", ".json"});
    // Across ranks (mpirun), every rank opens the inputs itself, stores
    // without locks (a shared file system), and scores its block; rank 0
    // gathers the rows and alone writes and prints.
    Communicator& ranks = World();
    auto source = OpenSceneSource(args->inputs, /*immutable=*/ranks.size() > 1);
    ScoreTable table;
    StepTable steps;
    const ScoreSummary s =
        ScoreScenesAcrossRanks(*source, opt, ranks, &table, &steps, /*progress=*/true);
    if (ranks.rank() != 0) return;
    if (!args->out.empty()) WriteScoreTable(table, args->out);
    if (!args->steps.empty()) WriteStepTable(steps, table.params, args->steps);
    if (!args->quiet) {
      std::vector<std::string> header{"scene"};
      header.insert(header.end(), table.columns.begin(), table.columns.end());
      std::vector<std::vector<std::string>> rows;
      for (std::size_t i = 0; i < table.scenes.size(); ++i) {
        std::vector<std::string> row{table.scenes[i]};
        for (std::size_t c = 0; c < table.columns.size(); ++c) {
          const std::string& name = table.columns[c];
          const bool integer = name == columns::kReplans || name == columns::kTrfdFlag ||
                               name == columns::kFramesInCollision ||
                               name == columns::kOffRoadFrames;
          row.push_back(Cell(table.at(i, c), integer ? 0 : 4));
        }
        rows.push_back(std::move(row));
      }
      PrintTable(header, rows);
    }
    const double rate = s.seconds > 0 ? static_cast<double>(s.evaluations) / s.seconds : 0.0;
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    std::fprintf(stderr,
                 "score: %zu scenes, %.3g evaluations (candidate x human x step) in %.2f s on %s"
                 "%d threads (rewards %s): %.3g evaluations/s; peak memory %.1f MiB%s%s\n",
                 s.scenes, static_cast<double>(s.evaluations), s.seconds,
                 ranks.size() > 1 ? fmt::format("{} ranks x ", ranks.size()).c_str() : "",
                 s.threads, rewards.c_str(), rate, usage.ru_maxrss / 1024.0,
                 args->out.empty() ? "" : "; table in ", args->out.c_str());
  });
}

void AddMineCommand(CLI::App& app) {
  struct Args {
    std::string scores, metric = "grm", top = "0.2", aggregate = "mean", out;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "mine",
      "The failure set: the scenes with the highest score of a metric (ties by scene id).\n"
      "--top F (0 < F < 1) takes ceil(F x N) scenes, --top N (an integer) takes N.\n"
      "Scenes where the metric has no value (e.g. ADE without predictions) are never mined.");
  AddScoresInput(cmd, &args->scores, &args->top, &args->aggregate);
  cmd->add_option("--metric", args->metric, "grm, rm, ade, fde, minade, minfde or trfd")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Write the mined scene ids, one per line");
  cmd->callback([args] {
    const TopSpec top = ParseOption([&] { return TopSpec::Parse(args->top); });
    const Aggregate aggregate =
        ParseFlag("--aggregate", [&] { return ParseAggregate(args->aggregate); });
    ParseFlag("--metric", [&] { return RankingColumn(args->metric, aggregate); });
    const ScoreTable t = ReadScoreTable(args->scores);
    const MineResult mined =
        OnTable(args->scores, [&] { return MineTable(t, args->metric, top, aggregate); });
    std::vector<std::vector<std::string>> rows;
    for (std::size_t r = 0; r < mined.scenes.size(); ++r) {
      const MinedScene& m = mined.scenes[r];
      rows.push_back({fmt::format("{}", r + 1), t.scenes[m.index], Cell(m.score)});
    }
    PrintTable({"rank", "scene", mined.column}, rows);
    std::fprintf(stderr, "mine: %zu of %zu scored scenes by %s (--top %s)\n", mined.scenes.size(),
                 mined.num_scored, mined.column.c_str(), args->top.c_str());
    if (!args->out.empty()) {
      std::vector<std::string> ids;
      for (const MinedScene& m : mined.scenes) ids.push_back(t.scenes[m.index]);
      WriteFailureList(args->out, ids);
    }
  });
}

void AddCompareCommand(CLI::App& app) {
  struct Args {
    std::string scores, top = "0.2", aggregate = "mean", metrics;
    std::vector<std::string> only;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "compare",
      "Compare metrics: the overlap |A n B| / |A| of their failure sets (row A, column B) and\n"
      "the Spearman rank correlation of their scene scores. Ranking metrics take their --top\n"
      "scenes; TRFD's set is the scenes it flags (it labels, it does not rank).");
  AddScoresInput(cmd, &args->scores, &args->top, &args->aggregate);
  cmd->add_option("--metrics", args->metrics,
                  "Which metrics (default: every one the table has, of grm,rm,ade,fde,minade,"
                  "minfde,trfd)");
  cmd->add_option("--only", args->only,
                  "Also list the scenes in one failure set and none of some others: A-B[-C...]\n"
                  "(e.g. grm-rm, rm-grm, ade-grm-rm); repeatable")
      ->expected(1)
      ->take_all();
  cmd->callback([args] {
    const TopSpec top = ParseOption([&] { return TopSpec::Parse(args->top); });
    const Aggregate aggregate =
        ParseFlag("--aggregate", [&] { return ParseAggregate(args->aggregate); });
    std::vector<std::string> metrics =
        ParseFlag("--metrics", [&] { return ParseMetricList(args->metrics); });
    const ScoreTable t = ReadScoreTable(args->scores);
    if (args->metrics.empty()) metrics = AvailableMetrics(t, aggregate);
    if (metrics.empty()) ThrowInvalid("compare: {}: no metric columns to compare", args->scores);
    // --only A-B[-C...]: checked against the compared metrics before any output.
    std::vector<std::pair<std::string, std::vector<std::size_t>>> only;
    for (const std::string& spec : args->only)
      only.emplace_back(spec,
                        ParseFlag("compare: --only", [&] { return ParseOnlySpec(spec, metrics); }));
    const std::vector<FailureSet> sets =
        OnTable(args->scores, [&] { return BuildFailureSets(t, metrics, top, aggregate); });
    const CorrelationMatrix spearman =
        OnTable(args->scores, [&] { return RankCorrelationMatrix(t, metrics, aggregate); });
    const OverlapMatrix overlap = ComputeOverlapMatrix(sets);
    std::printf("Failure sets (%zu scenes; --top %s, aggregate %s; trfd = flagged scenes)\n",
                t.scenes.size(), args->top.c_str(), args->aggregate.c_str());
    std::vector<std::vector<std::string>> size_rows;
    for (const auto& s : sets) size_rows.push_back({s.name, fmt::format("{}", s.scenes.size())});
    PrintTable({"metric", "scenes"}, size_rows);
    std::printf("\nOverlap |row n col| / |row|\n");
    std::vector<std::string> header{"metric"};
    header.insert(header.end(), metrics.begin(), metrics.end());
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      std::vector<std::string> row{metrics[i]};
      for (std::size_t j = 0; j < metrics.size(); ++j) row.push_back(Cell(overlap.at(i, j), 2));
      rows.push_back(std::move(row));
    }
    PrintTable(header, rows);
    std::printf("\nSpearman rank correlation of scene scores (trfd: max q)\n");
    rows.clear();
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      std::vector<std::string> row{metrics[i]};
      for (std::size_t j = 0; j < metrics.size(); ++j) row.push_back(Cell(spearman.at(i, j), 2));
      rows.push_back(std::move(row));
    }
    PrintTable(header, rows);
    if (!only.empty()) std::printf("\nScenes in one failure set and not the others\n");
    for (const auto& [spec, picked] : only) {
      std::vector<FailureSet> others;
      for (std::size_t i = 1; i < picked.size(); ++i) others.push_back(sets[picked[i]]);
      std::vector<std::string> ids;
      for (const std::size_t scene : OnlyIn(sets[picked[0]], others))
        ids.push_back(t.scenes[scene]);
      std::printf("%s (%zu): %s\n", spec.c_str(), ids.size(),
                  fmt::format("{}", fmt::join(ids, " ")).c_str());
    }
  });
}

}  // namespace hindsight::cli
