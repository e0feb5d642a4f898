// `hindsight train-predictor`, `eval-predictor`, `finetune`: the learned
// ego-conditioned predictor (src/learned; docs/learned.md).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "core/progress.h"
#include "driving/io/scene_sources.h"
#include "driving/prediction/registry.h"
#include "learned/predictor/dataset.h"
#include "learned/predictor/evaluation.h"
#include "learned/predictor/training.h"
#include "storage/atomic_file.h"
#include "storage/failure_list.h"
#include "storage/id_list.h"

namespace hindsight::cli {
namespace {

using learned::Dataset;
using learned::EpochReport;

// Reads the samples of the scenes of `store` that pass `filter`, with a progress bar.
Dataset Load(const std::string& store, const learned::SceneFilter& filter, int threads) {
  auto source = OpenSceneSource({store});
  Progress progress("read " + store, source->size(), "scenes");
  Dataset d = learned::LoadDataset(*source, filter, learned::DatasetOptions{}, threads,
                                   [&](std::size_t, std::size_t) { progress.Advance(); });
  progress.Finish();
  return d;
}

std::string Describe(const Dataset& d) {
  return fmt::format("{} scenes, {} samples, {} humans", d.scenes.size(), d.samples.size(),
                     d.num_humans());
}

void PrintEpoch(const EpochReport& e) {
  std::printf(
      "epoch %d/%d  lr %.2e  loss %.4f (pred %.4f, ec %.4f, div %.4f)  val ADE %s FDE %s minADE "
      "%s minFDE %s m  %.1f s\n",
      e.epoch, e.epochs, e.lr, e.loss, e.pred, e.ec, e.div, Cell(e.val_ade_m, 3).c_str(),
      Cell(e.val_fde_m, 3).c_str(), Cell(e.val_min_ade_m, 3).c_str(),
      Cell(e.val_min_fde_m, 3).c_str(), e.seconds);
  std::fflush(stdout);
}

// --scenes: a failure-list file (`hindsight mine --out`,
// storage/failure_list.h), or a comma-separated list.
std::vector<std::string> SceneList(const std::string& arg) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(arg, ec)) {
    std::vector<std::string> ids = ReadFailureList(arg);
    if (ids.empty()) throw UsageError(fmt::format("--scenes {}: the file lists no scene", arg));
    return ids;
  }
  std::vector<std::string> ids = SplitIdList(arg);
  if (ids.empty()) throw UsageError(fmt::format("--scenes \"{}\": no scene id", arg));
  return ids;
}

// One row of the eval-predictor table.
struct EvalRow {
  std::string predictor;
  learned::OpenLoopErrors errors;
};

// The eval-predictor table as a file, CSV or JSON by the extension of `path`
// (hindsight.openloop/1, docs/cli.md): NaN is an empty CSV field / JSON null,
// numbers in their shortest round-trip form. Written atomically
// (WriteFileAtomically). Throws IoError naming `path`.
void WriteEvalTable(const std::string& path, const std::string& data, const std::string& split,
                    const std::vector<EvalRow>& rows) {
  constexpr const char* kFormat = "hindsight.openloop/1";
  const std::vector<std::string> names = {"predictor", "K",        "humans",   "ADE_m",
                                          "FDE_m",     "minADE_m", "minFDE_m", "ms_per_sample"};
  auto numbers = [](const learned::OpenLoopErrors& e) {
    return std::vector<double>{e.mean.ade_m, e.mean.fde_m, e.mean.min_ade_m, e.mean.min_fde_m,
                               1e3 * e.seconds_per_sample};
  };
  std::string text;
  if (std::filesystem::path(path).extension() == ".json") {
    nlohmann::ordered_json doc = {{"format", kFormat}, {"data", data}, {"split", split}};
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const EvalRow& r : rows) {
      nlohmann::ordered_json row = {
          {names[0], r.predictor}, {names[1], r.errors.max_modes}, {names[2], r.errors.humans}};
      const std::vector<double> v = numbers(r.errors);
      for (std::size_t i = 0; i < v.size(); ++i)
        row[names[3 + i]] =
            std::isnan(v[i]) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v[i]);
      list.push_back(std::move(row));
    }
    doc["rows"] = std::move(list);
    text = doc.dump() + "\n";
  } else {
    auto field = [](const std::string& f) {  // RFC 4180 quoting
      if (f.find_first_of(",\"\n") == std::string::npos) return f;
      std::string q = "\"";
      for (char c : f) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      return q + "\"";
    };
    // data= is last: it takes the rest of the line (a path may hold spaces).
    text = fmt::format("# {} split={} data={}\n{}\n", kFormat, split, data, fmt::join(names, ","));
    for (const EvalRow& r : rows) {
      text += fmt::format("{},{},{}", field(r.predictor), r.errors.max_modes, r.errors.humans);
      for (double v : numbers(r.errors)) text += std::isnan(v) ? "," : fmt::format(",{}", v);
      text += '\n';
    }
  }
  WriteFileAtomically(path, text);
}

// A predictor spec, where a bare path to an existing .pt file means "learned:PATH".
std::string SpecOf(const std::string& model) {
  std::error_code ec;
  if (model.find(':') == std::string::npos && std::filesystem::is_regular_file(model, ec))
    return "learned:" + model;
  return model;
}

}  // namespace

void AddTrainPredictorCommand(CLI::App& app) {
  struct Args {
    std::string data, out, loss = "pred,div,ec";
    learned::TrainOptions options;
    double val_fraction = 0.1;
    std::uint64_t split_seed = 0;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "train-predictor",
      "Train the learned ego-conditioned predictor (docs/learned.md) on a store of simulated\n"
      "scenes, e.g. the `source` data of `hindsight simulate --behavior source --predictor cv\n"
      "--ego-noise 1 --no-replans`. Scenes are split into train / validation by a stable hash of\n"
      "their id. A checkpoint is written after every epoch (atomically); --resume continues it.");
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  cmd->add_option("--data", args->data, "Store of scenes to learn from (.db)")->required();
  cmd->add_option("--out", args->out, "Model checkpoint to write (.pt)")->required();
  flags.Bind("--epochs", &args->options.epochs, "epochs", "Training epochs")->capture_default_str();
  flags.Bind("--batch-size", &args->options.batch_size, "batch_size", "Scenes per batch")
      ->capture_default_str();
  flags.Bind("--lr", &args->options.lr, "lr", "Adam learning rate (cosine-decayed to 10 %)")
      ->capture_default_str();
  AddSeedOption(cmd, &args->options.seed, "Seed of the initial weights and the shuffling");
  cmd->add_option("--loss", args->loss, "Loss terms: pred[,div][,ec]")->capture_default_str();
  cmd->add_option("--val-fraction", args->val_fraction,
                  "Fraction of scenes held out for validation")
      ->capture_default_str();
  cmd->add_option("--split-seed", args->split_seed, "Seed of the train / validation split")
      ->capture_default_str();
  flags.Bind("--d-model", &args->options.model.d_model, "model.d_model", "Token width")
      ->capture_default_str();
  flags.Bind("--layers", &args->options.model.layers, "model.layers", "Attention layers")
      ->capture_default_str();
  flags.Bind("--hidden", &args->options.model.hidden, "model.hidden", "Hidden width")
      ->capture_default_str();
  flags.Bind("--modes", &args->options.model.modes, "model.modes", "K joint modes")
      ->capture_default_str();
  flags
      .Bind("--threads", &args->options.threads, "threads",
            "Workers for reading and featurising (training uses one torch thread)")
      ->capture_default_str();
  cmd->add_flag("--resume", args->options.resume, "Continue the checkpoint at --out, if there");
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".pt"});
    args->options.loss = ParseOption([&] { return learned::LossWeights::Parse(args->loss); });
    args->flags.Check("train-predictor: ", args->options.Validate());
    if (!(args->val_fraction >= 0.0 && args->val_fraction < 1.0))
      throw UsageError(fmt::format("--val-fraction {}: must be in [0, 1)", args->val_fraction));
    auto [train, val] = learned::SplitByScene(Load(args->data, {}, args->options.threads),
                                              args->val_fraction, args->split_seed);
    std::printf("train-predictor: train %s; validation %s\n", Describe(train).c_str(),
                Describe(val).c_str());
    std::fflush(stdout);
    const learned::TrainReport r = learned::TrainPredictor(train, val, args->options, args->out,
                                                           PrintEpoch, /*show_progress=*/true);
    if (r.resumed_from > 0)
      std::printf("resumed after epoch %d of %d\n", r.resumed_from, args->options.epochs);
    std::printf("model: %lld parameters -> %s\n", static_cast<long long>(r.parameters),
                args->out.c_str());
    std::string groups;
    for (const learned::ParameterGroup& g : learned::ParameterGroups(args->options.model))
      groups += fmt::format(
          "{}{} {} ({:.1f} %)", groups.empty() ? "" : ", ", g.name, g.parameters,
          100.0 * static_cast<double>(g.parameters) / static_cast<double>(r.parameters));
    std::printf("parameter groups (finetune --unfreeze): %s\n", groups.c_str());
  });
}

void AddEvalPredictorCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> models;
    std::string data, split = "all", scenes, out;
    double val_fraction = 0.1;
    std::uint64_t split_seed = 0;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "eval-predictor",
      "Open-loop ADE / FDE (most likely mode) and minADE / minFDE (over all K modes) of one or\n"
      "more predictors on the scenes of a store, every 0.5 s, each conditioned on the ego's\n"
      "logged future. MODEL: cv, idm, learned:FILE.pt (or just FILE.pt), torchscript:FILE.pt.");
  cmd->add_option("models", args->models, "Predictors to evaluate")->required();
  cmd->add_option("--data", args->data, "Store of scenes (.db)")->required();
  cmd->add_option("--split", args->split,
                  "all, train or val (the train-predictor split of the scene ids)")
      ->capture_default_str();
  cmd->add_option("--val-fraction", args->val_fraction, "As given to train-predictor")
      ->capture_default_str();
  cmd->add_option("--split-seed", args->split_seed, "As given to train-predictor")
      ->capture_default_str();
  cmd->add_option("--scenes", args->scenes, "Only these scenes: a file of ids or a comma list");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Also write the table: table.csv or table.json");
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".csv", ".json"});
    learned::SceneFilter filter;
    if (args->split == "train") {
      filter.split = learned::SceneFilter::Split::kTrain;
    } else if (args->split == "val") {
      filter.split = learned::SceneFilter::Split::kValidation;
    } else if (args->split != "all") {
      throw UsageError(fmt::format("--split \"{}\": must be all, train or val", args->split));
    }
    filter.val_fraction = args->val_fraction;
    filter.split_seed = args->split_seed;
    if (!args->scenes.empty()) filter.scenes = SceneList(args->scenes);
    std::vector<PredictorFactory> factories;
    for (const std::string& m : args->models)
      factories.push_back(ParseOption([&] { return MakePredictorFactory(SpecOf(m)); }));
    const Dataset data = Load(args->data, filter, args->threads);
    std::printf("eval-predictor: %s (%s split) %s\n", args->data.c_str(), args->split.c_str(),
                Describe(data).c_str());
    std::vector<std::vector<std::string>> rows;
    std::vector<EvalRow> results;
    for (std::size_t i = 0; i < factories.size(); ++i) {
      Progress progress("predict " + args->models[i], data.samples.size(), "samples");
      const learned::OpenLoopErrors e = learned::EvaluateOpenLoop(
          factories[i], data, args->threads, [&](std::size_t, std::size_t) { progress.Advance(); });
      progress.Finish();
      rows.push_back({args->models[i], std::to_string(e.max_modes), std::to_string(e.humans),
                      Cell(e.mean.ade_m, 3), Cell(e.mean.fde_m, 3), Cell(e.mean.min_ade_m, 3),
                      Cell(e.mean.min_fde_m, 3), Cell(1e3 * e.seconds_per_sample, 2)});
      results.push_back({args->models[i], e});
    }
    PrintTable({"predictor", "K", "humans", "ADE_m", "FDE_m", "minADE_m", "minFDE_m", "ms/sample"},
               rows);
    if (!args->out.empty()) WriteEvalTable(args->out, args->data, args->split, results);
  });
}

void AddFineTuneCommand(CLI::App& app) {
  struct Args {
    std::string model, data, scenes, out, loss = "pred", val_data;
    learned::FineTuneOptions options;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "finetune",
      "Fine-tune a trained predictor on chosen scenes of a store (e.g. the high-regret scenes\n"
      "`hindsight mine` found), with everything but --unfreeze frozen (the paper: the second\n"
      "half of the future decoder, lr 5e-5, 25 epochs, prediction loss only).");
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  cmd->add_option("--model", args->model, "Base checkpoint (.pt)")->required();
  cmd->add_option("--data", args->data, "Store holding the scenes (.db)")->required();
  cmd->add_option("--scenes", args->scenes,
                  "Scenes to train on: a file of ids (one per line) or a comma list")
      ->required();
  flags
      .Bind("--unfreeze", &args->options.unfreeze, "unfreeze",
            "Groups that train: decoder-last-half, decoder-last, decoder, mode-head, "
            "interaction, encoders, all (comma-separated)")
      ->capture_default_str();
  flags.Bind("--lr", &args->options.lr, "lr", "Adam learning rate (constant)")
      ->capture_default_str();
  flags.Bind("--epochs", &args->options.epochs, "epochs", "Epochs")->capture_default_str();
  flags.Bind("--batch-size", &args->options.batch_size, "batch_size", "Scenes per batch")
      ->capture_default_str();
  cmd->add_option("--loss", args->loss, "Loss terms: pred[,div][,ec]")->capture_default_str();
  AddSeedOption(cmd, &args->options.seed, "Shuffling seed");
  cmd->add_option("--val-data", args->val_data,
                  "Store whose every scene is reported each epoch (e.g. source validation)");
  flags.Bind("--threads", &args->options.threads, "threads", "Workers for reading and featurising")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Fine-tuned checkpoint to write (.pt)")->required();
  cmd->add_flag("--resume", args->options.resume,
                "Continue the checkpoint at --out, if there (the same fine-tuning, killed)");
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".pt"});
    args->options.loss = ParseOption([&] { return learned::LossWeights::Parse(args->loss); });
    args->flags.Check("finetune: ", args->options.Validate());
    // Checks the model file and the groups before any work (a bad value: exit 2).
    const auto [total, trainable] =
        ParseOption([&] { return learned::CountParameters(args->model, args->options.unfreeze); });
    learned::SceneFilter filter;
    filter.scenes = SceneList(args->scenes);
    const Dataset data = Load(args->data, filter, args->options.threads);
    const Dataset val =
        args->val_data.empty() ? Dataset{} : Load(args->val_data, {}, args->options.threads);
    std::printf("finetune: %s; %lld of %lld parameters train (%.1f %%: %s)\n",
                Describe(data).c_str(), static_cast<long long>(trainable),
                static_cast<long long>(total),
                100.0 * static_cast<double>(trainable) / static_cast<double>(total),
                args->options.unfreeze.c_str());
    std::fflush(stdout);
    const learned::TrainReport r = learned::FineTune(args->model, data, val, args->options,
                                                     args->out, PrintEpoch, /*show_progress=*/true);
    if (r.resumed_from > 0)
      std::printf("resumed after epoch %d of %d\n", r.resumed_from, args->options.epochs);
    std::printf("model -> %s\n", args->out.c_str());
  });
}

}  // namespace hindsight::cli
