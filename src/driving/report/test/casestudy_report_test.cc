#include "driving/report/casestudy_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "driving/report/test/report_fixture.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

int Count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (std::size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size()))
    ++n;
  return n;
}

CaseStudyTables Fixture() { return ReadCaseStudyTables(testing::CaseStudyFixtureDir()); }

TEST(CaseStudyTablesTest, ReadsTheFixture) {
  const CaseStudyTables t = Fixture();
  EXPECT_EQ(t.title, "N = 96 (the paper's protocol)");
  EXPECT_THAT(t.source, HasSubstr("tables.json"));
  EXPECT_EQ(t.table1.size(), 2u);
  EXPECT_EQ(t.table2.size(), 3u);
  EXPECT_EQ(t.table3.size(), 1u);
  EXPECT_EQ(t.contrasts.size(), 2u);
  EXPECT_EQ(t.tests.size(), 1u);
  EXPECT_EQ(t.dose_response.size(), 4u);
  EXPECT_DOUBLE_EQ(t.dose_base, 12.3);
  EXPECT_EQ(t.rows, 3u);
  // Values keep their kind: integers, numbers, strings, flags, null.
  const CaseStudyRow& r = t.table1[0];
  EXPECT_EQ(r.cells.front().first, "method");  // file order kept
  EXPECT_TRUE(std::holds_alternative<std::int64_t>(*r.Find("seeds")));
  EXPECT_DOUBLE_EQ(r.Number("best_ade_m"), 0.49);
  EXPECT_EQ(r.Text("method"), "Base");
  EXPECT_TRUE(std::isnan(t.table1[1].Number("paper_ade_m")));  // null
  EXPECT_TRUE(std::isnan(r.Number("nosuch")));
  EXPECT_EQ(t.contrasts[0].Text("testable"), "no");
  EXPECT_EQ(t.tail.Text("note").empty(), false);
}

TEST(CaseStudyTablesTest, MissingArraysAreEmptyTables) {
  const CaseStudyTables t =
      ParseCaseStudyTables(R"({"format": "hindsight.casestudy/1"})", "x/tables.json");
  EXPECT_EQ(t.title, "x");  // the folder's name
  EXPECT_TRUE(t.table1.empty() && t.table2.empty() && t.table3.empty() && t.contrasts.empty() &&
              t.tests.empty() && t.dose_response.empty());
  EXPECT_TRUE(std::isnan(t.dose_base));
  EXPECT_EQ(t.rows, 0u);
  const std::string html = RenderCaseStudySection(t, 2);
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  for (const char* id : {"casestudy-2", "casestudy-2-tail", "casestudy-2-table1",
                         "casestudy-2-table2", "casestudy-2-table3", "casestudy-2-contrasts",
                         "casestudy-2-tests", "casestudy-2-dose-response"})
    EXPECT_THAT(html, HasSubstr(fmt::format("id=\"{}\"", id))) << id;
  EXPECT_THAT(html, HasSubstr("no rows in tables.json"));
}

TEST(CaseStudyTablesTest, BadDocumentsNameTheFieldAndTheRule) {
  auto message = [](const std::string& json) {
    try {
      ParseCaseStudyTables(json, "t.json");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message("{"), HasSubstr("t.json: not JSON"));
  EXPECT_THAT(message(R"({"format": "other/1"})"),
              HasSubstr("format = \"other/1\": must be \"hindsight.casestudy/1\""));
  EXPECT_THAT(message(R"({"table1": []})"), HasSubstr("format = (missing)"));
  EXPECT_THAT(message(R"({"format": "hindsight.casestudy/1", "table2": {}})"),
              HasSubstr("table2: must be an array"));
  EXPECT_THAT(message(R"({"format": "hindsight.casestudy/1", "table2": [{"a": 1}, {"b": [1]}]})"),
              HasSubstr("t.json: table2[1].b: must be a number, string, boolean or null"));
  EXPECT_THAT(message(R"({"format": "hindsight.casestudy/1", "dose_base": "x"})"),
              HasSubstr("dose_base: must be a number or null"));
  EXPECT_THROW(ReadCaseStudyTables("/nonexistent/folder"), IoError);
}

TEST(CaseStudyHeaderTest, ReadableHeadersForTheSchemaKeys) {
  EXPECT_EQ(CaseStudyHeader("best_ade_m"), "best ADE (m)");
  EXPECT_EQ(CaseStudyHeader("collision_cost_change_pct"), "collision cost change (%)");
  EXPECT_EQ(CaseStudyHeader("paper_regret"), "paper: regret");
  EXPECT_EQ(CaseStudyHeader("paper_ade_m"), "paper: ADE (m)");
  EXPECT_EQ(CaseStudyHeader("p_value"), "p");
  EXPECT_EQ(CaseStudyHeader("min_p"), "smallest p at this N");
  EXPECT_EQ(CaseStudyHeader("grm_above_0_01"), "GRM > 0.01");
  EXPECT_EQ(CaseStudyHeader("seeds"), "seeds");
}

TEST(CaseStudySectionTest, RendersEveryTableTheContrastsTheTestsAndTheDoseResponse) {
  const std::string html = RenderCaseStudySection(Fixture(), 1);
  const auto xml = testing::CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  for (const char* id : {"casestudy-1", "casestudy-1-tail", "casestudy-1-table1",
                         "casestudy-1-table2", "casestudy-1-table3", "casestudy-1-contrasts",
                         "casestudy-1-tests", "casestudy-1-dose-response"})
    EXPECT_THAT(html, HasSubstr(fmt::format("id=\"{}\"", id))) << id;
  EXPECT_THAT(html, HasSubstr("N = 96 (the paper&apos;s protocol)"));
  // The options line and the tail.
  EXPECT_THAT(html, HasSubstr("options: scenes = 96"));
  EXPECT_THAT(html, HasSubstr("unfreeze = decoder-last-half"));
  EXPECT_THAT(html, HasSubstr("<th class=\"n\" title=\"with_collision\">with a collision</th>"));
  EXPECT_THAT(html, HasSubstr("the held-out high group is"));
  // Readable headers; mean ± std pairs as one column.
  EXPECT_THAT(html, HasSubstr(">best ADE (m)</th>"));
  EXPECT_THAT(html, HasSubstr(">ADE mean \u00b1 std (m)</th>"));
  EXPECT_THAT(html, HasSubstr(">collision cost mean \u00b1 std</th>"));
  EXPECT_THAT(html, HasSubstr(">paper: collision cost</th>"));
  EXPECT_THAT(html, Not(HasSubstr(">collision cost std</th>")));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">9.10 \u00b1 1.2</td>"));  // std: 2 digits
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">0.0187 \u00b1 0.0021</td>"));
  EXPECT_THAT(html, HasSubstr("lr = 5e-05 \u00b7"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">1.95</td>"));  // a null std: the mean alone
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">0.490</td>"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">3</td>"));  // integers as written
  // Table 2 per group: a rule above the first "low" row.
  EXPECT_EQ(Count(html, "<tr class=\"g\">"), 1);
  // Contrasts: not testable at this N instead of the CI; a CI where testable.
  EXPECT_THAT(html, HasSubstr("<td>High \u2212 Base</td>"));
  EXPECT_EQ(Count(html, "not testable at this N"), 1);
  EXPECT_THAT(html, HasSubstr("[-0.00720, -0.000900]"));
  EXPECT_THAT(html, Not(HasSubstr("[-5.10, -1.40]")));
  // Tests: the p-value and the smallest p the N can reach.
  EXPECT_THAT(html, HasSubstr(">smallest p at this N</th>"));
  EXPECT_THAT(html, HasSubstr("High-FT lowers collision cost"));
  EXPECT_THAT(html, HasSubstr("<td class=\"n\">0.125</td><td class=\"n\">0.125</td>"));
  // Per-scene rows are counted, not shown.
  EXPECT_THAT(html, HasSubstr("3 per-scene rows in tables.json"));
  EXPECT_THAT(html, Not(HasSubstr("stopped_truck-0000")));
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
}

TEST(DoseResponseTest, PointsErrorBarsAndTheBaseLine) {
  const CaseStudyTables t = Fixture();
  const std::string svg = DoseResponseSvg(t, "dose");
  const auto xml = testing::CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_EQ(xml.elements.at("circle"), 5);  // 4 points and the legend's
  EXPECT_THAT(svg, HasSubstr("<title>base model: 12.3</title>"));
  EXPECT_THAT(svg, HasSubstr("20 high-regret scenes: collision cost 9.10 \u00b1 1.2 over 3 seeds"));
  EXPECT_THAT(svg, HasSubstr("high-regret scenes in the fine-tuning set"));
  EXPECT_THAT(svg, HasSubstr("collision cost, held-out high scenes"));
  EXPECT_EQ(Count(svg, "class=\"ref\""), 2);  // the base line and its legend entry

  CaseStudyTables none = t;
  none.dose_response.clear();
  EXPECT_THAT(DoseResponseSvg(none, "dose"), HasSubstr("<p id=\"dose\" class=\"note\">"));
  CaseStudyTables no_base = t;
  no_base.dose_base = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Count(DoseResponseSvg(no_base, "dose"), "class=\"ref\""), 0);
}

}  // namespace
}  // namespace hindsight
