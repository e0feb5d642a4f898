#include "report/canvas.h"

#include <fmt/format.h>

#include "report/svg.h"

namespace hindsight {
namespace {

// " attrs", or nothing.
std::string Spaced(std::string_view attrs) {
  return attrs.empty() ? std::string() : fmt::format(" {}", attrs);
}

}  // namespace

std::vector<Point2> PixelFrame::Px(std::span<const Point2> world) const {
  std::vector<Point2> out;
  out.reserve(world.size());
  for (const Point2& p : world) out.push_back(Px(p));
  return out;
}

std::string SvgPath(std::string_view attrs, std::span<const Point2> px, bool closed,
                    std::string_view trailing) {
  return fmt::format("<path{} d=\"{}\"{}/>\n", Spaced(attrs), SvgPathData(px, closed),
                     Spaced(trailing));
}

std::string SvgCircle(std::string_view attrs, const Point2& center_px, double radius_px,
                      std::string_view trailing) {
  return fmt::format("<circle{} cx=\"{}\" cy=\"{}\" r=\"{}\"{}/>\n", Spaced(attrs),
                     SvgNumber(center_px.x_m), SvgNumber(center_px.y_m), SvgNumber(radius_px),
                     Spaced(trailing));
}

std::string SvgLine(std::string_view attrs, const Point2& from_px, const Point2& to_px,
                    std::string_view trailing) {
  return fmt::format("<line{} x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{}/>\n", Spaced(attrs),
                     SvgNumber(from_px.x_m), SvgNumber(from_px.y_m), SvgNumber(to_px.x_m),
                     SvgNumber(to_px.y_m), Spaced(trailing));
}

std::string SvgRect(std::string_view attrs, double x_px, double y_px, double width_px,
                    double height_px, std::string_view trailing) {
  return fmt::format("<rect{} x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{}/>\n", Spaced(attrs),
                     SvgNumber(x_px), SvgNumber(y_px), SvgNumber(width_px), SvgNumber(height_px),
                     Spaced(trailing));
}

std::string SvgText(std::string_view attrs, const Point2& at_px, std::string_view text,
                    std::string_view anchor) {
  return fmt::format("<text{} x=\"{}\" y=\"{}\" text-anchor=\"{}\">{}</text>\n", Spaced(attrs),
                     SvgNumber(at_px.x_m), SvgNumber(at_px.y_m), anchor, EscapeXml(text));
}

}  // namespace hindsight
