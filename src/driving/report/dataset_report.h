// The dataset report (`hindsight report`): one self-contained HTML page over
// a scored store, the page a researcher opens first. No network, no scripts:
// inline SVG and CSS only (the page is also well-formed XML). It shows, in
// order (the element ids in brackets):
//   1. what was scored: the store, its scenes, the score table's parameters,
//      and how to read the page [summary, score-params]; a contents list
//      [contents];
//   2. the distribution of scene GRM (AvgReg, grm_avg) as a histogram on a
//      log axis with the scenes of GRM 0 in a bin of their own
//      [grm-distribution, fig-grm-histogram];
//   3. GRM against ADE per scene, each metric's top-N failure set marked
//      (both / GRM only / ADE only / neither): the paper's overlap figure
//      [grm-vs-ade, fig-grm-ade];
//   4. the overlap |A∩B|/|A| of the metrics' failure sets and the Spearman
//      correlation of their rankings, as coloured grids (the numbers
//      `hindsight compare` prints) [agreement, fig-overlap,
//      fig-rank-correlation];
//   5. the failure table: the top-N scenes by GRM with their scores and,
//      when the table has them, closed-loop measures, each linked to its
//      animated replan page (driving/report/render.h) [failures, failure-table];
//      with options.explain_json, the responsible agents of the explained
//      replans (driving/report/explain_section.h) [explain, explain-table];
//   6. one section per case study (driving/report/casestudy_report.h)
//      [casestudy-1, casestudy-2, ...];
//   7. when given, the calibrated failure set of `mine --reference --fdr
//      --pvalues` next to the top-N set (driving/report/fdr_section.h) [fdr];
//   8. when given, further figures: SVG files made elsewhere (the
//      social-navigation and perception figures of scripts/paper.sh), each
//      embedded as a data: image so that its styles and ids stay its own
//      [figures, figure-1, figure-2, ...].
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "driving/io/fdr_file.h"
#include "driving/monitor/evaluation.h"
#include "driving/report/casestudy_report.h"
#include "driving/report/render.h"
#include "metrics/failure_sets.h"
#include "metrics/mining.h"
#include "metrics/score_table.h"

namespace hindsight {

/// How the report is made.
struct DatasetReportOptions {
  /// The failure sets (scatter markers, overlap, the failure table): each
  /// ranking metric's top scenes by its `_avg` column, as `hindsight mine
  /// --top` (metrics/mining.h); TRFD's set is its flagged scenes.
  TopSpec top = TopSpec::Count(20);
  /// Folder for the failure scenes' replan pages, relative to the report's
  /// folder (a relative path without ".."); empty: no pages, no links.
  std::string renders_dir = "renders";
  /// Histogram resolution: bins per decade of GRM, in [1, 20].
  int bins_per_decade = 4;
  /// How the scene pages are drawn. Its beta is replaced by the score
  /// table's, so that a page shows the GRM the table has.
  RenderOptions render;
  /// Runtime-monitor evaluations (`monitor eval --out`), one "Runtime
  /// monitor" section each (driving/report/monitor_section.h); none: no section.
  std::vector<std::filesystem::path> monitors;
  /// The p-value file of `mine --reference --fdr --pvalues`
  /// (driving/io/fdr_file.h): the "Calibrated failure set" section
  /// (driving/report/fdr_section.h); empty: none.
  std::filesystem::path fdr_pvalues;
  /// A `hindsight explain --json` file: adds the "Responsible agents" section
  /// (driving/report/explain_section.h) after the failure table; empty: none.
  std::filesystem::path explain_json;

  /// Empty when valid, else "bins_per_decade = 0: must be in [1, 20]".
  std::string Validate() const;
};

/// A figure made elsewhere, shown in the page's "Further figures" section.
struct ReportFigure {
  std::string caption;  ///< plain text
  std::string source;   ///< where it came from (shown under it)
  std::string svg;      ///< the SVG document
};

/// What the page says besides the scores.
struct DatasetReportInputs {
  std::string store_path;        ///< the store that was scored (shown, not read)
  std::size_t store_scenes = 0;  ///< scenes in the store
  /// Scored scenes that are not in the store (shown as a warning when > 0).
  std::size_t scenes_not_in_store = 0;
  std::string scores_path;                    ///< the score table's file
  std::vector<CaseStudyTables> case_studies;  ///< one section each, in order
  /// Scene id -> the relative link of its replan page; a failure scene not
  /// in the map is listed without a link.
  std::map<std::string, std::string> scene_pages;
  std::vector<ReportFigure> figures;  ///< further figures, in order
  /// Runtime-monitor evaluations (`report --monitor`), one section each
  /// (driving/report/monitor_section.h) [monitor-1, ...].
  std::vector<MonitorEvaluation> monitors;
  std::optional<FdrFile> fdr;   ///< the calibrated failure set, when given
  std::string fdr_path;         ///< its file (shown)
  std::string explain_section;  ///< RenderExplainSection's HTML, "" for none
};

/// A further figure to read from a file: its caption (empty: the file's
/// name) and the SVG file.
struct ReportFigureFile {
  std::string caption;
  std::filesystem::path svg;
};

/// The closed-loop columns the failure table shows when the score table has
/// them (`score --closed-loop`), in table order.
inline constexpr std::array<std::string_view, 6> kReportClosedLoopColumns{
    "collision_cost",  "frames_in_collision", "collision_severity",
    "off_road_frames", "progress_m",          "min_separation_m"};

/// The page. `scores` must have a grm_avg column; the other metrics and the
/// closed-loop columns are shown when present. Throws InvalidInput when
/// options are invalid or grm_avg is missing (naming inputs.scores_path).
std::string RenderDatasetReportHtml(const ScoreTable& scores, const DatasetReportInputs& inputs,
                                    const DatasetReportOptions& options);

/// The file name of a scene's page: the id with every character outside
/// [A-Za-z0-9._-] replaced by '_', plus ".html" ("cut-in-0002.html").
std::string ScenePageFileName(std::string_view scene);

/// What WriteDatasetReport did.
struct DatasetReportSummary {
  std::filesystem::path page;                      ///< the report written
  std::size_t page_bytes = 0;                      ///< its size
  std::size_t scenes = 0;                          ///< scenes in the score table
  std::size_t failures = 0;                        ///< scenes in the failure table
  std::vector<std::filesystem::path> scene_pages;  ///< the replan pages written
  std::size_t case_studies = 0;                    ///< sections
  std::size_t figures = 0;                         ///< further figures
};

/// Reads the store (read-only) and the score table (CSV or JSON), reads
/// `case_study_dirs`/tables.json and the `figures`' SVG files, writes the
/// report to `out` and, unless
/// options.renders_dir is empty, the failure scenes' replan pages
/// (RenderSceneHtml, opened at their highest-GRM replan) into
/// out's folder / renders_dir. Throws InvalidInput for invalid options, a
/// score table without grm_avg, a failure scene missing from the store (with
/// renders), a bad tables.json, a figure file that is not an SVG document or
/// a bad options.fdr_pvalues file (driving/io/fdr_file.h) or a bad
/// options.monitors file;
/// IoError when a file cannot be read or written.
DatasetReportSummary WriteDatasetReport(const std::filesystem::path& store,
                                        const std::filesystem::path& scores,
                                        std::span<const std::filesystem::path> case_study_dirs,
                                        const std::filesystem::path& out,
                                        const DatasetReportOptions& options,
                                        std::span<const ReportFigureFile> figures = {});

}  // namespace hindsight
