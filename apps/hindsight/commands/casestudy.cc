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
    FlagBinder flags;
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
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  cmd->add_option("--model", args->model, "Base predictor checkpoint (train-predictor)")
      ->required();
  cmd->add_option("--out", args->out, "Folder for every artefact and the tables")->required();
  flags.Bind("--scenes", &o.scenes, "scenes", "Scenes in the deployment suite (N)")
      ->capture_default_str();
  AddSeedOption(cmd, &o.seed, "Suite seed");
  flags.Bind("--suite", &o.suite, "suite", "Scenario suite")->capture_default_str();
  flags
      .Bind("--behavior", &o.behavior, "behavior",
            "Driver behavior of the deployment (deployment-hard: the harder shift)")
      ->capture_default_str();
  flags.Bind("--duration", &o.duration_s, "duration_s", "Scene length (s)")->capture_default_str();
  flags.Bind("--top", &o.top, "top", "Failure set: the top fraction by AvgReg")
      ->capture_default_str();
  flags
      .Bind("--holdout-high", &o.holdout_high, "holdout_high",
            "Held-out failure scenes (-1: 3 per 96 scenes, rounded)")
      ->capture_default_str();
  flags
      .Bind("--holdout-low", &o.holdout_low, "holdout_low",
            "Held-out other scenes (-1: 17 per 96 scenes, rounded)")
      ->capture_default_str();
  flags
      .Bind("--split-seed", &o.split_seed, "split_seed",
            "Seed of the hold-out and of the random sets")
      ->capture_default_str();
  flags.Bind("--set-size", &o.set_size, "set_size", "Scenes in the Low / Random / High sets")
      ->capture_default_str();
  flags.Bind("--all-size", &o.all_size, "all_size", "Scenes in the All set (0 = the whole pool)")
      ->capture_default_str();
  flags.Bind("--dose", &o.dose, "dose", "High-regret scenes per dose-response set (comma list)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_flag("--no-ablations", args->no_ablations, "Skip WstReg, High +div, High +col,+div");
  flags.Bind("--seeds", &o.seeds, "seeds", "Fine-tuning seeds per method")->capture_default_str();
  flags.Bind("--epochs", &o.epochs, "epochs", "Fine-tuning epochs")->capture_default_str();
  flags.Bind("--lr", &o.lr, "lr", "Fine-tuning learning rate (constant)")->capture_default_str();
  flags.Bind("--batch-size", &o.batch_size, "batch_size", "Scenes per batch")
      ->capture_default_str();
  flags
      .Bind("--unfreeze", &o.unfreeze, "unfreeze",
            "Parameter groups that train, or auto (the group closest to the paper's 8.5 %)")
      ->capture_default_str();
  flags.Bind("--replicates", &o.replicates, "replicates", "Traffic replicates per held-out scene")
      ->capture_default_str();
  flags.Bind("--source-data", &o.source_data, "source_data",
             "Store of source scenes for Table 1's source validation split");
  flags
      .Bind("--source-val-fraction", &o.source_val_fraction, "source_val_fraction",
            "As given to train-predictor")
      ->capture_default_str();
  flags.Bind("--bootstrap", &o.bootstrap_resamples, "bootstrap_resamples", "Bootstrap resamples")
      ->capture_default_str();
  flags.Bind("--title", &o.title, "title", "Title of the tables (default: N = <scenes>)");
  flags.Bind("--threads", &o.threads, "threads", "Workers (0 = all cores; one torch thread each)")
      ->capture_default_str();
  cmd->callback([args] {
    args->options.ablations = !args->no_ablations;
    args->flags.Check("casestudy: ", args->options.Validate());
    const casestudy::CaseStudyResult r =
        casestudy::RunCaseStudy(args->model, args->out, args->options, stderr);
    std::printf("casestudy: %zu fine-tuned models, %zu re-deployed scene rows -> %s\n",
                r.jobs.size(), r.rows.size(), r.tables_json.c_str());
  });
}

}  // namespace hindsight::cli
