#include "report/chart.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(FormatSignificantTest, WritesThreeSignificantDigitsInFixedNotation) {
  EXPECT_EQ(FormatSignificant(0.000912345), "0.000912");
  EXPECT_EQ(FormatSignificant(0.0123456), "0.0123");
  EXPECT_EQ(FormatSignificant(1.23456), "1.23");
  EXPECT_EQ(FormatSignificant(12.3456), "12.3");
  EXPECT_EQ(FormatSignificant(123.456), "123");
  EXPECT_EQ(FormatSignificant(1234.56), "1235");
  EXPECT_EQ(FormatSignificant(-0.5), "-0.500");
  EXPECT_EQ(FormatSignificant(0.49), "0.490");
  EXPECT_EQ(FormatSignificant(3.0), "3.00");
  EXPECT_EQ(FormatSignificant(0.9996), "1.00");  // rounding carries into the next decade
  EXPECT_EQ(FormatSignificant(3.21e-8), "3.21e-08");
  EXPECT_EQ(FormatSignificant(0.0), "0");
  EXPECT_EQ(FormatSignificant(-0.0), "0");
  EXPECT_EQ(FormatSignificant(kNaN), "\u2013");
  EXPECT_EQ(FormatSignificant(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatSignificant(0.123456, 6), "0.123456");
}

TEST(FormatFixedTest, FixedDecimalsAndADashForNaN) {
  EXPECT_EQ(FormatFixed(0.853, 2), "0.85");
  EXPECT_EQ(FormatFixed(1.0, 2), "1.00");
  EXPECT_EQ(FormatFixed(-0.001, 2), "0.00");
  EXPECT_EQ(FormatFixed(kNaN, 2), "\u2013");
}

TEST(NiceRangeTest, WidensToStepsOfOneTwoOrFive) {
  const NiceRange r = MakeNiceRange(0.0, 2.17, 6);
  EXPECT_DOUBLE_EQ(r.step, 0.5);
  EXPECT_DOUBLE_EQ(r.lo, 0.0);
  EXPECT_DOUBLE_EQ(r.hi, 2.5);
  EXPECT_THAT(r.Ticks(), ElementsAre(0.0, 0.5, 1.0, 1.5, 2.0, 2.5));
  EXPECT_EQ(r.Label(1.5), "1.5");
  EXPECT_EQ(r.Label(2.0), "2.0");

  const NiceRange c = MakeNiceRange(0.0, 17.0, 6);
  EXPECT_DOUBLE_EQ(c.step, 5.0);
  EXPECT_DOUBLE_EQ(c.hi, 20.0);
  EXPECT_EQ(c.Label(15.0), "15");

  const NiceRange n = MakeNiceRange(-3.2, 1.1, 6);
  EXPECT_DOUBLE_EQ(n.step, 1.0);
  EXPECT_DOUBLE_EQ(n.lo, -4.0);
  EXPECT_DOUBLE_EQ(n.hi, 2.0);
}

TEST(NiceRangeTest, ASingleValueIsWidenedAndZeroStaysTheFloor) {
  const NiceRange z = MakeNiceRange(0.0, 0.0, 6);
  EXPECT_DOUBLE_EQ(z.lo, 0.0);
  EXPECT_DOUBLE_EQ(z.hi, 1.0);
  const NiceRange v = MakeNiceRange(12.0, 12.0, 6);
  EXPECT_LE(v.lo, 12.0);
  EXPECT_GE(v.hi, 12.0);
  EXPECT_LT(v.lo, v.hi);
}

TEST(DecadeLabelTest, DecimalNearOneExponentFarAway) {
  EXPECT_EQ(DecadeLabel(-3), "0.001");
  EXPECT_EQ(DecadeLabel(0), "1");
  EXPECT_EQ(DecadeLabel(2), "100");
  EXPECT_EQ(DecadeLabel(-7), "1e-7");
}

TEST(LogHistogramTest, CountsAHandMadeColumnWithOneBinPerDecade) {
  // 0.0015 and 0.002 in [1e-3, 1e-2); 0.05 in [1e-2, 1e-1); two zeros; a NaN.
  const std::vector<double> v{0.0, 0.0015, kNaN, 0.002, 0.05, 0.0};
  const LogHistogram h = MakeLogHistogram(v, 1);
  EXPECT_EQ(h.zeros, 2u);
  EXPECT_EQ(h.missing, 1u);
  EXPECT_EQ(h.invalid, 0u);
  EXPECT_EQ(h.first_bin, -3);
  EXPECT_THAT(h.counts, ElementsAre(2u, 1u));
  EXPECT_EQ(h.FirstDecade(), -3);
  EXPECT_EQ(h.LastDecade(), -1);
  EXPECT_DOUBLE_EQ(h.Lower(0), 1e-3);
  EXPECT_DOUBLE_EQ(h.Upper(1), 1e-1);
}

TEST(LogHistogramTest, CountsAHandMadeColumnWithFourBinsPerDecadeOverWholeDecades) {
  // Edges 10^(k/4): 0.0015 in [1e-3, 10^-2.75 = 0.00178), 0.002 in
  // [0.00178, 0.00316), 0.05 in [10^-1.5 = 0.0316, 10^-1.25 = 0.0562).
  const std::vector<double> v{0.0015, 0.002, 0.05};
  const LogHistogram h = MakeLogHistogram(v, 4);
  EXPECT_EQ(h.first_bin, -12);
  EXPECT_THAT(h.counts, ElementsAre(1u, 1u, 0u, 0u, 0u, 0u, 1u, 0u));
  EXPECT_EQ(h.FirstDecade(), -3);
  EXPECT_EQ(h.LastDecade(), -1);
}

TEST(LogHistogramTest, ValuesOnAnEdgeGoIntoTheBinThatStartsThere) {
  const std::vector<double> v{0.01, 0.1, 1.0};
  const LogHistogram h = MakeLogHistogram(v, 1);
  EXPECT_EQ(h.first_bin, -2);
  EXPECT_THAT(h.counts, ElementsAre(1u, 1u, 1u));
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    EXPECT_LE(h.Lower(i), v[i]);
    EXPECT_LT(v[i], h.Upper(i));
  }
}

TEST(LogHistogramTest, DegenerateInputs) {
  const LogHistogram empty = MakeLogHistogram(std::vector<double>{}, 4);
  EXPECT_TRUE(empty.counts.empty());
  EXPECT_EQ(empty.zeros + empty.missing + empty.invalid, 0u);
  const LogHistogram zeros = MakeLogHistogram(std::vector<double>{0.0, 0.0, kNaN}, 4);
  EXPECT_TRUE(zeros.counts.empty());
  EXPECT_EQ(zeros.zeros, 2u);
  EXPECT_EQ(zeros.missing, 1u);
  const LogHistogram bad =
      MakeLogHistogram(std::vector<double>{-1.0, std::numeric_limits<double>::infinity()}, 4);
  EXPECT_EQ(bad.invalid, 2u);
  EXPECT_THROW(MakeLogHistogram(std::vector<double>{1.0}, 0), InvalidInput);
}

TEST(ColorMapTest, EndpointsAndMissing) {
  EXPECT_EQ(SequentialColor(0.0).Hex(), "#f7fbff");
  EXPECT_EQ(SequentialColor(1.0).Hex(), "#08306b");
  EXPECT_EQ(SequentialColor(7.0).Hex(), "#08306b");
  EXPECT_EQ(SequentialColor(kNaN).Hex(), "#e6e6e6");
  EXPECT_EQ(DivergingColor(-1.0).Hex(), "#2166ac");
  EXPECT_EQ(DivergingColor(0.0).Hex(), "#f7f7f7");
  EXPECT_EQ(DivergingColor(1.0).Hex(), "#b2182b");
  EXPECT_TRUE(IsDark(SequentialColor(1.0)));
  EXPECT_FALSE(IsDark(SequentialColor(0.0)));
  EXPECT_FALSE(IsDark(DivergingColor(0.0)));
}

TEST(MatrixSvgTest, WritesEveryCellWithItsNumberAndIsWellFormed) {
  MatrixFigure m;
  m.id = "fig-m";
  m.label = "overlap";
  m.row_labels = {"GRM (2)", "ADE (2)"};
  m.col_labels = {"GRM", "ADE"};
  m.values = {1.0, 0.5, 0.5, kNaN};
  const std::string svg = MatrixSvg(m);
  const auto xml = testing::CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_THAT(svg, HasSubstr("id=\"fig-m\""));
  EXPECT_THAT(svg, HasSubstr("<title>GRM (2) / ADE: 0.50</title>"));
  EXPECT_THAT(svg, HasSubstr("<title>ADE (2) / ADE: \u2013</title>"));
  EXPECT_THAT(svg, HasSubstr(">1.00</text>"));
  EXPECT_THAT(svg, Not(HasSubstr("http")));
  m.values.pop_back();
  EXPECT_THROW(MatrixSvg(m), InvalidInput);
}

TEST(AxisSvgTest, TicksAndTitles) {
  const std::vector<AxisTick> ticks{{10, "0"}, {60, "0.5"}};
  const std::string x = XAxisSvg(ticks, 0, 100, 50, "ADE (m)");
  EXPECT_THAT(x, HasSubstr(">0.5</text>"));
  EXPECT_THAT(x, HasSubstr(">ADE (m)</text>"));
  const std::string y = YAxisSvg(ticks, 40, 100, 0, 200, "scenes & more");
  EXPECT_THAT(y, HasSubstr("scenes &amp; more"));
  EXPECT_THAT(y, HasSubstr("class=\"gl\""));
  EXPECT_TRUE(testing::CheckXml("<svg>" + x + y + "</svg>").ok());
}

}  // namespace
}  // namespace hindsight
