#include "driving/report/dataset_report.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>

#include "core/error.h"
#include "driving/io/score_files.h"
#include "driving/report/explain_section.h"
#include "driving/report/test/report_fixture.h"
#include "metrics/failure_sets.h"
#include "metrics/overlap.h"
#include "report/chart.h"
#include "report/html.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int Count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (std::size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size()))
    ++n;
  return n;
}

// Every id the page promises (driving/report/dataset_report.h).
const std::vector<std::string> kPageIds{
    "summary",           "score-params",         "contents",    "grm-distribution",
    "fig-grm-histogram", "grm-vs-ade",           "fig-grm-ade", "agreement",
    "fig-overlap",       "fig-rank-correlation", "failures",    "failure-table"};

// Six scenes by hand. With --top 2: GRM's set {s0, s1}, ADE's set {s2, s1}:
// both s1, GRM only s0, ADE only s2, neither s3 and s4; s5 has no values.
ScoreTable HandTable(bool closed_loop = false) {
  ScoreTable t;
  t.params.beta = 1.5;
  t.params.source = "hand.db";
  t.columns = {"replans", "grm_avg", "grm_wst",   "rm_avg",   "rm_wst",
               "ade_avg", "ade_wst", "trfd_maxq", "trfd_flag"};
  t.scenes = {"s0", "s1", "s2", "s3", "s4", "s5"};
  const std::vector<std::vector<double>> rows{
      {4, 0.12, 0.4, 0.9, 2.0, 0.5, 1.0, 0.9, 1}, {4, 0.03, 0.1, 0.3, 0.8, 2.5, 4.0, 0.7, 1},
      {4, 0.0, 0.0, 0.0, 0.0, 3.0, 5.0, 0.2, 0},  {4, 0.001, 0.004, 0.01, 0.02, 1.0, 2.0, 0.5, 0},
      {4, 0.0, 0.0, 0.0, 0.0, 0.2, 0.3, 0.1, 0},  {0, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, 0}};
  for (const auto& r : rows) t.values.insert(t.values.end(), r.begin(), r.end());
  if (closed_loop) {
    ScoreTable c = t;
    c.columns.push_back("collision_cost");
    c.columns.push_back("frames_in_collision");
    c.values.clear();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      c.values.insert(c.values.end(), rows[i].begin(), rows[i].end());
      c.values.push_back(i == 0 ? 2.25 : 0.0);
      c.values.push_back(i == 0 ? 7 : 0);
    }
    return c;
  }
  return t;
}

DatasetReportOptions Top2() {
  DatasetReportOptions o;
  o.top = TopSpec::Count(2);
  return o;
}

DatasetReportInputs HandInputs() {
  DatasetReportInputs in;
  in.store_path = "hand.db";
  in.store_scenes = 6;
  in.scores_path = "hand.csv";
  in.scene_pages = {{"s0", "renders/s0.html"}, {"s1", "renders/s1.html"}};
  return in;
}

TEST(DatasetReportOptionsTest, DefaultsAreValidAndBadValuesNameThemselves) {
  EXPECT_EQ(DatasetReportOptions{}.Validate(), "");
  DatasetReportOptions o;
  o.bins_per_decade = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("bins_per_decade = 0: must be in [1, 20]"));
  o = {};
  o.renders_dir = "../up";
  EXPECT_THAT(o.Validate(), HasSubstr("renders_dir = ../up"));
  o.renders_dir = "/abs";
  EXPECT_THAT(o.Validate(), HasSubstr("renders_dir = /abs"));
  o.renders_dir = "pages/scenes";
  EXPECT_EQ(o.Validate(), "");
  o.render.view_radius_m = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("render: view_radius_m = 0"));
}

TEST(ScenePageFileNameTest, KeepsSafeCharactersOnly) {
  EXPECT_EQ(ScenePageFileName("cut-in-0002"), "cut-in-0002.html");
  EXPECT_EQ(ScenePageFileName("a/b c"), "a_b_c.html");
  EXPECT_EQ(ScenePageFileName(".."), "scene...html");
  EXPECT_EQ(ScenePageFileName(""), "scene.html");
}

TEST(DatasetReportTest, HasEverySectionFigureAndTableAndIsWellFormed) {
  const std::string html = RenderDatasetReportHtml(HandTable(), HandInputs(), Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "html");
  for (const std::string& id : kPageIds)
    EXPECT_EQ(Count(html, fmt::format("id=\"{}\"", id)), 1) << id;
  // The contents list links to every section.
  for (const char* id : {"grm-distribution", "grm-vs-ade", "agreement", "failures"})
    EXPECT_THAT(html, HasSubstr(fmt::format("<a href=\"#{}\">", id))) << id;
  EXPECT_EQ(xml.elements.at("svg"), 4);    // histogram, scatter, two matrices
  EXPECT_EQ(xml.elements.at("table"), 2);  // parameters, failures
  // The header: what was scored.
  EXPECT_THAT(html, HasSubstr("<h1>hindsight report: hand.db</h1>"));
  EXPECT_THAT(html, HasSubstr("hand.db (6 scenes)"));
  EXPECT_THAT(html, HasSubstr("hand.csv (6 scenes, 9 columns)"));
  EXPECT_THAT(html, HasSubstr("<td>1.5</td>"));  // beta
  EXPECT_THAT(html, HasSubstr("<td>grm,rm,ade,fde,trfd</td>"));
  EXPECT_THAT(html, HasSubstr("How to read this page"));
  EXPECT_THAT(html, HasSubstr("6 scenes scored, 5 with a GRM value"));
  EXPECT_THAT(html, HasSubstr("maximum 0.120; 2 scenes above 0.01"));
  EXPECT_THAT(html, Not(HasSubstr("Warning")));
}

TEST(DatasetReportTest, FdrSectionShowsTheCalibratedSetNextToTheTopSet) {
  // BH flagged s0 and s3 (s3 is outside the top 2 {s0, s1}); "gone" is not
  // in the score table; s1 is in the top set only.
  DatasetReportInputs in = HandInputs();
  FdrFile f;
  f.column = "grm_avg";
  f.q = 0.1;
  f.m = 4;
  f.n_ref = 99;
  f.k = 2;
  f.p_cutoff = 0.02;
  f.score_cutoff = 0.0009;
  f.reference = "source.csv";
  f.scores = "hand.csv";
  f.rows = {{"s0", 0.12, 0.01, 0.025, true, 0.02},
            {"s1", 0.03, 0.5, 0.075, false, 0.6},
            {"s3", 0.001, 0.02, 0.05, true, 0.04},
            {"gone", 0.0, 1.0, 0.1, false, 1.0}};
  in.fdr = f;
  in.fdr_path = "p.csv";
  const std::string html = RenderDatasetReportHtml(HandTable(), in, Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(html, "id=\"fdr\""), 1);
  EXPECT_EQ(Count(html, "id=\"fdr-table\""), 1);
  EXPECT_THAT(html, HasSubstr("<a href=\"#fdr\">"));
  EXPECT_THAT(html, HasSubstr("false-discovery rate q = 0.1 over the m = 4 scored scenes flags "
                              "<b>2</b>: a scene is flagged when p \u2264 0.0200, i.e. when its "
                              "grm_avg exceeds 0.0009000"));
  EXPECT_THAT(html, HasSubstr("1 scene is in both"));
  EXPECT_THAT(html, HasSubstr("1 scene of p.csv is not in the score table"));
  // Rows: s0, s1, s3 (the union), highest grm_avg first; s0 and s1 link to
  // their pages.
  const std::size_t table = html.find("id=\"fdr-table\"");
  const std::size_t a = html.find(">s0<", table), b = html.find(">s1<", table),
                    c = html.find(">s3<", table);
  ASSERT_NE(c, std::string::npos);
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  EXPECT_EQ(html.find(">gone<", table), std::string::npos);
  EXPECT_THAT(html.substr(table), HasSubstr("<a href=\"renders/s0.html\">"));
  // Without the file: no section.
  EXPECT_THAT(RenderDatasetReportHtml(HandTable(), HandInputs(), Top2()),
              Not(HasSubstr("id=\"fdr\"")));
}

TEST(Base64Test, Rfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(DatasetReportTest, FurtherFiguresAreEmbeddedAsImagesInTheirOwnSection) {
  DatasetReportInputs in = HandInputs();
  EXPECT_THAT(RenderDatasetReportHtml(HandTable(), in, Top2()), Not(HasSubstr("id=\"figures\"")));
  const std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"><style>p{}</style></svg>";
  in.figures = {{"Figure 3 & more", "sn/figure3.svg", svg}, {"perception", "p.svg", svg}};
  const std::string html = RenderDatasetReportHtml(HandTable(), in, Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_THAT(html, HasSubstr("<a href=\"#figures\">Further figures</a>"));
  EXPECT_EQ(xml.elements.at("img"), 2);
  EXPECT_EQ(xml.elements.at("svg"), 4);  // the embedded ones are images, not inline SVG
  EXPECT_THAT(html, HasSubstr("<figure id=\"figure-1\">"));
  EXPECT_THAT(html, HasSubstr("src=\"data:image/svg+xml;base64," + Base64(svg) + "\""));
  EXPECT_THAT(html, HasSubstr("<b>Figure 1.</b> Figure 3 &amp; more"));
  EXPECT_THAT(html, HasSubstr("(sn/figure3.svg)"));
  EXPECT_THAT(html, Not(HasSubstr("<style>p{}")));  // its styles stay inside the image
}

// The "Responsible agents" section of an explain JSON (hindsight.explain/1):
// one row per replan, linked where the scene has a page, agreement counted.
TEST(DatasetReportTest, ExplainSectionListsTheResponsibleAgents) {
  const std::string json = R"({"format": "hindsight.explain/1", "scenes": [
    {"scene": "s1", "step": 40, "grm": 0.5, "rm": 3.25, "top_agent": "h10", "top_share": 0.998,
     "grm_agent": "h10", "causal": {"reproduced": true, "top_agent": "h10",
       "agents": [{"agent": "h10", "rm_drop": 3.25}, {"agent": "h11", "rm_drop": 1.0}]}},
    {"scene": "s2 & co", "step": 5, "grm": 0.1, "rm": 0.2, "top_agent": "h01", "top_share": 0.1,
     "grm_agent": null, "causal": {"reproduced": true, "top_agent": "h02",
       "agents": [{"agent": "h02", "rm_drop": 0.2}]}},
    {"scene": "s3", "step": 0, "grm": 0, "rm": 0, "top_agent": null, "top_share": null,
     "causal": null, "causal_skipped": "not a log of hindsight simulate"}],
    "agreement": {"replans": 2, "causal_top": 2, "agree": 1}})";
  DatasetReportInputs in = HandInputs();
  in.explain_section = RenderExplainSection(json, "e.json", {{"s1", "renders/s1.html"}});
  const std::string html = RenderDatasetReportHtml(HandTable(), in, Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_LT(html.find("id=\"failures\""), html.find("<section id=\"explain\">"));
  EXPECT_THAT(html, HasSubstr("<td><a href=\"renders/s1.html\">s1</a></td><td>40</td><td>0.500</td>"
                              "<td>3.250</td><td>h10</td><td>100%</td><td>h10</td><td>h10</td>"
                              "<td>3.250</td><td>yes</td>"));
  EXPECT_THAT(html, HasSubstr("<td>s2 &amp; co</td>"));
  EXPECT_THAT(html, HasSubstr("<td>h02</td><td>0.200</td><td>no</td>"));
  EXPECT_THAT(html, HasSubstr("<td>not re-planned</td>"));
  EXPECT_THAT(html, HasSubstr("Of 2 replans with RM &gt; 0"));
  EXPECT_THAT(html, HasSubstr("in 1 of those it is the log's top contributor"));
  EXPECT_THAT([] { RenderExplainSection("{\"format\": \"x\"}", "bad.json"); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("bad.json: not a hindsight.explain/1 file")));
  EXPECT_THAT([] { RenderExplainSection("not json", "bad.json"); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("bad.json: not a hindsight.explain/1 file")));
}

TEST(DatasetReportTest, IsSelfContained) {
  DatasetReportInputs in = HandInputs();
  in.case_studies.push_back(ReadCaseStudyTables(testing::CaseStudyFixtureDir()));
  const std::string html = RenderDatasetReportHtml(HandTable(true), in, Top2());
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<link")));
  EXPECT_THAT(html, Not(HasSubstr("<img")));
  EXPECT_THAT(html, Not(HasSubstr("@import")));
  EXPECT_THAT(html, Not(HasSubstr("url(")));
  // Every link is to the page itself or a relative file.
  const std::regex href("href=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href); it != std::sregex_iterator();
       ++it) {
    const std::string target = (*it)[1];
    EXPECT_TRUE(target.starts_with("#") || target.starts_with("renders/")) << target;
  }
}

TEST(DatasetReportTest, HistogramCountsTheZerosApartAndMarksTheFailureCut) {
  const std::string html = RenderDatasetReportHtml(HandTable(), HandInputs(), Top2());
  EXPECT_THAT(html, HasSubstr("<title>GRM = 0: 2 scenes"));
  // 0.12 in [10^-1, 10^-0.75), 0.03 in [10^-1.75, 10^-1.5), 0.001 in [10^-3, 10^-2.75).
  EXPECT_THAT(html, HasSubstr("<title>GRM in [0.100, 0.178): 1 scene</title>"));
  EXPECT_THAT(html, HasSubstr("<title>GRM in [0.0178, 0.0316): 1 scene</title>"));
  EXPECT_THAT(html, HasSubstr("<title>GRM in [0.00100, 0.00178): 1 scene</title>"));
  EXPECT_THAT(html, HasSubstr(">0.001</text>"));  // decade ticks from 10^-3 to 10^0
  EXPECT_THAT(html, HasSubstr(">1</text>"));
  EXPECT_THAT(html, HasSubstr("2 failures: GRM &#8805; 0.0300"));
  EXPECT_THAT(html, HasSubstr("1 scene without a GRM value"));
  EXPECT_THAT(html, HasSubstr("scenes (count)"));
  EXPECT_THAT(html, HasSubstr("log scale"));
}

TEST(DatasetReportTest, ScatterMarksEachMetricsFailureSet) {
  const std::string html = RenderDatasetReportHtml(HandTable(), HandInputs(), Top2());
  EXPECT_THAT(html, HasSubstr(">both GRM and ADE (1)</text>"));
  EXPECT_THAT(html, HasSubstr(">GRM only (1)</text>"));
  EXPECT_THAT(html, HasSubstr(">ADE only (1)</text>"));
  EXPECT_THAT(html, HasSubstr(">neither (2)</text>"));
  EXPECT_THAT(html, HasSubstr("<title>s1: GRM 0.0300, ADE 2.50 m, GRM rank 2, ADE rank 2</title>"));
  EXPECT_THAT(html, HasSubstr("<title>s2: GRM 0, ADE 3.00 m, ADE rank 1</title>"));
  EXPECT_THAT(html, HasSubstr("1 scene without both values"));
  // GRM failures link to their pages.
  EXPECT_THAT(html, HasSubstr("<a href=\"renders/s0.html\"><path"));
}

TEST(DatasetReportTest, MatricesShowTheNumbersCompareComputes) {
  const ScoreTable t = HandTable();
  const std::string html = RenderDatasetReportHtml(t, HandInputs(), Top2());
  const std::vector<std::string> metrics = AvailableMetrics(t, Aggregate::kMean);
  ASSERT_EQ(metrics, (std::vector<std::string>{"grm", "rm", "ade", "trfd"}));
  const auto sets = BuildFailureSets(t, metrics, TopSpec::Count(2), Aggregate::kMean);
  const OverlapMatrix overlap = ComputeOverlapMatrix(sets);
  const CorrelationMatrix rho = RankCorrelationMatrix(t, metrics, Aggregate::kMean);
  const std::vector<std::string> labels{"GRM", "RM", "ADE", "TRFD"};
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    for (std::size_t j = 0; j < metrics.size(); ++j) {
      EXPECT_THAT(html, HasSubstr(fmt::format("<title>{} ({}) / {}: {}</title>", labels[i],
                                              sets[i].scenes.size(), labels[j],
                                              FormatFixed(overlap.at(i, j), 2))));
      EXPECT_THAT(html, HasSubstr(fmt::format("<title>{} / {}: {}</title>", labels[i], labels[j],
                                              FormatFixed(rho.at(i, j), 2))));
    }
  }
  EXPECT_THAT(html, HasSubstr("<title>GRM (2) / ADE: 0.50</title>"));   // {s0, s1} vs {s2, s1}
  EXPECT_THAT(html, HasSubstr("<title>TRFD (2) / GRM: 1.00</title>"));  // flagged: s0, s1
}

TEST(DatasetReportTest, FailureTableListsTheTopScenesWithLinks) {
  const std::string html = RenderDatasetReportHtml(HandTable(), HandInputs(), Top2());
  const std::size_t at = html.find("id=\"failure-table\"");
  ASSERT_NE(at, std::string::npos);
  const std::string table = html.substr(at, html.find("</table>", at) - at);
  EXPECT_EQ(Count(table, "<tr>"), 3);  // header and two scenes
  EXPECT_THAT(table, HasSubstr("<tr><td class=\"n\">1</td><td><a href=\"renders/s0.html\"><span "
                               "class=\"id\">s0</span></a></td>"
                               "<td class=\"n\">0.120</td><td class=\"n\">0.400</td>"
                               "<td class=\"n\">0.900</td><td class=\"n\">0.500</td>"
                               "<td class=\"n\">1</td></tr>"));
  EXPECT_LT(table.find(">s0</span>"), table.find(">s1</span>"));
  for (const char* h :
       {"GRM avg (AvgReg)", "GRM worst (WstReg)", "RM avg (reward)", "ADE avg (m)", "TRFD flag"})
    EXPECT_THAT(table, HasSubstr(h));
  EXPECT_THAT(table, Not(HasSubstr("collision")));
  EXPECT_THAT(html, HasSubstr("no closed-loop columns"));

  // Without pages: no links.
  DatasetReportInputs in = HandInputs();
  in.scene_pages.clear();
  const std::string bare = RenderDatasetReportHtml(HandTable(), in, Top2());
  EXPECT_THAT(bare, Not(HasSubstr("renders/")));
  EXPECT_THAT(bare, HasSubstr("<td><span class=\"id\">s0</span></td>"));
}

TEST(DatasetReportTest, FailureTableShowsClosedLoopColumnsWhenPresent) {
  const std::string html = RenderDatasetReportHtml(HandTable(true), HandInputs(), Top2());
  EXPECT_THAT(html, HasSubstr("<th class=\"n\" title=\"collision_cost\">collision cost</th>"));
  EXPECT_THAT(html,
              HasSubstr("<th class=\"n\" title=\"frames_in_collision\">frames in collision</th>"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">2.25</td><td class=\"n\">7</td></tr>"));
  EXPECT_THAT(html, Not(HasSubstr("progress (m)")));  // not in the table
}

TEST(DatasetReportTest, CaseStudySectionsFollowInOrder) {
  DatasetReportInputs in = HandInputs();
  in.case_studies.push_back(ReadCaseStudyTables(testing::CaseStudyFixtureDir()));
  in.case_studies.push_back(
      ParseCaseStudyTables(R"({"format": "hindsight.casestudy/1", "title": "small"})", "s.json"));
  const std::string html = RenderDatasetReportHtml(HandTable(), in, Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_THAT(html, HasSubstr("<a href=\"#casestudy-1\">Case study 1: N = 96"));
  EXPECT_THAT(html, HasSubstr("<a href=\"#casestudy-2\">Case study 2: small</a>"));
  EXPECT_LT(html.find("id=\"casestudy-1\""), html.find("id=\"casestudy-2\""));
  EXPECT_LT(html.find("id=\"failures\""), html.find("id=\"casestudy-1\""));
  EXPECT_THAT(html, HasSubstr("id=\"casestudy-1-dose-response\""));
  EXPECT_THAT(html, HasSubstr("not testable at this N"));
}

// The runtime-monitor section (monitor_section.h): its table, chart and
// importances, in the contents list, the page still well-formed.
TEST(DatasetReportTest, MonitorSectionShowsTheEvaluation) {
  MonitorEvaluation e;
  e.inputs = "heldout.db";
  e.model = "model.json";
  e.scenes = 4, e.replans = 40, e.positives = 5, e.collision_scenes = 1;
  e.grm_threshold = 0.05, e.alarm_fpr = 0.1, e.bootstrap = 20;
  ScoreEvaluation monitor{"monitor", true, 0.875, 0.8, 0.9, 0.5, 0.4, 0.6};
  monitor.warned = 1, monitor.collision_scenes = 1, monitor.median_lead_s = 1.5;
  ScoreEvaluation trfd{"trfd_q", false, 0.75, std::nan(""), std::nan(""), 0.25, std::nan("")};
  trfd.median_lead_s = std::nan("");
  e.scores = {monitor, trfd};
  e.importances = {{"min_gap_m", -2.5}, {"pred_grm", 0.25}};
  DatasetReportInputs in = HandInputs();
  in.monitors = {MonitorEvaluationFromJson(MonitorEvaluationToJson(e), "eval.json")};
  const std::string html = RenderDatasetReportHtml(HandTable(), in, Top2());
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_THAT(html, HasSubstr("<a href=\"#monitor-1\">Runtime monitor</a>"));
  EXPECT_EQ(Count(html, "id=\"monitor-1\""), 1);
  EXPECT_EQ(Count(html, "id=\"monitor-table-1\""), 1);
  EXPECT_EQ(Count(html, "id=\"fig-monitor-auroc-1\""), 1);
  EXPECT_EQ(Count(html, "id=\"monitor-importances-1\""), 1);
  EXPECT_THAT(html, HasSubstr("0.875 <span class=\"note\">[0.800, 0.900]</span>"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">1/1</td>"));
  EXPECT_THAT(html, HasSubstr("failures with GRM &gt; 0.05, base rate 0.125"));
  EXPECT_THAT(html, HasSubstr("<td>min_gap_m</td>"));
  EXPECT_THAT(html, HasSubstr("<h2>Runtime monitor</h2>"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">0.250</td>"));  // trfd_q's AUPRC, no interval
  EXPECT_LT(html.find("id=\"failures\""), html.find("id=\"monitor-1\""));
}

TEST(DatasetReportTest, MissingColumnsAndDegenerateTables) {
  // Without ADE: a note instead of the scatter, the id kept.
  ScoreTable t = HandTable();
  ScoreTable no_ade;
  no_ade.params = t.params;
  no_ade.scenes = t.scenes;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (!t.columns[c].starts_with("ade")) no_ade.columns.push_back(t.columns[c]);
  for (std::size_t s = 0; s < t.scenes.size(); ++s)
    for (std::size_t c = 0; c < t.columns.size(); ++c)
      if (!t.columns[c].starts_with("ade")) no_ade.values.push_back(t.at(s, c));
  const std::string html = RenderDatasetReportHtml(no_ade, HandInputs(), Top2());
  EXPECT_THAT(html, HasSubstr("<p id=\"fig-grm-ade\" class=\"note\">The score table has no "
                              "ade_avg column"));
  EXPECT_THAT(html, Not(HasSubstr("ADE avg (m)")));

  // Without GRM: an error naming the table and the column.
  ScoreTable no_grm = no_ade;
  no_grm.columns[1] = "other";
  try {
    RenderDatasetReportHtml(no_grm, HandInputs(), Top2());
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("hand.csv: has no column grm_avg"));
  }

  // No scenes at all, and scenes without any GRM value: a page without data.
  ScoreTable empty = t;
  empty.scenes.clear();
  empty.values.clear();
  for (const ScoreTable& d : {empty, [&] {
                                ScoreTable n = t;
                                for (double& v : n.values) v = kNaN;
                                return n;
                              }()}) {
    const std::string page = RenderDatasetReportHtml(d, HandInputs(), Top2());
    const auto xml = testing::CheckXml(page);
    ASSERT_TRUE(xml.ok()) << xml.error;
    for (const std::string& id : kPageIds) EXPECT_THAT(page, HasSubstr("id=\"" + id + "\"")) << id;
    EXPECT_THAT(page, HasSubstr("No scene has a GRM value"));
  }
}

TEST(DatasetReportTest, IsDeterministic) {
  EXPECT_EQ(RenderDatasetReportHtml(HandTable(true), HandInputs(), Top2()),
            RenderDatasetReportHtml(HandTable(true), HandInputs(), Top2()));
}

TEST(DatasetReportTest, AFractionTopIsResolvedLikeMine) {
  DatasetReportOptions o;
  o.top = TopSpec::Fraction(0.25);  // ceil(0.25 * 5 scored) = 2
  const std::string html = RenderDatasetReportHtml(HandTable(), HandInputs(), o);
  EXPECT_THAT(html, HasSubstr("2 of 5 scored scenes by GRM (--top 0.25, as hindsight mine)"));
}

// --- the files: a real store, scored, with pages ------------------------------

TEST(WriteDatasetReportTest, WritesThePageAndTheFailureScenesPages) {
  const auto dir = testing::FreshTempDir("write");
  const auto ex = testing::MakeScoredExample(dir, 6);
  DatasetReportOptions o;
  o.top = TopSpec::Count(2);
  const std::vector<std::filesystem::path> studies{testing::CaseStudyFixtureDir()};
  const DatasetReportSummary s =
      WriteDatasetReport(ex.store, ex.scores, studies, dir / "r.html", o);
  EXPECT_EQ(s.scenes, 6u);
  EXPECT_EQ(s.failures, 2u);
  EXPECT_EQ(s.case_studies, 1u);
  ASSERT_EQ(s.scene_pages.size(), 2u);
  const std::string html = testing::ReadText(dir / "r.html");
  EXPECT_EQ(html.size(), s.page_bytes);
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  for (const std::string& id : kPageIds) EXPECT_THAT(html, HasSubstr("id=\"" + id + "\"")) << id;
  EXPECT_THAT(html, HasSubstr("id=\"casestudy-1\""));
  const MineResult top = MineTable(ex.table, "grm", o.top, Aggregate::kMean);
  for (const MinedScene& m : top.scenes) {
    const std::string& id = ex.table.scenes[m.index];
    const auto page = dir / "renders" / ScenePageFileName(id);
    ASSERT_TRUE(std::filesystem::exists(page)) << page;
    EXPECT_THAT(html,
                HasSubstr(fmt::format("<a href=\"renders/{}\"><span class=\"id\">{}</span></a>",
                                      ScenePageFileName(id), id)));
    const std::string scene_page = testing::ReadText(page);
    EXPECT_THAT(scene_page, HasSubstr("hindsight: scene " + id));
    EXPECT_THAT(scene_page, Not(HasSubstr("src=\"http")));
    EXPECT_THAT(scene_page, Not(HasSubstr("href=\"http")));
  }
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  std::filesystem::remove_all(dir);
}

TEST(WriteDatasetReportTest, NoRendersWritesNoPagesAndNoLinks) {
  const auto dir = testing::FreshTempDir("norenders");
  const auto ex = testing::MakeScoredExample(dir, 4);
  DatasetReportOptions o;
  o.top = TopSpec::Count(2);
  o.renders_dir = "";
  const DatasetReportSummary s = WriteDatasetReport(ex.store, ex.scores, {}, dir / "r.html", o);
  EXPECT_TRUE(s.scene_pages.empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "renders"));
  const std::string html = testing::ReadText(dir / "r.html");
  EXPECT_THAT(html, Not(HasSubstr("renders/")));
  EXPECT_THAT(html, Not(HasSubstr("<a href=\"#casestudy")));
  std::filesystem::remove_all(dir);
}

TEST(WriteDatasetReportTest, AScoreTableFromAnotherStoreIsCaught) {
  const auto dir = testing::FreshTempDir("other");
  const auto ex = testing::MakeScoredExample(dir, 4);
  ScoreTable renamed = ex.table;
  for (auto& id : renamed.scenes) id = "other-" + id;
  WriteScoreTable(renamed, dir / "other.csv");
  DatasetReportOptions o;
  o.top = TopSpec::Count(2);
  try {
    WriteDatasetReport(ex.store, dir / "other.csv", {}, dir / "r.html", o);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not in"));
    EXPECT_THAT(e.what(), HasSubstr("--no-renders"));
  }
  // Without pages the report is written, with a warning.
  o.renders_dir = "";
  WriteDatasetReport(ex.store, dir / "other.csv", {}, dir / "r.html", o);
  EXPECT_THAT(testing::ReadText(dir / "r.html"), HasSubstr("4 scored scenes are not in the store"));
  // Missing inputs.
  EXPECT_THROW(WriteDatasetReport(dir / "missing.db", ex.scores, {}, dir / "r.html", o), IoError);
  EXPECT_THROW(WriteDatasetReport(ex.store, dir / "missing.csv", {}, dir / "r.html", o), IoError);
  const std::vector<std::filesystem::path> bad{dir / "nostudy"};
  EXPECT_THROW(WriteDatasetReport(ex.store, ex.scores, bad, dir / "r.html", o), IoError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hindsight
