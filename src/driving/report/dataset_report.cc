#include "driving/report/dataset_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/error.h"
#include "driving/io/score_files.h"
#include "driving/io/store.h"
#include "driving/report/explain_section.h"
#include "driving/report/fdr_section.h"
#include "driving/report/monitor_section.h"
#include "metrics/overlap.h"
#include "report/chart.h"
#include "report/html.h"
#include "report/svg.h"
#include "storage/atomic_file.h"

namespace hindsight {
namespace {

constexpr std::string_view kDash = "\u2013";
constexpr int kMaxBinsPerDecade = 20;

// Marker colours of the scatter (and its legend).
constexpr std::string_view kBothFill = "#6a3d9a", kBothStroke = "#2d004b";
constexpr std::string_view kGrmFill = "#e8552f", kGrmStroke = "#7a0010";
constexpr std::string_view kAdeFill = "#4292c6", kAdeStroke = "#08306b";
constexpr std::string_view kNeitherFill = "#c4c4c4", kNeitherStroke = "#8a8a8a";

// How a metric is written on the page.
std::string MetricLabel(std::string_view metric) {
  static const std::map<std::string_view, std::string_view> kLabels{
      {"grm", "GRM"},       {"rm", "RM"},         {"ade", "ADE"},  {"fde", "FDE"},
      {"minade", "minADE"}, {"minfde", "minFDE"}, {"trfd", "TRFD"}};
  const auto it = kLabels.find(metric);
  return it != kLabels.end() ? std::string(it->second) : std::string(metric);
}

// "--top 20" / "--top 0.2" as words.
std::string TopWords(const TopSpec& top, std::size_t scored) {
  if (top.kind == TopSpec::Kind::kCount) return fmt::format("top {}", top.count);
  if (scored == 0) return fmt::format("top {:.4g} %", 100.0 * top.fraction);
  return fmt::format("top {:.4g} % ({} of {} scenes)", 100.0 * top.fraction, top.Resolve(scored),
                     scored);
}

// The --top value that asks for `top`: "20", "0.2".
std::string TopOption(const TopSpec& top) {
  return top.kind == TopSpec::Kind::kCount ? fmt::format("{}", top.count)
                                           : fmt::format("{:.6g}", top.fraction);
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The marker of a scatter point (centred at x, y) as an SVG element.
std::string Marker(std::string_view kind, double x, double y, std::string_view title) {
  const std::string t = fmt::format("<title>{}</title>", EscapeXml(title));
  if (kind == "both") {
    return fmt::format(
        "<path d=\"M{} {}l6 6-6 6-6-6z\" fill=\"{}\" stroke=\"{}\" stroke-width=\"1\">{}</path>",
        SvgNumber(x), SvgNumber(y - 6), kBothFill, kBothStroke, t);
  }
  if (kind == "grm") {
    return fmt::format(
        "<path d=\"M{} {}l5.5 9.5h-11z\" fill=\"{}\" stroke=\"{}\" stroke-width=\"1\">{}</path>",
        SvgNumber(x), SvgNumber(y - 6), kGrmFill, kGrmStroke, t);
  }
  if (kind == "ade") {
    return fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"9\" height=\"9\" fill=\"{}\" stroke=\"{}\" "
        "stroke-width=\"1\">{}</rect>",
        SvgNumber(x - 4.5), SvgNumber(y - 4.5), kAdeFill, kAdeStroke, t);
  }
  return fmt::format(
      "<circle cx=\"{}\" cy=\"{}\" r=\"3.2\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.8\" "
      "fill-opacity=\"0.8\">{}</circle>",
      SvgNumber(x), SvgNumber(y), kNeitherFill, kNeitherStroke, t);
}

// A link around `element` when `href` is not empty.
std::string Linked(const std::string& element, const std::string& href) {
  if (href.empty()) return element;
  return fmt::format("<a href=\"{}\">{}</a>", EscapeXml(href), element);
}

std::string PageLink(const DatasetReportInputs& in, const std::string& scene) {
  const auto it = in.scene_pages.find(scene);
  return it != in.scene_pages.end() ? it->second : std::string();
}

// --- the GRM histogram ---------------------------------------------------------

std::string HistogramFigure(const std::vector<double>& grm, const MineResult& failures,
                            const DatasetReportOptions& options) {
  const LogHistogram h = MakeLogHistogram(grm, options.bins_per_decade);
  constexpr double kW = 900, kH = 350, kL = 72, kR = 24, kT = 38, kB = 62;
  const int d0 = h.counts.empty() ? -4 : h.FirstDecade();
  const int d1 = h.counts.empty() ? 0 : h.LastDecade();
  const int bins = (d1 - d0) * options.bins_per_decade;
  // The 0 bin as wide as a log bin, half a bin and 10 px apart from the log axis.
  const double slot = (kW - kR - kL - 16) / (bins + 1.5);
  const double zero_x0 = kL + 6, zero_x1 = zero_x0 + slot;
  const double log_x0 = zero_x1 + 0.5 * slot + 10;
  const LogScale sx{d0, d1, log_x0, kW - kR};
  std::size_t max_count = h.zeros;
  for (const std::size_t c : h.counts) max_count = std::max(max_count, c);
  // Headroom above the highest bar for its count.
  NiceRange yr =
      MakeNiceRange(0.0, 1.12 * static_cast<double>(std::max<std::size_t>(max_count, 1)), 6);
  if (yr.step < 1.0) yr = {0.0, std::ceil(yr.hi), 1.0};
  const LinearScale sy{yr.lo, yr.hi, kH - kB, kT};

  std::string out =
      SvgOpenInline(kW, kH, "fig-grm-histogram",
                    "Histogram of scene GRM (AvgReg) on a log axis, 0 in its own bin");
  out += "<title>Scene GRM (mean over replans): how many scenes in each bin</title>\n";
  std::vector<AxisTick> yt;
  for (const double v : yr.Ticks()) yt.push_back({sy(v), yr.Label(v)});
  out += YAxisSvg(yt, kL, kH - kB, kT, kW - kR, "scenes (count)", 46);
  std::vector<AxisTick> xt{{0.5 * (zero_x0 + zero_x1), "0"}};
  for (int k = d0; k <= d1; ++k) xt.push_back({sx(std::pow(10.0, k)), DecadeLabel(k)});
  out += XAxisSvg(xt, kL, kW - kR, kH - kB,
                  "scene GRM = mean over replans (AvgReg, grm_avg; a probability, log scale)");
  // Axis break between the 0 bin and the log axis.
  const double bx = zero_x1 + 0.25 * slot + 5;
  out += fmt::format(
      "<path d=\"M{0} {1}l-4 8M{2} {1}l-4 8\" stroke=\"#555555\" stroke-width=\"1.2\"/>\n",
      SvgNumber(bx), SvgNumber(kH - kB - 4), SvgNumber(bx + 5));

  auto bar = [&](double x0, double x1, std::size_t n, std::string_view fill,
                 const std::string& title) {
    if (n == 0) return;
    const double y = sy(static_cast<double>(n));
    out += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"#ffffff\" "
        "stroke-width=\"1\"><title>{}</title></rect>\n"
        "<text class=\"tk\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
        SvgNumber(x0), SvgNumber(y), SvgNumber(std::max(1.0, x1 - x0)), SvgNumber(kH - kB - y),
        fill, EscapeXml(title), SvgNumber(0.5 * (x0 + x1)), SvgNumber(y - 4), n);
  };
  bar(zero_x0, zero_x1, h.zeros, "#9a9a9a",
      fmt::format("GRM = 0: {} scene{} (the executed plan was the hindsight-best at every replan)",
                  h.zeros, h.zeros == 1 ? "" : "s"));
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    bar(sx(h.Lower(i)), sx(h.Upper(i)), h.counts[i], "#e8552f",
        fmt::format("GRM in [{}, {}): {} scene{}", FormatSignificant(h.Lower(i)),
                    FormatSignificant(h.Upper(i)), h.counts[i], h.counts[i] == 1 ? "" : "s"));
  }
  // The failure set's cut: the lowest GRM in the top N.
  if (!failures.scenes.empty() && failures.scenes.back().score > 0.0) {
    const double cut = failures.scenes.back().score;
    const double x = sx(cut);
    out += fmt::format(
        "<path class=\"ref\" stroke=\"#7a0010\" d=\"M{0} {1}V{2}\"><title>the {3} failure "
        "scenes have GRM &gt;= {4}</title></path>\n"
        "<text class=\"tk\" x=\"{5}\" y=\"{6}\" text-anchor=\"end\" fill=\"#7a0010\">{3} "
        "failures: GRM &#8805; {4}</text>\n",
        SvgNumber(x), SvgNumber(kT - 12), SvgNumber(kH - kB), failures.scenes.size(),
        FormatSignificant(cut), SvgNumber(x - 4), SvgNumber(kT - 16));
  }
  out += "</svg>\n";

  std::string caption = fmt::format(
      "Scene GRM, the mean over its replans (AvgReg), for {} scene{}: bins of 1/{} decade on a "
      "log axis. The grey bar \u201c0\u201d counts the scenes with GRM exactly 0 ({}: the "
      "executed plan was the hindsight-best at every replan). The dashed line marks the failure "
      "set's lowest GRM.",
      grm.size() - h.missing - h.invalid, grm.size() - h.missing - h.invalid == 1 ? "" : "s",
      options.bins_per_decade, h.zeros);
  if (h.missing > 0)
    caption += fmt::format(" {} scene{} without a GRM value (no replans) are not shown.", h.missing,
                           h.missing == 1 ? "" : "s");
  if (h.invalid > 0)
    caption += fmt::format(" {} negative or infinite value{} are not shown.", h.invalid,
                           h.invalid == 1 ? "" : "s");
  return "<figure>\n" + out + "<figcaption>" + EscapeXml(caption) + "</figcaption>\n</figure>\n";
}

// --- GRM against ADE -------------------------------------------------------------

std::string ScatterFigure(const ScoreTable& t, const std::vector<double>& grm,
                          const MineResult& grm_top, const DatasetReportInputs& in,
                          const DatasetReportOptions& options) {
  if (t.FindColumn(columns::kAdeAvg) < 0) {
    return "<p id=\"fig-grm-ade\" class=\"note\">The score table has no ade_avg column: score with "
           "the ade metric (score --metrics grm,ade,...) to see GRM against ADE.</p>\n";
  }
  const std::vector<double> ade = ScoreColumn(t, columns::kAdeAvg);
  const MineResult ade_top = MineTable(t, "ade", options.top, Aggregate::kMean);
  std::map<std::size_t, std::size_t> grm_rank, ade_rank;  // row -> 1-based rank
  for (std::size_t i = 0; i < grm_top.scenes.size(); ++i) grm_rank[grm_top.scenes[i].index] = i + 1;
  for (std::size_t i = 0; i < ade_top.scenes.size(); ++i) ade_rank[ade_top.scenes[i].index] = i + 1;

  std::vector<std::size_t> shown;
  double ade_max = 0.0;
  std::vector<double> positive;
  for (std::size_t i = 0; i < t.scenes.size(); ++i) {
    if (!std::isfinite(grm[i]) || grm[i] < 0 || !std::isfinite(ade[i])) continue;
    shown.push_back(i);
    ade_max = std::max(ade_max, ade[i]);
    if (grm[i] > 0) positive.push_back(grm[i]);
  }
  const LogHistogram decades = MakeLogHistogram(positive, 1);
  const int d0 = decades.counts.empty() ? -4 : decades.FirstDecade();
  const int d1 = decades.counts.empty() ? 0 : decades.LastDecade();

  constexpr double kW = 900, kH = 440, kL = 72, kR = 210, kT = 18, kB = 62;
  const double zero_y = kH - kB - 14;  // the "0" row, under the log axis
  const LogScale sy{d0, d1, kH - kB - 38, kT};
  const NiceRange xr = MakeNiceRange(0.0, ade_max > 0 ? ade_max : 1.0, 8);
  const LinearScale sx{xr.lo, xr.hi, kL, kW - kR};
  auto y_of = [&](double g) { return g > 0 ? sy(g) : zero_y; };

  std::string out = SvgOpenInline(
      kW, kH, "fig-grm-ade",
      "Scene GRM against ADE, each metric's failure set marked (both, GRM only, ADE only, "
      "neither)");
  out += "<title>Scene GRM (AvgReg) against ADE of the most likely mode</title>\n";
  std::vector<AxisTick> yt{{zero_y, "0"}};
  for (int k = d0; k <= d1; ++k) yt.push_back({sy(std::pow(10.0, k)), DecadeLabel(k)});
  out += YAxisSvg(yt, kL, kH - kB, kT, kW - kR, "scene GRM (AvgReg, log scale)", 50);
  const double by = kH - kB - 26;  // axis break between 0 and the log axis
  out += fmt::format(
      "<path d=\"M{0} {1}l8 -4M{0} {2}l8 -4\" stroke=\"#555555\" stroke-width=\"1.2\"/>\n",
      SvgNumber(kL - 4), SvgNumber(by + 2), SvgNumber(by + 7));
  std::vector<AxisTick> xt;
  for (const double v : xr.Ticks()) xt.push_back({sx(v), xr.Label(v)});
  out += XAxisSvg(xt, kL, kW - kR, kH - kB,
                  "scene ADE = mean over replans of the most likely mode's ADE (ade_avg, m)");

  // The two cuts: the lowest score in each failure set.
  if (!grm_top.scenes.empty() && grm_top.scenes.back().score > 0) {
    const double y = sy(grm_top.scenes.back().score);
    out += fmt::format(
        "<path class=\"ref\" stroke=\"{}\" d=\"M{} {}H{}\"/><text class=\"tk\" x=\"{}\" y=\"{}\" "
        "text-anchor=\"end\" fill=\"{}\">GRM failure set</text>\n",
        kGrmStroke, SvgNumber(kL), SvgNumber(y), SvgNumber(kW - kR), SvgNumber(kW - kR - 4),
        SvgNumber(y - 4), kGrmStroke);
  }
  if (!ade_top.scenes.empty()) {
    const double x = sx(ade_top.scenes.back().score);
    out += fmt::format(
        "<path class=\"ref\" stroke=\"{}\" d=\"M{} {}V{}\"/><text class=\"tk\" x=\"{}\" y=\"{}\" "
        "text-anchor=\"end\" fill=\"{}\" transform=\"rotate(-90 {} {})\">ADE failure set</text>\n",
        kAdeStroke, SvgNumber(x), SvgNumber(kT), SvgNumber(kH - kB), SvgNumber(x - 4),
        SvgNumber(kT + 4), kAdeStroke, SvgNumber(x - 4), SvgNumber(kT + 4));
  }

  std::map<std::string, std::size_t> counts{{"both", 0}, {"grm", 0}, {"ade", 0}, {"neither", 0}};
  std::map<std::string, std::string> layers;  // drawn neither first, both last
  for (const std::size_t i : shown) {
    const bool g = grm_rank.contains(i), a = ade_rank.contains(i);
    const std::string kind = g && a ? "both" : g ? "grm" : a ? "ade" : "neither";
    ++counts[kind];
    std::string title = fmt::format("{}: GRM {}, ADE {} m", t.scenes[i], FormatSignificant(grm[i]),
                                    FormatSignificant(ade[i]));
    if (g) title += fmt::format(", GRM rank {}", grm_rank[i]);
    if (a) title += fmt::format(", ADE rank {}", ade_rank[i]);
    layers[kind] +=
        Linked(Marker(kind, sx(ade[i]), y_of(grm[i]), title), PageLink(in, t.scenes[i]));
    layers[kind] += "\n";
  }
  for (const char* kind : {"neither", "ade", "grm", "both"}) out += layers[kind];

  // Legend.
  const double lx = kW - kR + 22;
  out += fmt::format(
      "<text class=\"lg\" x=\"{}\" y=\"{}\" font-weight=\"bold\">{} failure set"
      "</text>\n",
      SvgNumber(lx - 8), SvgNumber(kT + 14), EscapeXml(TopWords(options.top, grm_top.num_scored)));
  struct Entry {
    const char* kind;
    std::string text;
  };
  const std::vector<Entry> entries{{"both", "both GRM and ADE"},
                                   {"grm", "GRM only"},
                                   {"ade", "ADE only"},
                                   {"neither", "neither"}};
  double y = kT + 40;
  for (const Entry& e : entries) {
    out += Marker(e.kind, lx, y, e.text) + "\n";
    out += fmt::format("<text class=\"lg\" x=\"{}\" y=\"{}\">{} ({})</text>\n", SvgNumber(lx + 14),
                       SvgNumber(y + 4), e.text, counts[e.kind]);
    y += 24;
  }
  out +=
      fmt::format("<text class=\"tk\" x=\"{}\" y=\"{}\">dashed: each set's lowest score</text>\n",
                  SvgNumber(lx - 8), SvgNumber(y + 6));
  out += "</svg>\n";

  const std::size_t overlap = counts["both"];
  std::string caption = fmt::format(
      "One point per scene: GRM against the ADE of the most likely predicted mode, both means over "
      "the scene's replans. Marked: each metric's failure set, its {} (as hindsight mine --top); "
      "they share {} of {} scenes. Scenes of GRM 0 are on the row \u201c0\u201d. A large "
      "prediction error is "
      "neither necessary nor sufficient for regret: what matters is whether it changed what the "
      "robot should have done.",
      TopWords(options.top, 0), overlap, grm_top.scenes.size());
  const std::size_t hidden = t.scenes.size() - shown.size();
  if (hidden > 0)
    caption += fmt::format(" {} scene{} without both values are not shown.", hidden,
                           hidden == 1 ? "" : "s");
  if (!in.scene_pages.empty()) caption += " Click a GRM failure to open its replan page.";
  return "<figure>\n" + out + "<figcaption>" + EscapeXml(caption) + "</figcaption>\n</figure>\n";
}

// --- agreement matrices ----------------------------------------------------------

std::string AgreementFigures(const ScoreTable& t, const DatasetReportOptions& options) {
  const std::vector<std::string> metrics = AvailableMetrics(t, Aggregate::kMean);
  const std::vector<FailureSet> sets = BuildFailureSets(t, metrics, options.top, Aggregate::kMean);
  const OverlapMatrix overlap = ComputeOverlapMatrix(sets);
  const CorrelationMatrix spearman = RankCorrelationMatrix(t, metrics, Aggregate::kMean);
  std::vector<std::string> labels, row_labels;
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    labels.push_back(MetricLabel(metrics[i]));
    row_labels.push_back(fmt::format("{} ({})", MetricLabel(metrics[i]), sets[i].scenes.size()));
  }
  std::string out;
  MatrixFigure o;
  o.id = "fig-overlap";
  o.label = "Overlap of failure sets, |row \u2229 column| / |row|";
  o.row_labels = row_labels;
  o.col_labels = labels;
  o.values = overlap.values;
  o.row_title = "failures of (set size)";
  o.col_title = "also found by";
  o.scale_title = "fraction";
  MatrixFigure s;
  s.id = "fig-rank-correlation";
  s.label = "Spearman rank correlation of the scene scores";
  s.row_labels = labels;
  s.col_labels = labels;
  s.values = spearman.values;
  s.diverging = true;
  s.row_title = "metric";
  s.col_title = "metric";
  s.scale_title = "Spearman \u03c1";
  out += "<figure>\n" + MatrixSvg(o);
  out += "<figcaption>" +
         EscapeXml(fmt::format(
             "Overlap |A \u2229 B| / |A|: the fraction of the row metric's failures that the "
             "column metric also found (not symmetric when the sets differ in size). Each ranking "
             "metric's set is its {} by its _avg column; TRFD's set is the scenes it flags. "
             "\u201c\u2013\u201d: an empty set.",
             TopWords(options.top, 0))) +
         "</figcaption>\n</figure>\n";
  out += "<figure>\n" + MatrixSvg(s);
  out += "<figcaption>" +
         EscapeXml(
             "Spearman rank correlation of the metrics' scene scores (their _avg columns; TRFD: "
             "max q), over the scenes where both have a value; \u201c\u2013\u201d when fewer "
             "than 2 remain or a ranking is constant. The same numbers as hindsight compare.") +
         "</figcaption>\n</figure>\n";
  return out;
}

// --- the failure table -------------------------------------------------------------

struct ScoreColumnSpec {
  std::string_view column;
  std::string_view header;
  bool integer;
};

std::string FailureTable(const ScoreTable& t, const MineResult& failures,
                         const DatasetReportInputs& in) {
  std::vector<ScoreColumnSpec> specs;
  static constexpr ScoreColumnSpec kScores[] = {{"grm_avg", "GRM avg (AvgReg)", false},
                                                {"grm_wst", "GRM worst (WstReg)", false},
                                                {"rm_avg", "RM avg (reward)", false},
                                                {"ade_avg", "ADE avg (m)", false},
                                                {"trfd_flag", "TRFD flag", true}};
  static constexpr ScoreColumnSpec kClosedLoop[] = {
      {"collision_cost", "collision cost", false},
      {"frames_in_collision", "frames in collision", true},
      {"collision_severity", "collision severity", false},
      {"off_road_frames", "off-road frames", true},
      {"progress_m", "progress (m)", false},
      {"min_separation_m", "min separation (m)", false}};
  static_assert(std::size(kClosedLoop) == kReportClosedLoopColumns.size());
  bool closed_loop = false;
  for (const auto& s : kScores)
    if (t.FindColumn(std::string(s.column)) >= 0) specs.push_back(s);
  for (const auto& s : kClosedLoop) {
    if (t.FindColumn(std::string(s.column)) >= 0) specs.push_back(s), closed_loop = true;
  }
  std::vector<HtmlTableColumn> header{{"rank", true, ""}, {"scene", false, ""}};
  for (const auto& s : specs)
    header.push_back({std::string(s.header), true, std::string(s.column)});
  std::vector<std::vector<std::string>> rows;
  for (std::size_t r = 0; r < failures.scenes.size(); ++r) {
    const std::size_t i = failures.scenes[r].index;
    const std::string href = PageLink(in, t.scenes[i]);
    const std::string id = fmt::format("<span class=\"id\">{}</span>", EscapeXml(t.scenes[i]));
    std::vector<std::string> row{
        fmt::format("{}", r + 1),
        href.empty() ? id : fmt::format("<a href=\"{}\">{}</a>", EscapeXml(href), id)};
    for (const auto& s : specs) {
      const double v = t.at(i, static_cast<std::size_t>(t.FindColumn(std::string(s.column))));
      row.push_back(s.integer && std::isfinite(v) ? fmt::format("{:.0f}", v)
                                                  : FormatSignificant(v));
    }
    rows.push_back(std::move(row));
  }
  std::string out;
  if (rows.empty()) {
    out +=
        "<p id=\"failure-table\" class=\"note\">No scene has a GRM value: nothing to list.</p>\n";
  } else {
    out +=
        HtmlTable("failure-table",
                  fmt::format("The {} scenes with the highest GRM (grm_avg), highest first; ties "
                              "by scene id",
                              failures.scenes.size()),
                  header, rows);
  }
  std::string note =
      "GRM and RM are means (avg) or maxima (worst) over the scene's replans; ADE is the most "
      "likely mode's; a TRFD flag of 1 means TRFD flagged at least one replan.";
  if (closed_loop)
    note +=
        " Closed-loop measures of the whole drive: collision cost \u03a3 "
        "\u03c3(\u2212\u03ba\u00b7d) "
        "over the frames in contact, severity = cost / frames in collision, progress = path "
        "length, min separation = smallest box gap (< 0: overlap).";
  else
    note += " The table has no closed-loop columns (score --closed-loop adds them).";
  if (!in.scene_pages.empty())
    note += " Each scene links to its replan-by-replan page (opens at its highest-GRM replan).";
  return out + "<p class=\"note\">" + EscapeXml(note) + "</p>\n";
}

// --- further figures ----------------------------------------------------------------

// Each figure as an <img> with a data: URI: an SVG inlined into the page
// would share its <style> rules and ids with the page and with the others.
std::string FiguresSection(const std::vector<ReportFigure>& figures) {
  std::string out = "<section id=\"figures\">\n<h2>Further figures</h2>\n";
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const ReportFigure& f = figures[i];
    out += fmt::format(
        "<figure id=\"figure-{}\"><div class=\"tw\"><img src=\"data:image/svg+xml;base64,{}\" "
        "alt=\"{}\"/></div>\n<figcaption><b>Figure {}.</b> {} <span class=\"note\">({})</span>"
        "</figcaption></figure>\n",
        i + 1, Base64(f.svg), EscapeXml(f.caption), i + 1, EscapeXml(f.caption),
        EscapeXml(f.source));
  }
  out += "</section>\n";
  return out;
}

// --- the header ---------------------------------------------------------------------

std::string Header(const ScoreTable& t, const std::vector<double>& grm, const MineResult& failures,
                   const DatasetReportInputs& in, const DatasetReportOptions& options) {
  std::vector<double> valid;
  for (const double g : grm)
    if (std::isfinite(g)) valid.push_back(g);
  double sum = 0, max = 0;
  std::size_t above = 0;
  for (const double g : valid) sum += g, max = std::max(max, g), above += g > 0.01 ? 1 : 0;
  const double mean = valid.empty() ? std::numeric_limits<double>::quiet_NaN()
                                    : sum / static_cast<double>(valid.size());

  std::string out = "<section id=\"summary\">\n";
  out += fmt::format("<h1>hindsight report: {}</h1>\n", EscapeXml(in.store_path));
  out += fmt::format(
      "<p>{} scene{} scored, {} with a GRM value. Scene GRM (AvgReg): mean {}, median {}, "
      "maximum {}; {} scene{} above 0.01.</p>\n",
      t.scenes.size(), t.scenes.size() == 1 ? "" : "s", valid.size(), FormatSignificant(mean),
      FormatSignificant(Median(valid)),
      FormatSignificant(valid.empty() ? std::numeric_limits<double>::quiet_NaN() : max), above,
      above == 1 ? "" : "s");
  std::vector<std::pair<std::string, std::string>> kv{
      {"store", fmt::format("{} ({} scene{})", in.store_path, in.store_scenes,
                            in.store_scenes == 1 ? "" : "s")},
      {"score table", fmt::format("{} ({} scene{}, {} columns)", in.scores_path, t.scenes.size(),
                                  t.scenes.size() == 1 ? "" : "s", t.columns.size())},
      {"metrics", t.params.metrics},
      {"beta (GRM rationality)", fmt::format("{}", t.params.beta)},
      {"min_k (minADE_k)", fmt::format("{}", t.params.min_k)},
      {"trfd_p (TRFD flags q > 1 \u2212 p)", fmt::format("{}", t.params.trfd_p)},
      {"scored from", t.params.source.empty() ? std::string(kDash) : t.params.source},
      {"failure sets",
       fmt::format("{} of {} scored scenes by GRM (--top {}, as hindsight mine)",
                   failures.scenes.size(), failures.num_scored, TopOption(options.top))}};
  out += "<table id=\"score-params\" class=\"kv\">\n<caption>What was scored</caption>\n<tbody>\n";
  for (const auto& [k, v] : kv)
    out += fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", EscapeXml(k), EscapeXml(v));
  out += "</tbody>\n</table>\n";
  if (in.scenes_not_in_store > 0) {
    out += fmt::format(
        "<p class=\"note\"><b>Warning:</b> {} scored scene{} {} not in the store: was the table "
        "scored from another store?</p>\n",
        in.scenes_not_in_store, in.scenes_not_in_store == 1 ? "" : "s",
        in.scenes_not_in_store == 1 ? "is" : "are");
  }
  out +=
      "<p><b>How to read this page.</b> Every scene was replayed replan by replan against what "
      "the humans really did. At each replan, generalized regret (GRM) is how much more likely, "
      "in hindsight, the best candidate plan was than the one the robot executed (Luce-Shepard "
      "probabilities with rationality beta; 0 when the executed plan was the best, at most 1); a "
      "scene's GRM is the mean over its replans (AvgReg). Most scenes carry little regret, and "
      "the failures that mattered to the robot are the tail on the right of the histogram. The "
      "scatter shows that a large prediction error (ADE) is neither necessary nor sufficient "
      "for regret; the grids say how much the metrics' failure sets overlap and how their "
      "rankings agree. The failure table lists the highest-GRM scenes: open one to watch what "
      "the robot could have done, what it did, and where the prediction it acted on went "
      "wrong.</p>\n";
  out += "</section>\n";

  out += "<nav id=\"contents\">\n<h2>Contents</h2>\n<ol>\n";
  std::vector<std::pair<std::string, std::string>> items{
      {"grm-distribution", "Distribution of scene GRM"},
      {"grm-vs-ade", "GRM against ADE: which failures each metric finds"},
      {"agreement", "Agreement between metrics: overlap and rank correlation"},
      {"failures", "The failure table"}};
  for (std::size_t i = 0; i < in.case_studies.size(); ++i)
    items.push_back({fmt::format("casestudy-{}", i + 1),
                     fmt::format("Case study {}: {}", i + 1, in.case_studies[i].title)});
  if (in.fdr) items.push_back({"fdr", "Calibrated failure set (conformal p-values, BH)"});
  if (!in.figures.empty()) items.push_back({"figures", "Further figures"});
  for (std::size_t i = 0; i < in.monitors.size(); ++i)
    items.push_back({fmt::format("monitor-{}", i + 1), "Runtime monitor"});
  for (const auto& [id, title] : items)
    out += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", id, EscapeXml(title));
  out += "</ol>\n</nav>\n";
  return out;
}

}  // namespace

std::string DatasetReportOptions::Validate() const {
  if (bins_per_decade < 1 || bins_per_decade > kMaxBinsPerDecade)
    return fmt::format("bins_per_decade = {}: must be in [1, {}]", bins_per_decade,
                       kMaxBinsPerDecade);
  if (top.kind == TopSpec::Kind::kCount && top.count < 1)
    return fmt::format("top = {}: must be a count >= 1 or a fraction in (0, 1)", top.count);
  if (top.kind == TopSpec::Kind::kFraction && !(top.fraction > 0 && top.fraction < 1))
    return fmt::format("top = {}: must be a count >= 1 or a fraction in (0, 1)", top.fraction);
  if (!renders_dir.empty()) {
    const std::filesystem::path p(renders_dir);
    bool dots = false;
    for (const auto& part : p) dots = dots || part == "..";
    if (p.is_absolute() || dots || renders_dir.find('\\') != std::string::npos)
      return fmt::format("renders_dir = {}: must be a relative folder without \"..\"", renders_dir);
  }
  if (const std::string why = render.Validate(); !why.empty()) return "render: " + why;
  return {};
}

std::string ScenePageFileName(std::string_view scene) {
  std::string name;
  for (const char c : scene) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    name += ok ? c : '_';
  }
  if (name.empty() || name.front() == '.') name.insert(0, "scene");
  return name + ".html";
}

std::string RenderDatasetReportHtml(const ScoreTable& t, const DatasetReportInputs& in,
                                    const DatasetReportOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("report options: {}", why);
  std::vector<double> grm;
  MineResult failures;
  try {
    grm = ScoreColumn(t, columns::kGrmAvg);
    failures = MineTable(t, "grm", options.top, Aggregate::kMean);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {}", in.scores_path, e.what());
  }

  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  out += fmt::format("<title>hindsight report: {}</title>\n", EscapeXml(in.store_path));
  out += "<style>\n";
  out += kReportPageCss;
  out += "\n";
  out += kChartCss;
  out += "\n</style>\n</head>\n<body>\n";
  out += Header(t, grm, failures, in, options);

  out += "<section id=\"grm-distribution\">\n<h2>Distribution of scene GRM</h2>\n";
  out += HistogramFigure(grm, failures, options);
  out += "</section>\n";

  out +=
      "<section id=\"grm-vs-ade\">\n<h2>GRM against ADE: which failures each metric "
      "finds</h2>\n";
  try {
    out += ScatterFigure(t, grm, failures, in, options);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {}", in.scores_path, e.what());
  }
  out += "</section>\n";

  out += "<section id=\"agreement\">\n<h2>Agreement between metrics</h2>\n";
  try {
    out += AgreementFigures(t, options);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {}", in.scores_path, e.what());
  }
  out += "</section>\n";

  out += "<section id=\"failures\">\n<h2>The failure table</h2>\n";
  out += FailureTable(t, failures, in);
  out += "</section>\n";

  out += in.explain_section;

  for (std::size_t i = 0; i < in.case_studies.size(); ++i)
    out += RenderCaseStudySection(in.case_studies[i], static_cast<int>(i) + 1);

  if (in.fdr) out += RenderFdrSection(*in.fdr, in.fdr_path, t, failures, in.scene_pages);
  if (!in.figures.empty()) out += FiguresSection(in.figures);
  for (std::size_t i = 0; i < in.monitors.size(); ++i)
    out += RenderMonitorSection(in.monitors[i], static_cast<int>(i) + 1);

  out +=
      "<p class=\"note\">Written by hindsight report. Self-contained: no scripts, no external "
      "resources.</p>\n</body>\n</html>\n";
  return out;
}

DatasetReportSummary WriteDatasetReport(const std::filesystem::path& store,
                                        const std::filesystem::path& scores,
                                        std::span<const std::filesystem::path> case_study_dirs,
                                        const std::filesystem::path& out,
                                        const DatasetReportOptions& options,
                                        std::span<const ReportFigureFile> figures) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("report options: {}", why);
  DatasetReportInputs in;
  for (const ReportFigureFile& f : figures) {
    std::string svg = ReadWholeFile(f.svg.string());
    if (svg.find("<svg") == std::string::npos)
      ThrowInvalid("{}: not an SVG document (no <svg> element)", f.svg.string());
    in.figures.push_back({f.caption.empty() ? f.svg.filename().string() : f.caption, f.svg.string(),
                          std::move(svg)});
  }
  const DeploymentStore s = DeploymentStore::Open(store, DeploymentStore::Mode::kReadOnly);
  const ScoreTable table = ReadScoreTable(scores);
  in.store_path = store.string();
  in.scores_path = scores.string();
  const std::vector<std::string> ids = s.Ids();
  in.store_scenes = ids.size();
  const std::set<std::string> known(ids.begin(), ids.end());
  for (const std::string& id : table.scenes) in.scenes_not_in_store += known.contains(id) ? 0 : 1;
  for (const auto& dir : case_study_dirs) in.case_studies.push_back(ReadCaseStudyTables(dir));
  for (const auto& m : options.monitors) in.monitors.push_back(ReadMonitorEvaluation(m.string()));
  if (!options.fdr_pvalues.empty())
    in.fdr = ReadFdrFile(options.fdr_pvalues), in.fdr_path = options.fdr_pvalues.string();

  MineResult failures;
  try {
    failures = MineTable(table, "grm", options.top, Aggregate::kMean);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {}", in.scores_path, e.what());
  }
  DatasetReportSummary summary;
  summary.page = out;
  summary.scenes = table.scenes.size();
  summary.failures = failures.scenes.size();
  summary.case_studies = in.case_studies.size();
  summary.figures = in.figures.size();
  const std::filesystem::path folder = out.parent_path();

  if (!options.renders_dir.empty() && !failures.scenes.empty()) {
    RenderOptions render = options.render;
    render.beta = table.params.beta;
    const std::filesystem::path dir = folder / options.renders_dir;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) ThrowIo("{}: cannot create the folder ({})", dir.string(), ec.message());
    std::set<std::string> names;
    for (const MinedScene& m : failures.scenes) {
      const std::string& id = table.scenes[m.index];
      if (!known.contains(id)) {
        ThrowInvalid(
            "report: scene \"{}\" of {} is not in {}: was the table scored from another store? "
            "(or write the report without its scene pages: --no-renders)",
            id, in.scores_path, in.store_path);
      }
      std::string name = ScenePageFileName(id);
      for (int k = 2; names.contains(name); ++k)
        name = ScenePageFileName(fmt::format("{}-{}", id, k));
      names.insert(name);
      const Deployment d = s.Get(id);
      const std::filesystem::path page = dir / name;
      WriteFileAtomically(page.string(), RenderSceneHtml(d, render, in.store_path));
      summary.scene_pages.push_back(page);
      in.scene_pages[id] = (std::filesystem::path(options.renders_dir) / name).generic_string();
    }
  }
  if (!options.explain_json.empty())
    in.explain_section = RenderExplainSection(ReadWholeFile(options.explain_json.string()),
                                              options.explain_json.string(), in.scene_pages);
  const std::string html = RenderDatasetReportHtml(table, in, options);
  WriteFileAtomically(out.string(), html);
  summary.page_bytes = html.size();
  return summary;
}

}  // namespace hindsight
