#include "driving/report/monitor_section.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report/chart.h"
#include "report/html.h"
#include "report/svg.h"
#include "storage/atomic_file.h"

namespace hindsight {
namespace {

std::string WithInterval(double v, double lo, double hi) {
  if (!std::isfinite(lo)) return FormatFixed(v, 3);
  return fmt::format("{} <span class=\"note\">[{}, {}]</span>", FormatFixed(v, 3),
                     FormatFixed(lo, 3), FormatFixed(hi, 3));
}

// AUROC of each score as a horizontal bar from 0.5 (chance), with its
// interval as a whisker; hindsight scores in grey.
std::string AurocChart(const MonitorEvaluation& e, int index) {
  const double left = 140, right = 560, row_h = 26, top = 10;
  const double height = top + row_h * static_cast<double>(e.scores.size()) + 50;
  const LinearScale x{0.0, 1.0, left, right};
  std::string out = SvgOpenInline(right + 20, height, fmt::format("fig-monitor-auroc-{}", index),
                                  "AUROC of the monitor and the baselines");
  for (std::size_t i = 0; i < e.scores.size(); ++i) {
    const ScoreEvaluation& s = e.scores[i];
    const double y = top + row_h * static_cast<double>(i);
    out += fmt::format("<text class=\"tk\" x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n",
                       SvgNumber(left - 6), SvgNumber(y + 15), EscapeXml(s.name));
    if (!std::isfinite(s.auroc)) continue;
    const double x0 = x(0.5), x1 = x(s.auroc);
    out += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"{}\"><title>{}: AUROC "
        "{}</title></rect>\n",
        SvgNumber(std::min(x0, x1)), SvgNumber(y + 4), SvgNumber(std::abs(x1 - x0)),
        s.runtime ? "#2b6cb0" : "#a0aec0", EscapeXml(s.name), FormatFixed(s.auroc, 3));
    if (std::isfinite(s.auroc_lo))
      out += fmt::format("<path stroke=\"#1a202c\" d=\"M{} {}H{}\"/>\n", SvgNumber(x(s.auroc_lo)),
                         SvgNumber(y + 11), SvgNumber(x(s.auroc_hi)));
  }
  const double axis_y = top + row_h * static_cast<double>(e.scores.size()) + 4;
  std::vector<AxisTick> ticks;
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) ticks.push_back({x(t), FormatFixed(t, 2)});
  out += XAxisSvg(ticks, left, right, axis_y, "AUROC (bar from 0.5 = chance)");
  out += fmt::format("<path class=\"ref\" stroke=\"#7a0010\" d=\"M{0} {1}V{2}\"/>\n",
                     SvgNumber(x(0.5)), SvgNumber(top), SvgNumber(axis_y));
  out += "</svg>\n";
  return out;
}

}  // namespace

std::string RenderMonitorSection(const MonitorEvaluation& e, int index) {
  std::string out = fmt::format("<section id=\"monitor-{}\">\n<h2>Runtime monitor{}</h2>\n", index,
                                index > 1 ? fmt::format(" {}", index) : "");
  out += fmt::format(
      "<p>Can a monitor tell, at planning time, that a replan will turn out to have high "
      "hindsight regret? Evaluated on <span class=\"id\">{}</span> ({} scenes, {} replans, {} "
      "failures with GRM &gt; {}, base rate {}; scenes with a collision: {}) with the model "
      "<span class=\"id\">{}</span>. <b>runtime</b> scores use only what the planner knew; "
      "<b>hindsight</b> ones (TRFD's q, the ADE against the observed future) are references. "
      "Alarm thresholds were fixed on the training replans at a false-positive rate of {}; "
      "intervals: 95% bootstrap over scenes ({} resamples).</p>\n",
      EscapeXml(e.inputs), e.scenes, e.replans, e.positives, fmt::format("{}", e.grm_threshold),
      FormatFixed(e.replans > 0 ? static_cast<double>(e.positives) / e.replans : 0.0, 3),
      e.collision_scenes, EscapeXml(e.model), fmt::format("{}", e.alarm_fpr), e.bootstrap);
  const std::vector<HtmlTableColumn> columns{
      {"score"},
      {"known"},
      {"AUROC", true},
      {"AUPRC", true},
      {"recall", true, "failures (replans) with an alarm"},
      {"alarm rate", true, "non-failures with an alarm"},
      {"warned", true, "collision scenes with an alarm at or before the first collision"},
      {"median lead (s)", true, "over the warned scenes"},
      {"false-alarm scenes", true, "collision-free scenes with any alarm"}};
  std::vector<std::vector<std::string>> rows;
  for (const ScoreEvaluation& s : e.scores)
    rows.push_back({EscapeXml(s.name), s.runtime ? "runtime" : "hindsight",
                    WithInterval(s.auroc, s.auroc_lo, s.auroc_hi),
                    WithInterval(s.auprc, s.auprc_lo, s.auprc_hi), FormatFixed(s.recall, 3),
                    FormatFixed(s.alarm_rate, 3),
                    fmt::format("{}/{}", s.warned, s.collision_scenes),
                    FormatFixed(s.median_lead_s, 2), FormatFixed(s.false_alarm_scenes, 3)});
  out += HtmlTable(fmt::format("monitor-table-{}", index), "Failure prediction per replan", columns,
                   rows);
  out += "<figure>" + AurocChart(e, index) +
         "<figcaption>AUROC per score, with its bootstrap interval (blue: runtime, grey: "
         "hindsight).</figcaption></figure>\n";
  std::vector<std::vector<std::string>> imp;
  for (const auto& [name, w] : e.importances) imp.push_back({EscapeXml(name), FormatFixed(w, 3)});
  out += HtmlTable(fmt::format("monitor-importances-{}", index),
                   "Feature importances: standardised logistic-regression coefficients",
                   std::vector<HtmlTableColumn>{{"feature"}, {"coefficient", true}}, imp);
  out += "</section>\n";
  return out;
}

MonitorEvaluation ReadMonitorEvaluation(const std::string& path) {
  return MonitorEvaluationFromJson(ReadWholeFile(path), path);
}

}  // namespace hindsight
