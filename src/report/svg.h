// Small building blocks of the SVG the report module writes: XML escaping,
// compact and deterministic number formatting, path data, the probability
// colour map. Every function is pure: the same input gives the same bytes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "core/types.h"

namespace hindsight {

/// `text` with the five XML special characters replaced by entities
/// (& < > " '), so it is safe in element text and in attribute values.
/// Control characters other than tab, newline and carriage return (which XML
/// 1.0 forbids) become '?'.
std::string EscapeXml(std::string_view text);

/// A pixel coordinate or length with one decimal, shortest form: 12.5, 3,
/// -0.4; -0.0 prints as 0. NaN and infinities are a broken invariant (abort).
std::string SvgNumber(double value);

/// Path data ("d" attribute) of a polyline in pixel coordinates, compact:
/// an absolute move to the first point, then relative line segments, each
/// rounded to 0.1 px without drift (differences of the rounded absolute
/// points); points that round to the previous one are dropped. `closed`
/// appends "z". Empty when `points` is empty.
std::string SvgPathData(std::span<const Point2> points, bool closed = false);

/// An sRGB colour as "#rrggbb".
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  std::string Hex() const;
  /// The same hue at 60 % of the intensity (text in an agent's colour).
  Rgb Darker() const;
};

/// The colour map of candidate probabilities: t = 0 light grey (#d4d4d4),
/// t = 0.5 orange-red (#e8552f), t = 1 dark red (#7a0010), linear in sRGB
/// between the stops. `t` is clamped to [0, 1] (NaN counts as 0).
Rgb ProbabilityColor(double t);

/// The stops of ProbabilityColor as (offset in [0, 1], colour), for an SVG
/// gradient that shows the same map.
std::span<const std::pair<double, Rgb>> ProbabilityColorStops();

/// A categorical colour for the i-th human drawn (cycles; none is blue, green
/// or red, which mark the ego's candidates).
Rgb HumanColor(int i);

}  // namespace hindsight
