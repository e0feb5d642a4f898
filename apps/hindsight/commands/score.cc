// `hindsight score`, `mine`, `mine-check`, `compare`: the metrics over logs, and their
// failure sets.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "apps/hindsight/cli.h"
#include "apps/hindsight/run.h"
#include "core/error.h"
#include "core/progress.h"
#include "distributed/score_ranks.h"
#include "driving/io/fdr_file.h"
#include "driving/io/scene_sources.h"
#include "driving/io/score_files.h"
#include "driving/reward/simd.h"
#include "driving/scoring/scorer.h"
#include "metrics/conformal.h"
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
    std::string reference, fdr, pvalues;
    bool by_template = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "mine",
      "The failure set: the scenes with the highest score of a metric (ties by scene id).\n"
      "--top F (0 < F < 1) takes ceil(F x N) scenes, --top N (an integer) takes N.\n"
      "--reference REF --fdr Q instead: each scene's conformal p-value against the reference\n"
      "scenes' scores (a suite where prediction is as good as it gets, e.g. simulate --behavior\n"
      "source) and the scenes Benjamini-Hochberg flags at false-discovery rate Q (docs/fdr.md).\n"
      "Scenes where the metric has no value (e.g. ADE without predictions) are never mined.");
  AddScoresInput(cmd, &args->scores, &args->top, &args->aggregate);
  cmd->add_option("--metric", args->metric, "grm, rm, ade, fde, minade, minfde or trfd")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Write the mined scene ids, one per line");
  auto* reference = cmd->add_option(
      "--reference", args->reference,
      "Score table of the reference scenes (score --out), scored with the same options");
  auto* fdr = cmd->add_option("--fdr", args->fdr,
                              "False-discovery rate in (0, 1): flag by conformal p-value and BH");
  auto* pvalues = cmd->add_option(
      "--pvalues", args->pvalues,
      "With --fdr: write every scene's score, p, bh_threshold, flagged, q_value (.csv)");
  auto* by_template = cmd->add_flag(
      "--by-template", args->by_template,
      "With --fdr: each scene against the reference scenes of its own template (the scene id\n"
      "without its -<index>): stratified p-values, valid whatever the template mix");
  by_template->needs(fdr);
  fdr->needs(reference);
  reference->needs(fdr);
  pvalues->needs(fdr);
  fdr->excludes(cmd->get_option("--top"));
  cmd->callback([args, fdr] {
    const Aggregate aggregate =
        ParseFlag("--aggregate", [&] { return ParseAggregate(args->aggregate); });
    ParseFlag("--metric", [&] { return RankingColumn(args->metric, aggregate); });
    std::vector<std::string> ids;
    if (fdr->count() > 0) {
      FdrOptions options;
      options.q = ParseFlag("--fdr", [&] { return ParseFdrLevel(args->fdr); });
      options.metric = args->metric;
      options.aggregate = aggregate;
      options.by_group = args->by_template;
      CheckOutputExtension("--pvalues", args->pvalues, {".csv"});
      const ScoreTable t = ReadScoreTable(args->scores);
      const ScoreTable ref = ReadScoreTable(args->reference);
      const FdrResult r = OnTable(fmt::format("{} against {}", args->scores, args->reference),
                                  [&] { return MineFdr(t, ref, options); });
      std::vector<std::vector<std::string>> rows;
      for (std::size_t rank = 0; rank < r.flagged.size(); ++rank) {
        const FdrScene& s = r.scenes[r.flagged[rank]];
        rows.push_back({fmt::format("{}", rank + 1), t.scenes[s.index], Cell(s.score), Cell(s.p, 6),
                        Cell(s.adjusted, 4)});
      }
      PrintTable({"rank", "scene", r.column, "p", "q_value"}, rows);
      if (!r.warning.empty()) std::fprintf(stderr, "mine: warning: %s\n", r.warning.c_str());
      std::string cutoff = "nothing flagged";
      if (r.k > 0 && r.groups > 0)
        cutoff = fmt::format("p <= {:.4g}; the score threshold differs by template", r.p_cutoff);
      else if (r.k > 0)
        cutoff = fmt::format("p <= {:.4g}, i.e. {} > {:.4g}", r.p_cutoff, r.column, r.score_cutoff);
      std::string left_out;
      if (r.groups > 0)
        left_out +=
            fmt::format("; each scene against the reference scenes of its template ({})", r.groups);
      if (r.unscored > 0)
        left_out += fmt::format("; {} scene{} without a {} value, never flagged", r.unscored,
                                r.unscored == 1 ? "" : "s", r.column);
      if (r.reference_unscored > 0)
        left_out += fmt::format("; {} reference scene{} without a value left out",
                                r.reference_unscored, r.reference_unscored == 1 ? "" : "s");
      std::fprintf(stderr,
                   "mine: BH at q = %g flags %zu of m = %zu scenes by %s against n_ref = %zu "
                   "reference scenes (%s)%s\n",
                   r.q, r.k, r.m, r.column.c_str(), r.n_ref, cutoff.c_str(), left_out.c_str());
      if (!args->pvalues.empty())
        WriteFdrFile(MakeFdrFile(t, r, args->scores, args->reference), args->pvalues);
      for (const std::size_t i : r.flagged) ids.push_back(t.scenes[i]);
    } else {
      const TopSpec top = ParseOption([&] { return TopSpec::Parse(args->top); });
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
      for (const MinedScene& m : mined.scenes) ids.push_back(t.scenes[m.index]);
    }
    if (!args->out.empty()) WriteFailureList(args->out, ids);
  });
}

void AddMineCheckCommand(CLI::App& app) {
  struct Args {
    std::string pool, deployment, metric = "grm", aggregate = "mean", top = "20";
    std::vector<double> q = {0.05, 0.1, 0.2};
    std::vector<std::size_t> planted = {5, 10, 20};
    FdrCheckOptions options;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "mine-check",
      "Check mine --reference --fdr on real scores (docs/fdr.md): draw --splits random\n"
      "reference/test splits of one pool of reference scenes (e.g. simulate --behavior source,\n"
      "then score) and report (1) under the global null, the fraction of splits with any scene\n"
      "flagged against q plus its binomial 95 % margin; (2) with --plant deployment scenes mixed\n"
      "into each test set, how many BH finds and the realised false-discovery proportion; (3) the\n"
      "deployment table against the whole pool next to mine --top.");
  cmd->add_option("pool", args->pool, "Score table of the reference pool (score --out)")
      ->required();
  cmd->add_option("--deployment", args->deployment,
                  "Score table of the deployment suite: planted scenes and section (3)")
      ->required();
  cmd->add_option("--metric", args->metric, "grm, rm, ade, fde, minade, minfde or trfd")
      ->capture_default_str();
  cmd->add_option("--aggregate", args->aggregate, "mean (AvgReg) or worst (WstReg)")
      ->check(CLI::IsMember({"mean", "worst"}))
      ->capture_default_str();
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags.Bind("--fdr", &args->q, "q", "False-discovery rates, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  flags.Bind("--splits", &args->options.splits, "splits", "Random reference/test splits")
      ->capture_default_str();
  flags.Bind("--test", &args->options.test_size, "test_size", "Scenes per test set")
      ->capture_default_str();
  flags
      .Bind("--plant", &args->planted, "planted",
            "Deployment scenes planted per test set, comma-separated counts")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--top", args->top, "Section (3): mine's --top set to compare with")
      ->capture_default_str();
  AddSeedOption(cmd, &args->options.seed, "Seed of the splits (split r: stream r)");
  cmd->callback([args] {
    const Aggregate aggregate =
        ParseFlag("--aggregate", [&] { return ParseAggregate(args->aggregate); });
    ParseFlag("--metric", [&] { return RankingColumn(args->metric, aggregate); });
    const TopSpec top = ParseOption([&] { return TopSpec::Parse(args->top); });
    FdrCheckOptions options = args->options;
    options.q = args->q;
    options.planted = args->planted;
    args->flags.Check("mine-check: ", options.Validate());
    const ScoreTable pool = ReadScoreTable(args->pool);
    const ScoreTable deployment = ReadScoreTable(args->deployment);
    const auto start = std::chrono::steady_clock::now();
    const FdrTableCheck t = OnTable(fmt::format("{} / {}", args->pool, args->deployment), [&] {
      return CheckFdrTables(pool, deployment, args->metric, aggregate, options, top);
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const FdrCheck& c = t.check;
    std::printf(
        "(1) Global null: %d random splits of the %zu pool scenes with a %s value into %zu test "
        "and %zu reference scenes\n",
        options.splits, c.pool, t.column.c_str(), c.test_size, c.reference_size);
    std::vector<std::vector<std::string>> rows;
    for (const FdrNullRow& r : c.null) {
      rows.push_back({Cell(r.q, 2), fmt::format("{}", r.any_flagged), Cell(r.fwer, 3),
                      Cell(r.margin, 3), Cell(r.q + r.margin, 3), Cell(r.mean_flagged, 3),
                      fmt::format("{}", MinFlaggable(c.test_size, c.reference_size, r.q)),
                      r.holds ? "yes" : "NO"});
    }
    PrintTable({"q", "splits_with_any_flag", "fwer", "margin95", "q+margin", "flagged_per_split",
                "min_flaggable", "holds"},
               rows);
    std::printf("(the splits share scenes, so they are not independent: the margin is nominal)\n");
    if (!c.power.empty()) {
      std::printf(
          "\n(2) Planted: deployment scenes (of %zu with a value) replace pool scenes in "
          "each test set of %zu\n",
          c.alternatives, c.test_size);
      rows.clear();
      for (const FdrPowerRow& r : c.power) {
        rows.push_back({Cell(r.q, 2), fmt::format("{}", r.planted), Cell(r.mean_found, 2),
                        Cell(r.power, 3), Cell(r.mean_false, 3), Cell(r.fdr, 4),
                        Cell(r.fdr_margin, 4), Cell(r.bound, 4), r.holds ? "yes" : "NO"});
      }
      PrintTable({"q", "planted", "found", "power", "false_flags", "mean_fdp", "margin95",
                  "bound_q*m0/m", "holds"},
                 rows);
    }
    std::printf(
        "\n(3) The deployment table (%zu scenes) against the whole pool (%zu), next to "
        "mine --top %s\n",
        deployment.scenes.size(), c.pool, args->top.c_str());
    rows.clear();
    for (const FdrVersusTop& v : t.versus_top) {
      rows.push_back({Cell(v.q, 2), fmt::format("{}", v.flagged), Cell(v.p_cutoff, 6),
                      Cell(v.score_cutoff, 4), fmt::format("{}", v.top),
                      fmt::format("{}", v.both)});
    }
    PrintTable({"q", "flagged", "p_cutoff", "score_cutoff", "top", "both"}, rows);
    for (const FdrVersusTop& v : t.versus_top) {
      std::vector<std::string> only_flagged, only_top;
      for (const std::size_t i : v.only_flagged) only_flagged.push_back(deployment.scenes[i]);
      for (const std::size_t i : v.only_top) only_top.push_back(deployment.scenes[i]);
      std::printf("q = %g: flagged, not in the top set (%zu): %s\n", v.q, only_flagged.size(),
                  fmt::format("{}", fmt::join(only_flagged, " ")).c_str());
      std::printf("q = %g: in the top set, not flagged (%zu): %s\n", v.q, only_top.size(),
                  fmt::format("{}", fmt::join(only_top, " ")).c_str());
    }
    std::fprintf(stderr, "mine-check: %d splits x %zu levels in %.2f s\n", options.splits,
                 options.q.size(), seconds);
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
