// `hindsight example`, `import`, `export`: getting logs in and out.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "driving/example/example_dataset.h"
#include "driving/io/deployment_json.h"
#include "driving/io/import.h"
#include "driving/io/store.h"
#include "driving/reward/reward.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {

void AddExampleCommand(CLI::App& app) {
  struct Args {
    std::string out;
    ExampleOptions options;
    int threads = 0;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "example",
      "Write the built-in example deployment: synthetic highway scenes (cruise, braking lead,\n"
      "cut-in, stopped truck) with candidate sets, predictions and predicted rewards.\n"
      "A store (.db) is resumable: a rerun adds only the scenes it lacks.");
  cmd->add_option("--out", args->out, "Output: a store (.db) or a JSON Lines file (.jsonl)")
      ->required();
  auto& o = args->options;
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags.Bind("--scenes", &o.scenes, "scenes", "Number of scenes")->capture_default_str();
  flags.Bind("--duration", &o.duration_s, "duration_s", "Scene length, seconds")
      ->capture_default_str();
  flags
      .Bind("--replan-every", &o.replan_every_steps, "replan_every_steps",
            "Replanning period, steps")
      ->capture_default_str();
  flags.Bind("--candidates", &o.candidates, "candidates", "Candidate trajectories per replan (K)")
      ->capture_default_str();
  flags.Bind("--horizon", &o.horizon, "horizon", "Planning horizon, steps (H)")
      ->capture_default_str();
  flags.Bind("--humans", &o.humans, "humans", "Human vehicles per scene")->capture_default_str();
  AddSeedOption(cmd, &o.seed, "Seed; scene i uses seed + i");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  cmd->callback([args] {
    const ExampleOptions& opt = args->options;
    if (args->threads < 0)
      throw UsageError(fmt::format("example: --threads {}: must be >= 0", args->threads));
    args->flags.Check("example: ", opt.Validate());
    const bool to_store = !(args->out.ends_with(".jsonl") || args->out.ends_with(".json"));
    if (args->out.ends_with(".json") && opt.scenes != 1) {
      throw UsageError(fmt::format(
          "example: --out {} is a single JSON document but --scenes is {}; use .jsonl or a store",
          args->out, opt.scenes));
    }
    const int threads = ResolveThreadCount(args->threads);
    Progress progress("example", static_cast<std::size_t>(opt.scenes), "scenes");
    std::size_t written = 0, skipped = 0;
    if (to_store) {
      auto store = DeploymentStore::Open(args->out, DeploymentStore::Mode::kCreate);
      // Generate in parallel, write in scene order, a chunk at a time.
      const int chunk = std::max(1, 2 * threads);
      for (int first = 0; first < opt.scenes; first += chunk) {
        const int n = std::min(chunk, opt.scenes - first);
        std::vector<std::optional<Deployment>> batch(n);
        std::vector<char> present(n);  // the store connection is not shared across threads
        for (int i = 0; i < n; ++i) present[i] = store.Has(ExampleSceneId(first + i));
        ParallelFor(n, threads, [&](std::size_t i, int) {
          if (!present[i]) batch[i] = MakeExampleScene(opt, first + static_cast<int>(i));
        });
        for (auto& d : batch) {
          if (d && store.PutIfAbsent(*d))  // another example run may have stored it since
            ++written;
          else
            ++skipped;
          progress.Advance();
        }
      }
    } else {
      std::vector<Deployment> scenes(opt.scenes);
      ParallelFor(scenes.size(), threads, [&](std::size_t i, int) {
        scenes[i] = MakeExampleScene(opt, static_cast<int>(i));
        progress.Advance();
      });
      WriteDeploymentFile(args->out, scenes);
      written = scenes.size();
    }
    progress.Finish();
    std::fprintf(stderr, "example: wrote %zu scenes to %s%s\n", written, args->out.c_str(),
                 skipped ? fmt::format(" ({} already there)", skipped).c_str() : "");
  });
}

void AddImportCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> inputs;
    std::string store;
    bool replace = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "import",
      "Validate hindsight.deployment/1 files (one JSON document or JSON Lines) and add their\n"
      "scenes to a store. Every input is checked before anything is written; each scene is\n"
      "one transaction; scenes already in the store are skipped (so a rerun resumes).");
  cmd->add_option("inputs", args->inputs, "JSON / JSON Lines files")->required();
  cmd->add_option("--store", args->store, "The store to add to (created when missing)")->required();
  cmd->add_flag("--replace", args->replace, "Replace scenes that are already in the store");
  cmd->callback([args] {
    // Pass 1 (nothing is written unless every scene is valid, its reward
    // included: driving/io/scene_rules.h).
    const ImportPlan plan = CheckImportInputs(args->inputs, {});
    // Pass 2.
    Progress progress("import", plan.scenes.size(), "scenes");
    const ImportSummary s = WriteImport(plan, args->store, args->replace, &progress);
    progress.Finish();
    std::fprintf(stderr, "import: %zu scenes added to %s, %zu already there (%s)\n", s.added,
                 args->store.c_str(), args->replace ? s.replaced : s.skipped,
                 args->replace ? "replaced" : "skipped");
  });
}

void AddExportCommand(CLI::App& app) {
  struct Args {
    std::string store;
    std::string out = "-";
    std::vector<std::string> scenes;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "export",
      "Write a store's scenes as hindsight.deployment/1: JSON Lines, or one JSON document\n"
      "when --out ends in .json (exactly one scene). export -> import -> export is "
      "byte-identical.");
  cmd->add_option("store", args->store, "The store")->required();
  cmd->add_option("--out", args->out, "Output file; - for standard output (JSON Lines)")
      ->capture_default_str();
  cmd->add_option("--scene", args->scenes, "Only these scene ids (repeatable)");
  cmd->callback([args] {
    const auto store = DeploymentStore::Open(args->store, DeploymentStore::Mode::kReadOnly);
    std::vector<std::string> ids = args->scenes.empty() ? store.Ids() : args->scenes;
    for (const auto& id : ids)
      if (!store.Has(id)) ThrowInvalid("export: {}: no scene \"{}\"", args->store, id);
    if (args->out == "-") {
      for (const auto& id : ids) WriteDeploymentJsonLine(store.Get(id), std::cout);
      std::cout.flush();
      return;
    }
    if (args->out.ends_with(".json")) {
      if (ids.size() != 1) {
        ThrowInvalid(
            "export: --out {} is a single JSON document but {} scenes were selected; "
            "use a .jsonl file or --scene ID",
            args->out, ids.size());
      }
      const Deployment d = store.Get(ids[0]);
      WriteDeploymentFile(args->out, std::span(&d, 1));
    } else {
      Progress progress("export", ids.size(), "scenes");
      WriteFileAtomically(args->out, [&](std::ostream& out) {
        for (const auto& id : ids) {
          WriteDeploymentJsonLine(store.Get(id), out);
          progress.Advance();
        }
      });
      progress.Finish();
    }
    std::fprintf(stderr, "export: wrote %zu scenes to %s\n", ids.size(), args->out.c_str());
  });
}

void AddCheckCommand(CLI::App& app) {
  auto store_path = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "check",
      "Check a store's integrity: SQLite's own check, rows that belong to no scene, and every\n"
      "scene read back, re-validated and compared with the digest written with it (a deleted\n"
      "or changed row). One line per problem on stderr; exit 0 when intact, 3 when not.");
  cmd->add_option("store", *store_path, "The store")->required();
  cmd->callback([store_path] {
    const auto store = DeploymentStore::Open(*store_path, DeploymentStore::Mode::kReadOnly);
    Progress progress("check", store.Count(), "scenes");
    const StoreCheck c = store.Check([&] { progress.Advance(); });
    progress.Finish();
    for (const std::string& p : c.problems)
      std::fprintf(stderr, "hindsight: check: %s: %s\n", store_path->c_str(), p.c_str());
    const std::string older =
        c.without_digest == 0
            ? ""
            : fmt::format(", {} stored before digests existed (validated only)", c.without_digest);
    const std::string verdict =
        c.problems.empty() ? "intact" : fmt::format("{} problem(s)", c.problems.size());
    std::fprintf(stderr, "check: %s: %zu scenes, %zu verified against their digest%s: %s\n",
                 store_path->c_str(), c.scenes, c.verified, older.c_str(), verdict.c_str());
    if (!c.problems.empty()) throw ExitQuietly{kInvalidInput};
  });
}

}  // namespace hindsight::cli
