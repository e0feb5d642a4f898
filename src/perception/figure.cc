// The perception study's figure (figure.h).
#include "perception/figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "report/canvas.h"
#include "report/svg.h"

namespace hindsight::perception {
namespace {

using perception::PerceptionWorld;
using perception::PerceptionWorldOptions;

constexpr double kMarginPx = 16.0;       // around the grid and between panels
constexpr double kHeaderPx = 76.0;       // figure title, subtitle and legend
constexpr double kPanelTitlePx = 40.0;   // two lines above each map
constexpr double kPanelFooterPx = 98.0;  // outcome line and the per-step bars under each map
constexpr double kBarsHeightPx = 44.0;   // the per-step GRM bars
constexpr double kPadM = 0.35;           // world margin around the drawn content
constexpr double kMaxMapPx = 900.0;      // a map side never exceeds this (the scale shrinks)

constexpr std::string_view kStyle =
    ".bg{fill:#ffffff}"
    ".pn{fill:#f6f5f1;stroke:#c8c8c8;stroke-width:1}"
    ".ts,.rs,.ex{fill:none;stroke-linecap:round;stroke-linejoin:round}"
    ".ts{stroke:#11923a;stroke-width:1;stroke-opacity:0.14}"
    ".rs{stroke:#e8552f;stroke-width:1;stroke-opacity:0.14}"
    ".ex{stroke:#1452c8;stroke-width:3.5}"
    ".op{fill:#5a5a5a;fill-opacity:0.85;stroke:#222222;stroke-width:1.5}"
    ".oa{fill:none;stroke:#777777;stroke-width:1.5;stroke-dasharray:6 5}"
    ".gt{fill:none;stroke:#555555;stroke-width:1;stroke-dasharray:3 3}"
    ".gd{fill:#222222}"
    ".st{fill:#222222}"
    ".co{fill:#d7191c;fill-opacity:0.3;stroke:#d7191c;stroke-width:2}"
    ".cx{stroke:#d7191c;stroke-width:2.5;stroke-linecap:round}"
    ".tt{font-family:sans-serif;font-size:14px;font-weight:bold;fill:#111111}"
    ".ft{font-family:sans-serif;font-size:15px;font-weight:bold;fill:#111111}"
    ".sm{font-family:sans-serif;font-size:12px;fill:#333333}"
    ".lb{font-family:sans-serif;font-size:12px;fill:#111111;paint-order:stroke;"
    "stroke:#ffffff;stroke-width:3;stroke-linejoin:round}"
    ".bad{fill:#b00012;font-weight:bold}"
    ".ax{stroke:#999999;stroke-width:1;fill:none}"
    ".ok{fill:#11923a}"
    ".vl{font-family:sans-serif;font-size:10px;fill:#444444}";

struct Bounds {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  void Add(const Point2& p, double r = 0.0) {
    x_min = std::min(x_min, p.x_m - r);
    x_max = std::max(x_max, p.x_m + r);
    y_min = std::min(y_min, p.y_m - r);
    y_max = std::max(y_max, p.y_m + r);
  }
};

// The positions of the first `count` samples of `samples` (one heading dim).
std::vector<std::vector<Point2>> SamplePaths(const PerceptionWorld& world,
                                             const JointActionSamples& samples, int count) {
  std::vector<std::vector<Point2>> paths;
  const int n = std::min(count, samples.num_samples);
  for (int s = 0; s < n; ++s) {
    std::vector<double> headings(static_cast<std::size_t>(samples.horizon));
    for (int t = 0; t < samples.horizon; ++t) headings[t] = samples.at(s, t, 0);
    paths.push_back(world.Positions(headings));
  }
  return paths;
}

// The point of the polyline `path` (non-empty) nearest to `p` (the first on ties).
Point2 NearestPoint(const std::vector<Point2>& path, const Point2& p) {
  Point2 best = path.front();
  double best_d2 = INFINITY;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Point2 a = path[i], b = path[i + 1];
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m, len2 = dx * dx + dy * dy;
    const double u =
        len2 > 0 ? std::clamp(((p.x_m - a.x_m) * dx + (p.y_m - a.y_m) * dy) / len2, 0.0, 1.0) : 0;
    const Point2 q{a.x_m + u * dx, a.y_m + u * dy};
    const double d2 = (q.x_m - p.x_m) * (q.x_m - p.x_m) + (q.y_m - p.y_m) * (q.y_m - p.y_m);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

// class="cls".
std::string Class(std::string_view cls) { return fmt::format("class=\"{}\"", cls); }

std::string Text(double x, double y, std::string_view cls, std::string_view text,
                 std::string_view anchor = "start") {
  return SvgText(Class(cls), {x, y}, text, anchor);
}

std::string Rect(double x, double y, double w, double h, std::string_view cls) {
  return SvgRect(Class(cls), x, y, w, h);
}

std::string Line(double x1, double y1, double x2, double y2, std::string_view cls) {
  return SvgLine(Class(cls), {x1, y1}, {x2, y2});
}

bool IsBox(const PerceptionStudyOptions& o) {
  return o.regret.likelihood == RegretLikelihood::kBoxProbability;
}

// A GRM value as text: probabilities with 3 decimals, nats with 2 and the unit.
std::string Grm(double v, bool box) {
  return box ? fmt::format("{:.3f}", v) : fmt::format("{:.2f} nats", v);
}

std::string GoalName(int goal) { return goal < 0 ? "no goal" : fmt::format("g{}", goal + 1); }

// The world, the samples, the executed path and its collision.
std::string DrawMap(const PerceptionWorld& world, const PerceptionConditionResult& c,
                    const PixelFrame& f, const std::vector<std::vector<Point2>>& truth_paths,
                    const std::vector<std::vector<Point2>>& reading_paths,
                    const std::vector<Point2>& executed_path) {
  const PerceptionWorldOptions& w = world.options();
  std::string out;
  const Point2 obstacle = f.Px(w.obstacle_center);
  out += SvgCircle(Class(c.condition.obstacle_present ? "op" : "oa"), obstacle,
                   f.Length(w.obstacle_radius_m));
  out += Text(obstacle.x_m, obstacle.y_m + f.Length(w.obstacle_radius_m) + 15, "lb",
              c.condition.obstacle_present ? "obstacle" : "no obstacle", "middle");
  for (int g = 0; g < 2; ++g) {
    const Point2 p = f.Px(w.goals[g]);
    out += SvgCircle(Class("gt"), p, f.Length(w.goal_tolerance_m));
    out += SvgCircle(Class("gd"), p, 3.5);
    out += Text(p.x_m + 7, p.y_m - 7, "lb", GoalName(g));
  }
  for (const auto& path : truth_paths) out += SvgPath(Class("ts"), f.Px(path));
  for (const auto& path : reading_paths) out += SvgPath(Class("rs"), f.Px(path));
  out += SvgPath(Class("ex"), f.Px(executed_path));
  // The start: a triangle pointing along the start heading.
  const Point2 s = f.Px(w.start.position());
  const double h = w.start.heading_rad;
  auto corner = [&](double along, double across) {
    return Point2{s.x_m + along * std::cos(h) - across * std::sin(h),
                  s.y_m - (along * std::sin(h) + across * std::cos(h))};
  };
  out += SvgPath(Class("st"), std::vector<Point2>{corner(9, 0), corner(-6, 6), corner(-6, -6)},
                 /*closed=*/true);
  out += Text(s.x_m, s.y_m + 20, "lb", "start", "middle");
  if (c.collides) {
    const Point2 hit = f.Px(NearestPoint(executed_path, w.obstacle_center));
    out += SvgCircle(Class("co"), hit, std::max(f.Length(w.robot_radius_m), 4.0));
    const double k = 6.0;
    out += Line(hit.x_m - k, hit.y_m - k, hit.x_m + k, hit.y_m + k, "cx");
    out += Line(hit.x_m - k, hit.y_m + k, hit.x_m + k, hit.y_m - k, "cx");
    out += Text(hit.x_m, hit.y_m - f.Length(w.robot_radius_m) - 6, "lb bad", "collision", "middle");
  }
  return out;
}

// GRM_t as bars in [x, x + width] x [y, y + kBarsHeightPx], scaled to `scale`.
std::string DrawBars(const PerceptionConditionResult& c, double x, double y, double width,
                     double scale, bool box) {
  std::string out;
  const std::size_t T = c.regret.steps.size();
  const double label_px = 104.0;
  out += Text(x, y + 14, "sm", "GRM per step");
  out += Text(x, y + 30, "sm", box ? "(0 to 1)" : fmt::format("(0 to {:.1f} nats)", scale));
  const double x0 = x + label_px, w = width - label_px;
  out += Line(x0, y + kBarsHeightPx, x0 + w, y + kBarsHeightPx, "ax");
  out += Line(x0, y, x0 + w, y, "ax");
  const double slot = w / static_cast<double>(std::max<std::size_t>(T, 1));
  for (std::size_t t = 0; t < T; ++t) {
    const double v = std::clamp(c.regret.steps[t].grm / scale, 0.0, 1.0);
    const double bh = v * kBarsHeightPx;
    out += SvgRect("", x0 + t * slot + 0.15 * slot, y + kBarsHeightPx - bh, 0.7 * slot, bh,
                   fmt::format("fill=\"{}\"", ProbabilityColor(v).Hex()));
    // The value under its bar.
    out += Text(x0 + (t + 0.5) * slot, y + kBarsHeightPx + 13, "vl",
                fmt::format("{:.{}f}", c.regret.steps[t].grm, box ? 2 : 1), "middle");
  }
  return out;
}

std::string Legend(double x, double y) {
  std::string out;
  struct Item {
    std::string_view cls, label;
  };
  const std::array<Item, 3> items{{{"ts", "samples under the truth"},
                                   {"rs", "samples under the reading"},
                                   {"ex", "executed = their mean"}}};
  for (const Item& it : items) {
    // A swatch with full opacity (the faint sample strokes are for bundles).
    out += SvgLine(
        Class(it.cls), {x, y - 4}, {x + 26, y - 4},
        fmt::format("style=\"stroke-opacity:1;stroke-width:{}\"", it.cls == "ex" ? "3.5" : "2"));
    out += Text(x + 32, y, "sm", it.label);
    x += 44 + 6.6 * static_cast<double>(it.label.size());
  }
  out += SvgCircle(Class("op"), {x + 8, y - 4}, 7);
  out += Text(x + 20, y, "sm", "obstacle present");
  x += 125;
  out += SvgCircle(Class("oa"), {x + 8, y - 4}, 7);
  out += Text(x + 20, y, "sm", "obstacle absent");
  return out;
}

}  // namespace

std::string PerceptionFigureOptions::Validate() const {
  if (max_drawn_samples < 0)
    return fmt::format("max_drawn_samples = {}: must be >= 0", max_drawn_samples);
  if (!(pixels_per_m >= 10.0 && pixels_per_m <= 400.0))
    return fmt::format("pixels_per_m = {}: must be in [10, 400]", pixels_per_m);
  return {};
}

std::string RenderPerceptionFigure(const PerceptionStudyResult& result,
                                   const PerceptionFigureOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("PerceptionFigureOptions.{}", why);
  if (result.conditions.size() != 4)
    ThrowInvalid("RenderPerceptionFigure: {} conditions: expected the study's 4",
                 result.conditions.size());
  const PerceptionWorld world(result.options.world);
  const PerceptionWorldOptions& w = world.options();
  const bool box = IsBox(result.options);

  // Everything drawn, per condition, and the common view of the four maps.
  struct Drawn {
    std::vector<std::vector<Point2>> truth, reading;
    std::vector<Point2> executed;
  };
  std::array<Drawn, 4> drawn;
  Bounds b{w.start.x_m, w.start.x_m, w.start.y_m, w.start.y_m};
  for (int g = 0; g < 2; ++g) b.Add(w.goals[g], w.goal_tolerance_m);
  b.Add(w.obstacle_center, w.obstacle_radius_m);
  double bar_scale = box ? 1.0 : 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const PerceptionConditionResult& c = result.conditions[i];
    drawn[i].truth = SamplePaths(world, c.truth_samples, options.max_drawn_samples);
    drawn[i].reading = SamplePaths(world, c.reading_samples, options.max_drawn_samples);
    drawn[i].executed = world.Positions(c.executed.values);
    for (const auto* set : {&drawn[i].truth, &drawn[i].reading})
      for (const auto& path : *set)
        for (const Point2& p : path) b.Add(p);
    for (const Point2& p : drawn[i].executed) b.Add(p);
    for (const GeneralizedRegretStep& s : c.regret.steps) bar_scale = std::max(bar_scale, s.grm);
  }
  if (!(bar_scale > 0.0)) bar_scale = 1.0;
  b.x_min -= kPadM;
  b.x_max += kPadM;
  b.y_min -= kPadM;
  b.y_max += kPadM;
  const double width_m = b.x_max - b.x_min, height_m = b.y_max - b.y_min;
  const double ppm = std::min(options.pixels_per_m, kMaxMapPx / std::max(width_m, height_m));
  const double map_w = std::round(width_m * ppm), map_h = std::round(height_m * ppm);
  const double panel_w = std::max(map_w, 470.0);
  const double panel_h = kPanelTitlePx + map_h + kPanelFooterPx;
  const double fig_w = 3 * kMarginPx + 2 * panel_w;
  const double fig_h = kHeaderPx + 3 * kMarginPx + 2 * panel_h;

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\">\n<style>{2}</style>\n",
      SvgNumber(fig_w), SvgNumber(fig_h), kStyle);
  out += Rect(0, 0, fig_w, fig_h, "bg");
  const PerceptionStudyOptions& o = result.options;
  std::string bandwidth = "Scott bandwidths";
  if (o.regret.kde.bandwidth_rule == BandwidthRule::kFixed &&
      !o.regret.kde.fixed_bandwidths.empty())
    bandwidth = fmt::format("bandwidth {} rad", o.regret.kde.fixed_bandwidths[0]);
  out += Text(kMarginPx, 22, "ft",
              fmt::format("Perception failure: generalized regret of planner {}", result.planner));
  out += Text(kMarginPx, 41, "sm",
              fmt::format("Per deployment {} samples under the sensor's reading and {} under the "
                          "truth; seed {}; box \u00b1{} rad; {}; {}",
                          o.samples, o.samples, o.seed, o.regret.box_half_width, bandwidth,
                          box ? "box probability" : "clipped log-density (nats)"));
  out += Legend(kMarginPx, 64);

  for (std::size_t i = 0; i < 4; ++i) {
    const PerceptionConditionResult& c = result.conditions[i];
    // Rows: obstacle present / absent; columns: sensor right / wrong.
    const int row = c.condition.obstacle_present ? 0 : 1;
    const int col = c.condition.sensor_correct ? 0 : 1;
    const double px = kMarginPx + col * (panel_w + kMarginPx);
    const double py = kHeaderPx + kMarginPx + row * (panel_h + kMarginPx);
    out += fmt::format("<g id=\"{}\">\n", EscapeXml(c.condition.Name()));
    out += Rect(px, py, panel_w, panel_h, "pn");
    out +=
        Text(px + 10, py + 18, "tt",
             fmt::format("obstacle {}, sensor {}: GRM {}",
                         c.condition.obstacle_present ? "present" : "absent",
                         c.condition.sensor_correct ? "right" : "wrong", Grm(c.regret.avg, box)));
    auto bit = [](bool b) { return b ? "obstacle (bit 1)" : "clear (bit 0)"; };
    out += Text(px + 10, py + 34, "sm",
                fmt::format("worst step {}; sensor reads {}, truth {}", Grm(c.regret.wst, box),
                            bit(c.condition.SensorReading()), bit(c.condition.TrueReading())));
    const PixelFrame f{.x_min_m = b.x_min,
                       .y_max_m = b.y_max,
                       .px_per_m = ppm,
                       .left_px = px + (panel_w - map_w) / 2,
                       .top_px = py + kPanelTitlePx};
    out += DrawMap(world, c, f, drawn[i].truth, drawn[i].reading, drawn[i].executed);
    const double fy = py + kPanelTitlePx + map_h;
    const std::string outcome =
        fmt::format("executed: reaches {}, {} (clearance {:.2f} m)", GoalName(c.executed_goal),
                    c.collides ? "collides" : "no collision", c.obstacle_clearance_m);
    out += Text(px + 10, fy + 18, c.collides ? "sm bad" : "sm", outcome);
    out += Text(px + panel_w - 10, fy + 18, c.as_expected ? "sm ok" : "sm bad",
                c.as_expected ? "as expected" : "NOT as expected", "end");
    out += DrawBars(c, px + 10, fy + 28, panel_w - 20, bar_scale, box);
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace hindsight::perception
