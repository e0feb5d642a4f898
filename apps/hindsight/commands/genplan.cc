// `hindsight train-vqvae` and `hindsight train-cvae`: the learned generative
// planners (src/genplan; docs/genplan.md). Progress per epoch on stderr, the
// summary on stdout; the summary is measured on the written checkpoint,
// loaded back through the sampler registry ("vqvae:<out>", "cvae:<out>").
#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "generative/sampler_registry.h"
#include "learned/planners/cvae.h"
#include "learned/planners/evaluation.h"
#include "learned/planners/vqvae.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::cli {
namespace {

using learned::planners::EpochSummary;
using learned::planners::TrainLoopOptions;

// What both commands read.
struct CommonArgs {
  std::string out;
  int demos = socialnav::kPaperDatasetSize;
  bool quiet = false;
  FlagBinder flags;
};

void AddCommonOptions(CLI::App* cmd, CommonArgs* common, TrainLoopOptions* loop) {
  FlagBinder& flags = common->flags = FlagBinder(cmd);
  cmd->add_option("--out", common->out, "Checkpoint to write (.pt)")->required();
  cmd->add_option("--demos", common->demos, "Training demonstrations to generate")
      ->capture_default_str();
  AddSeedOption(cmd, &loop->seed,
                "Seed of the demonstrations, the initial weights and the shuffling");
  flags.Bind("--epochs", &loop->epochs, "loop.epochs", "Training epochs")->capture_default_str();
  flags.Bind("--batch", &loop->batch_size, "loop.batch_size", "Demonstrations per Adam step")
      ->capture_default_str();
  flags.Bind("--lr", &loop->lr, "loop.lr", "Adam learning rate (constant)")->capture_default_str();
  cmd->add_flag("--quiet", common->quiet, "No per-epoch progress on stderr");
}

// The checks both commands make before any work (usage errors, exit 2).
void CheckCommon(const std::string& command, const CommonArgs& common, int min_demos,
                 const std::string& options_error) {
  CheckOutputExtension("--out", common.out, {".pt"});
  if (common.demos < min_demos || common.demos > 10000000)
    throw UsageError(fmt::format("--demos {}: must be in [{}, 10000000]", common.demos, min_demos));
  common.flags.Check(command + ": ", options_error);
}

learned::planners::EpochCallback Progress(const CommonArgs& common) {
  if (common.quiet) return {};
  return [](const EpochSummary& e) {
    std::fprintf(stderr, "%s\n", learned::planners::FormatEpoch(e).c_str());
    std::fflush(stderr);
  };
}

void PrintTraining(const std::string& out, const char* format, std::int64_t parameters, int demos,
                   const std::vector<EpochSummary>& epochs, double seconds) {
  std::printf("model: %lld parameters -> %s (%s)\n", static_cast<long long>(parameters),
              out.c_str(), format);
  std::string losses;
  for (const auto& [name, value] : epochs.back().losses)
    losses += fmt::format("{}{} {:.4f}", losses.empty() ? "" : ", ", name, value);
  std::printf("training: %d demos, %zu epochs in %.1f s (one thread); final %s\n", demos,
              epochs.size(), seconds, losses.c_str());
}

void PrintSamplingSpeed(const JointSampler& sampler, const SamplerContext& context) {
  std::string speeds;
  for (int s : {250, 500})
    speeds += fmt::format("{}{:.0f} samples/s at S = {}", speeds.empty() ? "" : ", ",
                          learned::planners::MeasureSamplesPerSecond(sampler, context, s, 0.3), s);
  std::printf("sampling (one thread): %s\n", speeds.c_str());
}

void PrintVqVaeSummary(const std::string& out, const learned::planners::VqVaeTrainReport& r,
                       const socialnav::RuleBasedGenerator& generator,
                       const std::vector<socialnav::SocialNavDemo>& demos) {
  using socialnav::OutcomeName;
  PrintTraining(out, learned::planners::kVqVaeFormat, r.parameters, r.num_demos, r.epochs,
                r.seconds);
  std::printf(
      "codes: purity %.4f (after the k-means initialisation %.4f); min code distance %.3f\n",
      r.codes.purity, r.initial_codes.purity, r.min_code_distance);
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < r.codes.usage.size(); ++k) {
    const int major = r.codes.majority[k];
    int total = 0;
    for (int c : r.codes.counts[k]) total += c;
    rows.push_back({std::to_string(k), Cell(r.codes.usage[k]), major < 0 ? "-" : OutcomeName(major),
                    major < 0 ? "-" : Cell(static_cast<double>(r.codes.counts[k][major]) / total)});
  }
  PrintTable({"code", "usage", "outcome", "share"}, rows);

  const auto sampler = MakeSampler("vqvae:" + out);
  constexpr int kContexts = 2000, kPerContext = 50, kAtContext = 10000;
  const learned::planners::OutcomeFrequencyComparison all =
      learned::planners::CompareOutcomeFrequencies(*sampler, generator, kContexts, kPerContext, 1);
  const learned::planners::OutcomeFrequencyComparison mid =
      learned::planners::CompareOutcomeFrequenciesAt(*sampler, generator, {0.5, 0}, kAtContext, 2);
  const learned::planners::OutcomeFrequencyComparison right =
      learned::planners::CompareOutcomeFrequenciesAt(*sampler, generator, {0.9, 0}, kAtContext, 3);
  std::printf(
      "\noutcome frequencies, generator (exact) vs model: all contexts (%d x %d samples, "
      "delta ~ U[0, 1), g uniform) and at two contexts (%d samples each)\n",
      kContexts, kPerContext, kAtContext);
  rows.clear();
  for (int o = 0; o < socialnav::kNumOutcomes; ++o)
    rows.push_back({OutcomeName(o), Cell(all.expected[o]), Cell(all.model[o]),
                    Cell(mid.expected[o]), Cell(mid.model[o]), Cell(right.expected[o]),
                    Cell(right.model[o])});
  rows.push_back({"max |diff|", "", Cell(all.MaxAbsDifference()), "", Cell(mid.MaxAbsDifference()),
                  "", Cell(right.MaxAbsDifference())});
  PrintTable(
      {"outcome", "all gen", "all model", "d=0.5,g=0 gen", "model", "d=0.9,g=0 gen", "model"},
      rows);

  constexpr int kSpreadDemos = 1000, kPerDemo = 20;
  const std::size_t n = std::min<std::size_t>(demos.size(), kSpreadDemos);
  const learned::planners::SpreadComparison spread = learned::planners::CompareWithinOutcomeSpread(
      *sampler, generator.world(), std::span(demos).first(n), kPerDemo, 4);
  std::printf(
      "\nwithin-outcome spread of the heading offsets per step, rad (pooled std; %zu demos, "
      "%d samples at each demo's context)\n",
      n, kPerDemo);
  rows.clear();
  for (std::size_t t = 0; t < spread.data_robot_rad.size(); ++t)
    rows.push_back({std::to_string(t + 1), Cell(spread.data_robot_rad[t]),
                    Cell(spread.model_robot_rad[t]), Cell(spread.data_human_rad[t]),
                    Cell(spread.model_human_rad[t])});
  PrintTable({"step", "robot data", "robot model", "human data", "human model"}, rows);
  std::printf("\n");
  PrintSamplingSpeed(*sampler, socialnav::SocialNavRuleSampler::ToSamplerContext({0.5, 0}));
}

void PrintCvaeSummary(const std::string& out, const learned::planners::CvaeTrainReport& r,
                      const perception::PerceptionWorld& world) {
  PrintTraining(out, learned::planners::kCvaeFormat, r.parameters, r.num_demos, r.epochs,
                r.seconds);
  const auto sampler = MakeSampler("cvae:" + out);
  constexpr int kSamples = 2000;
  const learned::planners::GoalReachRates rates =
      learned::planners::MeasureGoalReaching(*sampler, world, kSamples, 1);
  std::printf("\ngoal reaching (%d samples per bit)\n", kSamples);
  std::vector<std::vector<std::string>> rows;
  for (int bit = 0; bit < 2; ++bit)
    rows.push_back({std::to_string(bit), bit == 1 ? "g_2" : "g_1", Cell(rates.correct_goal[bit]),
                    Cell(rates.no_goal[bit])});
  PrintTable({"sensor_bit", "goal", "reached", "neither"}, rows);
  constexpr int kSpreadSamples = 2000;
  std::printf(
      "\nspread of the heading per step, rad (std over %d samples per bit; data = the "
      "demonstrator)\n",
      kSpreadSamples);
  const perception::PerceptionRuleSampler demonstrator(world);
  std::array<learned::planners::StepSpread, 2> spread;
  for (int bit = 0; bit < 2; ++bit)
    spread[bit] = learned::planners::ComparePerStepSpread(
        *sampler, demonstrator, perception::PerceptionRuleSampler::ToSamplerContext(bit == 1),
        kSpreadSamples, 5 + bit);
  rows.clear();
  for (int t = 0; t < spread[0].horizon; ++t)
    rows.push_back({std::to_string(t + 1), Cell(spread[0].reference[t]), Cell(spread[0].model[t]),
                    Cell(spread[1].reference[t]), Cell(spread[1].model[t])});
  PrintTable({"step", "bit 0 data", "bit 0 model", "bit 1 data", "bit 1 model"}, rows);
  std::printf("\n");
  PrintSamplingSpeed(*sampler, perception::PerceptionRuleSampler::ToSamplerContext(true));
}

// Both commands: the common options, --hidden, the model's own options
// (`add_options`), the checks, then `run` on the checked options.
template <typename Options>
void AddTrainCommand(CLI::App& app, const std::string& name, const std::string& help, int min_demos,
                     const std::function<void(FlagBinder&, Options*)>& add_options,
                     const std::function<void(const CommonArgs&, const Options&)>& run) {
  struct Args {
    CommonArgs common;
    Options options;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(name, help);
  AddCommonOptions(cmd, &args->common, &args->options.loop);
  args->common.flags
      .Bind("--hidden", &args->options.model.hidden, "model.hidden", "Width of every hidden layer")
      ->capture_default_str();
  add_options(args->common.flags, &args->options);
  cmd->callback([args, name, min_demos, run] {
    CheckCommon(name, args->common, min_demos, args->options.Validate());
    run(args->common, args->options);
  });
}

}  // namespace

void AddTrainVqVaeCommand(CLI::App& app) {
  AddTrainCommand<learned::planners::VqVaeTrainOptions>(
      app, "train-vqvae",
      "Train the VQ-VAE social-navigation planner (docs/genplan.md) on the rule-based\n"
      "generator's joint trajectories (docs/method.md §3), write the checkpoint "
      "(hindsight.vqvae/1,\n"
      "atomically, after every epoch) and print what it reproduces: code purity, outcome\n"
      "frequencies against the generator, per-step spread against the data, samples/s.\n"
      "The checkpoint is the sampler \"vqvae:<out>\".",
      learned::planners::VqVaeConfig{}.num_codes,
      [](FlagBinder& flags, learned::planners::VqVaeTrainOptions* o) {
        flags
            .Bind("--code-noise", &o->model.code_noise_stddev, "model.code_noise_stddev",
                  "Standard deviation of the noise on the quantised code (latent units)")
            ->capture_default_str();
      },
      [](const CommonArgs& common, const learned::planners::VqVaeTrainOptions& options) {
        const socialnav::RuleBasedGenerator generator;
        const auto demos = generator.Generate(common.demos, options.loop.seed);
        const learned::planners::VqVaeTrainReport r = learned::planners::TrainVqVae(
            demos, generator.world(), options, common.out, Progress(common));
        PrintVqVaeSummary(common.out, r, generator, demos);
      });
}

void AddTrainCvaeCommand(CLI::App& app) {
  AddTrainCommand<learned::planners::CvaeTrainOptions>(
      app, "train-cvae",
      "Train the CVAE perception planner (docs/genplan.md) on the perception world's\n"
      "demonstrations (docs/method.md §3, second case), write the checkpoint (hindsight.cvae/1,\n"
      "atomically, after every epoch) and print the goal-reaching rates and the per-step\n"
      "spread per sensor bit, and samples/s. The checkpoint is the sampler \"cvae:<out>\".",
      1,
      [](FlagBinder& flags, learned::planners::CvaeTrainOptions* o) {
        flags.Bind("--latent", &o->model.latent_dim, "model.latent_dim", "Latent dimension")
            ->capture_default_str();
      },
      [](const CommonArgs& common, const learned::planners::CvaeTrainOptions& options) {
        const perception::PerceptionWorld world;
        const auto demos = world.Generate(common.demos, options.loop.seed);
        const learned::planners::CvaeTrainReport r =
            learned::planners::TrainCvae(demos, world, options, common.out, Progress(common));
        PrintCvaeSummary(common.out, r, world);
      });
}

}  // namespace hindsight::cli
