// `hindsight render`: pictures of one scene in hindsight (SVG / HTML).
#include "driving/report/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "storage/atomic_file.h"

namespace hindsight::cli {

void AddRenderCommand(CLI::App& app) {
  struct Args {
    std::string input, scene, out;
    std::optional<std::int64_t> step;
    RenderOptions options;
    bool no_horizon_boxes = false;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "render",
      "Draw one scene in hindsight: lanes, agents as boxes, the candidate set coloured by its\n"
      "hindsight probability P(a_k) (Luce-Shepard, beta), the executed (blue) and hindsight-best\n"
      "(green) candidate, each human's observed future (solid) against the predicted modes\n"
      "(dashed), and GRM, RM, rewards, probabilities and ADE. --step N with .svg: that replan;\n"
      "without --step, .svg: the replans with the highest GRM side by side; .html: every replan\n"
      "as an animation with a GRM-over-time chart (opens at --step, or the highest GRM).");
  cmd->add_option("input", args->input, "A store (.db) or a JSON / JSON Lines file")->required();
  cmd->add_option("--scene", args->scene, "Scene id")->required();
  cmd->add_option("--step", args->step, "Simulation step of a replan");
  cmd->add_option("--out", args->out, "Output: file.svg or file.html")->required();
  auto& o = args->options;
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  flags.Bind("--beta", &o.beta, "beta", "Luce-Shepard rationality beta (>= 0)")
      ->capture_default_str();
  flags.Bind("--radius", &o.view_radius_m, "view_radius_m", "View keeps to ego +- this, metres")
      ->capture_default_str();
  flags.Bind("--scale", &o.pixels_per_m, "pixels_per_m", "Pixels per metre")->capture_default_str();
  flags
      .Bind("--top", &o.strip_replans, "strip_replans",
            "Replans in the .svg strip (without --step)")
      ->capture_default_str();
  flags
      .Bind("--interval-ms", &o.play_interval_ms, "play_interval_ms",
            "HTML animation: milliseconds per frame")
      ->capture_default_str();
  cmd->add_flag("--explain", args->options.explain,
                "Outline the replan's responsible agent (the top contributor to RM, as\n"
                "`hindsight explain` finds it) in red, with its share of RM");
  cmd->add_flag("--no-horizon-boxes", args->no_horizon_boxes,
                "Do not draw the humans' boxes at the end of the horizon");
  AddPrecisionFlags(cmd, &o.precision);
  cmd->callback([args] {
    RenderOptions opt = args->options;
    opt.horizon_boxes = !args->no_horizon_boxes;
    args->flags.Check("render: ", opt.Validate());
    CheckOutputExtension("--out", args->out, {".svg", ".html"});
    const bool html = args->out.ends_with(".html");

    const Deployment d = LoadScene("render", args->input, args->scene);
    std::optional<std::size_t> replan;
    if (args->step) replan = ReplanAtStep("render", args->input, d, *args->step);
    std::string document;
    std::string what;
    if (html) {
      document = RenderSceneHtml(d, opt, args->input, replan);
      what = fmt::format("{} replans of scene {}", d.replans.size(), d.scene);
    } else if (replan) {
      document = RenderReplanSvg(d, *replan, opt, args->input);
      what = fmt::format("step {} of scene {}", *args->step, d.scene);
    } else {
      document = RenderStripSvg(d, opt, args->input);
      what = fmt::format("the {} highest-GRM replans of scene {}",
                         std::min<std::size_t>(d.replans.size(), opt.strip_replans), d.scene);
    }
    WriteFileAtomically(args->out, document);
    std::fprintf(stderr, "render: wrote %s (%s, %.1f KiB)\n", args->out.c_str(), what.c_str(),
                 static_cast<double>(document.size()) / 1024.0);
  });
}

}  // namespace hindsight::cli
