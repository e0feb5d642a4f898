#include "socialnav/study/figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "report/canvas.h"
#include "report/svg.h"
#include "socialnav/world/kinematics.h"
#include "socialnav/world/world.h"

namespace hindsight::socialnav::study {
namespace {

using socialnav::HumanGoal;
using socialnav::SocialNavWorld;
using socialnav::study::SocialNavDeployment;

constexpr double kMarginPx = 12.0;
constexpr double kTitleLinePx = 16.0;
constexpr int kTitleLines = 4;
constexpr double kMinPanelWidthPx = 470.0;
constexpr double kSceneMarginM = 0.7;
constexpr double kChartHeightPx = 114.0;
constexpr double kChartBarsPx = 64.0;
constexpr double kLegendRowPx = 18.0;

const Rgb kRobotBlue{0x1f, 0x77, 0xb4};
const Rgb kHumanDark{0x22, 0x22, 0x22};
const Rgb kCloseRed{0xd6, 0x27, 0x28};
const Rgb kGrey{0x99, 0x99, 0x99};

// The colour of a human goal: left purple, straight olive, right orange.
Rgb GoalColor(HumanGoal g) {
  switch (g) {
    case HumanGoal::kLeft:
      return HumanColor(1);
    case HumanGoal::kStraight:
      return HumanColor(5);
    case HumanGoal::kRight:
      return HumanColor(0);
  }
  return kGrey;
}

constexpr const char* kStyle =
    ".t1{font-family:sans-serif;font-size:13px;font-weight:bold;fill:#111111}"
    ".t2{font-family:sans-serif;font-size:11px;fill:#222222}"
    ".lb{font-family:sans-serif;font-size:10px;fill:#333333}"
    ".warn{font-family:sans-serif;font-size:11px;font-weight:bold;fill:#d62728}"
    ".sample-robot{fill:none;stroke-width:1;stroke-opacity:0.18}"
    ".sample-human{fill:none;stroke-width:1;stroke-opacity:0.18;stroke-dasharray:3 2}"
    ".executed-robot{fill:none;stroke:#1f77b4;stroke-width:3.2;stroke-linejoin:round}"
    ".observed-human{fill:none;stroke:#222222;stroke-width:3.2;stroke-linejoin:round}";

Point2 Lerp(Point2 a, Point2 b, double u) {
  return {a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m)};
}

// The executed plan's positions, then the observed human's.
std::vector<Point2> OwnPaths(const SocialNavDeployment& d) {
  std::vector<Point2> own = socialnav::study::StudyWorld().RobotPositions(d.robot_headings_rad);
  own.insert(own.end(), d.human_positions_m.begin(), d.human_positions_m.end());
  return own;
}

// The world's fixed points and the deployment's own paths, with a margin.
void SceneBounds(const SocialNavWorld& w, const std::vector<Point2>& extra, double* x_min,
                 double* x_max, double* y_min, double* y_max) {
  std::vector<Point2> points = extra;
  const socialnav::SocialNavWorldOptions& o = w.options();
  points.push_back(o.robot_start.position());
  points.push_back(o.human_start.position());
  points.insert(points.end(), o.robot_goals.begin(), o.robot_goals.end());
  points.insert(points.end(), o.human_goals.begin(), o.human_goals.end());
  *x_min = *y_min = std::numeric_limits<double>::infinity();
  *x_max = *y_max = -std::numeric_limits<double>::infinity();
  for (const Point2& p : points) {
    *x_min = std::min(*x_min, p.x_m), *x_max = std::max(*x_max, p.x_m);
    *y_min = std::min(*y_min, p.y_m), *y_max = std::max(*y_max, p.y_m);
  }
  *x_min -= kSceneMarginM, *x_max += kSceneMarginM, *y_min -= kSceneMarginM,
      *y_max += kSceneMarginM;
}

// class="cls".
std::string Class(std::string_view cls) { return fmt::format("class=\"{}\"", cls); }

std::string GoalName(HumanGoal g) { return std::string(socialnav::ToString(g)); }

// The four title lines of a panel.
std::array<std::string, kTitleLines> TitleLines(const SocialNavDeployment& d,
                                                const GeneralizedRegretResult& r, bool nats) {
  const std::string unit = nats ? " nats" : "";
  std::array<std::string, kTitleLines> lines;
  if (d.kind == socialnav::study::DeploymentKind::kCase)
    lines[0] = fmt::format("case: {}", d.case_name);
  else if (d.track)
    lines[0] = fmt::format("real: {}, track {}, t = {:.1f} s", d.track->source, d.track->track_id,
                           d.track->start_time_s);
  else
    lines[0] = fmt::format("{}: {}", socialnav::study::ToString(d.kind), d.id);
  lines[1] = fmt::format("\u03b4 = {:.2f}   g\u1d3f = {}   GRM avg {:.3f}{}   worst step {:.3f}{}",
                         d.context.behaviour_cue, d.context.robot_goal, r.avg, unit, r.wst, unit);
  lines[2] = fmt::format(
      "predicted {} ({:.0f}% of samples) \u00b7 actual {}{}", GoalName(d.prediction.goal),
      100.0 * d.prediction.fractions[static_cast<int>(d.prediction.goal)],
      GoalName(d.actual_human_goal), d.mispredicted ? " \u00b7 mispredicted" : "");
  lines[3] = fmt::format("min distance {:.2f} m{} \u00b7 {}", d.min_distance_m,
                         d.close_proximity ? " (close proximity)" : "",
                         r.any_out_of_support()
                             ? fmt::format("OUT OF SUPPORT ({} of {} steps): GRM not trusted",
                                           r.num_out_of_support, r.steps.size())
                             : std::string("in the planner's support"));
  return lines;
}

// The bar chart of GRM_t below the scene, its top-left corner at (left, top).
std::string GrmChart(const GeneralizedRegretResult& r, bool nats, double left, double top,
                     double width) {
  double y_max = 1.0;
  if (nats)
    for (const GeneralizedRegretStep& s : r.steps) y_max = std::max(y_max, s.grm);
  std::string svg = "<g class=\"grm-strip\">\n";
  svg += SvgText(Class("t2"), {left, top + 11}, nats ? "GRM per step (nats)" : "GRM per step");
  const double base = top + 30 + kChartBarsPx;
  const double slot = width / std::max<std::size_t>(1, r.steps.size());
  svg += SvgLine("", {left, base}, {left + width, base}, "stroke=\"#555555\"");
  for (std::size_t t = 0; t < r.steps.size(); ++t) {
    const GeneralizedRegretStep& s = r.steps[t];
    const double h = std::clamp(s.grm / y_max, 0.0, 1.0) * kChartBarsPx;
    const double x = left + slot * t + 0.2 * slot;
    // An out-of-support step: its whole column hatched behind the bar.
    if (s.out_of_support)
      svg += SvgRect(Class("out-of-support"), x, base - kChartBarsPx, 0.6 * slot, kChartBarsPx,
                     "fill=\"url(#oos-hatch)\"");
    svg += SvgRect(
        Class(s.out_of_support ? "grm-bar out-of-support" : "grm-bar"), x, base - h, 0.6 * slot, h,
        fmt::format("fill=\"{}\" stroke=\"#555555\" stroke-width=\"0.5\"",
                    s.out_of_support ? kGrey.Hex() : ProbabilityColor(s.grm / y_max).Hex()));
    svg += SvgText(
        Class("lb"), {x + 0.3 * slot, (s.out_of_support ? base - kChartBarsPx : base - h) - 3},
        s.out_of_support ? fmt::format("{:.2f} out", s.grm) : fmt::format("{:.2f}", s.grm),
        "middle");
    svg += SvgText(Class("lb"), {x + 0.3 * slot, base + 12}, fmt::format("t={}", t + 1), "middle");
  }
  return svg + "</g>\n";
}

// One panel, its top-left corner at x = left.
std::string Panel(const SocialNavPanel& panel, std::size_t index, double left, double panel_width,
                  const SocialNavFigureOptions& options, double* height) {
  const SocialNavWorld& w = socialnav::study::StudyWorld();
  const SocialNavDeployment& d = *panel.deployment;
  const JointActionSamples& samples = panel.score->samples;
  const GeneralizedRegretResult& r = panel.score->regret;
  const std::vector<Point2> robot = w.RobotPositions(d.robot_headings_rad);
  const std::vector<Point2>& human = d.human_positions_m;
  double x_min, x_max, y_min, y_max;
  SceneBounds(w, OwnPaths(d), &x_min, &x_max, &y_min, &y_max);
  const double scale = options.pixels_per_m;
  const double scene_width_px = (x_max - x_min) * scale;
  const double scene_height_px = (y_max - y_min) * scale;
  const PixelFrame v{.x_min_m = x_min,
                     .y_max_m = y_max,
                     .px_per_m = scale,
                     .left_px = left + (panel_width - scene_width_px) / 2,
                     .top_px = kMarginPx + kTitleLinePx * kTitleLines + 6};

  std::string svg = fmt::format("<g class=\"panel\" id=\"panel-{}\">\n<title>{}</title>\n", index,
                                EscapeXml(d.id));
  const auto lines = TitleLines(d, r, panel.grm_in_nats);
  for (int i = 0; i < kTitleLines; ++i) {
    const bool warn = i == 3 && (r.any_out_of_support() || d.close_proximity);
    svg += SvgText(Class(i == 0 ? "t1"
                         : warn ? "warn"
                                : "t2"),
                   {left + kMarginPx, kMarginPx + 12 + kTitleLinePx * i}, lines[i]);
  }
  svg += fmt::format(
      "<clipPath id=\"scene-clip-{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>"
      "</clipPath>\n",
      index, SvgNumber(v.left_px), SvgNumber(v.top_px), SvgNumber(scene_width_px),
      SvgNumber(scene_height_px));
  svg += SvgRect(Class("scene-frame"), v.left_px, v.top_px, scene_width_px, scene_height_px,
                 "fill=\"#fbfbfb\" stroke=\"#cccccc\"");

  // The planner's samples, faint, coloured by where their human goes.
  svg += fmt::format("<g class=\"samples\" clip-path=\"url(#scene-clip-{})\">\n", index);
  const int drawn = std::min(samples.num_samples, options.max_samples_drawn);
  std::vector<double> robot_h(samples.horizon), human_h(samples.horizon);
  for (int s = 0; s < drawn; ++s) {
    for (int t = 0; t < samples.horizon; ++t) {
      robot_h[t] = samples.at(s, t, 0);
      human_h[t] = samples.at(s, t, 1);
    }
    const HumanGoal g = w.ClassifyHumanGoal(human_h);
    const std::string stroke = fmt::format("stroke=\"{}\"", GoalColor(g).Hex());
    svg += SvgPath(Class("sample-human goal-" + GoalName(g)), v.Px(w.HumanPositions(human_h)),
                   false, stroke);
    svg += SvgPath(Class("sample-robot goal-" + GoalName(g)), v.Px(w.RobotPositions(robot_h)),
                   false, stroke);
  }
  svg += "</g>\n";

  // The scene's fixed points.
  const socialnav::SocialNavWorldOptions& o = w.options();
  svg += "<g class=\"scene\">\n";
  for (int g = 0; g < socialnav::kNumHumanGoals; ++g) {
    const Point2 p = v.Px(o.human_goals[g]);
    const Rgb c = GoalColor(static_cast<HumanGoal>(g));
    svg += fmt::format(
        "<path class=\"human-goal\" d=\"M{} {}l8 8m0-8l-8 8\" stroke=\"{}\" "
        "stroke-width=\"2.5\"/>\n",
        SvgNumber(p.x_m - 4), SvgNumber(p.y_m - 4), c.Hex());
    svg +=
        SvgText(Class("lb"), {p.x_m + 8, p.y_m + 14}, "H " + GoalName(static_cast<HumanGoal>(g)));
  }
  for (int g = 0; g < socialnav::kNumRobotGoals; ++g) {
    const Point2 p = v.Px(o.robot_goals[g]);
    const bool primary = g == d.context.robot_goal;
    svg += SvgRect(Class(primary ? "robot-goal primary" : "robot-goal backup"), p.x_m - 6,
                   p.y_m - 6, 12, 12,
                   fmt::format("fill=\"{}\" stroke=\"#1f77b4\" stroke-width=\"2\"",
                               primary ? kRobotBlue.Hex() : "#ffffff"));
    svg += SvgText(Class("lb"), {p.x_m, p.y_m - 10},
                   fmt::format("goal {}{}", g, primary ? " (g\u1d3f)" : " (backup)"), "middle");
  }
  const Point2 rs = v.Px(o.robot_start.position()), hs = v.Px(o.human_start.position());
  svg += SvgCircle(Class("robot-start"), rs, 6, "fill=\"#1f77b4\"");
  svg += SvgText(Class("lb"), {rs.x_m, rs.y_m + 18}, "robot", "middle");
  svg += SvgRect(Class("human-start"), hs.x_m - 5.5, hs.y_m - 5.5, 11, 11, "fill=\"#222222\"");
  svg += SvgText(Class("lb"), {hs.x_m, hs.y_m + 18}, "human", "middle");
  svg += "</g>\n";

  // What happened: the observed human and the executed plan, step by step.
  svg += SvgPath(Class("observed-human"), v.Px(human));
  svg += SvgPath(Class("executed-robot"), v.Px(robot));
  for (const Point2& p : human)
    svg += SvgCircle(Class("human-step"), v.Px(p), 3.2, "fill=\"#222222\"");
  for (const Point2& p : robot)
    svg += SvgCircle(Class("robot-step"), v.Px(p), 3.2, "fill=\"#1f77b4\"");

  // The closest approach (kinematics.h: the agents move linearly between steps).
  const socialnav::NearestApproach a = socialnav::FindNearestApproach(robot, human);
  const std::size_t next = std::min(a.step + 1, robot.size() - 1);
  const Point2 ar = v.Px(Lerp(robot[a.step], robot[next], a.fraction));
  const Point2 ah = v.Px(Lerp(human[a.step], human[next], a.fraction));
  const std::string colour = d.close_proximity ? kCloseRed.Hex() : kGrey.Hex();
  svg +=
      fmt::format("<g class=\"{}\">\n", d.close_proximity ? "close-proximity" : "closest-approach");
  svg +=
      SvgLine("", ar, ah,
              fmt::format("stroke=\"{}\" stroke-width=\"1.5\" stroke-dasharray=\"4 2\"", colour));
  if (d.close_proximity)
    svg +=
        SvgCircle(Class("proximity-ring"), ar, v.Length(o.proximity_radius_m),
                  "fill=\"#d62728\" fill-opacity=\"0.08\" stroke=\"#d62728\" stroke-width=\"1.5\"");
  svg += SvgText(Class(d.close_proximity ? "warn" : "lb"),
                 {(ar.x_m + ah.x_m) / 2 + 6, (ar.y_m + ah.y_m) / 2 - 4},
                 fmt::format("{:.2f} m", a.distance_m));
  svg += "</g>\n";

  const double chart_top = v.top_px + scene_height_px + 8;
  svg += GrmChart(r, panel.grm_in_nats, left + kMarginPx, chart_top, panel_width - 2 * kMarginPx);
  *height = chart_top + kChartHeightPx;
  return svg + "</g>\n";
}

// The legend below the panels, wrapped to `width`; adds its height to *height.
std::string Legend(double top, double width, double* height) {
  std::string svg = "<g class=\"legend\">\n";
  double x = kMarginPx, y = top;
  auto swatch = [&](const std::string& colour, double stroke_width, const std::string& label) {
    const double item_px = 32 + 5.8 * static_cast<double>(label.size());
    if (x > kMarginPx && x + item_px > width) x = kMarginPx, y += kLegendRowPx;
    svg +=
        SvgLine("", {x, y + 9}, {x + 18, y + 9},
                fmt::format("stroke=\"{}\" stroke-width=\"{}\"", colour, SvgNumber(stroke_width)));
    svg += SvgText(Class("lb"), {x + 22, y + 13}, label);
    x += item_px;
  };
  swatch(kRobotBlue.Hex(), 3.2, "executed robot plan");
  swatch(kHumanDark.Hex(), 3.2, "observed human");
  for (const HumanGoal g : {HumanGoal::kLeft, HumanGoal::kStraight, HumanGoal::kRight})
    swatch(GoalColor(g).Hex(), 1.5, "samples, human goes " + GoalName(g));
  swatch(kCloseRed.Hex(), 1.5, "close proximity");
  *height += y - top + kLegendRowPx + 6;
  return svg + "</g>\n";
}

}  // namespace

std::string SocialNavFigureOptions::Validate() const {
  if (!(pixels_per_m >= 10.0 && pixels_per_m <= 200.0))
    return fmt::format("pixels_per_m = {}: must be in [10, 200]", pixels_per_m);
  if (max_samples_drawn < 0)
    return fmt::format("max_samples_drawn = {}: must be >= 0", max_samples_drawn);
  return "";
}

std::string RenderSocialNavSvg(std::span<const SocialNavPanel> panels,
                               const SocialNavFigureOptions& options) {
  if (std::string why = options.Validate(); !why.empty())
    ThrowInvalid("SocialNavFigureOptions.{}", why);
  if (panels.empty()) ThrowInvalid("RenderSocialNavSvg: no panels: needs at least one deployment");
  const int T = socialnav::study::StudyWorld().num_steps();
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const SocialNavPanel& p = panels[i];
    if (p.deployment == nullptr || p.score == nullptr)
      ThrowInvalid("RenderSocialNavSvg: panels[{}] has no deployment or no score", i);
    if (p.score->samples.horizon != T || static_cast<int>(p.score->regret.steps.size()) != T ||
        p.score->samples.dims() != 2)
      ThrowInvalid(
          "RenderSocialNavSvg: panels[{}] (deployment \"{}\"): samples of horizon {} and {} dims, "
          "{} regret steps: expected horizon {}, 2 dims (robot, human heading), {} steps",
          i, p.deployment->id, p.score->samples.horizon, p.score->samples.dims(),
          p.score->regret.steps.size(), T, T);
  }
  // Every panel has the same width: the widest scene (at least the title's).
  double panel_width = kMinPanelWidthPx;
  for (const SocialNavPanel& p : panels) {
    double x_min, x_max, y_min, y_max;
    SceneBounds(socialnav::study::StudyWorld(), OwnPaths(*p.deployment), &x_min, &x_max, &y_min,
                &y_max);
    panel_width = std::max(panel_width, (x_max - x_min) * options.pixels_per_m + 2 * kMarginPx);
  }
  std::string body;
  double height = 0.0;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    double panel_height = 0.0;
    body += Panel(panels[i], i, panel_width * static_cast<double>(i), panel_width, options,
                  &panel_height);
    height = std::max(height, panel_height);
  }
  const double width = panel_width * static_cast<double>(panels.size());
  body += Legend(height, width, &height);
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\">\n<style>{2}</style>\n<defs><pattern id=\"oos-hatch\" width=\"6\" height=\"6\" "
      "patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\"><rect width=\"6\" "
      "height=\"6\" fill=\"#dddddd\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" "
      "stroke=\"#888888\" stroke-width=\"2\"/></pattern></defs>\n<rect width=\"{0}\" "
      "height=\"{1}\" fill=\"#ffffff\"/>\n{3}</svg>\n",
      SvgNumber(width), SvgNumber(height), kStyle, body);
}

}  // namespace hindsight::socialnav::study
