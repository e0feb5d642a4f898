#include "report/chart.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr std::string_view kDash = "\u2013";  // en dash: a missing value

// Integer floor of a / b for b > 0 (C++ division truncates towards zero).
int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Linear interpolation between colour stops (offset, colour), t in the
// stops' range.
template <std::size_t N>
Rgb Interpolate(const std::array<std::pair<double, Rgb>, N>& stops, double t) {
  t = std::clamp(t, stops.front().first, stops.back().first);
  std::size_t i = 0;
  while (i + 2 < N && t > stops[i + 1].first) ++i;
  const auto& [t0, c0] = stops[i];
  const auto& [t1, c1] = stops[i + 1];
  const double u = (t - t0) / (t1 - t0);
  auto mix = [u](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (static_cast<double>(b) - a) * u));
  };
  return {mix(c0.r, c1.r), mix(c0.g, c1.g), mix(c0.b, c1.b)};
}

constexpr Rgb kMissingColor{0xe6, 0xe6, 0xe6};

constexpr std::array<std::pair<double, Rgb>, 4> kSequentialStops{{
    {0.0, {0xf7, 0xfb, 0xff}},
    {0.35, {0xc6, 0xdb, 0xef}},
    {0.7, {0x42, 0x92, 0xc6}},
    {1.0, {0x08, 0x30, 0x6b}},
}};

constexpr std::array<std::pair<double, Rgb>, 5> kDivergingStops{{
    {-1.0, {0x21, 0x66, 0xac}},
    {-0.5, {0x92, 0xc5, 0xde}},
    {0.0, {0xf7, 0xf7, 0xf7}},
    {0.5, {0xf4, 0xa5, 0x82}},
    {1.0, {0xb2, 0x18, 0x2b}},
}};

}  // namespace

const std::string_view kChartCss =
    "svg text{font-family:sans-serif}"
    ".ax{stroke:#555555;stroke-width:1;fill:none}"
    ".gl{stroke:#e4e4e4;stroke-width:1}"
    ".tk{font-size:11px;fill:#333333}"
    ".at{font-size:12px;fill:#111111}"
    ".lg{font-size:12px;fill:#111111}"
    ".ref{stroke-width:1.4;stroke-dasharray:6 4;fill:none}"
    ".cv{font-size:12px;font-variant-numeric:tabular-nums}"
    ".cb{stroke:#ffffff;stroke-width:1}";

std::string FormatSignificant(double value, int digits) {
  HINDSIGHT_CHECK(digits >= 1);
  if (std::isnan(value)) return std::string(kDash);
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";
  const double magnitude = std::abs(value);
  if (magnitude < 1e-6) return fmt::format("{:.{}e}", value, digits - 1);
  if (magnitude >= std::pow(10.0, digits)) return fmt::format("{:.0f}", value);
  int exponent = static_cast<int>(std::floor(std::log10(magnitude)));
  int decimals = std::max(0, digits - 1 - exponent);
  std::string s = fmt::format("{:.{}f}", value, decimals);
  // Rounding may carry into the next decade (0.9996 -> "1.000"): one decimal less.
  if (decimals > 0 && std::abs(std::stod(s)) >= std::pow(10.0, exponent + 1))
    s = fmt::format("{:.{}f}", value, decimals - 1);
  if (s.find_first_not_of("-0.") == std::string::npos) return "0";
  return s;
}

std::string FormatFixed(double value, int decimals) {
  if (std::isnan(value)) return std::string(kDash);
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s.starts_with('-') && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::vector<double> NiceRange::Ticks() const {
  std::vector<double> ticks;
  const int n = static_cast<int>(std::lround((hi - lo) / step));
  for (int i = 0; i <= n; ++i) {
    const double v = lo + i * step;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

std::string NiceRange::Label(double value) const {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return FormatFixed(value, decimals);
}

NiceRange MakeNiceRange(double lo, double hi, int max_ticks) {
  HINDSIGHT_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo <= hi && max_ticks >= 1);
  if (lo == hi) {
    const double pad = lo == 0.0 ? 1.0 : 0.5 * std::abs(lo);
    lo -= pad, hi += pad;
    if (lo < 0.0 && lo + pad >= 0.0) lo = 0.0;  // a non-negative value keeps a 0 floor
  }
  const double span = hi - lo;
  double p = std::pow(10.0, std::floor(std::log10(span / max_ticks)));
  NiceRange r;
  for (int guard = 0; guard < 8; ++guard, p *= 10.0) {
    for (const double m : {1.0, 2.0, 5.0}) {
      const double step = m * p;
      const double a = std::floor(lo / step + 1e-9) * step;
      const double b = std::ceil(hi / step - 1e-9) * step;
      if ((b - a) / step <= max_ticks + 1e-9) return {a, b, step};
    }
  }
  HINDSIGHT_CHECK(false);
  return r;
}

std::string DecadeLabel(int k) {
  if (k >= 0 && k <= 6) return fmt::format("{:.0f}", std::pow(10.0, k));
  if (k < 0 && k >= -6) return fmt::format("{:.{}f}", std::pow(10.0, k), -k);
  return fmt::format("1e{}", k);
}

LogHistogram MakeLogHistogram(std::span<const double> values, int bins_per_decade) {
  if (bins_per_decade < 1 || bins_per_decade > 100)
    ThrowInvalid("bins_per_decade = {}: must be in [1, 100]", bins_per_decade);
  LogHistogram h;
  h.bins_per_decade = bins_per_decade;
  std::vector<int> bins;
  for (const double v : values) {
    if (std::isnan(v)) {
      ++h.missing;
    } else if (v < 0.0 || std::isinf(v)) {
      ++h.invalid;
    } else if (v == 0.0) {
      ++h.zeros;
    } else {
      int k = static_cast<int>(std::floor(std::log10(v) * bins_per_decade));
      // Agree with Edge() exactly at the bin edges.
      while (v < h.Edge(k)) --k;
      while (v >= h.Edge(k + 1)) ++k;
      bins.push_back(k);
    }
  }
  if (bins.empty()) return h;
  const auto [lo, hi] = std::minmax_element(bins.begin(), bins.end());
  h.first_bin = FloorDiv(*lo, bins_per_decade) * bins_per_decade;
  const int end_bin = (FloorDiv(*hi, bins_per_decade) + 1) * bins_per_decade;
  h.counts.assign(static_cast<std::size_t>(end_bin - h.first_bin), 0);
  for (const int k : bins) ++h.counts[static_cast<std::size_t>(k - h.first_bin)];
  return h;
}

Rgb SequentialColor(double t) {
  if (std::isnan(t)) return kMissingColor;
  return Interpolate(kSequentialStops, t);
}

Rgb DivergingColor(double t) {
  if (std::isnan(t)) return kMissingColor;
  return Interpolate(kDivergingStops, t);
}

bool IsDark(Rgb c) {
  auto linear = [](std::uint8_t v) {
    const double s = v / 255.0;
    return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b) < 0.4;
}

std::string SvgOpenInline(double width_px, double height_px, std::string_view id,
                          std::string_view label) {
  return fmt::format(
      "<svg{} width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" role=\"img\" "
      "aria-label=\"{}\">\n",
      id.empty() ? "" : fmt::format(" id=\"{}\"", EscapeXml(id)), SvgNumber(width_px),
      SvgNumber(height_px), SvgNumber(width_px), SvgNumber(height_px), EscapeXml(label));
}

std::string XAxisSvg(std::span<const AxisTick> ticks, double x0_px, double x1_px, double y_px,
                     std::string_view title) {
  std::string out = fmt::format("<path class=\"ax\" d=\"M{} {}H{}\"/>\n", SvgNumber(x0_px),
                                SvgNumber(y_px), SvgNumber(x1_px));
  for (const AxisTick& t : ticks) {
    out += fmt::format(
        "<path class=\"ax\" d=\"M{0} {1}v5\"/><text class=\"tk\" x=\"{0}\" y=\"{2}\" "
        "text-anchor=\"middle\">{3}</text>\n",
        SvgNumber(t.px), SvgNumber(y_px), SvgNumber(y_px + 17), EscapeXml(t.label));
  }
  out += fmt::format("<text class=\"at\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     SvgNumber(0.5 * (x0_px + x1_px)), SvgNumber(y_px + 36), EscapeXml(title));
  return out;
}

std::string YAxisSvg(std::span<const AxisTick> ticks, double x_px, double y0_px, double y1_px,
                     double grid_x1_px, std::string_view title, double title_dx_px) {
  std::string out;
  for (const AxisTick& t : ticks) {
    if (grid_x1_px > x_px)
      out += fmt::format("<path class=\"gl\" d=\"M{} {}H{}\"/>\n", SvgNumber(x_px), SvgNumber(t.px),
                         SvgNumber(grid_x1_px));
    out += fmt::format(
        "<path class=\"ax\" d=\"M{0} {1}h-5\"/><text class=\"tk\" x=\"{2}\" y=\"{3}\" "
        "text-anchor=\"end\">{4}</text>\n",
        SvgNumber(x_px), SvgNumber(t.px), SvgNumber(x_px - 8), SvgNumber(t.px + 4),
        EscapeXml(t.label));
  }
  out += fmt::format("<path class=\"ax\" d=\"M{0} {1}V{2}\"/>\n", SvgNumber(x_px), SvgNumber(y0_px),
                     SvgNumber(y1_px));
  const double cx = x_px - title_dx_px, cy = 0.5 * (y0_px + y1_px);
  out += fmt::format(
      "<text class=\"at\" x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0} {1})\">{2}</text>\n",
      SvgNumber(cx), SvgNumber(cy), EscapeXml(title));
  return out;
}

std::string MatrixSvg(const MatrixFigure& m) {
  const std::size_t rows = m.row_labels.size(), cols = m.col_labels.size();
  if (rows == 0 || cols == 0) ThrowInvalid("matrix figure \"{}\": no rows or columns", m.label);
  if (m.values.size() != rows * cols) {
    ThrowInvalid("matrix figure \"{}\": {} values for {} x {} cells", m.label, m.values.size(),
                 rows, cols);
  }
  constexpr double kCell = 58, kCellH = 34, kTop = 58, kBarGap = 28, kBarW = 14;
  std::size_t longest = 0;
  for (const auto& l : m.row_labels) longest = std::max(longest, l.size());
  const double left = 40 + 7.0 * static_cast<double>(longest);
  const double grid_w = kCell * static_cast<double>(cols);
  const double grid_h = kCellH * static_cast<double>(rows);
  const double bar_x = left + grid_w + kBarGap;
  const double width = bar_x + kBarW + 70;
  const double height = kTop + std::max(grid_h, 120.0) + 16;
  std::string out = SvgOpenInline(width, height, m.id, m.label);
  out += fmt::format("<title>{}</title>\n", EscapeXml(m.label));
  // Column title and labels above the grid.
  out += fmt::format("<text class=\"at\" x=\"{}\" y=\"16\" text-anchor=\"middle\">{}</text>\n",
                     SvgNumber(left + 0.5 * grid_w), EscapeXml(m.col_title));
  for (std::size_t c = 0; c < cols; ++c) {
    out += fmt::format("<text class=\"lg\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                       SvgNumber(left + kCell * (c + 0.5)), SvgNumber(kTop - 10),
                       EscapeXml(m.col_labels[c]));
  }
  // Row title (rotated) and labels left of the grid.
  out += fmt::format(
      "<text class=\"at\" x=\"14\" y=\"{0}\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 14 {0})\">{1}</text>\n",
      SvgNumber(kTop + 0.5 * grid_h), EscapeXml(m.row_title));
  for (std::size_t r = 0; r < rows; ++r) {
    out += fmt::format("<text class=\"lg\" x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n",
                       SvgNumber(left - 8), SvgNumber(kTop + kCellH * (r + 0.5) + 4),
                       EscapeXml(m.row_labels[r]));
  }
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = m.values[r * cols + c];
      const Rgb fill = m.diverging ? DivergingColor(v) : SequentialColor(v);
      const double x = left + kCell * c, y = kTop + kCellH * r;
      const std::string text = FormatFixed(v, m.decimals);
      out += fmt::format(
          "<rect class=\"cb\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"><title>{} / "
          "{}: {}</title></rect>\n"
          "<text class=\"cv\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"{}\">{}</text>\n",
          SvgNumber(x), SvgNumber(y), SvgNumber(kCell), SvgNumber(kCellH), fill.Hex(),
          EscapeXml(m.row_labels[r]), EscapeXml(m.col_labels[c]), text, SvgNumber(x + 0.5 * kCell),
          SvgNumber(y + 0.5 * kCellH + 4), IsDark(fill) ? "#ffffff" : "#111111", text);
    }
  }
  // Colour bar: the map from its bottom (lowest) to its top, 20 bands.
  const double lo = m.diverging ? -1.0 : 0.0, hi = 1.0;
  const double bar_h = std::max(grid_h, 120.0);
  constexpr int kBands = 20;
  for (int i = 0; i < kBands; ++i) {
    const double t = lo + (hi - lo) * (i + 0.5) / kBands;
    const Rgb c = m.diverging ? DivergingColor(t) : SequentialColor(t);
    const double y = kTop + bar_h * (1.0 - static_cast<double>(i + 1) / kBands);
    out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
                       SvgNumber(bar_x), SvgNumber(y), SvgNumber(kBarW),
                       SvgNumber(bar_h / kBands + 0.5), c.Hex());
  }
  for (const double t :
       m.diverging ? std::vector<double>{-1, 0, 1} : std::vector<double>{0, 0.5, 1}) {
    const double y = kTop + bar_h * (hi - t) / (hi - lo);
    out += fmt::format("<text class=\"tk\" x=\"{}\" y=\"{}\">{}</text>\n",
                       SvgNumber(bar_x + kBarW + 4), SvgNumber(y + 4), FormatFixed(t, 1));
  }
  out += fmt::format(
      "<text class=\"tk\" x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0} {1})\">{2}</text>\n",
      SvgNumber(bar_x + kBarW + 40), SvgNumber(kTop + 0.5 * bar_h), EscapeXml(m.scale_title));
  out += "</svg>\n";
  return out;
}

}  // namespace hindsight
