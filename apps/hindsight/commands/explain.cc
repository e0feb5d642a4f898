// `hindsight explain`: whose error was it at a replan (docs/explain.md).
#include "driving/sim/explain.h"

#include <fmt/format.h>

#include <cstdio>
#include <optional>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "driving/io/scene_sources.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {

void AddExplainCommand(CLI::App& app) {
  struct Args {
    std::string input, scene, json;
    std::optional<std::int64_t> step;
    std::optional<int> top;
    int agents = 8;
    bool no_causal = false;
    SceneExplainOptions options;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "explain",
      "Whose error was it: split a replan's regret by agent. RM = r_best - r_exec is a sum of\n"
      "one interaction term per agent (the tpp collision term) and ego-only terms (lane,\n"
      "progress, control); each agent's share is printed beside its ADE/FDE, with GRM recomputed\n"
      "without it. For logs of `hindsight simulate` also the causal check: the planner re-run at\n"
      "that replan with each nearby agent's prediction replaced by its observed future.\n"
      "--scene ID [--step N] (default: the scene's highest-GRM replan), or --top N scenes.");
  cmd->add_option("input", args->input, "A store (.db) or a JSON / JSON Lines file")->required();
  auto* scene = cmd->add_option("--scene", args->scene, "Scene id");
  cmd->add_option("--step", args->step, "Simulation step of a replan (with --scene)")->needs(scene);
  cmd->add_option("--top", args->top,
                  "Instead of --scene: the N scenes with the highest-GRM replans, each at it")
      ->excludes(scene);
  cmd->add_option("--json", args->json, "Also write everything as JSON (hindsight.explain/1)");
  cmd->add_option("--agents", args->agents, "Agents listed per table")->capture_default_str();
  cmd->add_flag("--no-causal", args->no_causal, "Skip the causal re-plan");
  auto& o = args->options;
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags.Bind("--beta", &o.beta, "beta", "Luce-Shepard rationality beta (>= 0)")
      ->capture_default_str();
  flags
      .Bind("--radius", &o.radius_m, "radius_m",
            "Causal re-plan: correct each agent within this many metres of the ego")
      ->capture_default_str();
  AddPrecisionFlags(cmd, &o.precision);
  cmd->callback([args] {
    SceneExplainOptions opt = args->options;
    opt.causal = !args->no_causal;
    args->flags.Check("explain: ", opt.Validate());
    if (args->scene.empty() && !args->top)
      throw UsageError("explain: give --scene ID (optionally --step N) or --top N");
    if (args->top && *args->top < 1)
      throw UsageError(fmt::format("explain: --top {}: must be >= 1", *args->top));
    if (args->agents < 1)
      throw UsageError(fmt::format("explain: --agents {}: must be >= 1", args->agents));
    CheckOutputExtension("--json", args->json, {".json"});
    std::vector<SceneExplanation> all;
    if (args->top) {
      auto source = OpenSceneSource({args->input});
      all = ExplainTopScenes(*source, *args->top, opt);
    } else {
      const Deployment d = LoadScene("explain", args->input, args->scene);
      std::optional<std::size_t> replan;
      if (args->step) replan = ReplanAtStep("explain", args->input, d, *args->step);
      all.push_back(ExplainScene(d, replan, opt, args->input));
    }
    for (std::size_t i = 0; i < all.size(); ++i)
      std::fputs((i > 0 ? "\n" + FormatExplanation(all[i], args->agents)
                        : FormatExplanation(all[i], args->agents))
                     .c_str(),
                 stdout);
    const ExplainAgreement g = Agreement(all);
    if (all.size() > 1)
      std::printf(
          "\nexplain: %zu replans; %d with RM > 0 re-planned faithfully, %d of them with a causal "
          "top agent, %d of those the log's top contributor\n",
          all.size(), g.replans, g.causal_top, g.agree);
    if (!args->json.empty()) {
      WriteFileAtomically(args->json, ExplanationJson(all, opt, args->input));
      std::fprintf(stderr, "explain: wrote %s\n", args->json.c_str());
    }
  });
}

}  // namespace hindsight::cli
