// The replans of a scene as frames: options, closest approaches, the facts a
// frame shows, the view fitted to a replan and the common frames of several.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/report/render.h"
#include "driving/report/render_internal.h"
#include "geometry/box.h"

namespace hindsight {

void CheckRenderOptions(const RenderOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("render options: {}", why);
}

void CheckReplanIndex(const Deployment& d, std::size_t replan) {
  if (replan >= d.replans.size()) {
    ThrowInvalid("scene \"{}\": replan {} out of range: the scene has {} replans", d.scene, replan,
                 d.replans.size());
  }
}

std::string SceneWhere(const Deployment& d, const std::string& origin) {
  return origin.empty() ? fmt::format("scene \"{}\"", d.scene)
                        : fmt::format("{}: scene \"{}\"", origin, d.scene);
}

ReplayOptions ToReplayOptions(const RenderOptions& o) { return {o.beta, o.precision}; }

std::string PanelNumber(double v, int digits) {
  if (std::isnan(v)) return "-";
  if (v == 0.0) return "0";
  return fmt::format("{:.{}g}", v, digits);
}

void RequireReplans(const Deployment& d, const std::string& origin) {
  if (d.replans.empty())
    ThrowInvalid("{}: has no replans: nothing to render", SceneWhere(d, origin));
}

RenderFrame::RenderFrame(const ViewRect& v, double pixels_per_m)
    : view(v),
      canvas{.x_min_m = v.x_min_m, .y_max_m = v.y_min_m + v.height_m, .px_per_m = pixels_per_m} {
  width_px = std::round(view.width_m * canvas.px_per_m);
  map_height_px = std::round(view.height_m * canvas.px_per_m);
  height_px = map_height_px + kPanelHeightPx;
}

std::vector<Point2> BoxCorners(const State& s, const BoxSize& size) {
  const auto c = OrientedBox::FromState(s, size).Corners();
  return {c.begin(), c.end()};
}

ViewRect Expanded(const ViewRect& v, double by_m) {
  return {v.x_min_m - by_m, v.y_min_m - by_m, v.width_m + 2 * by_m, v.height_m + 2 * by_m};
}

std::vector<std::vector<Point2>> ObservedRuns(const Agent& a, const Replan& r) {
  std::vector<std::vector<Point2>> runs;
  std::vector<Point2> run;
  if (a.ObservedAt(r.step)) run.push_back(a.rows[r.step].position());
  for (int h = 0; h < r.horizon; ++h) {
    const std::int64_t s = r.step + 1 + h;
    if (a.ObservedAt(s)) {
      run.push_back(a.rows[s].position());
    } else {
      if (run.size() >= 2) runs.push_back(std::move(run));
      run.clear();
    }
  }
  if (run.size() >= 2) runs.push_back(std::move(run));
  return runs;
}

int LastObservedRow(const Agent& a, const Replan& r) {
  for (int h = r.horizon - 1; h >= 0; --h)
    if (a.ObservedAt(r.step + 1 + h)) return h;
  return -1;
}

const HumanPrediction* PredictionOf(const Replan& r, int agent) {
  for (const HumanPrediction& p : r.predictions)
    if (p.agent == agent) return &p;
  return nullptr;
}

std::vector<Point2> ModePoints(const Agent& a, const Replan& r, const HumanPrediction& p, int m) {
  std::vector<Point2> pts;
  if (a.ObservedAt(r.step)) pts.push_back(a.rows[r.step].position());
  for (int h = 0; h < p.horizon; ++h) pts.push_back(p.at(m, h));
  return pts;
}

std::vector<Point2> CandidatePoints(const Deployment& d, const Replan& r, int k) {
  std::vector<Point2> pts{d.agents[d.ego_index()].rows[r.step].position()};
  for (int h = 0; h < r.horizon; ++h) pts.push_back(r.candidate(k, h).position());
  return pts;
}

std::vector<Point2> HumanPoints(const Deployment& d, const Replan& r, int j) {
  const Agent& a = d.agents[j];
  std::vector<Point2> pts;
  if (a.ObservedAt(r.step)) {
    const auto c = BoxCorners(a.rows[r.step], a.size);
    pts.insert(pts.end(), c.begin(), c.end());
  }
  for (const auto& run : ObservedRuns(a, r)) pts.insert(pts.end(), run.begin(), run.end());
  if (const HumanPrediction* p = PredictionOf(r, j))
    pts.insert(pts.end(), p->modes.begin(), p->modes.end());
  return pts;
}

bool AnyInside(const std::vector<Point2>& pts, const ViewRect& v) {
  return std::any_of(pts.begin(), pts.end(), [&](const Point2& p) { return v.Contains(p); });
}

std::string RenderOptions::Validate() const {
  if (!(std::isfinite(beta) && beta >= 0))
    return fmt::format("beta = {}: must be finite and >= 0", beta);
  if (!(std::isfinite(view_radius_m) && view_radius_m > 0))
    return fmt::format("view_radius_m = {}: must be > 0", view_radius_m);
  if (!(pixels_per_m >= 0.5 && pixels_per_m <= 100))
    return fmt::format("pixels_per_m = {}: must be in [0.5, 100]", pixels_per_m);
  if (strip_replans < 1) return fmt::format("strip_replans = {}: must be >= 1", strip_replans);
  if (play_interval_ms < 20)
    return fmt::format("play_interval_ms = {}: must be >= 20", play_interval_ms);
  return {};
}

ClosestApproach FindClosestApproach(const Deployment& d, const Replan& r, int k) {
  HINDSIGHT_CHECK(k >= 0 && k < r.num_candidates);
  const int ego = d.ego_index();
  ClosestApproach best;
  for (int h = 0; h < r.horizon; ++h) {
    const OrientedBox e = OrientedBox::FromState(r.candidate(k, h), d.agents[ego].size);
    for (int j = 0; j < static_cast<int>(d.agents.size()); ++j) {
      if (j == ego || !d.agents[j].ObservedAt(r.step + 1 + h)) continue;
      const double gap = SeparatingAxisGap(
          e, OrientedBox::FromState(d.agents[j].rows[r.step + 1 + h], d.agents[j].size));
      if (gap < best.gap_m) best = {j, h, gap};
    }
  }
  return best;
}

ReplanFacts DescribeReplan(const Deployment& d, std::size_t replan, const ReplanReplay& replay) {
  CheckReplanIndex(d, replan);
  const Replan& r = d.replans[replan];
  ReplanFacts f;
  f.replan = replan;
  f.replay = replay;
  f.humans = HumanDisplacements(d, r, 1);
  std::vector<DisplacementErrors> errors;
  for (const auto& h : f.humans) errors.push_back(h.displacement.errors);
  f.ade = MeanOverHumans(errors);
  f.executed_approach = FindClosestApproach(d, r, replay.regret.executed);
  f.best_approach = FindClosestApproach(d, r, replay.regret.best);
  return f;
}

ViewRect FitView(const Deployment& d, std::size_t replan, const RenderOptions& options) {
  CheckRenderOptions(options);
  CheckReplanIndex(d, replan);
  const Replan& r = d.replans[replan];
  const int ego = d.ego_index();
  const State& e = d.agents[ego].rows[r.step];
  const double radius = options.view_radius_m;
  const ViewRect reach{e.x_m - radius, e.y_m - radius, 2 * radius, 2 * radius};

  std::vector<Point2> pts = BoxCorners(e, d.agents[ego].size);
  for (const State& s : r.candidates) pts.push_back(s.position());
  for (int j = 0; j < static_cast<int>(d.agents.size()); ++j) {
    if (j == ego) continue;
    const std::vector<Point2> human = HumanPoints(d, r, j);
    if (AnyInside(human, reach)) pts.insert(pts.end(), human.begin(), human.end());
  }
  double x0 = e.x_m, x1 = e.x_m, y0 = e.y_m, y1 = e.y_m;
  for (const Point2& p : pts) {
    if (!reach.Contains(p)) continue;
    x0 = std::min(x0, p.x_m), x1 = std::max(x1, p.x_m);
    y0 = std::min(y0, p.y_m), y1 = std::max(y1, p.y_m);
  }
  x0 -= kMarginM, y0 -= kMarginM, x1 += kMarginM, y1 += kMarginM;
  const double min_w = kMinFrameWidthPx / options.pixels_per_m;
  if (x1 - x0 < min_w) {
    const double grow = 0.5 * (min_w - (x1 - x0));
    x0 -= grow, x1 += grow;
  }
  if (y1 - y0 < kMinViewHeightM) {
    const double grow = 0.5 * (kMinViewHeightM - (y1 - y0));
    y0 -= grow, y1 += grow;
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

std::optional<std::size_t> FindReplanAtStep(const Deployment& d, std::int64_t step) {
  for (std::size_t t = 0; t < d.replans.size(); ++t)
    if (d.replans[t].step == step) return t;
  return std::nullopt;
}

std::vector<std::int64_t> NearestReplanSteps(const Deployment& d, std::int64_t step, int count) {
  std::vector<std::int64_t> steps;
  for (const Replan& r : d.replans) steps.push_back(r.step);
  std::stable_sort(steps.begin(), steps.end(), [&](std::int64_t a, std::int64_t b) {
    const std::int64_t da = a > step ? a - step : step - a, db = b > step ? b - step : step - b;
    return da != db ? da < db : a < b;
  });
  steps.resize(std::min<std::size_t>(steps.size(), static_cast<std::size_t>(std::max(0, count))));
  std::sort(steps.begin(), steps.end());
  return steps;
}

std::vector<RenderFrame> CommonFrames(const Deployment& d, std::span<const std::size_t> replans,
                                      const RenderOptions& o) {
  std::vector<ViewRect> views;
  double w = 0, h = 0;
  for (const std::size_t t : replans) {
    views.push_back(FitView(d, t, o));
    w = std::max(w, views.back().width_m), h = std::max(h, views.back().height_m);
  }
  std::vector<RenderFrame> frames;
  for (const ViewRect& v : views) {
    const ViewRect grown{v.x_min_m - 0.5 * (w - v.width_m), v.y_min_m - 0.5 * (h - v.height_m), w,
                         h};
    frames.emplace_back(grown, o.pixels_per_m);
  }
  return frames;
}

}  // namespace hindsight
