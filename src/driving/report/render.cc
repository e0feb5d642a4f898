#include "driving/report/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string_view>

#include "core/error.h"
#include "geometry/box.h"
#include "report/svg.h"

namespace hindsight {
namespace {

constexpr double kMarginM = 4.0;            // around the fitted content
constexpr double kMinViewHeightM = 28.0;    // a frame shows at least this much road across
constexpr double kMinFrameWidthPx = 820.0;  // what the text panel and legend need
constexpr double kPanelHeightPx = 132.0;    // text panel under the map
constexpr double kRelevanceMarginM = 10.0;  // agents this close to the view are drawn
constexpr double kShowApproachGapM = 3.0;   // closest approaches nearer than this are drawn
constexpr double kShowAdeM = 0.1;           // humans predicted at least this badly show their ADE

constexpr std::string_view kExecutedColor = "#1452c8";
constexpr std::string_view kBestColor = "#11923a";

// Styles shared by every frame (classes keep the elements short).
constexpr std::string_view kSvgStyle =
    ".bg{fill:#f3f2ee}"
    ".ln{fill:#dcdcdc;stroke:#c4c4c4;stroke-width:1}"
    ".cl{fill:none;stroke:#ffffff;stroke-width:1.2;stroke-dasharray:8 7}"
    ".cd,.ex,.bs,.ob,.pr{fill:none;stroke-linecap:round;stroke-linejoin:round}"
    ".cd{stroke-width:1.6}"
    ".ex{stroke:#1452c8;stroke-width:3}"
    ".bs{stroke:#11923a;stroke-width:7;stroke-opacity:0.8}"
    ".same{stroke-width:3;stroke-dasharray:9 8;stroke-opacity:1}"
    ".ob{stroke-width:2.4}"
    ".pr{stroke-width:1.8;stroke-dasharray:5 4}"
    ".ag{stroke:#222222;stroke-width:1}"
    ".eg{fill:#4f86e8;stroke:#0d2f6e;stroke-width:1.4}"
    ".hd{stroke:#111111;stroke-width:1.2}"
    ".hz{fill:none;stroke-width:1;stroke-dasharray:3 3;opacity:0.6}"
    ".gh{fill:none;stroke-width:1.6;stroke-dasharray:4 3}"
    ".ld{stroke-width:0.8;fill:none}"
    ".lb{font-family:sans-serif;font-size:11px;fill:#111111;paint-order:stroke;"
    "stroke:#ffffff;stroke-width:3;stroke-linejoin:round}"
    ".pn{fill:#ffffff;stroke:#bbbbbb;stroke-width:1}"
    ".tx{font-family:monospace;font-size:12px;fill:#111111}"
    ".tt{font-family:sans-serif;font-size:13px;font-weight:bold;fill:#111111}"
    ".sm{font-family:sans-serif;font-size:11px;fill:#333333}"
    ".ax{stroke:#999999;stroke-width:1;fill:none}"
    ".gl{stroke:#e2e2e2;stroke-width:1}"
    ".gr{fill:none;stroke:#7a0010;stroke-width:1.6}"
    ".pt{fill:#e8552f;stroke:#7a0010;stroke-width:1;cursor:pointer}"
    ".pt.on{fill:#1452c8;stroke:#0d2f6e}";

void CheckOptions(const RenderOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("render options: {}", why);
}

void CheckReplan(const Deployment& d, std::size_t replan) {
  if (replan >= d.replans.size()) {
    ThrowInvalid("scene \"{}\": replan {} out of range: the scene has {} replans", d.scene, replan,
                 d.replans.size());
  }
}

// The error message prefix of a scene from `origin`.
std::string Where(const Deployment& d, const std::string& origin) {
  return origin.empty() ? fmt::format("scene \"{}\"", d.scene)
                        : fmt::format("{}: scene \"{}\"", origin, d.scene);
}

ReplayOptions ToReplayOptions(const RenderOptions& o) { return {o.beta, o.precision}; }

// Number formats of the text panel.
std::string Sig(double v, int digits) {
  if (std::isnan(v)) return "-";
  if (v == 0.0) return "0";
  return fmt::format("{:.{}g}", v, digits);
}

// ---------------------------------------------------------------------------
// Geometry of one frame: a world rectangle drawn at pixels_per_m, y up.

struct Frame {
  ViewRect view;
  double ppm = 8.0;
  double width_px = 0.0, map_height_px = 0.0, height_px = 0.0;

  Frame(const ViewRect& v, double pixels_per_m) : view(v), ppm(pixels_per_m) {
    width_px = std::round(view.width_m * ppm);
    map_height_px = std::round(view.height_m * ppm);
    height_px = map_height_px + kPanelHeightPx;
  }
  Point2 Px(const Point2& w) const {
    return {(w.x_m - view.x_min_m) * ppm, (view.y_min_m + view.height_m - w.y_m) * ppm};
  }
  std::vector<Point2> Px(const std::vector<Point2>& world) const {
    std::vector<Point2> out;
    out.reserve(world.size());
    for (const Point2& p : world) out.push_back(Px(p));
    return out;
  }
};

std::vector<Point2> BoxCorners(const State& s, const BoxSize& size) {
  const auto c = OrientedBox::FromState(s, size).Corners();
  return {c.begin(), c.end()};
}

ViewRect Expanded(const ViewRect& v, double by_m) {
  return {v.x_min_m - by_m, v.y_min_m - by_m, v.width_m + 2 * by_m, v.height_m + 2 * by_m};
}

// One contiguous observed stretch of an agent's future, as world points;
// starts at the agent's state at the step when that is observed and the
// first horizon row is too.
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

// The last observed row of the horizon, or -1.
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

// Mode m of a prediction as world points, from the agent's state at the step
// when observed.
std::vector<Point2> ModePoints(const Agent& a, const Replan& r, const HumanPrediction& p, int m) {
  std::vector<Point2> pts;
  if (a.ObservedAt(r.step)) pts.push_back(a.rows[r.step].position());
  for (int h = 0; h < p.horizon; ++h) pts.push_back(p.at(m, h));
  return pts;
}

// Candidate k as world points, from the ego's state at the step.
std::vector<Point2> CandidatePoints(const Deployment& d, const Replan& r, int k) {
  std::vector<Point2> pts{d.agents[d.ego_index()].rows[r.step].position()};
  for (int h = 0; h < r.horizon; ++h) pts.push_back(r.candidate(k, h).position());
  return pts;
}

// Every point of a human that should be in view: box at the step, observed
// future, predicted modes.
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

// ---------------------------------------------------------------------------
// Lanes, clipped to the view.

// The parts of a lane's centreline whose segments may reach into `v`
// (segment bounding box meets v), as runs of consecutive points.
std::vector<std::vector<Point2>> VisibleRuns(const std::vector<Point2>& line, const ViewRect& v) {
  std::vector<std::vector<Point2>> runs;
  std::vector<Point2> run;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Point2 &a = line[i], &b = line[i + 1];
    const bool meets =
        std::max(a.x_m, b.x_m) >= v.x_min_m && std::min(a.x_m, b.x_m) <= v.x_min_m + v.width_m &&
        std::max(a.y_m, b.y_m) >= v.y_min_m && std::min(a.y_m, b.y_m) <= v.y_min_m + v.height_m;
    if (meets) {
      if (run.empty()) run.push_back(a);
      run.push_back(b);
    } else if (!run.empty()) {
      runs.push_back(std::move(run));
      run.clear();
    }
  }
  if (!run.empty()) runs.push_back(std::move(run));
  return runs;
}

// The lane area of a centreline run: the run offset by ±width/2 along the
// (mitred) normals, left side forward and right side back.
std::vector<Point2> LaneArea(const std::vector<Point2>& run, double width_m) {
  std::vector<Point2> pts;  // without repeated points
  for (const Point2& p : run)
    if (pts.empty() || std::hypot(p.x_m - pts.back().x_m, p.y_m - pts.back().y_m) > 1e-9)
      pts.push_back(p);
  if (pts.size() < 2) return {};
  const std::size_t n = pts.size();
  std::vector<Point2> seg_normal(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dx = pts[i + 1].x_m - pts[i].x_m, dy = pts[i + 1].y_m - pts[i].y_m;
    const double len = std::hypot(dx, dy);
    seg_normal[i] = {-dy / len, dx / len};
  }
  std::vector<Point2> left(n), right(n);
  const double half = 0.5 * width_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = seg_normal[i == 0 ? 0 : i - 1], b = seg_normal[i + 1 == n ? n - 2 : i];
    Point2 m{a.x_m + b.x_m, a.y_m + b.y_m};
    const double len = std::hypot(m.x_m, m.y_m);
    if (len < 1e-9)
      m = b;
    else
      m = {m.x_m / len, m.y_m / len};
    const double scale = half / std::max(0.5, m.x_m * b.x_m + m.y_m * b.y_m);  // mitre, capped
    left[i] = {pts[i].x_m + m.x_m * scale, pts[i].y_m + m.y_m * scale};
    right[i] = {pts[i].x_m - m.x_m * scale, pts[i].y_m - m.y_m * scale};
  }
  std::vector<Point2> area = left;
  area.insert(area.end(), right.rbegin(), right.rend());
  return area;
}

// ---------------------------------------------------------------------------
// Drawing.

class FrameWriter {
 public:
  FrameWriter(const Deployment& d, const ReplanFacts& facts, const Frame& frame,
              const RenderOptions& options, std::string id, std::string heading, std::string* out)
      : d_(d),
        r_(d.replans[facts.replan]),
        f_(facts),
        frame_(frame),
        o_(options),
        id_(std::move(id)),
        heading_(std::move(heading)),
        out_(*out),
        ego_(d.ego_index()) {}

  void Write() {
    const ViewRect& v = frame_.view;
    out_ += fmt::format("<clipPath id=\"{}c\"><rect width=\"{}\" height=\"{}\"/></clipPath>\n", id_,
                        SvgNumber(frame_.width_px), SvgNumber(frame_.map_height_px));
    out_ += fmt::format("<g clip-path=\"url(#{}c)\">\n", id_);
    out_ += fmt::format("<rect class=\"bg\" width=\"{}\" height=\"{}\"/>\n",
                        SvgNumber(frame_.width_px), SvgNumber(frame_.map_height_px));
    const ViewRect near = Expanded(v, kRelevanceMarginM);
    for (int j = 0; j < static_cast<int>(d_.agents.size()); ++j)
      if (j != ego_ && AnyInside(HumanPoints(d_, r_, j), near)) humans_.push_back(j);
    Lanes();
    HorizonBoxes();
    Candidates();
    HumanFutures();
    Approaches();
    Boxes();
    EndLabels();
    ScaleBar();
    out_ += "</g>\n";
    Panel();
  }

 private:
  // Index of agent j among the non-ego agents (its colour, stable over frames).
  int ColorIndex(int j) const { return j < ego_ ? j : j - 1; }
  std::string HumanHex(int j) const { return HumanColor(ColorIndex(j)).Hex(); }

  void Path(const std::vector<Point2>& world, std::string_view attrs, bool closed = false) {
    if (world.size() < 2) return;
    out_ += fmt::format("<path d=\"{}\" {}/>\n", SvgPathData(frame_.Px(world), closed), attrs);
  }

  void Lanes() {
    double widest = 0.0;
    for (const Lane& l : d_.map.lanes) widest = std::max(widest, l.width_m);
    const ViewRect reach = Expanded(frame_.view, widest);
    std::vector<std::vector<Point2>> lines;
    for (const Lane& lane : d_.map.lanes) {
      if (lane.centerline.size() == 1) {
        const Point2 c = lane.centerline[0];
        if (!reach.Contains(c)) continue;
        const Point2 p = frame_.Px(c);
        out_ +=
            fmt::format("<circle class=\"ln\" cx=\"{}\" cy=\"{}\" r=\"{}\"/>\n", SvgNumber(p.x_m),
                        SvgNumber(p.y_m), SvgNumber(0.5 * lane.width_m * frame_.ppm));
        continue;
      }
      for (auto& run : VisibleRuns(lane.centerline, reach)) {
        Path(LaneArea(run, lane.width_m), "class=\"ln\"", true);
        lines.push_back(std::move(run));
      }
    }
    for (const auto& line : lines) Path(line, "class=\"cl\"");
  }

  void HorizonBoxes() {
    if (!o_.horizon_boxes) return;
    for (const int j : humans_) {
      const Agent& a = d_.agents[j];
      const int h = LastObservedRow(a, r_);
      if (h < 0) continue;
      Path(BoxCorners(a.rows[r_.step + 1 + h], a.size),
           fmt::format("class=\"hz\" stroke=\"{}\"", HumanHex(j)), true);
    }
  }

  void Candidates() {
    const auto& p = f_.replay.probabilities;
    const double p_max = f_.replay.regret.p_best;
    std::vector<int> order(r_.num_candidates);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[a] < p[b]; });
    for (const int k : order) {
      const double t = p_max > 0 ? p[k] / p_max : 0.0;
      Path(CandidatePoints(d_, r_, k),
           fmt::format("class=\"cd\" stroke=\"{}\"", ProbabilityColor(t).Hex()));
    }
    // The best candidate as a wide band under the executed one, so both stay
    // visible where they run together; dashed over it when they are the same.
    const int exec = f_.replay.regret.executed, best = f_.replay.regret.best;
    if (exec != best) Path(CandidatePoints(d_, r_, best), "class=\"bs\"");
    Path(CandidatePoints(d_, r_, exec), "class=\"ex\"");
    if (exec == best) Path(CandidatePoints(d_, r_, best), "class=\"bs same\"");
  }

  void HumanFutures() {
    for (const int j : humans_) {
      const Agent& a = d_.agents[j];
      const std::string hex = HumanHex(j);
      if (const HumanPrediction* p = PredictionOf(r_, j)) {
        const double p_max = *std::max_element(p->probs.begin(), p->probs.end());
        for (int m = 0; m < p->num_modes; ++m) {
          const double opacity = p_max > 0 ? std::max(0.12, p->probs[m] / p_max) : 1.0;
          Path(ModePoints(a, r_, *p, m),
               fmt::format("class=\"pr\" stroke=\"{}\" opacity=\"{:.2f}\"", hex, opacity));
        }
      }
      for (const auto& run : ObservedRuns(a, r_))
        Path(run, fmt::format("class=\"ob\" stroke=\"{}\"", hex));
    }
  }

  // Where the executed (and the best) candidate comes closest to a human:
  // the ego's box on the candidate and the human's observed box at that row.
  void Approaches() {
    auto draw = [&](const ClosestApproach& c, int k, std::string_view color) {
      if (c.agent < 0 || !(c.gap_m < kShowApproachGapM)) return;
      const Agent& a = d_.agents[c.agent];
      Path(BoxCorners(r_.candidate(k, c.row), d_.agents[ego_].size),
           fmt::format("class=\"gh\" stroke=\"{}\"", color), true);
      Path(BoxCorners(a.rows[r_.step + 1 + c.row], a.size),
           fmt::format("class=\"gh\" stroke=\"{}\"", HumanHex(c.agent)), true);
    };
    draw(f_.executed_approach, f_.replay.regret.executed, kExecutedColor);
    if (f_.replay.regret.best != f_.replay.regret.executed)
      draw(f_.best_approach, f_.replay.regret.best, kBestColor);
  }

  void HeadingTick(const State& s, double length_m) {
    const Point2 c = frame_.Px(s.position());
    const Point2 tip = frame_.Px({s.x_m + 0.5 * length_m * std::cos(s.heading_rad),
                                  s.y_m + 0.5 * length_m * std::sin(s.heading_rad)});
    out_ +=
        fmt::format("<path class=\"hd\" d=\"{}\"/>\n", SvgPathData(std::vector<Point2>{c, tip}));
  }

  // Writes `text` centred on the anchor, at the first of `offsets_px`
  // (vertical, anchor to baseline) where it overlaps no label or box written
  // before in this frame (at the first one when all do). `fill`: the text
  // colour (empty: the default); placed beyond the first two offsets, the
  // label gets a leader line to the anchor in that colour.
  void Label(const Point2& world, std::initializer_list<double> offsets_px, const std::string& text,
             const std::string& fill = "") {
    struct Rect {
      double x0, y0, x1, y1;
    };
    const Point2 p = frame_.Px(world);
    std::size_t chars = 0;  // UTF-8 code points
    for (const char c : text) chars += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
    const double half_w = 0.5 * (6.3 * static_cast<double>(chars) + 4);
    auto rect_at = [&](double dy) {
      return Rect{p.x_m - half_w, p.y_m + dy - 9, p.x_m + half_w, p.y_m + dy + 3};
    };
    auto free = [&](const Rect& r) {
      return std::none_of(labels_.begin(), labels_.end(), [&](const std::array<double, 4>& q) {
        return r.x0 < q[2] && q[0] < r.x1 && r.y0 < q[3] && q[1] < r.y1;
      });
    };
    double dy = *offsets_px.begin();
    std::size_t chosen = 0;
    for (const double candidate : offsets_px) {
      if (free(rect_at(candidate))) {
        dy = candidate;
        break;
      }
      ++chosen;
    }
    if (chosen == offsets_px.size()) chosen = 0;
    const Rect r = rect_at(dy);
    labels_.push_back({r.x0, r.y0, r.x1, r.y1});
    if (chosen >= 2) {
      const Point2 end{p.x_m, dy < 0 ? r.y1 : r.y0};
      out_ +=
          fmt::format("<path class=\"ld\" stroke=\"{}\" d=\"{}\"/>\n",
                      fill.empty() ? "#111111" : fill, SvgPathData(std::vector<Point2>{end, p}));
    }
    out_ += fmt::format("<text class=\"lb\"{} x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                        fill.empty() ? "" : fmt::format(" style=\"fill:{}\"", fill),
                        SvgNumber(p.x_m), SvgNumber(p.y_m + dy), EscapeXml(text));
  }

  // A label above a box, or below it, or further away, wherever it is free.
  void BoxLabel(const State& s, const BoxSize& size, const std::string& text,
                const std::string& fill = "") {
    const double h = HalfScreenHeight(s, size);
    Label(s.position(), {-h - 4, h + 13, -h - 18, h + 27, -h - 32, h + 41}, text, fill);
  }

  // Half the box's vertical extent on screen, px (labels go just above it).
  double HalfScreenHeight(const State& s, const BoxSize& size) const {
    double top = 0.0;
    for (const Point2& c : BoxCorners(s, size)) top = std::max(top, c.y_m - s.y_m);
    return top * frame_.ppm;
  }

  // The box of an agent at the step; labels keep clear of it.
  void Box(const State& s, const BoxSize& size, const std::string& attrs) {
    const std::vector<Point2> corners = BoxCorners(s, size);
    Path(corners, attrs, true);
    HeadingTick(s, size.length_m);
    std::array<double, 4> r{1e300, 1e300, -1e300, -1e300};
    for (const Point2& c : frame_.Px(corners))
      r = {std::min(r[0], c.x_m), std::min(r[1], c.y_m), std::max(r[2], c.x_m),
           std::max(r[3], c.y_m)};
    labels_.push_back(r);
  }

  void Boxes() {
    for (const int j : humans_) {
      const Agent& a = d_.agents[j];
      if (a.ObservedAt(r_.step))
        Box(a.rows[r_.step], a.size, fmt::format("class=\"ag\" fill=\"{}\"", HumanHex(j)));
    }
    const Agent& ego = d_.agents[ego_];
    const State& s = ego.rows[r_.step];
    Box(s, ego.size, "class=\"eg\"");
    // Labels last, over everything: the ego's first.
    BoxLabel(s, ego.size, ego.id == "ego" ? ego.id : ego.id + " (ego)");
    for (const int j : humans_) {
      const Agent& a = d_.agents[j];
      if (!a.ObservedAt(r_.step)) continue;
      std::string text = a.id;
      for (const auto& h : f_.humans)
        if (h.agent == j && h.displacement.errors.ade_m >= kShowAdeM)
          text += fmt::format(" · ADE {:.1f} m", h.displacement.errors.ade_m);
      BoxLabel(a.rows[r_.step], a.size, text, HumanColor(ColorIndex(j)).Darker().Hex());
    }
  }

  // "executed p=…" / "best p=…" at the ends of those candidates.
  void EndLabels() {
    const RegretResult& g = f_.replay.regret;
    const Point2 e = r_.candidate(g.executed, r_.horizon - 1).position();
    if (g.executed == g.best) {
      Label(e, {16, -8, 29, -21}, fmt::format("executed = best, p {}", Sig(g.p_exec, 3)));
      return;
    }
    const Point2 b = r_.candidate(g.best, r_.horizon - 1).position();
    // Put the upper label above, the lower one below, so they never overlap.
    const bool exec_lower = e.y_m < b.y_m;
    const std::initializer_list<double> below{16, 29, -8, -21}, above{-8, -21, 16, 29};
    Label(e, exec_lower ? below : above,
          fmt::format("executed #{}, p {}", g.executed, Sig(g.p_exec, 3)));
    Label(b, exec_lower ? above : below, fmt::format("best #{}, p {}", g.best, Sig(g.p_best, 3)));
  }

  void ScaleBar() {
    double len_m = 10.0;
    if (frame_.ppm * len_m < 40) len_m = 50.0;
    if (frame_.ppm * len_m < 40) len_m = 200.0;
    const double x0 = 12, y = frame_.map_height_px - 12, x1 = x0 + len_m * frame_.ppm;
    out_ += fmt::format(
        "<path class=\"hd\" d=\"M{0} {1}H{2}M{0} {3}V{1}M{2} {3}V{1}\"/>\n"
        "<text class=\"lb\" x=\"{4}\" y=\"{5}\" text-anchor=\"middle\">{6} m</text>\n",
        SvgNumber(x0), SvgNumber(y), SvgNumber(x1), SvgNumber(y - 5), SvgNumber(0.5 * (x0 + x1)),
        SvgNumber(y - 6), len_m);
  }

  std::string ApproachText(const ClosestApproach& c) const {
    if (c.agent < 0) return "no human observed in the horizon";
    return fmt::format("{} gap {:.2f} m at +{:.1f} s{}", d_.agents[c.agent].id, c.gap_m,
                       (c.row + 1) * d_.dt_s, c.gap_m < 0 ? " (overlap)" : "");
  }

  void Panel() {
    const double y0 = frame_.map_height_px;
    out_ += fmt::format("<rect class=\"pn\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n", SvgNumber(y0),
                        SvgNumber(frame_.width_px), SvgNumber(kPanelHeightPx));
    const RegretResult& g = f_.replay.regret;
    const double t_s = static_cast<double>(r_.step) * d_.dt_s;
    std::string title = fmt::format("{} · step {} · t = {:.2f} s · replan {} of {}", d_.scene,
                                    r_.step, t_s, f_.replan + 1, d_.replans.size());
    if (!heading_.empty()) title = heading_ + " · " + title;
    out_ += fmt::format("<text class=\"tt\" x=\"10\" y=\"{}\">{}</text>\n", SvgNumber(y0 + 18),
                        EscapeXml(title));
    std::vector<std::string> lines{
        fmt::format("GRM {}   RM {}   (beta = {}, K = {}, H = {})", Sig(g.grm, 3), Sig(g.rm, 4),
                    o_.beta, r_.num_candidates, r_.horizon),
        fmt::format("executed #{:<3} r_exec {:<10} p_exec {}", g.executed, Sig(g.r_exec, 4),
                    Sig(g.p_exec, 3)),
        fmt::format("best     #{:<3} r_best {:<10} p_best {}", g.best, Sig(g.r_best, 4),
                    Sig(g.p_best, 3)),
        f_.ade ? fmt::format("ADE (most likely mode) {:.2f} m, mean over {} human{}", f_.ade->ade_m,
                             f_.humans.size(), f_.humans.size() == 1 ? "" : "s")
               : std::string("ADE: no predicted human observed in the horizon"),
        "closest, executed: " + ApproachText(f_.executed_approach),
        "closest, best:     " + ApproachText(f_.best_approach),
    };
    for (std::size_t i = 0; i < lines.size(); ++i) {
      out_ += fmt::format("<text class=\"tx\" x=\"10\" y=\"{}\" xml:space=\"preserve\">{}</text>\n",
                          SvgNumber(y0 + 38 + 15.5 * static_cast<double>(i)), EscapeXml(lines[i]));
    }
    Legend(y0);
  }

  void Legend(double y0) {
    const double x = frame_.width_px - 262;
    out_ += fmt::format("<linearGradient id=\"{}g\">", id_);
    for (const auto& [offset, rgb] : ProbabilityColorStops())
      out_ += fmt::format("<stop offset=\"{}\" stop-color=\"{}\"/>", offset, rgb.Hex());
    out_ += "</linearGradient>\n";
    out_ += fmt::format(
        "<text class=\"sm\" x=\"{0}\" y=\"{1}\">candidates: P(a_k) in hindsight</text>\n"
        "<rect x=\"{0}\" y=\"{2}\" width=\"150\" height=\"9\" fill=\"url(#{3}g)\"/>\n"
        "<text class=\"sm\" x=\"{0}\" y=\"{4}\">0</text>\n"
        "<text class=\"sm\" x=\"{5}\" y=\"{4}\" text-anchor=\"end\">{6}</text>\n",
        SvgNumber(x), SvgNumber(y0 + 16), SvgNumber(y0 + 22), id_, SvgNumber(y0 + 43),
        SvgNumber(x + 150), Sig(f_.replay.regret.p_best, 3));
    struct Key {
      std::string attrs, text;
    };
    const std::vector<Key> keys{
        {"class=\"ex\"", "executed"},
        {"class=\"bs\"", "best in hindsight (dashed: = executed)"},
        {"class=\"ob\" stroke=\"#555555\"", "observed human future"},
        {"class=\"pr\" stroke=\"#555555\"", "predicted modes (opacity = P)"},
    };
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const double y = y0 + 60 + 16 * static_cast<double>(i);
      out_ +=
          fmt::format("<path {} d=\"M{} {}h26\"/><text class=\"sm\" x=\"{}\" y=\"{}\">{}</text>\n",
                      keys[i].attrs, SvgNumber(x), SvgNumber(y), SvgNumber(x + 34),
                      SvgNumber(y + 4), EscapeXml(keys[i].text));
    }
  }

  const Deployment& d_;
  const Replan& r_;
  const ReplanFacts& f_;
  const Frame& frame_;
  const RenderOptions& o_;
  std::string id_, heading_;
  std::string& out_;
  int ego_;
  std::vector<int> humans_;                    // non-ego agents drawn, in agents order
  std::vector<std::array<double, 4>> labels_;  // px rectangles of the labels written
};

// The common frame of several replans: every view grown to the largest width
// and height among them, about its own centre.
std::vector<Frame> CommonFrames(const Deployment& d, std::span<const std::size_t> replans,
                                const RenderOptions& o) {
  std::vector<ViewRect> views;
  double w = 0, h = 0;
  for (const std::size_t t : replans) {
    views.push_back(FitView(d, t, o));
    w = std::max(w, views.back().width_m), h = std::max(h, views.back().height_m);
  }
  std::vector<Frame> frames;
  for (const ViewRect& v : views) {
    const ViewRect grown{v.x_min_m - 0.5 * (w - v.width_m), v.y_min_m - 0.5 * (h - v.height_m), w,
                         h};
    frames.emplace_back(grown, o.pixels_per_m);
  }
  return frames;
}

std::string SvgOpen(double width, double height) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\">\n",
      SvgNumber(width), SvgNumber(height));
}

std::string StyleElement() { return fmt::format("<style>{}</style>\n", kSvgStyle); }

void RequireReplans(const Deployment& d, const std::string& origin) {
  if (d.replans.empty()) ThrowInvalid("{}: has no replans: nothing to render", Where(d, origin));
}

// The smallest of 1, 2, 5 x 10^k that is >= v (>= 0.01).
double NiceCeil(double v) {
  double p = 0.01;
  while (true) {
    for (const double m : {1.0, 2.0, 5.0})
      if (m * p >= v) return m * p;
    p *= 10;
  }
}

}  // namespace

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
  CheckReplan(d, replan);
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
  CheckOptions(options);
  CheckReplan(d, replan);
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

std::vector<std::size_t> TopGrmReplans(std::span<const ReplanReplay> replay, int count) {
  std::vector<std::size_t> order(replay.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return replay[a].regret.grm > replay[b].regret.grm;
  });
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(0, count))));
  return order;
}

std::string RenderReplanSvg(const Deployment& d, std::size_t replan, const RenderOptions& options,
                            const std::string& origin) {
  CheckOptions(options);
  CheckReplan(d, replan);
  const std::unique_ptr<Reward> reward = CreateSceneReward(d, origin);
  const ReplanReplay replay =
      ReplayReplan(d, d.replans[replan], *reward, LaneLocator(d.map), ToReplayOptions(options));
  const ReplanFacts facts = DescribeReplan(d, replan, replay);
  const std::size_t one[] = {replan};
  const Frame frame = CommonFrames(d, one, options)[0];
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += SvgOpen(frame.width_px, frame.height_px);
  out += fmt::format(
      "<title>{}</title>\n",
      EscapeXml(fmt::format("hindsight: scene {}, step {}", d.scene, d.replans[replan].step)));
  out += StyleElement();
  FrameWriter(d, facts, frame, options, "s", "", &out).Write();
  out += "</svg>\n";
  return out;
}

std::string RenderStripSvg(const Deployment& d, const RenderOptions& options,
                           const std::string& origin) {
  CheckOptions(options);
  RequireReplans(d, origin);
  const std::vector<ReplanReplay> replay = ReplayScene(d, ToReplayOptions(options), origin);
  const std::vector<std::size_t> top = TopGrmReplans(replay, options.strip_replans);
  const std::vector<Frame> frames = CommonFrames(d, top, options);
  constexpr double kGapPx = 16, kTitlePx = 30;
  double width = 0, height = 0;
  for (const Frame& f : frames) width += f.width_px, height = std::max(height, f.height_px);
  width += kGapPx * static_cast<double>(frames.size() - 1);
  height += kTitlePx;
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += SvgOpen(width, height);
  const std::string title =
      fmt::format("scene {}: the {} replan{} with the highest GRM of {} (beta = {})", d.scene,
                  top.size(), top.size() == 1 ? "" : "s", d.replans.size(), options.beta);
  out += fmt::format("<title>{}</title>\n", EscapeXml("hindsight: " + title));
  out += StyleElement();
  out += fmt::format("<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n", SvgNumber(width),
                     SvgNumber(height));
  out += fmt::format("<text class=\"tt\" x=\"10\" y=\"20\">{}</text>\n", EscapeXml(title));
  double x = 0;
  for (std::size_t i = 0; i < top.size(); ++i) {
    out += fmt::format("<g transform=\"translate({} {})\">\n", SvgNumber(x), SvgNumber(kTitlePx));
    FrameWriter(d, DescribeReplan(d, top[i], replay[top[i]]), frames[i], options,
                fmt::format("r{}", i), fmt::format("GRM rank {}", i + 1), &out)
        .Write();
    out += "</g>\n";
    x += frames[i].width_px + kGapPx;
  }
  out += "</svg>\n";
  return out;
}

std::string RenderSceneHtml(const Deployment& d, const RenderOptions& options,
                            const std::string& origin, std::optional<std::size_t> initial_replan) {
  CheckOptions(options);
  RequireReplans(d, origin);
  if (initial_replan) CheckReplan(d, *initial_replan);
  const std::vector<ReplanReplay> replay = ReplayScene(d, ToReplayOptions(options), origin);
  const std::size_t n = d.replans.size();
  const std::size_t initial = initial_replan ? *initial_replan : TopGrmReplans(replay, 1)[0];
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  const std::vector<Frame> frames = CommonFrames(d, all, options);

  double grm_sum = 0, grm_max = 0;
  for (const auto& r : replay) grm_sum += r.regret.grm, grm_max = std::max(grm_max, r.regret.grm);
  const std::string scene = EscapeXml(d.scene);
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
  out += fmt::format("<title>hindsight: scene {}</title>\n", scene);
  out += "<style>\n";
  out +=
      "body{font-family:sans-serif;margin:16px;color:#111111}"
      "h1{font-size:18px;margin:0 0 4px 0}p{margin:2px 0 8px 0;font-size:13px}"
      "#controls{margin:6px 0}#controls button{margin-right:4px}"
      "#slider{width:420px;vertical-align:middle}#label{font-family:monospace;margin-left:8px}"
      ".frame{display:none}\n";
  out += kSvgStyle;
  out += "\n</style>\n</head>\n<body>\n";
  out += fmt::format("<h1>hindsight: scene {}</h1>\n", scene);
  out += fmt::format("<p>{} replans · GRM mean (AvgReg) {} · worst (WstReg) {} · beta = {}{}</p>\n",
                     n, Sig(grm_sum / static_cast<double>(n), 3), Sig(grm_max, 3), options.beta,
                     origin.empty() ? "" : " · from " + EscapeXml(origin));
  out += fmt::format(
      "<div id=\"controls\"><button id=\"prev\" type=\"button\">previous</button>"
      "<button id=\"play\" type=\"button\">play</button>"
      "<button id=\"next\" type=\"button\">next</button>"
      "<input id=\"slider\" type=\"range\" min=\"0\" max=\"{}\" value=\"{}\"/>"
      "<span id=\"label\"></span></div>\n",
      n - 1, initial);

  // GRM over time.
  constexpr double kW = 820, kH = 150, kL = 56, kR = 16, kT = 12, kB = 30;
  const double t0 = static_cast<double>(d.replans.front().step) * d.dt_s;
  const double t1 = static_cast<double>(d.replans.back().step) * d.dt_s;
  const double y_max = NiceCeil(grm_max);
  auto cx = [&](std::size_t i) {
    const double t = static_cast<double>(d.replans[i].step) * d.dt_s;
    return t1 > t0 ? kL + (t - t0) / (t1 - t0) * (kW - kL - kR) : 0.5 * (kL + kW - kR);
  };
  auto cy = [&](double g) { return kT + (1.0 - g / y_max) * (kH - kT - kB); };
  out += SvgOpen(kW, kH);
  out += "<title>GRM over time: click a point to show its replan</title>\n";
  for (const double g : {0.0, 0.5 * y_max, y_max}) {
    out += fmt::format(
        "<path class=\"gl\" d=\"M{0} {1}H{2}\"/><text class=\"sm\" x=\"{3}\" y=\"{4}\" "
        "text-anchor=\"end\">{5}</text>\n",
        SvgNumber(kL), SvgNumber(cy(g)), SvgNumber(kW - kR), SvgNumber(kL - 6),
        SvgNumber(cy(g) + 4), Sig(g, 3));
  }
  out += fmt::format(
      "<path class=\"ax\" d=\"M{0} {1}V{2}H{3}\"/>\n"
      "<text class=\"sm\" x=\"{0}\" y=\"{4}\">t = {5:.1f} s</text>\n"
      "<text class=\"sm\" x=\"{3}\" y=\"{4}\" text-anchor=\"end\">t = {6:.1f} s</text>\n"
      "<text class=\"sm\" x=\"{7}\" y=\"{4}\" text-anchor=\"middle\">GRM per replan "
      "(click a point)</text>\n",
      SvgNumber(kL), SvgNumber(kT), SvgNumber(kH - kB), SvgNumber(kW - kR), SvgNumber(kH - kB + 18),
      t0, t1, SvgNumber(0.5 * (kL + kW - kR)));
  out += fmt::format("<path id=\"marker\" class=\"ax\" d=\"M{0} {1}V{2}\"/>\n",
                     SvgNumber(cx(initial)), SvgNumber(kT), SvgNumber(kH - kB));
  std::vector<Point2> line;
  for (std::size_t i = 0; i < n; ++i) line.push_back({cx(i), cy(replay[i].regret.grm)});
  if (n >= 2) out += fmt::format("<path class=\"gr\" d=\"{}\"/>\n", SvgPathData(line));
  for (std::size_t i = 0; i < n; ++i) {
    out += fmt::format(
        "<circle class=\"pt{}\" data-frame=\"{}\" cx=\"{}\" cy=\"{}\" r=\"4.5\"><title>step {}, "
        "t = {:.2f} s: GRM {}</title></circle>\n",
        i == initial ? " on" : "", i, SvgNumber(line[i].x_m), SvgNumber(line[i].y_m),
        d.replans[i].step, static_cast<double>(d.replans[i].step) * d.dt_s,
        Sig(replay[i].regret.grm, 3));
  }
  out += "</svg>\n<div id=\"frames\">\n";

  for (std::size_t i = 0; i < n; ++i) {
    const Replan& r = d.replans[i];
    out += fmt::format(
        "<div class=\"frame\" data-label=\"{}\"{}>\n",
        EscapeXml(fmt::format("replan {}/{} · step {} · t = {:.2f} s · GRM {}", i + 1, n, r.step,
                              static_cast<double>(r.step) * d.dt_s, Sig(replay[i].regret.grm, 3))),
        i == initial ? " style=\"display:block\"" : "");
    out += SvgOpen(frames[i].width_px, frames[i].height_px);
    FrameWriter(d, DescribeReplan(d, i, replay[i]), frames[i], options, fmt::format("f{}-", i), "",
                &out)
        .Write();
    out += "</svg>\n</div>\n";
  }
  out += "</div>\n<script>\n//<![CDATA[\n";
  out += fmt::format(
      "(function () {{\n"
      "  var frames = document.querySelectorAll('.frame');\n"
      "  var points = document.querySelectorAll('.pt');\n"
      "  var slider = document.getElementById('slider');\n"
      "  var label = document.getElementById('label');\n"
      "  var marker = document.getElementById('marker');\n"
      "  var play = document.getElementById('play');\n"
      "  var timer = null, current = -1;\n"
      "  function show(i) {{\n"
      "    i = Math.max(0, Math.min(frames.length - 1, i));\n"
      "    if (current >= 0) {{\n"
      "      frames[current].style.display = 'none';\n"
      "      points[current].setAttribute('class', 'pt');\n"
      "    }}\n"
      "    current = i;\n"
      "    frames[i].style.display = 'block';\n"
      "    points[i].setAttribute('class', 'pt on');\n"
      "    slider.value = i;\n"
      "    label.textContent = frames[i].getAttribute('data-label');\n"
      "    var x = points[i].getAttribute('cx');\n"
      "    marker.setAttribute('d', 'M' + x + ' {0}V{1}');\n"
      "  }}\n"
      "  function stop() {{\n"
      "    if (timer !== null) {{ clearInterval(timer); timer = null; play.textContent = 'play'; "
      "}}\n"
      "  }}\n"
      "  play.addEventListener('click', function () {{\n"
      "    if (timer !== null) {{ stop(); return; }}\n"
      "    play.textContent = 'pause';\n"
      "    timer = setInterval(function () {{ show((current + 1) % frames.length); }}, {2});\n"
      "  }});\n"
      "  document.getElementById('prev').addEventListener('click', function () {{ stop(); "
      "show(current - 1); }});\n"
      "  document.getElementById('next').addEventListener('click', function () {{ stop(); "
      "show(current + 1); }});\n"
      "  slider.addEventListener('input', function () {{ stop(); show(Number(slider.value)); }});\n"
      "  for (var k = 0; k < points.length; ++k) {{\n"
      "    points[k].addEventListener('click', (function (j) {{\n"
      "      return function () {{ stop(); show(j); }};\n"
      "    }})(k));\n"
      "  }}\n"
      "  document.addEventListener('keydown', function (e) {{\n"
      "    if (e.key === 'ArrowLeft') {{ stop(); show(current - 1); }}\n"
      "    if (e.key === 'ArrowRight') {{ stop(); show(current + 1); }}\n"
      "  }});\n"
      "  show({3});\n"
      "}})();\n",
      SvgNumber(kT), SvgNumber(kH - kB), options.play_interval_ms, initial);
  out += "//]]>\n</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace hindsight
