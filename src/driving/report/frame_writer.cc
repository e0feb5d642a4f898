// One replan's frame (docs/render.md shows what is drawn): the lanes clipped
// to the view, the candidates coloured by P(a_k), the executed and the best,
// the humans' observed and predicted futures, closest approaches, boxes and
// labels, and the text panel with its legend.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "driving/report/render_internal.h"
#include "driving/scoring/attribution.h"
#include "report/canvas.h"
#include "report/svg.h"

namespace hindsight {

// Styles shared by every frame (classes keep the elements short).
const std::string_view kSvgStyle =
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
    ".rs{fill:none;stroke:#d01c1c;stroke-width:4;stroke-opacity:0.85}"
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

namespace {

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

class FrameWriter {
 public:
  FrameWriter(const Deployment& d, const ReplanFacts& facts, const RenderFrame& frame,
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
    if (o_.explain) {
      const auto reward = CreateSceneReward(d_);
      if (IsDecomposable(*reward))
        std::tie(responsible_, responsible_share_) =
            TopContributor(d_, r_, *reward, LaneLocator(d_.map), f_.replay.regret);
    }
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
    out_ += SvgPath("", frame_.canvas.Px(world), closed, attrs);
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
        out_ += SvgCircle("class=\"ln\"", frame_.canvas.Px(c),
                          0.5 * lane.width_m * frame_.canvas.px_per_m);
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
    const Point2 c = frame_.canvas.Px(s.position());
    const Point2 tip = frame_.canvas.Px({s.x_m + 0.5 * length_m * std::cos(s.heading_rad),
                                         s.y_m + 0.5 * length_m * std::sin(s.heading_rad)});
    out_ += SvgPath("class=\"hd\"", std::vector<Point2>{c, tip});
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
    const Point2 p = frame_.canvas.Px(world);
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
      out_ += SvgPath(fmt::format("class=\"ld\" stroke=\"{}\"", fill.empty() ? "#111111" : fill),
                      std::vector<Point2>{end, p});
    }
    out_ +=
        SvgText(fill.empty() ? "class=\"lb\"" : fmt::format("class=\"lb\" style=\"fill:{}\"", fill),
                {p.x_m, p.y_m + dy}, text, "middle");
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
    return top * frame_.canvas.px_per_m;
  }

  // The box of an agent at the step; labels keep clear of it.
  void Box(const State& s, const BoxSize& size, const std::string& attrs) {
    const std::vector<Point2> corners = BoxCorners(s, size);
    Path(corners, attrs, true);
    HeadingTick(s, size.length_m);
    std::array<double, 4> r{1e300, 1e300, -1e300, -1e300};
    for (const Point2& c : frame_.canvas.Px(corners))
      r = {std::min(r[0], c.x_m), std::min(r[1], c.y_m), std::max(r[2], c.x_m),
           std::max(r[3], c.y_m)};
    labels_.push_back(r);
  }

  void Boxes() {
    for (const int j : humans_) {
      const Agent& a = d_.agents[j];
      if (a.ObservedAt(r_.step))
        Box(a.rows[r_.step], a.size, fmt::format("class=\"ag\" fill=\"{}\"", HumanHex(j)));
      if (j == responsible_ && a.ObservedAt(r_.step))
        Path(BoxCorners(a.rows[r_.step], {a.size.length_m + 1.2, a.size.width_m + 1.2}),
             "class=\"rs\"", true);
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
      if (j == responsible_)
        text += fmt::format(" · responsible: {:.0f}% of RM", 100 * responsible_share_);
      BoxLabel(a.rows[r_.step], a.size, text, HumanColor(ColorIndex(j)).Darker().Hex());
    }
  }

  // "executed p=…" / "best p=…" at the ends of those candidates.
  void EndLabels() {
    const RegretResult& g = f_.replay.regret;
    const Point2 e = r_.candidate(g.executed, r_.horizon - 1).position();
    if (g.executed == g.best) {
      Label(e, {16, -8, 29, -21}, fmt::format("executed = best, p {}", PanelNumber(g.p_exec, 3)));
      return;
    }
    const Point2 b = r_.candidate(g.best, r_.horizon - 1).position();
    // Put the upper label above, the lower one below, so they never overlap.
    const bool exec_lower = e.y_m < b.y_m;
    const std::initializer_list<double> below{16, 29, -8, -21}, above{-8, -21, 16, 29};
    Label(e, exec_lower ? below : above,
          fmt::format("executed #{}, p {}", g.executed, PanelNumber(g.p_exec, 3)));
    Label(b, exec_lower ? above : below,
          fmt::format("best #{}, p {}", g.best, PanelNumber(g.p_best, 3)));
  }

  void ScaleBar() {
    double len_m = 10.0;
    const double ppm = frame_.canvas.px_per_m;
    if (ppm * len_m < 40) len_m = 50.0;
    if (ppm * len_m < 40) len_m = 200.0;
    const double x0 = 12, y = frame_.map_height_px - 12, x1 = x0 + len_m * ppm;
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
        fmt::format("GRM {}   RM {}   (beta = {}, K = {}, H = {})", PanelNumber(g.grm, 3),
                    PanelNumber(g.rm, 4), o_.beta, r_.num_candidates, r_.horizon),
        fmt::format("executed #{:<3} r_exec {:<10} p_exec {}", g.executed, PanelNumber(g.r_exec, 4),
                    PanelNumber(g.p_exec, 3)),
        fmt::format("best     #{:<3} r_best {:<10} p_best {}", g.best, PanelNumber(g.r_best, 4),
                    PanelNumber(g.p_best, 3)),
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
        SvgNumber(x + 150), PanelNumber(f_.replay.regret.p_best, 3));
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
  const RenderFrame& frame_;
  const RenderOptions& o_;
  std::string id_, heading_;
  std::string& out_;
  int ego_;
  std::vector<int> humans_;                    // non-ego agents drawn, in agents order
  int responsible_ = -1;                       // options.explain: the top contributor, or -1
  double responsible_share_ = 0.0;             // its share of RM
  std::vector<std::array<double, 4>> labels_;  // px rectangles of the labels written
};

}  // namespace

std::string SvgOpen(double width, double height) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\">\n",
      SvgNumber(width), SvgNumber(height));
}

std::string StyleElement() { return fmt::format("<style>{}</style>\n", kSvgStyle); }

void WriteFrame(const Deployment& d, const ReplanFacts& facts, const RenderFrame& frame,
                const RenderOptions& options, std::string id, std::string heading,
                std::string* out) {
  FrameWriter(d, facts, frame, options, std::move(id), std::move(heading), out).Write();
}

}  // namespace hindsight
