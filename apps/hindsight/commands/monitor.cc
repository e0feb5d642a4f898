// `hindsight monitor train|eval`: a runtime monitor that predicts, at
// planning time, whether a replan will have high hindsight regret
// (docs/monitor.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "apps/hindsight/cli.h"
#include "core/progress.h"
#include "driving/io/scene_sources.h"
#include "driving/monitor/evaluation.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {
namespace {

std::string Joined(const std::vector<std::string>& inputs) {
  std::string out;
  for (const std::string& i : inputs) out += (out.empty() ? "" : " ") + i;
  return out;
}

// The data set of `inputs`, with a progress line on a terminal.
MonitorDataset Build(const std::vector<std::string>& inputs, const FeatureOptions& options,
                     const char* label) {
  auto source = OpenSceneSource(inputs);
  Progress progress(label, source->size(), "scenes");
  MonitorDataset data = BuildMonitorDataset(*source, options, &progress);
  progress.Finish();
  return data;
}

void PrintImportances(const std::vector<std::pair<std::string, double>>& importances) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, w] : importances) rows.push_back({name, Cell(w, 4)});
  PrintTable({"feature", "coefficient"}, rows);
}

void AddTrain(CLI::App* parent) {
  struct Args {
    std::vector<std::string> inputs;
    std::string out, features;
    MonitorTrainOptions train;
    FeatureOptions features_options;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "train",
      "Fit the runtime monitor: for every replan of the inputs, features known at planning\n"
      "time (no observed future) and the label hindsight GRM > --grm-threshold; L2 logistic\n"
      "regression on standardised features; alarm thresholds fixed at --alarm-fpr on these\n"
      "replans. Writes the model (JSON, hindsight.monitor/1). See docs/monitor.md.");
  cmd->add_option("inputs", args->inputs, "Training stores (.db) and/or JSON / JSON Lines logs")
      ->required();
  cmd->add_option("--out", args->out, "Model file to write (.json)")->required();
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags
      .Bind("--grm-threshold", &args->train.grm_threshold, "grm_threshold",
            "A replan is a failure when its hindsight GRM is above this, in [0, 1)")
      ->capture_default_str();
  flags
      .Bind("--alarm-fpr", &args->train.alarm_fpr, "alarm_fpr",
            "Alarm thresholds: this false-positive rate on the training replans, in [0, 1]")
      ->capture_default_str();
  flags.Bind("--features", &args->features, "features",
             "Comma-separated subset of the features (default: all; docs/monitor.md)");
  flags.Bind("--l2", &args->train.fit.l2, "l2", "L2 penalty on the standardised weights (>= 0)")
      ->capture_default_str();
  flags
      .Bind("--beta", &args->features_options.beta, "beta",
            "Luce-Shepard beta of the GRM labels and the predicted-choice features (>= 0)")
      ->capture_default_str();
  flags
      .Bind("--threads", &args->features_options.threads, "threads",
            "Worker threads (0 = all cores)")
      ->capture_default_str();
  cmd->callback([args] {
    std::stringstream list(args->features);
    for (std::string f; std::getline(list, f, ',');)
      if (!f.empty()) args->train.features.push_back(f);
    args->flags.Check("monitor train: ", args->features_options.Validate());
    args->flags.Check("monitor train: ", args->train.Validate());
    CheckOutputExtension("--out", args->out, {".json"});
    const MonitorDataset data = Build(args->inputs, args->features_options, "monitor train");
    MonitorModel m;
    try {
      m = TrainMonitor(data, args->train, args->features_options.beta, Joined(args->inputs));
    } catch (const InvalidInput& e) {  // "... (grm_threshold = 0.99)" in the flags' terms
      throw InvalidInput(args->flags.InFlagTerms(e.what()));
    }
    SaveMonitorModel(m, args->out);
    std::vector<std::pair<std::string, double>> importances;
    for (std::size_t f = 0; f < m.features.size(); ++f)
      importances.emplace_back(m.features[f], m.model.weights[f]);
    std::stable_sort(importances.begin(), importances.end(), [](const auto& a, const auto& b) {
      return std::abs(a.second) > std::abs(b.second);
    });
    PrintImportances(importances);
    std::fprintf(stderr,
                 "monitor train: %zu scenes, %zu replans, %zu failures (GRM > %g); %d Newton "
                 "steps%s; alarm at P >= %.4f; model in %s\n",
                 m.scenes, m.replans, m.positives, m.grm_threshold, m.summary.iterations,
                 m.summary.converged ? "" : " (not converged)", m.AlarmThreshold("monitor"),
                 args->out.c_str());
  });
}

void AddEval(CLI::App* parent) {
  struct Args {
    std::vector<std::string> inputs;
    std::string model, out;
    MonitorEvalOptions options;
    int threads = 0;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "eval",
      "Evaluate a monitor on held-out scenes (other stores than it was trained on): AUROC and\n"
      "AUPRC of failure (GRM > the model's threshold) per replan, with bootstrap intervals over\n"
      "scenes, and the lead time of the first alarm before a collision; beside it TRFD's q,\n"
      "the ADE known at runtime and the hindsight ADE (an oracle reference).");
  cmd->add_option("inputs", args->inputs, "Held-out stores (.db) and/or JSON / JSON Lines logs")
      ->required();
  cmd->add_option("--model", args->model, "Model from `hindsight monitor train`")->required();
  cmd->add_option("--out", args->out, "Also write the evaluation (.json, for `report --monitor`)");
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags
      .Bind("--bootstrap", &args->options.bootstrap, "bootstrap",
            "Resamples of the scenes for the 95% intervals (0 = none)")
      ->capture_default_str();
  AddSeedOption(cmd, &args->options.seed, "Seed of the bootstrap resampling")
      ->capture_default_str();
  flags.Bind("--threads", &args->threads, "threads", "Worker threads (0 = all cores)")
      ->capture_default_str();
  cmd->callback([args] {
    args->flags.Check("monitor eval: ", args->options.Validate());
    CheckOutputExtension("--out", args->out, {".json"});
    const MonitorModel model = LoadMonitorModel(args->model);
    FeatureOptions fo;
    fo.beta = model.beta;
    fo.threads = args->threads;
    args->flags.Check("monitor eval: ", fo.Validate());
    const MonitorDataset data = Build(args->inputs, fo, "monitor eval");
    MonitorEvaluation e = EvaluateMonitor(data, model, args->options);
    e.inputs = Joined(args->inputs);
    e.model = args->model;
    if (!args->out.empty()) WriteFileAtomically(args->out, MonitorEvaluationToJson(e));
    std::vector<std::vector<std::string>> rows;
    auto interval = [](double v, double lo, double hi) {
      return std::isfinite(lo) ? fmt::format("{} [{}, {}]", Cell(v, 3), Cell(lo, 3), Cell(hi, 3))
                               : Cell(v, 3);
    };
    for (const ScoreEvaluation& s : e.scores)
      rows.push_back({s.name, s.runtime ? "runtime" : "hindsight",
                      interval(s.auroc, s.auroc_lo, s.auroc_hi),
                      interval(s.auprc, s.auprc_lo, s.auprc_hi), Cell(s.recall, 3),
                      Cell(s.alarm_rate, 3), fmt::format("{}/{}", s.warned, s.collision_scenes),
                      Cell(s.median_lead_s, 2), Cell(s.false_alarm_scenes, 3)});
    PrintTable({"score", "known", "AUROC [95%]", "AUPRC [95%]", "recall", "alarm_rate", "warned",
                "median_lead_s", "false_alarm_scenes"},
               rows);
    std::fprintf(stderr,
                 "monitor eval: %zu scenes, %zu replans, %zu failures (GRM > %g, base rate "
                 "%.3f), %zu scenes with a collision; %d bootstrap resamples%s%s\n",
                 e.scenes, e.replans, e.positives, e.grm_threshold,
                 e.replans > 0 ? static_cast<double>(e.positives) / e.replans : 0.0,
                 e.collision_scenes, e.bootstrap, args->out.empty() ? "" : "; evaluation in ",
                 args->out.c_str());
  });
}

}  // namespace

void AddMonitorCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "monitor",
      "A runtime monitor that predicts, at planning time, whether a replan will turn out to have\n"
      "high hindsight regret (GRM). See docs/monitor.md.");
  cmd->require_subcommand(1);
  AddTrain(cmd);
  AddEval(cmd);
}

}  // namespace hindsight::cli
