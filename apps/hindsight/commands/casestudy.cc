// `hindsight casestudy`: the paper's fine-tuning case study in one command
// (src/casestudy; docs/casestudy.md).
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "apps/hindsight/cli.h"
#include "casestudy/case_study.h"
#include "core/error.h"

namespace hindsight::cli {

void AddCaseStudyCommand(CLI::App& app) {
  struct Args {
    std::string model, out;
    casestudy::CaseStudyOptions options;
    bool no_ablations = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "casestudy",
      "The paper's fine-tuning case study: deploy --model closed loop on the suite, score it,\n"
      "mine the top --top by AvgReg, hold out a stratified evaluation set, fine-tune the\n"
      "Low / Random / High / All sets (and the ablations and dose-response mixes) over --seeds,\n"
      "re-deploy every model on the held-out scenes with --replicates traffic replicates, and\n"
      "write tables.md / tables.json (Tables 1-3, bootstrap CIs, permutation tests) into --out.\n"
      "Resumable: rerun the same command and finished work is reused.");
  auto& o = args->options;
  cmd->add_option("--model", args->model, "Base predictor checkpoint (train-predictor)")
      ->required();
  cmd->add_option("--out", args->out, "Folder for every artefact and the tables")->required();
  cmd->add_option("--scenes", o.scenes, "Scenes in the deployment suite (N)")
      ->capture_default_str();
  AddSeedOption(cmd, &o.seed, "Suite seed");
  cmd->add_option("--suite", o.suite, "Scenario suite")->capture_default_str();
  cmd->add_option("--behavior", o.behavior,
                  "Driver behavior of the deployment (deployment-hard: the harder shift)")
      ->capture_default_str();
  cmd->add_option("--duration", o.duration_s, "Scene length (s)")->capture_default_str();
  cmd->add_option("--top", o.top, "Failure set: the top fraction by AvgReg")->capture_default_str();
  cmd->add_option("--holdout-high", o.holdout_high,
                  "Held-out failure scenes (-1: 3 per 96 scenes, rounded)")
      ->capture_default_str();
  cmd->add_option("--holdout-low", o.holdout_low,
                  "Held-out other scenes (-1: 17 per 96 scenes, rounded)")
      ->capture_default_str();
  cmd->add_option("--split-seed", o.split_seed, "Seed of the hold-out and of the random sets")
      ->capture_default_str();
  cmd->add_option("--set-size", o.set_size, "Scenes in the Low / Random / High sets")
      ->capture_default_str();
  cmd->add_option("--all-size", o.all_size, "Scenes in the All set (0 = the whole pool)")
      ->capture_default_str();
  cmd->add_option("--dose", o.dose, "High-regret scenes per dose-response set (comma list)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_flag("--no-ablations", args->no_ablations, "Skip WstReg, High +div, High +col,+div");
  cmd->add_option("--seeds", o.seeds, "Fine-tuning seeds per method")->capture_default_str();
  cmd->add_option("--epochs", o.epochs, "Fine-tuning epochs")->capture_default_str();
  cmd->add_option("--lr", o.lr, "Fine-tuning learning rate (constant)")->capture_default_str();
  cmd->add_option("--batch-size", o.batch_size, "Scenes per batch")->capture_default_str();
  cmd->add_option("--unfreeze", o.unfreeze,
                  "Parameter groups that train, or auto (the group closest to the paper's 8.5 %)")
      ->capture_default_str();
  cmd->add_option("--replicates", o.replicates, "Traffic replicates per held-out scene")
      ->capture_default_str();
  cmd->add_option("--source-data", o.source_data,
                  "Store of source scenes for Table 1's source validation split");
  cmd->add_option("--source-val-fraction", o.source_val_fraction, "As given to train-predictor")
      ->capture_default_str();
  cmd->add_option("--bootstrap", o.bootstrap_resamples, "Bootstrap resamples")
      ->capture_default_str();
  cmd->add_option("--title", o.title, "Title of the tables (default: N = <scenes>)");
  cmd->add_option("--threads", o.threads, "Workers (0 = all cores; one torch thread each)")
      ->capture_default_str();
  cmd->callback([args] {
    args->options.ablations = !args->no_ablations;
    if (const auto why = args->options.Validate(); !why.empty())
      throw UsageError("casestudy: " + why);
    const casestudy::CaseStudyResult r =
        casestudy::RunCaseStudy(args->model, args->out, args->options, stderr);
    std::printf("casestudy: %zu fine-tuned models, %zu re-deployed scene rows -> %s\n",
                r.jobs.size(), r.rows.size(), r.tables_json.c_str());
  });
}

}  // namespace hindsight::cli
