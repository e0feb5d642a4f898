#include "report/svg.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "report/test/xml_check.h"

namespace hindsight {
namespace {

using testing::CheckXml;
using ::testing::HasSubstr;

TEST(EscapeXmlTest, EscapesTheFiveSpecialCharactersAndControlBytes) {
  EXPECT_EQ(EscapeXml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(EscapeXml("plain-id_7"), "plain-id_7");
  EXPECT_EQ(EscapeXml(std::string("x\x01y\tz", 5)), "x?y\tz");
  EXPECT_EQ(EscapeXml(""), "");
  EXPECT_EQ(EscapeXml("\xce\xb2"), "\xce\xb2");  // UTF-8 passes through
}

TEST(SvgNumberTest, OneDecimalShortestFormNoNegativeZero) {
  EXPECT_EQ(SvgNumber(12.5), "12.5");
  EXPECT_EQ(SvgNumber(3.0), "3");
  EXPECT_EQ(SvgNumber(3.04), "3");
  EXPECT_EQ(SvgNumber(2.25), "2.3");  // exact in binary: half away from zero
  EXPECT_EQ(SvgNumber(-0.04), "0");
  EXPECT_EQ(SvgNumber(-0.4), "-0.4");
  EXPECT_EQ(SvgNumber(-12.25), "-12.3");
  EXPECT_EQ(SvgNumber(1234567.0), "1234567");
}

TEST(SvgPathDataTest, RelativeSegmentsWithoutDrift) {
  // 0.04 per step rounds to 0 each time if taken relative to the previous
  // *unrounded* point; from the rounded absolute points the path still ends
  // at 0.4 after ten steps.
  std::vector<Point2> pts;
  for (int i = 0; i <= 10; ++i) pts.push_back({0.04 * i, 10.0});
  EXPECT_EQ(SvgPathData(pts), "M0 10l0.1 0 0.1 0 0.1 0 0.1 0");
  EXPECT_EQ(SvgPathData(std::vector<Point2>{{1, 2}, {4, -2}, {3, 5}}, true), "M1 2l3-4-1 7z");
  EXPECT_EQ(SvgPathData(std::vector<Point2>{}), "");
  EXPECT_EQ(SvgPathData(std::vector<Point2>{{5, 5}, {5.01, 5.02}}), "M5 5");  // repeats dropped
}

TEST(ProbabilityColorTest, StopsAndClamping) {
  EXPECT_EQ(ProbabilityColor(0.0).Hex(), "#d4d4d4");
  EXPECT_EQ(ProbabilityColor(0.5).Hex(), "#e8552f");
  EXPECT_EQ(ProbabilityColor(1.0).Hex(), "#7a0010");
  EXPECT_EQ(ProbabilityColor(-3.0).Hex(), "#d4d4d4");
  EXPECT_EQ(ProbabilityColor(7.0).Hex(), "#7a0010");
  EXPECT_EQ(ProbabilityColor(std::nan("")).Hex(), "#d4d4d4");
  // Halfway between the first two stops: (0xd4 + 0xe8) / 2 = 0xde, ...
  EXPECT_EQ(ProbabilityColor(0.25).Hex(), "#de9582");
  // Darker (lower green) as the probability grows.
  EXPECT_GT(ProbabilityColor(0.3).g, ProbabilityColor(0.6).g);
  EXPECT_EQ(ProbabilityColorStops().size(), 3u);
}

TEST(HumanColorTest, CyclesAndAvoidsTheCandidateColours) {
  EXPECT_EQ(HumanColor(0).Hex(), HumanColor(6).Hex());
  EXPECT_EQ(HumanColor(-1).Hex(), HumanColor(5).Hex());
  for (int i = 0; i < 6; ++i) {
    const std::string hex = HumanColor(i).Hex();
    EXPECT_NE(hex, "#1452c8");
    EXPECT_NE(hex, "#11923a");
    for (int j = 0; j < i; ++j) EXPECT_NE(hex, HumanColor(j).Hex());
  }
}

// The checker the render tests rely on must itself reject broken documents.
TEST(XmlCheckTest, AcceptsWellFormedAndRejectsBrokenDocuments) {
  const auto good = CheckXml(
      "<?xml version=\"1.0\"?>\n<svg a=\"1\"><g><path d=\"M0 0\"/></g><text>a &amp; b</text>"
      "<script>//<![CDATA[\nif (a < b && c) {}\n//]]></script></svg>\n");
  EXPECT_TRUE(good.ok()) << good.error;
  EXPECT_EQ(good.root, "svg");
  EXPECT_EQ(good.elements.at("path"), 1);
  EXPECT_THAT(good.text, HasSubstr("a & b"));
  EXPECT_TRUE(CheckXml("<!DOCTYPE html>\n<html><meta charset=\"utf-8\"/></html>").ok());
  EXPECT_THAT(CheckXml("<svg><g></svg>").error, HasSubstr("does not match"));
  EXPECT_THAT(CheckXml("<svg><g>").error, HasSubstr("unclosed <g>"));
  EXPECT_THAT(CheckXml("<svg a=1/>").error, HasSubstr("not quoted"));
  EXPECT_THAT(CheckXml("<svg a=\"1\" a=\"2\"/>").error, HasSubstr("duplicate"));
  EXPECT_THAT(CheckXml("<svg>a & b</svg>").error, HasSubstr("entity"));
  EXPECT_THAT(CheckXml("<svg>a < b</svg>").error, HasSubstr("'<'"));
  EXPECT_THAT(CheckXml("<svg/><svg/>").error, HasSubstr("second root"));
  EXPECT_THAT(CheckXml("").error, HasSubstr("no root"));
  EXPECT_THAT(CheckXml("<svg t=\"<\"/>").error, HasSubstr("in attribute"));
}

}  // namespace
}  // namespace hindsight
