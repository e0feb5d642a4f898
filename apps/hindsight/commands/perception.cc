// `hindsight perception`: the perception-failure case study (docs/method.md §3;
// src/perception/study.h; docs/perception.md).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "driving/io/score_files.h"
#include "generative/kde.h"
#include "generative/sampler_registry.h"
#include "perception/figure.h"
#include "perception/study.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {

using namespace perception;  // this file is the perception domain's commands

namespace {

void PrintResult(const PerceptionStudyResult& r) {
  const bool box = r.options.regret.likelihood == RegretLikelihood::kBoxProbability;
  auto goal = [](int g) { return g < 0 ? std::string("none") : fmt::format("g{}", g + 1); };
  std::vector<std::vector<std::string>> rows;
  for (const PerceptionConditionResult& c : r.conditions)
    rows.push_back({c.condition.Name(), fmt::format("{:d}", c.condition.SensorReading()),
                    fmt::format("{:d}", c.condition.TrueReading()), Cell(c.regret.avg, 4),
                    Cell(c.regret.wst, 4), goal(c.executed_goal), c.collides ? "yes" : "no",
                    c.as_expected ? "yes" : "NO"});
  PrintTable({"condition", "reading", "truth", box ? "grm_avg" : "grm_avg_nats",
              box ? "grm_wst" : "grm_wst_nats", "goal", "collides", "as_expected"},
             rows);
  std::printf("\n");
  std::vector<std::string> header{"GRM per step"};
  const std::size_t T = r.conditions.front().regret.steps.size();
  for (std::size_t t = 0; t < T; ++t) header.push_back(fmt::format("t{}", t));
  rows.clear();
  for (const PerceptionConditionResult& c : r.conditions) {
    std::vector<std::string> row{c.condition.Name()};
    for (const GeneralizedRegretStep& s : c.regret.steps) row.push_back(Cell(s.grm, 3));
    rows.push_back(std::move(row));
  }
  PrintTable(header, rows);
}

}  // namespace

void AddPerceptionCommand(CLI::App& app) {
  struct Args {
    std::string planner, out, steps, figure, bandwidth = "scott", likelihood = "box";
    PerceptionStudyOptions options;
    std::optional<double> expect_low, expect_high;
    int figure_samples = PerceptionFigureOptions{}.max_drawn_samples;
    bool quiet = false;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "perception",
      "The perception-failure case study (docs/method.md §3, docs/perception.md): a planner "
      "conditioned\n"
      "on a sensor bit, deployed with the obstacle present/absent and the sensor right/wrong.\n"
      "Per deployment: --samples samples under the sensor's reading, whose mean is the executed\n"
      "trajectory, and --samples under the truth, whose per-step KDE gives the likelihood and\n"
      "whose trajectories are the candidates; generalized regret per step (box ±--delta rad),\n"
      "averaged. Expected: low when the sensor is right, high when it is wrong.");
  cmd->add_option("--planner", args->planner,
                  "Sampler spec: perception-rules or cvae:<checkpoint> (context sensor_bit, robot "
                  "dim robot_heading_rad, no human)")
      ->required();
  cmd->add_option("--out", args->out, "Score table to write: table.csv or table.json")->required();
  cmd->add_option("--steps", args->steps, "Also write the per-step table: steps.csv or .json");
  cmd->add_option("--figure", args->figure, "Also write the 2 x 2 figure: figure.svg");
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags
      .Bind("--samples", &args->options.samples, "samples",
            "Samples per deployment under the reading, and again under the truth")
      ->capture_default_str();
  AddSeedOption(cmd, &args->options.seed, "Seed of every sample stream");
  flags
      .Bind("--delta", &args->options.regret.box_half_width, "regret.box_half_width",
            "Box half width δ, rad")
      ->capture_default_str();
  flags.Name("regret.kde.fixed_bandwidths", "--bandwidth");
  cmd->add_option("--bandwidth", args->bandwidth,
                  "KDE bandwidth: scott (per step) or a fixed value in rad")
      ->capture_default_str();
  cmd->add_option("--likelihood", args->likelihood,
                  "box (box probability, GRM in [0, 1]) or logpdf (clipped log-density, nats)")
      ->check(CLI::IsMember({"box", "logpdf"}))
      ->capture_default_str();
  flags.Name("expected_low_max", "--expect-low");
  flags.Name("expected_high_min", "--expect-high");
  cmd->add_option("--expect-low", args->expect_low,
                  "A sensor-right deployment is as expected when grm_avg <= this (default 0.05; "
                  "logpdf: 1 nat)");
  cmd->add_option("--expect-high", args->expect_high,
                  "A sensor-wrong deployment is as expected when grm_avg >= this (default 0.25; "
                  "logpdf: 5 nats)");
  flags
      .Bind("--figure-samples", &args->figure_samples, "max_drawn_samples",
            "Samples drawn per set and panel in the figure")
      ->capture_default_str();
  flags
      .Bind("--threads", &args->options.threads, "threads",
            "Workers over the four deployments (0 = all cores); results do not depend on it")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Do not print the tables");
  cmd->callback([args] {
    PerceptionStudyOptions o = args->options;
    o.regret.kde = ParseFlag("--bandwidth", [&] { return ParseBandwidthSpec(args->bandwidth, 1); });
    const bool box = args->likelihood == "box";
    o.regret.likelihood = box ? RegretLikelihood::kBoxProbability : RegretLikelihood::kLogDensity;
    const PerceptionExpectation e = DefaultPerceptionExpectation(o.regret.likelihood);
    o.expected_low_max = args->expect_low.value_or(e.low_max);
    o.expected_high_min = args->expect_high.value_or(e.high_min);
    args->flags.Check("perception: ", o.Validate());
    PerceptionFigureOptions figure;
    figure.max_drawn_samples = args->figure_samples;
    args->flags.Check("perception: ", figure.Validate());
    CheckOutputExtension("--out", args->out, {".csv", ".json"});
    CheckOutputExtension("--steps", args->steps, {".csv", ".json"});
    CheckOutputExtension("--figure", args->figure, {".svg"});

    const auto sampler = ParseOption([&] {
      try {
        return MakeSampler(args->planner);
      } catch (const InvalidInput& e) {
        throw InvalidInput(fmt::format("--planner {}: {}", args->planner, e.what()));
      }
    });
    const int num_steps = perception::PerceptionWorld(o.world).num_steps();
    if (const std::string why = CheckPerceptionPlanner(*sampler, num_steps); !why.empty())
      throw UsageError(fmt::format("--planner {}: {}", args->planner, why));

    const PerceptionStudyResult r = RunPerceptionStudy(*sampler, o);
    const ScoreTable table = PerceptionScoreTable(r);
    WriteScoreTable(table, args->out);
    if (!args->steps.empty()) WriteStepTable(PerceptionStepTable(r), table.params, args->steps);
    if (!args->figure.empty()) WriteFileAtomically(args->figure, RenderPerceptionFigure(r, figure));
    if (!args->quiet) PrintResult(r);
    int unexpected = 0;
    for (const PerceptionConditionResult& c : r.conditions) unexpected += !c.as_expected;
    std::fprintf(stderr,
                 "perception: planner %s, 4 deployments x 2 x %d samples in %.2f s; %s; table in "
                 "%s%s%s%s%s\n",
                 r.planner.c_str(), o.samples, r.seconds,
                 unexpected == 0 ? "all as expected"
                                 : fmt::format("{} of 4 NOT as expected", unexpected).c_str(),
                 args->out.c_str(), args->steps.empty() ? "" : ", steps in ", args->steps.c_str(),
                 args->figure.empty() ? "" : ", figure in ", args->figure.c_str());
  });
}

}  // namespace hindsight::cli
