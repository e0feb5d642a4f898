#include "driving/report/fdr_section.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "report/chart.h"
#include "report/html.h"

namespace hindsight {

std::string RenderFdrSection(const FdrFile& fdr, const std::string& fdr_path,
                             const ScoreTable& scores, const MineResult& top,
                             const std::map<std::string, std::string>& scene_pages) {
  std::string out =
      "<section id=\"fdr\">\n<h2>Calibrated failure set (conformal p-values, BH)</h2>\n";
  std::set<std::string> in_table(scores.scenes.begin(), scores.scenes.end());
  std::set<std::string> top_ids;
  for (const MinedScene& m : top.scenes) top_ids.insert(scores.scenes[m.index]);
  std::size_t not_in_table = 0, both = 0;
  std::vector<const FdrFileRow*> listed;
  std::set<std::string> listed_ids;
  for (const FdrFileRow& row : fdr.rows) {
    if (!in_table.contains(row.scene)) ++not_in_table;
    if (row.flagged) both += top_ids.contains(row.scene) ? 1 : 0;
    if (row.flagged || top_ids.contains(row.scene)) {
      listed.push_back(&row);
      listed_ids.insert(row.scene);
    }
  }
  std::string cutoff = "nothing is flagged";
  if (fdr.k > 0) {
    cutoff = fmt::format("a scene is flagged when p \u2264 {}", FormatSignificant(fdr.p_cutoff));
    if (std::isnan(fdr.score_cutoff))
      cutoff += " (the score threshold differs by template: mine --by-template)";
    else
      cutoff += fmt::format(
          ", i.e. when its {} exceeds {}", fdr.column,
          std::isinf(fdr.score_cutoff) ? "\u2212\u221e" : FormatSignificant(fdr.score_cutoff, 4));
  }
  out += fmt::format(
      "<p>Each scene's conformal p-value is (1 + the number of reference scenes that score at "
      "least as high) / (n_ref + 1), against {} reference scenes ({}) where prediction is as "
      "good as it gets; Benjamini-Hochberg at false-discovery rate q = {} over the m = {} "
      "scored scenes flags <b>{}</b>: {}. Under exchangeability of the non-failures with the "
      "reference, the expected share of false alarms among the flagged scenes is at most q. "
      "The top-{} set by GRM (grm_avg) is a hand-picked quantile; {} scene{} in both.</p>\n",
      fdr.n_ref, EscapeXml(fdr.reference.empty() ? "reference" : fdr.reference),
      fmt::format("{}", fdr.q), fdr.m, fdr.k, EscapeXml(cutoff), top.scenes.size(), both,
      both == 1 ? " is" : "s are");
  if (not_in_table > 0) {
    out += fmt::format(
        "<p class=\"note\"><b>Warning:</b> {} scene{} of {} {} not in the score table: was it "
        "mined from another table?</p>\n",
        not_in_table, not_in_table == 1 ? "" : "s", EscapeXml(fdr_path),
        not_in_table == 1 ? "is" : "are");
  }
  // The top-N scenes the p-value file does not have still get a row.
  std::vector<std::pair<std::string, double>> extra;
  for (const MinedScene& m : top.scenes)
    if (!listed_ids.contains(scores.scenes[m.index]))
      extra.emplace_back(scores.scenes[m.index], m.score);
  struct Row {
    std::string scene;
    double score, p, q_value;
    bool flagged, in_top;
  };
  std::vector<Row> rows;
  for (const FdrFileRow* r : listed)
    rows.push_back({r->scene, r->score, r->p, r->q_value, r->flagged, top_ids.contains(r->scene)});
  for (const auto& [scene, score] : extra)
    rows.push_back({scene, std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::quiet_NaN(), false, true});
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    const double x = std::isnan(a.score) ? -1e300 : a.score,
                 y = std::isnan(b.score) ? -1e300 : b.score;
    if (x != y) return x > y;
    return a.scene < b.scene;
  });
  const std::vector<HtmlTableColumn> header{
      {"scene", false, ""},
      {fdr.column, true, "the score the p-value was computed from"},
      {"p", true, "conformal p-value against the reference"},
      {"q-value", true, "BH-adjusted p-value: flagged at every q at or above it"},
      {fmt::format("BH q = {}", fmt::format("{}", fdr.q)), false, "flagged by BH"},
      {fmt::format("top {}", top.scenes.size()), false, "in the report's top set by grm_avg"}};
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) {
    const std::string id = fmt::format("<span class=\"id\">{}</span>", EscapeXml(r.scene));
    const auto page = scene_pages.find(r.scene);
    cells.push_back({page == scene_pages.end()
                         ? id
                         : fmt::format("<a href=\"{}\">{}</a>", EscapeXml(page->second), id),
                     FormatSignificant(r.score, 4), FormatSignificant(r.p),
                     FormatSignificant(r.q_value), r.flagged ? "\u2713" : "",
                     r.in_top ? "\u2713" : ""});
  }
  if (cells.empty()) {
    out += "<p id=\"fdr-table\" class=\"note\">Neither set has a scene.</p>\n";
  } else {
    out += HtmlTable("fdr-table",
                     fmt::format("The scenes BH flags at q = {} and the top {} by GRM, highest "
                                 "{} first (a dash: not in the p-value file)",
                                 fmt::format("{}", fdr.q), top.scenes.size(), fdr.column),
                     header, cells);
  }
  out += fmt::format(
      "<p class=\"note\">From {} (hindsight mine --reference --fdr --pvalues), "
      "mined from {}.</p>\n",
      EscapeXml(fdr_path), EscapeXml(fdr.scores));
  return out + "</section>\n";
}

}  // namespace hindsight
