#include "casestudy/case_study.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "casestudy/splits.h"
#include "core/error.h"
#include "core/parallel.h"
#include "driving/io/scene_sources.h"
#include "driving/io/score_files.h"
#include "driving/io/store.h"
#include "driving/report/dataset_report.h"
#include "driving/scenarios/scenarios.h"
#include "driving/scoring/scorer.h"
#include "driving/sim/suite_runner.h"
#include "learned/predictor/dataset.h"
#include "learned/predictor/evaluation.h"
#include "learned/predictor/learned_predictor.h"
#include "learned/predictor/training.h"
#include "metrics/mining.h"
#include "metrics/score_table.h"
#include "storage/atomic_file.h"

namespace hindsight::casestudy {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// The study scores its deployments with float64 rewards: its published
// tables (docs/casestudy.md) were measured so, and a re-run reproduces them
// bit for bit.
constexpr RewardPrecision kStudyPrecision = RewardPrecision::kFloat64;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPaperTrainableShare = 1.5 / 17.7;  // the paper unfroze 1.5 M of 17.7 M

// A wall-clock stage timer that appends to the result when it ends.
class Stage {
 public:
  Stage(std::string name, CaseStudyResult* result, std::FILE* log)
      : result_(result), log_(log), start_(std::chrono::steady_clock::now()) {
    time_.stage = std::move(name);
  }
  void Ran(int n = 1) { time_.ran += n; }
  void Reused(int n = 1) { time_.reused += n; }
  void End() {
    time_.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (log_)
      std::fprintf(log_, "casestudy: %s done in %.1f s (%d run, %d reused)\n", time_.stage.c_str(),
                   time_.seconds, time_.ran, time_.reused);
    result_->stages.push_back(time_);
  }

 private:
  CaseStudyResult* result_;
  std::FILE* log_;
  std::chrono::steady_clock::time_point start_;
  StageTime time_;
};

void Say(std::FILE* log, const std::string& line) {
  if (!log) return;
  std::fprintf(log, "casestudy: %s\n", line.c_str());
  std::fflush(log);
}

Json OptionsJson(const CaseStudyOptions& o, const std::string& base_model) {
  // Everything that changes a result (not threads nor the title).
  return Json{{"base_model", base_model},
              {"suite", o.suite},
              {"scenes", o.scenes},
              {"seed", o.seed},
              {"behavior", o.behavior},
              {"duration_s", o.duration_s},
              {"top", o.top},
              {"holdout_high", o.Holdout().high},
              {"holdout_low", o.Holdout().low},
              {"split_seed", o.split_seed},
              {"set_size", o.set_size},
              {"all_size", o.all_size},
              {"dose", o.dose},
              {"ablations", o.ablations},
              {"seeds", o.seeds},
              {"epochs", o.epochs},
              {"lr", o.lr},
              {"batch_size", o.batch_size},
              {"unfreeze", o.unfreeze},
              {"replicates", o.replicates},
              {"source_data", o.source_data},
              {"source_val_fraction", o.source_val_fraction},
              {"source_split_seed", o.source_split_seed},
              {"bootstrap_resamples", o.bootstrap_resamples},
              {"stats_seed", o.stats_seed},
              {"tail_grm_threshold", o.tail_grm_threshold}};
}

SuiteOptions SuiteOf(const CaseStudyOptions& o, int replicate) {
  SuiteOptions s;
  s.suite = o.suite;
  s.scenes = o.scenes;
  s.seed = o.seed;
  s.behavior = o.behavior;
  s.duration_s = o.duration_s;
  s.replicate = replicate;
  return s;
}

// Simulates the scenes of `suite` whose ids are in `only` (all when empty)
// that `store_path` does not hold yet. Returns the number simulated.
int Deploy(const SuiteOptions& suite, const PredictorFactory& factory, int threads,
           const std::string& store_path, const std::set<std::string>& only,
           const std::string& label) {
  auto store = DeploymentStore::Open(store_path, DeploymentStore::Mode::kCreate);
  std::set<std::string> have;
  for (const std::string& id : store.Ids()) have.insert(id);
  bool missing = false;
  for (int i = 0; i < suite.scenes && !missing; ++i) {
    const std::string id = ScenarioId(SuiteTemplate(suite.suite, i), i);
    missing = (only.empty() || only.count(id)) && !have.count(id);
  }
  if (!missing) return 0;
  // SimulateSuite advances the progress for every suite index, skipped or not.
  Progress progress(label, static_cast<std::size_t>(suite.scenes), "scenes");
  const SuiteSummary s = SimulateSuite(
      suite, SimulationOptions{}, factory, threads,
      [&](const std::string& id) { return (!only.empty() && !only.count(id)) || have.count(id); },
      [&](SimulationResult&& r) { store.Put(r.log); }, &progress);
  progress.Finish();
  return s.simulated;
}

double ClosedLoopValue(const Deployment& d, const std::string& name) {
  for (const auto& [k, v] : d.closed_loop)
    if (k == name) return v;
  return kNaN;
}

// The ranked ids of `table` by `column` (descending, ties by id).
std::vector<std::string> Ranked(const ScoreTable& table, const std::string& column) {
  const int c = table.FindColumn(column);
  if (c < 0) ThrowInvalid("score table has no column {}", column);
  std::vector<RankedScene> v;
  for (std::size_t i = 0; i < table.scenes.size(); ++i)
    v.push_back({table.scenes[i], table.at(i, static_cast<std::size_t>(c))});
  return RankDescending(std::move(v));
}

learned::Dataset Subset(const learned::Dataset& all, const std::vector<std::string>& scenes) {
  const std::set<std::string> want(scenes.begin(), scenes.end());
  learned::Dataset out;
  for (const learned::Sample& s : all.samples)
    if (want.count(s.scene)) out.samples.push_back(s);
  for (const std::string& id : all.scenes)
    if (want.count(id)) out.scenes.push_back(id);
  return out;
}

learned::Dataset LoadScenes(const std::string& store, const std::vector<std::string>& scenes,
                            int threads) {
  auto source = OpenSceneSource({store});
  learned::SceneFilter filter;
  filter.scenes = scenes;
  return learned::LoadDataset(*source, filter, learned::DatasetOptions{}, threads);
}

// The parameter group whose share is closest to the paper's.
std::pair<std::string, double> ChooseUnfreeze(const std::string& base, const std::string& wanted) {
  if (wanted != "auto") {
    const auto [total, trainable] = learned::CountParameters(base, wanted);
    return {wanted, static_cast<double>(trainable) / static_cast<double>(total)};
  }
  std::string best;
  double best_share = 0.0;
  for (const char* group :
       {"decoder-last-half", "decoder-last", "decoder", "mode-head", "interaction", "encoders"}) {
    const auto [total, trainable] = learned::CountParameters(base, group);
    const double share = static_cast<double>(trainable) / static_cast<double>(total);
    if (best.empty() ||
        std::abs(share - kPaperTrainableShare) < std::abs(best_share - kPaperTrainableShare)) {
      best = group;
      best_share = share;
    }
  }
  return {best, best_share};
}

Json CellJson(const Cell& c) {
  switch (c.kind) {
    case Cell::Kind::kText:
      return c.text;
    case Cell::Kind::kFlag:
      return c.flag;
    case Cell::Kind::kNumber:
      break;
  }
  if (!std::isfinite(c.number)) return nullptr;
  if (c.count) return static_cast<std::int64_t>(c.number);
  return c.number;
}

Json RowsJson(const std::vector<FlatRow>& rows) {
  Json a = Json::array();
  for (const FlatRow& r : rows) {
    Json o = Json::object();
    for (const Cell& c : r) o[c.key] = CellJson(c);
    a.push_back(std::move(o));
  }
  return a;
}

Json NumberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

std::string Fmt(double v, int digits = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–";
}

std::string CellText(const FlatRow& row, const std::string& key, int digits = 3) {
  const Cell* c = Find(row, key);
  if (!c) return "–";
  if (c->kind == Cell::Kind::kText) return c->text;
  if (c->kind == Cell::Kind::kFlag) return c->flag ? "yes" : "no";
  return Fmt(c->number, digits);
}

// A p-value: four decimals, or two significant digits below 1e-4 (the
// smallest p of 20 scenes is 2^-20 ≈ 9.5e-07, not "0.0000").
std::string PValueText(const FlatRow& row, const std::string& key) {
  const Cell* c = Find(row, key);
  if (!c || c->kind != Cell::Kind::kNumber || !(c->number < 1e-4)) return CellText(row, key, 4);
  return fmt::format("{:.1e}", c->number);
}

// "mean ± std" from two cells (just the mean when the std is NaN: one seed).
std::string MeanStdText(const FlatRow& row, const std::string& mean_key, const std::string& std_key,
                        int digits = 3) {
  const std::string m = CellText(row, mean_key, digits);
  const Cell* s = Find(row, std_key);
  if (!s || !std::isfinite(s->number)) return m;
  return m + " ± " + Fmt(s->number, digits);
}

std::string PlusMinus(const FlatRow& row, const std::string& stem, int digits = 3) {
  return MeanStdText(row, stem + "_mean", stem + "_std", digits);
}

std::string Markdown(const CaseStudyResult& r, const CaseStudyOptions& o,
                     const std::string& title) {
  std::string md = fmt::format("# Fine-tuning case study: {}\n\n", title);
  md += fmt::format(
      "{} scenes (suite `{}`, seed {}, behavior `{}`); failure set: top {:.0f} % by AvgReg; "
      "held out {} high-regret + {} low-regret scenes (split seed {}); fine-tuning sets of {} "
      "scenes from a pool of {}; {} seeds; {} epochs at lr {} (constant), unfrozen: `{}` ({:.1f} % "
      "of the parameters; the paper: 8.5 %); {} traffic replicates per held-out scene.\n\n",
      o.scenes, o.suite, o.seed, o.behavior, 100 * o.top, o.Holdout().high, o.Holdout().low,
      o.split_seed, o.set_size, o.scenes - o.Holdout().high - o.Holdout().low, o.seeds, o.epochs,
      o.lr, r.unfreeze, 100 * r.trainable_fraction, o.replicates);
  md += fmt::format(
      "**Tail of the base deployment**: {} of {} scenes with a collision, {} with AvgReg above "
      "{}, {} with either.\n\n",
      r.tail.with_collision, r.tail.scenes, r.tail.grm_above, r.tail.threshold, r.tail.either);

  md += "## Table 1: open-loop ADE / FDE (m): most likely mode, and minADE / minFDE over K\n\n";
  md +=
      "| method | split | seeds | best ADE / FDE | mean ADE ± std | mean FDE ± std | best minADE / "
      "minFDE | mean minADE ± std | paper (best) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const FlatRow& row : r.tables.table1)
    md += fmt::format(
        "| {} | {} | {} | {} / {} | {} | {} | {} / {} | {} | {} / {} |\n", CellText(row, "method"),
        CellText(row, "split"), CellText(row, "seeds", 0), CellText(row, "best_ade_m"),
        CellText(row, "best_fde_m"), MeanStdText(row, "mean_ade_m", "std_ade_m"),
        MeanStdText(row, "mean_fde_m", "std_fde_m"), CellText(row, "best_min_ade_m"),
        CellText(row, "best_min_fde_m"), MeanStdText(row, "mean_min_ade_m", "std_min_ade_m"),
        CellText(row, "paper_ade_m"), CellText(row, "paper_fde_m"));
  md += "\n";

  auto closed_loop_table = [&](const std::vector<FlatRow>& rows, const std::string& first_key,
                               const std::string& group) {
    std::string s = fmt::format(
        "| {} | seeds | collision cost | severity (pooled) | severity (per scene) | regret | "
        "Δ cost vs base | Δ regret vs base | paper cost / severity / regret |\n"
        "|---|---|---|---|---|---|---|---|---|\n",
        first_key);
    for (const FlatRow& row : rows) {
      if (CellText(row, "group") != group) continue;
      s += fmt::format("| {} | {} | {} | {} | {} | {} | {} % | {} % | {} / {} / {} |\n",
                       CellText(row, first_key), CellText(row, "seeds", 0),
                       PlusMinus(row, "collision_cost"), PlusMinus(row, "severity_pooled"),
                       PlusMinus(row, "severity_scene"), PlusMinus(row, "regret", 4),
                       CellText(row, "collision_cost_change_pct", 0),
                       CellText(row, "regret_change_pct", 0), CellText(row, "paper_collision_cost"),
                       CellText(row, "paper_severity"), CellText(row, "paper_regret"));
    }
    return s + "\n";
  };
  for (const std::string group : {"high", "low"}) {
    md += fmt::format(
        "## Table 2: closed loop on the held-out {}-regret scenes (mean ± std over seeds)\n\n",
        group);
    md += closed_loop_table(r.tables.table2, "method", group);
  }
  for (const std::string group : {"high", "low"}) {
    md += fmt::format("## Table 3: ablations, one seed, held-out {}-regret scenes\n\n", group);
    md += closed_loop_table(r.tables.table3, "ablation", group);
  }
  md += "## Paired differences, bootstrap 95 % CIs over scenes\n\n";
  md +=
      "| group | measure | a − b | estimate | 95 % CI | distinct outcomes |\n"
      "|---|---|---|---|---|---|\n";
  for (const FlatRow& row : r.tables.contrasts) {
    const Cell* t = Find(row, "testable");
    const std::string ci = t && t->flag ? fmt::format("[{}, {}]", CellText(row, "ci_low", 4),
                                                      CellText(row, "ci_high", 4))
                                        : "not testable at this N";
    md += fmt::format("| {} | {} | {} − {} | {} | {} | {} |\n", CellText(row, "group"),
                      CellText(row, "measure"), CellText(row, "a"), CellText(row, "b"),
                      CellText(row, "estimate", 4), ci, CellText(row, "distinct_outcomes", 0));
  }
  md += "\n## One-sided sign-flip permutation tests over scenes\n\n";
  md +=
      "| hypothesis | scenes | mean difference | p-value | smallest p this N can reach |\n"
      "|---|---|---|---|---|\n";
  for (const FlatRow& row : r.tables.tests)
    md += fmt::format("| {} | {} | {} | {} | {} |\n", CellText(row, "name"),
                      CellText(row, "scenes", 0), CellText(row, "statistic", 4),
                      PValueText(row, "p_value"), PValueText(row, "min_p"));
  md += "\n## Dose–response: held-out high-regret scenes\n\n";
  md += fmt::format("Base model: collision cost {}.\n\n", Fmt(r.tables.dose_base));
  md +=
      "| high-regret scenes in the set | set | seeds | collision cost | regret |\n"
      "|---|---|---|---|---|\n";
  for (const FlatRow& row : r.tables.dose_response)
    md += fmt::format("| {} | {} | {} | {} | {} |\n", CellText(row, "high_scenes", 0),
                      CellText(row, "method"), CellText(row, "seeds", 0),
                      PlusMinus(row, "collision_cost"), PlusMinus(row, "regret", 4));
  md += "\n## Stages\n\n| stage | seconds | run | reused |\n|---|---|---|---|\n";
  for (const StageTime& s : r.stages)
    md += fmt::format("| {} | {:.1f} | {} | {} |\n", s.stage, s.seconds, s.ran, s.reused);
  md += fmt::format(
      "\nThe paper's numbers are its own (nuScenes, BITS agents, AgentFormer, 17.7 M "
      "parameters); ours come from this run. High-FT trains on {} of the {} pool scenes ({:.0f} "
      "%; the paper says 23 %).\n",
      o.set_size, o.scenes - o.Holdout().high - o.Holdout().low,
      100.0 * o.set_size / std::max(1, o.scenes - o.Holdout().high - o.Holdout().low));
  return md;
}

}  // namespace

Tail MeasureTail(const std::string& store_path, const std::string& scores_csv, double threshold) {
  const ScoreTable table = ReadScoreTable(scores_csv);
  const int grm = table.FindColumn(columns::kGrmAvg);
  if (grm < 0) ThrowInvalid("{}: has no column grm_avg", scores_csv);
  auto store = DeploymentStore::Open(store_path, DeploymentStore::Mode::kReadOnly);
  Tail t;
  t.threshold = threshold;
  for (std::size_t i = 0; i < table.scenes.size(); ++i) {
    const Deployment d = store.Get(table.scenes[i]);
    const bool collided = ClosedLoopValue(d, "frames_in_collision") > 0;
    const bool high = table.at(i, static_cast<std::size_t>(grm)) > threshold;
    ++t.scenes;
    t.with_collision += collided;
    t.grm_above += high;
    t.either += collided || high;
  }
  return t;
}

CaseStudyResult RunCaseStudy(const std::string& base_model, const std::string& dir,
                             const CaseStudyOptions& options, std::FILE* log) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("casestudy options: {}", why);
  // Catches an unknown suite or behavior before any work.
  MakeScenario(SuiteOf(options, 0), 0);
  std::error_code ec;
  if (!fs::is_regular_file(base_model, ec)) ThrowIo("{}: no such model file", base_model);
  CaseStudyResult result;
  std::tie(result.unfreeze, result.trainable_fraction) =
      ChooseUnfreeze(base_model, options.unfreeze);
  const int threads = ResolveThreadCount(options.threads);
  fs::create_directories(fs::path(dir) / "models", ec);
  fs::create_directories(fs::path(dir) / "redeploy", ec);
  fs::create_directories(fs::path(dir) / "openloop", ec);
  if (ec) ThrowIo("{}: cannot create the folder ({})", dir, ec.message());
  const auto path = [&](const std::string& rel) { return (fs::path(dir) / rel).string(); };

  // The options: a resumed run must be the same experiment.
  {
    const Json wanted = OptionsJson(options, fs::absolute(base_model).string());
    const std::string file = path("options.json");
    if (fs::exists(file, ec)) {
      const Json have = Json::parse(ReadWholeFile(file), nullptr, false);
      if (have != wanted)
        ThrowInvalid(
            "{}: this folder holds a case study with other options (its options.json: {}; now: "
            "{}): use another folder or delete this one",
            dir, have.dump(), wanted.dump());
    } else {
      WriteFileAtomically(file, wanted.dump(2) + "\n");
    }
  }
  const std::string base_spec = fs::absolute(base_model).string();
  Say(log, fmt::format("base model {}; unfreezing {} ({:.1f} % of the parameters); {} threads",
                       base_model, result.unfreeze, 100 * result.trainable_fraction, threads));

  // 1. Deploy the base predictor on the suite and score it.
  {
    Stage stage("deploy the base model", &result, log);
    const int n = Deploy(SuiteOf(options, 0), learned::MakeLearnedPredictorFactory(base_spec),
                         threads, path("deploy.db"), {}, "deploy base");
    stage.Ran(n);
    stage.Reused(options.scenes - n);
    stage.End();
  }
  ScoreTable scores;
  {
    Stage stage("score the deployment", &result, log);
    auto source = OpenSceneSource({path("deploy.db")});
    ScoreOptions so;
    so.precision = kStudyPrecision;
    so.threads = threads;
    so.closed_loop = true;  // the report's failure table shows them
    ScoreScenes(*source, so, &scores, nullptr, nullptr);
    WriteFileAtomically(path("scores.csv"), ScoreTableToCsv(scores));
    stage.Ran();
    stage.End();
  }
  if (scores.scenes.size() != static_cast<std::size_t>(options.scenes))
    ThrowInvalid("{}: holds {} scenes, the suite has {}", path("deploy.db"), scores.scenes.size(),
                 options.scenes);
  result.tail = MeasureTail(path("deploy.db"), path("scores.csv"), options.tail_grm_threshold);
  Say(log, fmt::format("tail: {} of {} scenes with a collision, {} with AvgReg > {}, {} either",
                       result.tail.with_collision, result.tail.scenes, result.tail.grm_above,
                       result.tail.threshold, result.tail.either));

  // 2. Failure set, hold-out, fine-tuning sets.
  StudyInputs inputs;
  const std::vector<std::string> ranked = Ranked(scores, columns::kGrmAvg);
  const std::size_t flagged = TopSpec::Fraction(options.top).Resolve(ranked.size());
  inputs.flagged.assign(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(flagged));
  inputs.split =
      StratifiedHoldout(ranked, static_cast<int>(flagged), options.Holdout(), options.split_seed);
  {
    const std::set<std::string> in_pool(inputs.split.pool.begin(), inputs.split.pool.end());
    for (const std::string& id : Ranked(scores, columns::kGrmWst))
      if (in_pool.count(id)) inputs.pool_by_worst.push_back(id);
  }
  result.jobs = PlanJobs(inputs, options);
  {
    Json split{{"flagged", inputs.flagged},
               {"heldout_high", inputs.split.heldout_high},
               {"heldout_low", inputs.split.heldout_low},
               {"pool", inputs.split.pool},
               {"pool_by_worst", inputs.pool_by_worst},
               {"jobs", Json::array()}};
    for (const FineTuneJob& j : result.jobs)
      split["jobs"].push_back({{"model", j.model},
                               {"method", j.method},
                               {"family", j.family},
                               {"seed", j.seed},
                               {"dose", j.dose},
                               {"loss", j.loss},
                               {"scenes", j.scenes}});
    WriteFileAtomically(path("split.json"), split.dump(2) + "\n");
  }
  Say(log, fmt::format("failure set {} scenes; held out {} high + {} low; pool {}; {} fine-tuning "
                       "jobs",
                       flagged, inputs.split.heldout_high.size(), inputs.split.heldout_low.size(),
                       inputs.split.pool.size(), result.jobs.size()));

  // 3. Fine-tune: each job on one torch thread, jobs in parallel.
  {
    Stage stage("fine-tune", &result, log);
    std::vector<const FineTuneJob*> todo;
    std::set<std::string> needed;
    for (const FineTuneJob& j : result.jobs) {
      if (fs::is_regular_file(path("models/" + j.model + ".pt"), ec)) {
        stage.Reused();
        continue;
      }
      todo.push_back(&j);
      needed.insert(j.scenes.begin(), j.scenes.end());
    }
    if (!todo.empty()) {
      const learned::Dataset all =
          LoadScenes(path("deploy.db"), {needed.begin(), needed.end()}, threads);
      std::mutex mutex;
      int done = 0;
      ParallelFor(todo.size(), threads, [&](std::size_t i, int) {
        const FineTuneJob& j = *todo[i];
        learned::FineTuneOptions ft;
        ft.epochs = options.epochs;
        ft.lr = options.lr;
        ft.batch_size = options.batch_size;
        ft.seed = static_cast<std::uint64_t>(j.seed);
        ft.loss = learned::LossWeights::Parse(j.loss);
        ft.unfreeze = result.unfreeze;
        ft.threads = 1;
        // A job a kill interrupted continues from its last finished epoch
        // (its partial checkpoint), to the same bytes.
        ft.resume = true;
        const learned::Dataset data = Subset(all, j.scenes);
        const auto start = std::chrono::steady_clock::now();
        const std::string final_path = path("models/" + j.model + ".pt");
        const std::string partial = path("models/" + j.model + ".partial.pt");
        learned::FineTune(base_spec, data, {}, ft, partial);
        fs::rename(partial, final_path);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        Say(log, fmt::format("fine-tuned {} ({}/{}): {} scenes, {} samples, {:.1f} s", j.model,
                             done, todo.size(), data.scenes.size(), data.samples.size(), s));
      });
      stage.Ran(static_cast<int>(todo.size()));
    }
    stage.End();
  }

  // 4. Re-deploy every model on the held-out scenes, R traffic replicates.
  struct Model {
    std::string name, method, family, spec;
    int seed = 0, dose = -1;
  };
  std::vector<Model> models = {{"base", kBase, "base", base_spec, 0, -1}};
  for (const FineTuneJob& j : result.jobs)
    models.push_back({j.model, j.method, j.family,
                      fs::absolute(path("models/" + j.model + ".pt")).string(), j.seed, j.dose});
  std::set<std::string> heldout(inputs.split.heldout_high.begin(), inputs.split.heldout_high.end());
  heldout.insert(inputs.split.heldout_low.begin(), inputs.split.heldout_low.end());
  const std::set<std::string> high_set(inputs.split.heldout_high.begin(),
                                       inputs.split.heldout_high.end());
  {
    Stage stage("re-deploy on the held-out scenes", &result, log);
    int k = 0;
    for (const Model& m : models) {
      ++k;
      for (int r = 0; r < options.replicates; ++r) {
        const std::string store = path(fmt::format("redeploy/{}-r{}.db", m.name, r));
        const int n = Deploy(SuiteOf(options, r), learned::MakeLearnedPredictorFactory(m.spec),
                             threads, store, heldout,
                             fmt::format("redeploy {} r{} ({}/{})", m.name, r, k, models.size()));
        if (n > 0) {
          stage.Ran();
          Say(log, fmt::format("re-deployed {} replicate {} ({} scenes; model {}/{})", m.name, r, n,
                               k, models.size()));
        } else {
          stage.Reused();
        }
      }
    }
    stage.End();
  }

  // 5. Per-scene rows: closed-loop measures and the re-deployment's scores.
  {
    Stage stage("score the re-deployments", &result, log);
    struct Cell2 {
      std::size_t model;
      int replicate;
    };
    std::vector<Cell2> cells;
    for (std::size_t m = 0; m < models.size(); ++m)
      for (int r = 0; r < options.replicates; ++r) cells.push_back({m, r});
    std::vector<std::vector<SceneRow>> per_cell(cells.size());
    ScoreOptions so;
    so.precision = kStudyPrecision;
    so.metrics = MetricSet::Parse("grm,ade,fde");
    so.threads = 1;
    const std::vector<std::string> cols = SceneColumns(so.metrics);
    const auto col = [&](const char* name) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    };
    const std::size_t c_grm = col(columns::kGrmAvg), c_ade = col(columns::kAdeAvg),
                      c_fde = col(columns::kFdeAvg);
    ParallelFor(cells.size(), threads, [&](std::size_t i, int) {
      const Model& m = models[cells[i].model];
      const std::string store_path =
          path(fmt::format("redeploy/{}-r{}.db", m.name, cells[i].replicate));
      auto store = DeploymentStore::Open(store_path, DeploymentStore::Mode::kReadOnly);
      for (const std::string& id : store.Ids()) {
        if (!heldout.count(id)) continue;
        const Deployment d = store.Get(id);
        const SceneScores s = ScoreDeployment(d, so, store_path);
        SceneRow row;
        row.model = m.name;
        row.method = m.method;
        row.family = m.family;
        row.seed = m.seed;
        row.dose = m.dose;
        row.group = high_set.count(id) ? "high" : "low";
        row.scene = id;
        row.replicate = cells[i].replicate;
        row.collision_cost = ClosedLoopValue(d, "total_collision_cost");
        row.frames_in_collision =
            static_cast<int>(std::lround(ClosedLoopValue(d, "frames_in_collision")));
        row.grm_mean = s.values[c_grm];
        row.ade_m = s.values[c_ade];
        row.fde_m = s.values[c_fde];
        per_cell[i].push_back(std::move(row));
      }
    });
    for (auto& v : per_cell)
      for (auto& row : v) result.rows.push_back(std::move(row));
    stage.Ran(static_cast<int>(cells.size()));
    stage.End();
  }

  // 6. Open loop (Table 1): the base and the main methods' models.
  {
    Stage stage("open-loop errors", &result, log);
    std::vector<std::pair<std::string, learned::Dataset>> splits;
    bool loaded = false;
    auto load_splits = [&] {
      if (loaded) return;
      loaded = true;
      if (!options.source_data.empty()) {
        auto source = OpenSceneSource({options.source_data});
        learned::SceneFilter f;
        f.split = learned::SceneFilter::Split::kValidation;
        f.val_fraction = options.source_val_fraction;
        f.split_seed = options.source_split_seed;
        splits.emplace_back("source-val",
                            learned::LoadDataset(*source, f, learned::DatasetOptions{}, threads));
      }
      splits.emplace_back("heldout-high",
                          LoadScenes(path("deploy.db"), inputs.split.heldout_high, threads));
      splits.emplace_back("heldout-low",
                          LoadScenes(path("deploy.db"), inputs.split.heldout_low, threads));
    };
    for (const Model& m : models) {
      if (m.family != "base" && m.family != "main") continue;
      const std::string file = path("openloop/" + m.name + ".json");
      Json j;
      if (fs::is_regular_file(file, ec)) {
        j = Json::parse(ReadWholeFile(file), nullptr, false);
        stage.Reused();
      }
      if (!j.is_array()) {
        load_splits();
        j = Json::array();
        const PredictorFactory factory = learned::MakeLearnedPredictorFactory(m.spec);
        for (const auto& [name, data] : splits) {
          const learned::OpenLoopErrors e = learned::EvaluateOpenLoop(factory, data, threads);
          j.push_back({{"split", name},
                       {"ade_m", NumberOrNull(e.mean.ade_m)},
                       {"fde_m", NumberOrNull(e.mean.fde_m)},
                       {"min_ade_m", NumberOrNull(e.mean.min_ade_m)},
                       {"min_fde_m", NumberOrNull(e.mean.min_fde_m)},
                       {"humans", e.humans}});
        }
        WriteFileAtomically(file, j.dump(2) + "\n");
        stage.Ran();
        Say(log, fmt::format("open-loop errors of {}", m.name));
      }
      for (const Json& e : j) {
        OpenLoopRow row;
        row.model = m.name;
        row.method = m.method;
        row.family = m.family;
        row.seed = m.seed;
        row.split = e.at("split").get<std::string>();
        const auto num = [&](const char* k) {
          return e.at(k).is_number() ? e.at(k).get<double>() : kNaN;
        };
        row.ade_m = num("ade_m");
        row.fde_m = num("fde_m");
        row.min_ade_m = num("min_ade_m");
        row.min_fde_m = num("min_fde_m");
        row.humans = e.at("humans").get<long long>();
        result.open_loop.push_back(row);
      }
    }
    stage.End();
  }

  // 7. The tables.
  SummaryOptions so;
  so.bootstrap_resamples = options.bootstrap_resamples;
  so.seed = options.stats_seed;
  so.set_size = options.set_size;
  so.dose = options.dose;
  result.tables = Summarize(result.rows, result.open_loop, so);

  const std::string title =
      options.title.empty() ? fmt::format("N = {}", options.scenes) : options.title;
  Json doc;
  doc["format"] = "hindsight.casestudy/1";
  doc["title"] = title;
  Json opts = OptionsJson(options, base_model);
  opts["unfreeze_used"] = result.unfreeze;
  opts["trainable_fraction"] = result.trainable_fraction;
  opts["pool"] = inputs.split.pool.size();
  opts["high_ft_fraction_of_pool"] =
      static_cast<double>(options.set_size) / static_cast<double>(inputs.split.pool.size());
  opts["seed_changes"] =
      "the order of the fine-tuning batches (the model has no dropout or other randomness), and "
      "the draw of the Random, All (when drawn) and dose-response sets";
  opts["dose"] = fmt::format("{}", fmt::join(options.dose, ","));
  doc["options"] = opts;
  doc["tail"] = {{"scenes", result.tail.scenes},
                 {"with_collision", result.tail.with_collision},
                 {"grm_above_0_01", result.tail.grm_above},
                 {"either", result.tail.either},
                 {"threshold", result.tail.threshold}};
  doc["split"] = {{"heldout_high", inputs.split.heldout_high},
                  {"heldout_low", inputs.split.heldout_low},
                  {"flagged", inputs.flagged}};
  doc["table1"] = RowsJson(result.tables.table1);
  doc["table2"] = RowsJson(result.tables.table2);
  doc["table3"] = RowsJson(result.tables.table3);
  doc["contrasts"] = RowsJson(result.tables.contrasts);
  doc["tests"] = RowsJson(result.tables.tests);
  doc["dose_response"] = RowsJson(result.tables.dose_response);
  doc["dose_base"] = NumberOrNull(result.tables.dose_base);
  Json stages = Json::array();
  for (const StageTime& s : result.stages)
    stages.push_back(
        {{"stage", s.stage}, {"seconds", s.seconds}, {"ran", s.ran}, {"reused", s.reused}});
  doc["stages"] = stages;
  Json rows = Json::array();
  for (const SceneRow& r : result.rows)
    rows.push_back({{"model", r.model},
                    {"method", r.method},
                    {"family", r.family},
                    {"seed", r.seed},
                    {"dose", r.dose},
                    {"group", r.group},
                    {"scene", r.scene},
                    {"replicate", r.replicate},
                    {"collision_cost", NumberOrNull(r.collision_cost)},
                    {"frames_in_collision", r.frames_in_collision},
                    {"grm_mean", NumberOrNull(r.grm_mean)},
                    {"ade_m", NumberOrNull(r.ade_m)},
                    {"fde_m", NumberOrNull(r.fde_m)}});
  doc["rows"] = rows;
  Json ol = Json::array();
  for (const OpenLoopRow& r : result.open_loop)
    ol.push_back({{"model", r.model},
                  {"method", r.method},
                  {"seed", r.seed},
                  {"split", r.split},
                  {"ade_m", NumberOrNull(r.ade_m)},
                  {"fde_m", NumberOrNull(r.fde_m)},
                  {"min_ade_m", NumberOrNull(r.min_ade_m)},
                  {"min_fde_m", NumberOrNull(r.min_fde_m)},
                  {"humans", r.humans}});
  doc["open_loop"] = ol;
  result.tables_json = path("tables.json");
  WriteFileAtomically(result.tables_json, doc.dump(1) + "\n");
  WriteFileAtomically(path("tables.md"), Markdown(result, options, title));
  Say(log, fmt::format("tables -> {}, {}", result.tables_json, path("tables.md")));

  // 7. The page over the deployment and the tables (driving/report/dataset_report.h).
  const std::filesystem::path study[] = {dir};
  const DatasetReportSummary page =
      WriteDatasetReport(path("deploy.db"), path("scores.csv"), study, path("report.html"), {});
  result.report_html = page.page.string();
  Say(log,
      fmt::format("report -> {} ({} scene pages)", result.report_html, page.scene_pages.size()));
  return result;
}

}  // namespace hindsight::casestudy
