// `hindsight simulate`: the driving world in closed loop, written to a store.
#include <fmt/format.h>

#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>

#include "apps/hindsight/cli.h"
#include "apps/hindsight/run.h"
#include "core/error.h"
#include "core/progress.h"
#include "distributed/simulate_ranks.h"
#include "driving/io/store.h"
#include "driving/prediction/registry.h"
#include "driving/scenarios/scenarios.h"

namespace hindsight::cli {
namespace {

// The provenance value of `key` in `d`, or "".
std::string ProvenanceOf(const Deployment& d, const std::string& key) {
  for (const auto& [k, v] : d.provenance)
    if (k == key) return v;
  return "";
}

// The closed-loop measure `name` of `d` (driving/sim/closed_loop.h ToList), or 0.
double MeasureOf(const Deployment& d, const std::string& name) {
  for (const auto& [k, v] : d.closed_loop)
    if (k == name) return v;
  return 0.0;
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  struct Args {
    SuiteOptions suite;
    SimulationOptions sim;
    std::string predictor = "idm";
    std::string out;
    int threads = 0;
    bool no_replans = false;
    bool replace = false;
    bool quiet = false;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "simulate",
      "Drive the robot through a scenario suite in closed loop: the tree planner (docs/method.md "
      "§2)\n"
      "with an ego-conditioned predictor against reactive traffic (IDM, MOBIL, gap acceptance)\n"
      "whose drivers come from a behavior distribution. Every scene is stored with its replans\n"
      "(candidates, executed leaf, predictions, predicted rewards) and closed-loop measures.\n"
      "Resumable: scenes already in the store are skipped (--replace re-simulates them).");
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags
      .Bind("--suite", &args->suite.suite, "suite",
            "Scenario suite: default (every template in turn) or one template")
      ->capture_default_str();
  flags.Bind("--scenes", &args->suite.scenes, "scenes", "Number of scenes")->capture_default_str();
  AddSeedOption(cmd, &args->suite.seed, "Suite seed (scene i uses a seed derived from it)");
  flags
      .Bind("--behavior", &args->suite.behavior, "behavior",
            "Driver behavior distribution: deployment (shifted) or source")
      ->capture_default_str();
  flags.Bind("--duration", &args->suite.duration_s, "duration_s", "Scene length (s)")
      ->capture_default_str();
  flags.Bind("--dt", &args->suite.dt_s, "dt_s", "Simulation step (s)")->capture_default_str();
  flags
      .Bind("--replicate", &args->suite.replicate, "replicate",
            "Traffic replicate: 0 = the scenes as drawn; R > 0 keeps each scene's map,\n"
            "vehicles and initial states and re-draws every driver's parameters")
      ->capture_default_str();
  flags
      .Bind("--replan-period", &args->sim.replan_period_s, "replan_period_s",
            "Time between replans (s), a multiple of --dt")
      ->capture_default_str();
  cmd->add_option("--predictor", args->predictor, "Predictor: cv, idm (or a registered prefix:arg)")
      ->capture_default_str();
  flags
      .Bind("--ego-noise", &args->sim.ego_noise.scale, "ego_noise.scale",
            "Perturb the robot's own driving by this scale (OU noise on its executed plan;\n"
            "1 = the default model, 0 = off): data for training predictors")
      ->capture_default_str();
  cmd->add_flag("--no-replans", args->no_replans,
                "Store no replans (states, map, measures and provenance only): training data,\n"
                "~30x smaller, nothing for score to score");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Deployment store to write (.db)")->required();
  cmd->add_flag("--replace", args->replace, "Re-simulate scenes already in the store");
  cmd->add_flag("--quiet", args->quiet, "Do not print the per-template summary");
  cmd->callback([args] {
    args->sim.log_replans = !args->no_replans;
    args->flags.Check("simulate: ", args->suite.Validate());
    args->flags.Check("simulate: ", args->sim.ValidateFor(args->suite.dt_s));
    if (args->threads < 0)
      throw UsageError(fmt::format("simulate: --threads {}: must be >= 0", args->threads));
    CheckOutputExtension("--out", args->out, {".db"});
    const PredictorFactory factory =
        ParseOption([&] { return MakePredictorFactory(args->predictor); });
    const std::string predictor_name = factory()->name();
    // Catch an unknown suite or behavior before any work.
    ParseOption([&] { return MakeScenario(args->suite, 0); });

    // Across ranks (mpirun), rank 0 alone opens the store, checks a resumed
    // run and tells the others which scenes it has; each rank simulates its
    // share and rank 0 writes every scene in suite order.
    Communicator& ranks = World();
    std::optional<DeploymentStore> store;
    std::map<std::string, bool> have;  // the store's scene ids
    if (ranks.rank() == 0) {
      store.emplace(DeploymentStore::Open(args->out, DeploymentStore::Mode::kCreate));
      for (const std::string& id : store->Ids()) have[id] = true;
    }
    // A resumed run must continue the same experiment: the scenes already there
    // must have been simulated with this predictor, behavior, replicate, ego
    // noise and replan logging (the provenance keys SimulateScenario writes; a
    // key it leaves out means the default).
    const std::vector<std::pair<std::string, std::string>> wanted = {
        {"predictor", predictor_name},
        {"behavior", args->suite.behavior},
        {"replicate", fmt::format("{}", args->suite.replicate)},
        {"ego_noise",
         args->sim.ego_noise.enabled() ? fmt::format("{}", args->sim.ego_noise.scale) : "0"},
        {"replans", args->sim.log_replans ? "logged" : "not logged"},
    };
    const std::map<std::string, std::string> absent_means = {
        {"replicate", "0"}, {"ego_noise", "0"}, {"replans", "logged"}};
    if (ranks.rank() == 0 && !args->replace) {
      for (int i = 0; i < args->suite.scenes; ++i) {
        const Scenario s = MakeScenario(args->suite, i);
        if (!have.count(s.id)) continue;
        const Deployment d = store->Get(s.id);
        std::string stored_list, wanted_list;
        bool same = true;
        for (const auto& [key, value] : wanted) {
          std::string stored = ProvenanceOf(d, key);
          if (stored.empty() && absent_means.count(key)) stored = absent_means.at(key);
          same = same && stored == value;
          const std::string sep = stored_list.empty() ? "" : ", ";
          stored_list += fmt::format("{}{} \"{}\"", sep, key, stored);
          wanted_list += fmt::format("{}{} \"{}\"", sep, key, value);
        }
        if (!same)
          throw InvalidInput(fmt::format(
              "{}: scene \"{}\" was simulated with {}, not {}: write to another --out, or pass "
              "--replace",
              args->out, s.id, stored_list, wanted_list));
        break;  // one check is enough: a store is written by one configuration
      }
    }
    if (ranks.size() > 1) {  // the other ranks learn the ids, one per line
      std::string ids;
      for (const auto& [id, stored] : have) ids += id + "\n";
      ids = ranks.Broadcast(std::move(ids));
      for (std::size_t at = 0; at < ids.size();) {
        const std::size_t end = ids.find('\n', at);
        have[ids.substr(at, end - at)] = true;
        at = end + 1;
      }
    }
    std::map<std::string, std::vector<double>> by_template;  // collisions, cost, progress
    Progress progress("simulate", static_cast<std::size_t>(args->suite.scenes), "scenes");
    std::function<bool(const std::string&)> skip;  // none when there is nothing to skip
    if (!args->replace && !have.empty())
      skip = [&](const std::string& id) { return have.count(id) > 0; };
    const SuiteSummary s = SimulateSuiteAcrossRanks(
        args->suite, args->sim, factory, args->threads, skip,
        [&](Deployment&& log) {
          store->Put(log, /*replace=*/have.count(log.scene) > 0);
          auto& t = by_template[ProvenanceOf(log, "template")];
          t.resize(5, 0.0);
          t[0] += 1;
          t[1] += MeasureOf(log, "frames_in_collision") > 0 ? 1 : 0;
          t[2] += MeasureOf(log, "total_collision_cost");
          t[3] += MeasureOf(log, "off_road_frames");
          t[4] += MeasureOf(log, "progress_m");
        },
        ranks, ranks.rank() == 0 ? &progress : nullptr);
    if (ranks.rank() != 0) return;
    progress.Finish();
    if (!args->quiet && !by_template.empty()) {
      std::vector<std::vector<std::string>> rows;
      for (const auto& [name, t] : by_template)
        rows.push_back({name, Cell(t[0], 0), Cell(t[1], 0), Cell(t[2], 2), Cell(t[3], 0),
                        Cell(t[4] / t[0], 1)});
      PrintTable({"template", "scenes", "with_collision", "collision_cost", "off_road_frames",
                  "mean_progress_m"},
                 rows);
    }
    const double rate = s.seconds > 0 ? s.simulated_seconds / s.seconds : 0.0;
    const std::string layout = ranks.size() > 1
                                   ? fmt::format("{} ranks x {} threads", ranks.size(), s.threads)
                                   : fmt::format("{} threads", s.threads);
    const std::string writing = ranks.size() > 1
                                    ? fmt::format(
                                          "rank 0 decoding and writing scenes {:.1f} s ({:.1f} MB "
                                          "received)",
                                          s.sink_seconds, s.received_bytes / 1e6)
                                    : fmt::format("writing scenes {:.1f} s", s.sink_seconds);
    std::fprintf(
        stderr,
        "simulate: %d scenes (%d simulated, %d already in the store) with predictor %s "
        "in %.1f s on %s: %.1f scene-s per wall-s; planner %.1f%% of the time; %s; "
        "store %s\n",
        s.scenes, s.simulated, s.skipped, predictor_name.c_str(), s.seconds, layout.c_str(), rate,
        s.seconds > 0 ? 100.0 * s.planner_seconds / (s.seconds * s.threads * ranks.size()) : 0.0,
        writing.c_str(), args->out.c_str());
  });
}

}  // namespace hindsight::cli
