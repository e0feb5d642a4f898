#include "report/svg.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <utility>

#include "core/error.h"

namespace hindsight {
namespace {

// value in tenths of a pixel, rounded half away from zero.
std::int64_t Tenths(double value) {
  HINDSIGHT_CHECK(std::isfinite(value));
  return std::llround(value * 10.0);
}

// A number of tenths in the shortest decimal form: 125 -> "12.5", 30 -> "3".
std::string FormatTenths(std::int64_t tenths) {
  const bool negative = tenths < 0;
  const std::int64_t a = negative ? -tenths : tenths;
  std::string s = fmt::format("{}{}", negative ? "-" : "", a / 10);
  if (a % 10 != 0) s += fmt::format(".{}", a % 10);
  return s;
}

constexpr std::array<std::pair<double, Rgb>, 3> kProbabilityStops{{
    {0.0, {0xd4, 0xd4, 0xd4}},
    {0.5, {0xe8, 0x55, 0x2f}},
    {1.0, {0x7a, 0x00, 0x10}},
}};

// Tableau-like categorical colours without its blue, green and red.
constexpr std::array<Rgb, 6> kHumanColors{{
    {0xff, 0x8c, 0x00},  // orange
    {0x94, 0x67, 0xbd},  // purple
    {0x8c, 0x56, 0x4b},  // brown
    {0xe3, 0x77, 0xc2},  // pink
    {0x17, 0xa6, 0xb8},  // teal
    {0xa8, 0xa0, 0x1a},  // olive
}};

}  // namespace

std::string EscapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r')
          out += '?';
        else
          out += c;
    }
  }
  return out;
}

std::string SvgNumber(double value) { return FormatTenths(Tenths(value)); }

std::string SvgPathData(std::span<const Point2> points, bool closed) {
  std::string d;
  if (points.empty()) return d;
  std::int64_t x = Tenths(points[0].x_m), y = Tenths(points[0].y_m);
  d = "M" + FormatTenths(x) + " " + FormatTenths(y);
  bool first_segment = true;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const std::int64_t nx = Tenths(points[i].x_m), ny = Tenths(points[i].y_m);
    if (nx == x && ny == y) continue;
    const std::string dx = FormatTenths(nx - x), dy = FormatTenths(ny - y);
    d += first_segment ? "l" : (dx[0] == '-' ? "" : " ");
    d += dx;
    d += dy[0] == '-' ? "" : " ";
    d += dy;
    first_segment = false;
    x = nx, y = ny;
  }
  if (closed) d += "z";
  return d;
}

std::string Rgb::Hex() const { return fmt::format("#{:02x}{:02x}{:02x}", r, g, b); }

Rgb Rgb::Darker() const {
  auto dim = [](std::uint8_t v) { return static_cast<std::uint8_t>((v * 3 + 2) / 5); };
  return {dim(r), dim(g), dim(b)};
}

Rgb ProbabilityColor(double t) {
  if (!(t > 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  std::size_t i = 0;
  while (i + 2 < kProbabilityStops.size() && t > kProbabilityStops[i + 1].first) ++i;
  const auto& [t0, c0] = kProbabilityStops[i];
  const auto& [t1, c1] = kProbabilityStops[i + 1];
  const double u = (t - t0) / (t1 - t0);
  auto mix = [u](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (static_cast<double>(b) - a) * u));
  };
  return {mix(c0.r, c1.r), mix(c0.g, c1.g), mix(c0.b, c1.b)};
}

std::span<const std::pair<double, Rgb>> ProbabilityColorStops() { return kProbabilityStops; }

Rgb HumanColor(int i) {
  const int n = static_cast<int>(kHumanColors.size());
  return kHumanColors[static_cast<std::size_t>(((i % n) + n) % n)];
}

}  // namespace hindsight
