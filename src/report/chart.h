// Small building blocks of the charts on report pages (driving/report/dataset_report.h,
// driving/report/casestudy_report.h): number formatting for tables and tick labels,
// "nice" linear axis ranges, logarithmic axes over whole decades with a
// separate slot for 0, the log-scale histogram with a separate zero bin,
// colour maps for matrices, axes and a labelled heat-map grid. The SVG is
// written for embedding in an HTML page (no xmlns, no external resources):
// element classes (ax, gl, tk, at, ...) are styled by kChartCss. Built on
// report/svg.h; every function is pure and deterministic.
#pragma once

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "report/svg.h"

namespace hindsight {

/// CSS for the chart classes used below (axis lines, grid, tick labels, axis
/// titles, legend text, reference lines, matrix cells), for a page's <style>.
extern const std::string_view kChartCss;

/// `value` with `digits` (>= 1) significant digits in fixed notation: 0.000912,
/// 0.0123, 1.23, 12.3, 123; values of 10^digits and more are rounded to an
/// integer (1235), nonzero values below 1e-6 in magnitude use an exponent
/// (3.21e-08). 0 (and -0) is "0"; NaN is "–" (an en dash); infinities are
/// "inf" / "-inf".
std::string FormatSignificant(double value, int digits = 3);

/// `value` with a fixed number of decimals ("0.85"), "–" for NaN.
std::string FormatFixed(double value, int decimals);

/// An axis range [lo, hi] widened outwards to multiples of `step`, a 1, 2 or
/// 5 × 10^k step that gives at most `max_ticks` intervals.
struct NiceRange {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
  /// The tick values lo, lo + step, ..., hi.
  std::vector<double> Ticks() const;
  /// A tick label with as many decimals as `step` needs ("0.25", "10").
  std::string Label(double value) const;
};

/// The nice range covering [lo, hi] (finite, lo <= hi) with at most
/// `max_ticks` (>= 1) intervals; lo == hi is widened to a range around it
/// (0 to 1 for 0). Aborts on non-finite input (a broken invariant).
NiceRange MakeNiceRange(double lo, double hi, int max_ticks = 6);

/// A linear map from data values [d0, d1] to pixels [p0, p1] (p1 < p0 for an
/// upward y axis). d0 == d1 maps everything to the middle.
struct LinearScale {
  double d0 = 0.0, d1 = 1.0, p0 = 0.0, p1 = 1.0;
  double operator()(double v) const {
    return d1 == d0 ? 0.5 * (p0 + p1) : p0 + (v - d0) / (d1 - d0) * (p1 - p0);
  }
};

/// A log10 map from [10^first_decade, 10^last_decade] to pixels [p0, p1]
/// (first_decade < last_decade). Values outside are extrapolated; callers
/// place 0 in a slot of their own (the "0" bin).
struct LogScale {
  int first_decade = -4, last_decade = 0;
  double p0 = 0.0, p1 = 1.0;
  double operator()(double v) const {
    return p0 + (std::log10(v) - first_decade) / (last_decade - first_decade) * (p1 - p0);
  }
};

/// The label of the decade 10^k: "0.001", "1", "1000" for |k| <= 6, else
/// "1e-7".
std::string DecadeLabel(int k);

/// A histogram of non-negative values on a log10 axis, with the zeros in a
/// separate bin. Bin i covers [Edge(first_bin + i), Edge(first_bin + i + 1))
/// with Edge(k) = 10^(k / bins_per_decade); the bins span whole decades, from
/// the decade of the smallest positive value to that of the largest.
struct LogHistogram {
  int bins_per_decade = 4;
  int first_bin = 0;
  std::vector<std::size_t> counts;  ///< per bin; empty when no value is positive
  std::size_t zeros = 0;            ///< values exactly 0
  std::size_t missing = 0;          ///< NaN values (not drawn)
  std::size_t invalid = 0;          ///< negative or infinite values (not drawn)

  double Edge(int k) const { return std::pow(10.0, static_cast<double>(k) / bins_per_decade); }
  double Lower(std::size_t i) const { return Edge(first_bin + static_cast<int>(i)); }
  double Upper(std::size_t i) const { return Edge(first_bin + static_cast<int>(i) + 1); }
  /// The decades the bins span: [10^FirstDecade(), 10^LastDecade()].
  int FirstDecade() const { return first_bin / bins_per_decade; }
  int LastDecade() const { return (first_bin + static_cast<int>(counts.size())) / bins_per_decade; }
};

/// Bins `values`: a value v > 0 (finite) goes into the bin whose
/// [Lower, Upper) holds it, computed so that it agrees with Edge() exactly;
/// 0 counts in `zeros`, NaN in `missing`, a negative or infinite value in
/// `invalid`. Throws InvalidInput unless 1 <= bins_per_decade <= 100.
LogHistogram MakeLogHistogram(std::span<const double> values, int bins_per_decade);

/// Sequential colour map for fractions: t = 0 near white (#f7fbff), t = 1
/// dark blue (#08306b), through light and mid blues; t clamped to [0, 1].
/// NaN is light grey (#e6e6e6).
Rgb SequentialColor(double t);

/// Diverging colour map for correlations: t = -1 blue (#2166ac), 0 near
/// white (#f7f7f7), +1 red (#b2182b); t clamped to [-1, 1]. NaN is light
/// grey (#e6e6e6).
Rgb DivergingColor(double t);

/// True when dark text would be hard to read on `background` (its relative
/// luminance is below 0.4): write white text on it.
bool IsDark(Rgb background);

/// An opening <svg> element for embedding in HTML: width, height, viewBox, an
/// id (when not empty), role="img" and an aria-label.
std::string SvgOpenInline(double width_px, double height_px, std::string_view id,
                          std::string_view label);

/// A tick on an axis: its pixel position along the axis and its label.
struct AxisTick {
  double px = 0.0;
  std::string label;
};

/// A horizontal (x) axis: the line at `y_px` from `x0_px` to `x1_px`, tick
/// marks and labels below it, and `title` centred under them.
std::string XAxisSvg(std::span<const AxisTick> ticks, double x0_px, double x1_px, double y_px,
                     std::string_view title);

/// A vertical (y) axis at `x_px` from `y0_px` (bottom) to `y1_px` (top), ticks
/// and labels on its left, light grid lines from the axis to `grid_x1_px`
/// (none when grid_x1_px <= x_px), and `title` rotated along it, `title_dx_px`
/// left of the axis.
std::string YAxisSvg(std::span<const AxisTick> ticks, double x_px, double y0_px, double y1_px,
                     double grid_x1_px, std::string_view title, double title_dx_px = 46.0);

/// A labelled heat map of a [rows, cols] matrix, each cell coloured and
/// with its value written in it.
struct MatrixFigure {
  std::string id;                       ///< id of the <svg> element (may be empty)
  std::string label;                    ///< aria-label and <title>
  std::vector<std::string> row_labels;  ///< one per row
  std::vector<std::string> col_labels;  ///< one per column
  std::vector<double> values;           ///< [rows, cols] row-major; NaN is drawn grey, "–"
  bool diverging = false;               ///< DivergingColor over [-1, 1], else SequentialColor
  int decimals = 2;                     ///< of the numbers in the cells
  std::string row_title;                ///< what the rows are (left, rotated)
  std::string col_title;                ///< what the columns are (top)
  std::string scale_title;              ///< the colour bar's label
};

/// The heat map as an inline SVG with a colour bar. Throws InvalidInput when
/// `values` does not have rows × cols entries or there are no rows.
std::string MatrixSvg(const MatrixFigure& figure);

}  // namespace hindsight
