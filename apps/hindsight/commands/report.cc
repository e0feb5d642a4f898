// `hindsight report`: one self-contained HTML page over a scored store
// (driving/report/dataset_report.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/hindsight/cli.h"
#include "driving/report/dataset_report.h"
#include "metrics/mining.h"

namespace hindsight::cli {

void AddReportCommand(CLI::App& app) {
  struct Args {
    std::string store, scores, out, top = "20", renders = "renders", fdr, explain;
    std::vector<std::string> case_studies, figures, monitors;
    bool no_renders = false;
    FlagBinder flags;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML page over a scored store: what was scored, the histogram of\n"
      "scene GRM, GRM against ADE with each metric's failure set, the overlap and "
      "rank-correlation\n"
      "matrices, the failure table (linked to each failure scene's replan page) and, per\n"
      "--casestudy folder, its tables.json (tables, contrasts, tests, dose-response), and any\n"
      "--figure made elsewhere (e.g. socialnav render, perception --figure).");
  cmd->add_option("store", args->store, "The store that was scored (.db)")->required();
  cmd->add_option("--scores", args->scores, "Its score table (score --out: .csv or .json)")
      ->required();
  cmd->add_option("--casestudy", args->case_studies,
                  "A case-study folder with a tables.json (repeatable; one section each)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--figure", args->figures,
                  "An SVG figure to show in a \"Further figures\" section, as FILE.svg or\n"
                  "CAPTION=FILE.svg (repeatable; embedded, so the page stays self-contained)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--monitor", args->monitors,
                  "A runtime-monitor evaluation (monitor eval --out EVAL.json) to show in a\n"
                  "\"Runtime monitor\" section (repeatable)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--fdr", args->fdr,
                  "The p-value file of mine --reference --fdr --pvalues (.csv): a section with\n"
                  "the calibrated failure set next to the --top set");
  cmd->add_option("--explain", args->explain,
                  "A `hindsight explain --json` file: adds a \"Responsible agents\" section");
  cmd->add_option("--top", args->top,
                  "Failure sets: a count N >= 1 or a fraction in (0, 1), as for mine --top")
      ->capture_default_str();
  FlagBinder& flags = args->flags = FlagBinder(cmd);
  auto* renders = flags
                      .Bind("--renders", &args->renders, "renders_dir",
                            "Folder, next to the report, for the failure scenes' replan pages")
                      ->capture_default_str();
  cmd->add_flag("--no-renders", args->no_renders, "Write no scene pages (and no links)")
      ->excludes(renders);
  cmd->add_option("--out", args->out, "The page to write (.html)")->required();
  cmd->callback([args] {
    DatasetReportOptions options;
    options.top = ParseOption([&] { return TopSpec::Parse(args->top); });
    options.renders_dir = args->no_renders ? "" : args->renders;
    options.explain_json = args->explain;
    options.render.explain = !args->explain.empty();  // the scene pages outline the agent too
    if (!args->no_renders && args->renders.empty())
      throw UsageError("report: --renders: must not be empty (use --no-renders for no pages)");
    args->flags.Check("report: ", options.Validate());
    CheckOutputExtension("--out", args->out, {".html"});
    const std::vector<std::filesystem::path> studies(args->case_studies.begin(),
                                                     args->case_studies.end());
    std::vector<ReportFigureFile> figures;
    for (const std::string& f : args->figures) {
      // CAPTION=FILE.svg, unless the whole argument names a file.
      const std::size_t eq = f.find('=');
      if (eq == std::string::npos || std::filesystem::is_regular_file(f))
        figures.push_back({"", f});
      else
        figures.push_back({f.substr(0, eq), f.substr(eq + 1)});
      CheckOutputExtension("--figure", figures.back().svg.string(), {".svg"});
    }
    options.fdr_pvalues = args->fdr;
    options.monitors.assign(args->monitors.begin(), args->monitors.end());
    const DatasetReportSummary s =
        WriteDatasetReport(args->store, args->scores, studies, args->out, options, figures);
    std::fprintf(stderr,
                 "report: wrote %s (%zu scenes, %zu failures, %zu case stud%s, %zu further "
                 "figure%s, %.1f KiB)",
                 args->out.c_str(), s.scenes, s.failures, s.case_studies,
                 s.case_studies == 1 ? "y" : "ies", s.figures, s.figures == 1 ? "" : "s",
                 static_cast<double>(s.page_bytes) / 1024.0);
    if (!s.scene_pages.empty())
      std::fprintf(stderr, " and %zu scene pages in %s/", s.scene_pages.size(),
                   s.scene_pages.front().parent_path().string().c_str());
    std::fprintf(stderr, "\n");
  });
}

}  // namespace hindsight::cli
