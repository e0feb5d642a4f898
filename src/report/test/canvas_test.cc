#include "report/canvas.h"

#include <gtest/gtest.h>

#include <vector>

namespace hindsight {
namespace {

TEST(PixelFrameTest, MapsTheTopLeftCornerToItsPixelAndFlipsY) {
  const PixelFrame f{
      .x_min_m = -2.0, .y_max_m = 5.0, .px_per_m = 10.0, .left_px = 30.0, .top_px = 7.0};
  const Point2 corner = f.Px(Point2{-2.0, 5.0});
  EXPECT_EQ(corner.x_m, 30.0);
  EXPECT_EQ(corner.y_m, 7.0);
  const Point2 p = f.Px(Point2{1.0, 3.0});  // 3 m right, 2 m down
  EXPECT_EQ(p.x_m, 60.0);
  EXPECT_EQ(p.y_m, 27.0);
  EXPECT_EQ(f.Length(0.25), 2.5);
  const std::vector<Point2> world{{-2.0, 5.0}, {1.0, 3.0}};
  const std::vector<Point2> px = f.Px(world);
  ASSERT_EQ(px.size(), 2u);
  EXPECT_EQ(px[1].x_m, 60.0);
  EXPECT_EQ(px[1].y_m, 27.0);
}

TEST(PixelFrameTest, DefaultIsTheIdentityOnXAndAFlipOnY) {
  const PixelFrame f;
  const Point2 p = f.Px(Point2{3.0, -4.0});
  EXPECT_EQ(p.x_m, 3.0);
  EXPECT_EQ(p.y_m, 4.0);
}

TEST(SvgElementsTest, AttributesBeforeAndAfterTheGeometry) {
  const std::vector<Point2> px{{0, 0}, {10, 0}, {10, 5}};
  EXPECT_EQ(SvgPath("class=\"ex\"", px), "<path class=\"ex\" d=\"M0 0l10 0 0 5\"/>\n");
  EXPECT_EQ(SvgPath("", px, true, "class=\"ln\""), "<path d=\"M0 0l10 0 0 5z\" class=\"ln\"/>\n");
  EXPECT_EQ(SvgCircle("class=\"op\"", {1.25, 2}, 3),
            "<circle class=\"op\" cx=\"1.3\" cy=\"2\" r=\"3\"/>\n");
  EXPECT_EQ(SvgCircle("class=\"s\"", {0, 0}, 1, "fill=\"#222222\""),
            "<circle class=\"s\" cx=\"0\" cy=\"0\" r=\"1\" fill=\"#222222\"/>\n");
  EXPECT_EQ(SvgLine("", {0, 1}, {2, 3}, "stroke=\"#555555\""),
            "<line x1=\"0\" y1=\"1\" x2=\"2\" y2=\"3\" stroke=\"#555555\"/>\n");
  EXPECT_EQ(SvgRect("class=\"pn\"", 1, 2, 3, 4),
            "<rect class=\"pn\" x=\"1\" y=\"2\" width=\"3\" height=\"4\"/>\n");
  EXPECT_EQ(SvgText("class=\"lb\"", {5, 6}, "a < b", "middle"),
            "<text class=\"lb\" x=\"5\" y=\"6\" text-anchor=\"middle\">a &lt; b</text>\n");
  EXPECT_EQ(SvgText("class=\"lb\"", {5, 6}, "x"),
            "<text class=\"lb\" x=\"5\" y=\"6\" text-anchor=\"start\">x</text>\n");
}

}  // namespace
}  // namespace hindsight
