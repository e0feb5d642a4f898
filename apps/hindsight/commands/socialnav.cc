// `hindsight socialnav simulate|score|render|export`: the social-navigation
// study of a generative planner (docs/socialnav.md).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "driving/io/score_files.h"
#include "generative/kde.h"
#include "generative/sampler_registry.h"
#include "socialnav/study/deployments.h"
#include "socialnav/study/figure.h"
#include "socialnav/study/scoring.h"
#include "socialnav/study/store.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {
namespace {

using socialnav::study::RenderSocialNavSvg;
using socialnav::study::SocialNavDeployment;
using socialnav::study::SocialNavFigureOptions;
using socialnav::study::SocialNavPanel;
using socialnav::study::SocialNavStore;

// The planner `spec` names, checked against the social-navigation world. An
// unknown spec or a planner of other dimensions is a bad --planner (usage);
// a missing checkpoint stays an I/O error, a broken one invalid input.
std::shared_ptr<const JointSampler> MakePlanner(const std::string& spec) {
  std::shared_ptr<const JointSampler> planner;
  try {
    planner = MakeSampler(spec);
  } catch (const InvalidInput& e) {
    if (std::string_view(e.what()).starts_with("unknown sampler"))
      throw UsageError(fmt::format("--planner {}: {}", spec, e.what()));
    throw;
  }
  if (std::string why =
          socialnav::study::CheckPlannerFitsWorld(*planner, socialnav::study::StudyWorld());
      !why.empty())
    throw UsageError(
        fmt::format("--planner {}: planner {} does not fit the social-navigation world: {}", spec,
                    planner->name(), why));
  return planner;
}

// --planner, or the planner that simulated the store.
std::string PlannerSpec(const std::string& given, const SocialNavStore& store) {
  if (!given.empty()) return given;
  if (std::optional<std::string> stored = store.Planner()) return *stored;
  throw InvalidInput(
      fmt::format("{}: the store has no deployments (and so no planner)", store.path()));
}

// What score and render share: the store, the planner and the regret options.
struct StudyArgs {
  std::string store, planner;
  double delta = 0.1;
  std::string bandwidth = "scott";
  std::string likelihood = "box";
  std::string candidates = "samples";
  double min_support = 1e-12;
  bool no_replay_check = false;
  FlagBinder flags;

  void Add(CLI::App* cmd) {
    flags = FlagBinder(cmd);
    flags.Name("regret.box_half_width", "--delta");
    flags.Name("regret.min_support_probability", "--min-support");
    flags.Name("regret.kde.fixed_bandwidths", "--bandwidth");
    cmd->add_option("store", store, "Social-navigation store (.db)")->required();
    cmd->add_option("--planner", planner,
                    "Planner spec (default: the planner that simulated the store)");
    cmd->add_option("--delta", delta, "Box half width (rad) of the likelihoods, in both dims")
        ->capture_default_str();
    cmd->add_option("--bandwidth", bandwidth,
                    "KDE bandwidths: scott (per step) or a fixed value in rad for both dims")
        ->capture_default_str();
    cmd->add_option("--likelihood", likelihood,
                    "box (box probability, the paper's GRM in [0, 1]) or logpdf (clipped "
                    "log-density, nats)")
        ->check(CLI::IsMember({"box", "logpdf"}))
        ->capture_default_str();
    cmd->add_option("--candidates", candidates,
                    "The max over: samples (the planner's own robot samples) or grid (constant "
                    "headings every <= delta rad)")
        ->check(CLI::IsMember({"samples", "grid"}))
        ->capture_default_str();
    cmd->add_option("--min-support", min_support,
                    "A step is out of the planner's support when the observed human's box "
                    "probability is <= this")
        ->capture_default_str();
    cmd->add_flag("--no-replay-check", no_replay_check,
                  "Score even when the planner's redrawn samples differ from the logged digest "
                  "(another planner)");
  }

  // The store (read-only), the planner's spec and the planner.
  struct Opened {
    SocialNavStore store;
    std::string spec;
    std::shared_ptr<const JointSampler> planner;
  };
  Opened Open() const {
    SocialNavStore s = SocialNavStore::Open(store, SocialNavStore::Mode::kReadOnly);
    std::string spec = PlannerSpec(planner, s);
    auto made = MakePlanner(spec);
    return {std::move(s), std::move(spec), std::move(made)};
  }

  socialnav::study::NavScoreOptions Options() const {
    socialnav::study::NavScoreOptions o;
    o.regret.box_half_width = delta;
    o.regret.min_support_probability = min_support;
    o.regret.likelihood =
        likelihood == "logpdf" ? RegretLikelihood::kLogDensity : RegretLikelihood::kBoxProbability;
    o.regret.kde = ParseFlag("--bandwidth", [&] { return ParseBandwidthSpec(bandwidth, 2); });
    o.candidates = ParseOption([&] { return socialnav::study::ParseCandidateSet(candidates); });
    o.check_replay = !no_replay_check;
    flags.Check("socialnav: ", o.Validate());
    return o;
  }
};

std::string GoalCell(double goal) {
  if (std::isnan(goal)) return "-";
  return std::string(
      socialnav::ToString(static_cast<socialnav::HumanGoal>(static_cast<int>(goal))));
}

void PrintScoreSummary(const std::vector<SocialNavDeployment>& deployments,
                       const ScoreTable& table) {
  namespace c = socialnav::study::nav_columns;
  std::vector<std::vector<std::string>> rows;
  for (const socialnav::study::GroupSummary& g :
       socialnav::study::SummarizeScores(deployments, table))
    rows.push_back({g.group, Cell(g.count, 0), Cell(g.out_of_support, 0),
                    Cell(g.out_of_support_fraction, 3), Cell(g.mean_grm, 3), Cell(g.max_grm, 3),
                    Cell(g.mean_grm_all, 3), Cell(g.close_proximity, 0), Cell(g.mean_grm_close, 3),
                    Cell(g.mean_grm_not_close, 3), Cell(g.grm_close_correlation, 3),
                    Cell(g.mispredicted, 0)});
  PrintTable({"group", "n", "out_of_support", "oos_frac", "mean_grm", "max_grm", "mean_grm_all",
              "close", "grm_close", "grm_not_close", "corr_grm_close", "mispredicted"},
             rows);
  std::vector<std::vector<std::string>> cases;
  const auto col = [&](std::size_t row, const char* name) {
    return table.at(row, static_cast<std::size_t>(table.FindColumn(name)));
  };
  for (std::size_t i = 0; i < deployments.size(); ++i) {
    if (deployments[i].kind != socialnav::study::DeploymentKind::kCase) continue;
    cases.push_back({deployments[i].case_name, Cell(col(i, c::kGrmAvg), 3),
                     Cell(col(i, c::kGrmWst), 3), GoalCell(col(i, c::kPredictedHumanGoal)),
                     GoalCell(col(i, c::kActualHumanGoal)), Cell(col(i, c::kMinDistance), 2),
                     col(i, c::kCloseProximity) != 0 ? "yes" : "no",
                     col(i, c::kOutOfSupport) != 0 ? "yes" : "no"});
  }
  if (cases.empty()) return;
  std::fprintf(stdout, "\n");
  PrintTable({"case", "grm_avg", "grm_wst", "predicted", "actual", "min_distance_m", "close",
              "out_of_support"},
             cases);
}

void AddSimulate(CLI::App* parent) {
  struct Args {
    std::string planner, out, interpolation = "none", robot_goal;
    bool cases = false, replace = false, quiet = false;
    int random = 0, samples = socialnav::study::kPaperNumSamples, threads = 0;
    std::vector<std::string> tracks;
    double lidar_noise_m = 0.0;
    std::uint64_t seed = 1;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "simulate",
      "Deploy a generative planner open loop (one 6-step plan, as on the paper's hardware):\n"
      "the three qualitative cases (--cases), random deployments (--random N) and/or real\n"
      "pedestrians (--tracks). The planner draws --samples joint samples from a logged seed and\n"
      "executes its most likely robot plan; each deployment is stored as hindsight.socialnav/1.");
  cmd->add_option("--planner", args->planner,
                  "Planner spec: socialnav-rules, vqvae:<checkpoint>, ...")
      ->required();
  cmd->add_option("--out", args->out, "Social-navigation store to write (.db)")->required();
  cmd->add_flag("--cases", args->cases,
                "The paper's three cases: nominal, harmless-misprediction, close-proximity");
  cmd->add_option("--random", args->random, "N random deployments (delta ~ U[0,1])")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tracks", args->tracks,
                  "Real pedestrian track files or folders (CITR *_traj_ped_filtered.csv,\n"
                  "ETH/UCY eth_ucy/*.txt)")
      ->expected(1, -1);
  cmd->add_option("--interpolation", args->interpolation,
                  "How a recording slower than 12 Hz (ETH/UCY, 2.5 Hz) reaches the lidar rate:\n"
                  "none (refuse it) or linear")
      ->check(CLI::IsMember({"none", "linear"}))
      ->capture_default_str();
  cmd->add_option("--lidar-noise", args->lidar_noise_m,
                  "Gaussian noise (m) added to real positions at 12 Hz, emulating the lidar")
      ->capture_default_str();
  cmd->add_option("--robot-goal", args->robot_goal,
                  "g^R of random and real deployments: 0, 1, alternate or uniform\n"
                  "(default: uniform for --random, alternate for --tracks)")
      ->check(CLI::IsMember({"0", "1", "alternate", "uniform"}));
  AddSeedOption(cmd, &args->seed, "Study seed (every deployment's seed derives from it)");
  cmd->add_option("--samples", args->samples, "Planner samples per deployment")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--replace", args->replace,
                "Overwrite deployments already in the store (else those of the same setup are "
                "kept: a rerun resumes)");
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  cmd->callback([args] {
    if (!args->cases && args->random == 0 && args->tracks.empty())
      throw UsageError(
          "socialnav simulate: nothing to simulate: give --cases, --random N and/or --tracks PATH");
    CheckOutputExtension("--out", args->out, {".db"});
    if (!(std::isfinite(args->lidar_noise_m) && args->lidar_noise_m >= 0.0))
      throw UsageError(
          fmt::format("--lidar-noise {}: must be a finite number >= 0", args->lidar_noise_m));
    const auto planner = MakePlanner(args->planner);
    const auto rule = [&](socialnav::study::RobotGoalRule fallback) {
      return args->robot_goal.empty() ? fallback
                                      : socialnav::study::ParseRobotGoalRule(args->robot_goal);
    };

    std::vector<socialnav::study::DeploymentSetup> setups;
    if (args->cases) setups = socialnav::study::CaseSetups(args->seed);
    for (auto& s : socialnav::study::RandomSetups(args->random, args->seed,
                                                  rule(socialnav::study::RobotGoalRule::kUniform)))
      setups.push_back(std::move(s));
    socialnav::study::RealSetups real;
    if (!args->tracks.empty()) {
      std::vector<std::filesystem::path> inputs(args->tracks.begin(), args->tracks.end());
      socialnav::study::RealTrackOptions options;
      options.path.upsampling = tracks::ParseInterpolation(args->interpolation);
      options.path.noise_stddev_m = args->lidar_noise_m;
      options.robot_goal = rule(socialnav::study::RobotGoalRule::kAlternate);
      real = socialnav::study::MakeRealSetups(socialnav::study::ResolveTrackInputs(inputs), options,
                                              args->seed);
      for (const socialnav::study::RealFileSummary& f : real.files) {
        if (f.refused.empty()) continue;
        throw UsageError(fmt::format(
            "--tracks: {} is recorded at {} Hz, slower than the hardware path's {} Hz lidar "
            "rate: nearest frames would hold each position for {:.1f} samples (a stop-and-go "
            "walk) and interpolation invents positions nobody observed, so neither is done "
            "silently; pass --interpolation linear to interpolate linearly between observed "
            "samples (marked interpolated, never across a gap){}",
            f.relative_path, f.recording_rate_hz, options.path.input_rate_hz,
            options.path.input_rate_hz / f.recording_rate_hz,
            real.num_refused() > 1
                ? fmt::format(" (and {} more such files)", real.num_refused() - 1)
                : ""));
      }
      if (real.setups.empty())
        throw InvalidInput(fmt::format(
            "--tracks: no episode of {} actions in {} file(s): every track is too short or too "
            "broken (see docs/socialnav.md)",
            options.episode.num_actions, real.files.size()));
      for (auto& s : real.setups) setups.push_back(std::move(s));
    }

    SocialNavStore store = SocialNavStore::Open(args->out, SocialNavStore::Mode::kCreate);
    store.CheckPlanner(args->planner);
    // Resumable: a deployment already stored from the same setup (a killed
    // run's) is kept and skipped; one from other options is refused unless
    // --replace. The rest is deployed in chunks of one transaction each, in
    // setup order, so that a kill loses only the chunk in flight and a
    // resumed store holds its deployments in the order an uninterrupted one
    // does.
    socialnav::study::StoredSetups stored =
        socialnav::study::FindStoredSetups(store, setups, args->samples, args->replace);
    std::vector<SocialNavDeployment> deployments = std::move(stored.kept);
    const std::vector<std::size_t>& todo = stored.todo;
    Progress progress("socialnav simulate", setups.size(), "deployments");
    progress.Advance(setups.size() - todo.size());
    const std::size_t chunk = 8 * static_cast<std::size_t>(ResolveThreadCount(args->threads));
    for (std::size_t begin = 0; begin < todo.size(); begin += chunk) {
      const std::size_t end = std::min(todo.size(), begin + chunk);
      std::vector<socialnav::study::DeploymentSetup> part;
      for (std::size_t k = begin; k < end; ++k) part.push_back(setups[todo[k]]);
      std::vector<SocialNavDeployment> done = socialnav::study::DeployAll(
          *planner, args->planner, part, args->samples, args->threads, &progress);
      store.Put(done, args->replace);
      for (std::size_t k = begin; k < end; ++k) deployments[todo[k]] = std::move(done[k - begin]);
    }
    progress.Finish();

    if (!args->quiet) {
      std::vector<std::vector<std::string>> rows;
      for (const socialnav::study::DeploymentCounts& g :
           socialnav::study::CountByGroup(deployments))
        rows.push_back(
            {g.group, Cell(g.deployments, 0), Cell(g.mispredicted, 0), Cell(g.close_proximity, 0)});
      PrintTable({"group", "deployments", "mispredicted", "close_proximity"}, rows);
    }
    std::fprintf(stderr,
                 "socialnav simulate: %zu deployments (%zu real from %zu track files; %zu already "
                 "in the store) with planner %s, %d samples each, in %.2f s; store %s\n",
                 deployments.size(), real.setups.size(), real.files.size(),
                 setups.size() - todo.size(), args->planner.c_str(), args->samples,
                 progress.ElapsedSeconds(), args->out.c_str());
  });
}

void AddScore(CLI::App* parent) {
  struct Args {
    std::string out, steps;
    StudyArgs study;
    int threads = 0;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "score",
      "Generalized regret of every deployment: the planner's samples are redrawn from the\n"
      "logged seed (checked against the logged digest) and the executed plan is scored against\n"
      "the observed human, GRM_t = max_k P(a_k | human) - P(executed | human), averaged over the\n"
      "6 steps. Deployments whose human leaves the planner's support are flagged, not trusted.");
  args->study.Add(cmd);
  cmd->add_option("--out", args->out, "Write the per-deployment table: scores.csv or .json");
  cmd->add_option("--steps", args->steps, "Also write the per-step table: steps.csv or .json");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Do not print the summary");
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".csv", ".json"});
    CheckOutputExtension("--steps", args->steps, {".csv", ".json"});
    const socialnav::study::NavScoreOptions options = args->study.Options();
    const auto [store, spec, planner] = args->study.Open();
    const std::vector<SocialNavDeployment> deployments = store.GetAll();
    ScoreTable table;
    StepTable steps;
    Progress progress("socialnav score", deployments.size(), "deployments");
    socialnav::study::ScoreDeployments(deployments, *planner, spec, options, args->threads,
                                       store.path(), &table, args->steps.empty() ? nullptr : &steps,
                                       &progress);
    progress.Finish();
    if (!args->out.empty()) WriteScoreTable(table, args->out);
    if (!args->steps.empty()) WriteStepTable(steps, table.params, args->steps);
    if (!args->quiet) PrintScoreSummary(deployments, table);
    std::fprintf(
        stderr,
        "socialnav score: %zu deployments with planner %s (%s) in %.2f s on %d threads%s%s\n",
        deployments.size(), spec.c_str(), options.Describe().c_str(), progress.ElapsedSeconds(),
        ResolveThreadCount(args->threads), args->out.empty() ? "" : "; table in ",
        args->out.c_str());
  });
}

void AddRender(CLI::App* parent) {
  struct Args {
    std::string out;
    std::vector<std::string> scenes;
    StudyArgs study;
    SocialNavFigureOptions figure;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "render",
      "An SVG figure like the paper's Figure 3: per deployment the scene, the planner's samples\n"
      "(coloured by the human goal they go to), the executed robot plan, the observed human,\n"
      "close proximity and the per-step GRM; several deployments side by side.");
  args->study.Add(cmd);
  cmd->add_option("--scene,--scenes", args->scenes,
                  "Deployment id(s), comma-separated (a case also by its name: nominal)")
      ->required()
      ->delimiter(',');
  cmd->add_option("--out", args->out, "The figure (.svg)")->required();
  FlagBinder& flags = args->study.flags;  // the render flags join the study's
  flags
      .Bind("--max-samples", &args->figure.max_samples_drawn, "max_samples_drawn",
            "Draw at most this many samples per deployment")
      ->capture_default_str();
  flags.Bind("--scale", &args->figure.pixels_per_m, "pixels_per_m", "Pixels per metre (10..200)")
      ->capture_default_str();
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".svg"});
    args->study.flags.Check("socialnav render: ", args->figure.Validate());
    const socialnav::study::NavScoreOptions options = args->study.Options();
    const auto [store, spec, planner] = args->study.Open();
    const std::vector<SocialNavDeployment> deployments = store.GetSome(args->scenes);
    std::vector<socialnav::study::DeploymentScore> scores;
    for (const SocialNavDeployment& d : deployments)
      scores.push_back(socialnav::study::ScoreDeployment(d, *planner, options));
    std::vector<SocialNavPanel> panels;
    for (std::size_t i = 0; i < deployments.size(); ++i)
      panels.push_back({&deployments[i], &scores[i],
                        options.regret.likelihood == RegretLikelihood::kLogDensity});
    const std::string svg = RenderSocialNavSvg(panels, args->figure);
    WriteFileAtomically(args->out, svg);
    std::fprintf(stderr, "socialnav render: %zu deployment(s) to %s\n", deployments.size(),
                 args->out.c_str());
  });
}

void AddExport(CLI::App* parent) {
  struct Args {
    std::string store, out;
    std::vector<std::string> scenes;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = parent->add_subcommand(
      "export", "Write deployments as hindsight.socialnav/1 JSON Lines (one document a line).");
  cmd->add_option("store", args->store, "Social-navigation store (.db)")->required();
  cmd->add_option("--out", args->out, "JSON Lines file (.jsonl)")->required();
  cmd->add_option("--scene,--scenes", args->scenes, "Only these deployment id(s), comma-separated")
      ->delimiter(',');
  cmd->callback([args] {
    CheckOutputExtension("--out", args->out, {".jsonl"});
    const SocialNavStore store = SocialNavStore::Open(args->store, SocialNavStore::Mode::kReadOnly);
    // Read (and so validated) before anything is written.
    const std::vector<SocialNavDeployment> deployments = store.GetSome(args->scenes);
    WriteFileAtomically(args->out, [&](std::ostream& out) {
      for (const SocialNavDeployment& d : deployments) out << store.GetJson(d.id) << '\n';
    });
    std::fprintf(stderr, "socialnav export: %zu deployment(s) to %s\n", deployments.size(),
                 args->out.c_str());
  });
}

}  // namespace

void AddSocialNavCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "socialnav",
      "The social-navigation study of a generative planner (docs/method.md §3): simulate "
      "deployments,\n"
      "score them with generalized regret, render figures. See docs/socialnav.md.");
  cmd->require_subcommand(1);
  AddSimulate(cmd);
  AddScore(cmd);
  AddRender(cmd);
  AddExport(cmd);
}

}  // namespace hindsight::cli
