// The one world → pixel frame every figure draws with, and the SVG elements
// it draws: world metres (x right, y up) to picture pixels (x right, y down),
// the same scale on both axes. Domain-free: the driving scenes, the
// social-navigation panels and the perception maps each place a PixelFrame
// and write these elements. Coordinates and lengths are written at 0.1 px
// (SvgNumber, svg.h); the same input gives the same bytes.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace hindsight {

/// World metres to picture pixels: the world point (x_min_m, y_max_m) lands
/// at (left_px, top_px); x grows to the right in both, world y up and
/// picture y down.
struct PixelFrame {
  double x_min_m = 0.0;   ///< world x at the frame's left edge (m)
  double y_max_m = 0.0;   ///< world y at its top edge (m)
  double px_per_m = 1.0;  ///< scale (px per m), > 0
  double left_px = 0.0;   ///< picture x of the left edge
  double top_px = 0.0;    ///< picture y of the top edge

  /// left_px + (x − x_min_m) px_per_m, top_px + (y_max_m − y) px_per_m.
  Point2 Px(const Point2& world) const {
    return {left_px + (world.x_m - x_min_m) * px_per_m, top_px + (y_max_m - world.y_m) * px_per_m};
  }
  /// Px of every point, in order.
  std::vector<Point2> Px(std::span<const Point2> world) const;
  /// A world length (m) in pixels.
  double Length(double m) const { return m * px_per_m; }
};

// SVG elements, in pixels. `attrs` are written before the geometry and
// `trailing` after it, each verbatim after one space (nothing when empty):
// SvgPath("class=\"ex\"", px) gives <path class="ex" d="M..."/>. Each ends
// with a newline.

/// <path {attrs} d="{SvgPathData(px, closed)}" {trailing}/>
std::string SvgPath(std::string_view attrs, std::span<const Point2> px, bool closed = false,
                    std::string_view trailing = {});
/// <circle {attrs} cx cy r {trailing}/>
std::string SvgCircle(std::string_view attrs, const Point2& center_px, double radius_px,
                      std::string_view trailing = {});
/// <line {attrs} x1 y1 x2 y2 {trailing}/>
std::string SvgLine(std::string_view attrs, const Point2& from_px, const Point2& to_px,
                    std::string_view trailing = {});
/// <rect {attrs} x y width height {trailing}/>
std::string SvgRect(std::string_view attrs, double x_px, double y_px, double width_px,
                    double height_px, std::string_view trailing = {});
/// <text {attrs} x y text-anchor="{anchor}">{EscapeXml(text)}</text>
std::string SvgText(std::string_view attrs, const Point2& at_px, std::string_view text,
                    std::string_view anchor = "start");

}  // namespace hindsight
