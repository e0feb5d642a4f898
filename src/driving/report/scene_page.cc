// The pages of a scene: one replan as an SVG, the strip of the highest-GRM
// replans, and the self-contained HTML page that animates every replan.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "driving/report/render.h"
#include "driving/report/render_internal.h"
#include "driving/scoring/scene_grm.h"
#include "report/svg.h"

namespace hindsight {
namespace {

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

std::string RenderReplanSvg(const Deployment& d, std::size_t replan, const RenderOptions& options,
                            const std::string& origin) {
  CheckRenderOptions(options);
  CheckReplanIndex(d, replan);
  const std::unique_ptr<Reward> reward = CreateSceneReward(d, origin);
  const ReplanReplay replay =
      ReplayReplan(d, d.replans[replan], *reward, LaneLocator(d.map), ToReplayOptions(options));
  const ReplanFacts facts = DescribeReplan(d, replan, replay);
  const std::size_t one[] = {replan};
  const RenderFrame frame = CommonFrames(d, one, options)[0];
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += SvgOpen(frame.width_px, frame.height_px);
  out += fmt::format(
      "<title>{}</title>\n",
      EscapeXml(fmt::format("hindsight: scene {}, step {}", d.scene, d.replans[replan].step)));
  out += StyleElement();
  WriteFrame(d, facts, frame, options, "s", "", &out);
  out += "</svg>\n";
  return out;
}

std::string RenderStripSvg(const Deployment& d, const RenderOptions& options,
                           const std::string& origin) {
  CheckRenderOptions(options);
  RequireReplans(d, origin);
  const std::vector<ReplanReplay> replay = ReplayScene(d, ToReplayOptions(options), origin);
  const std::vector<std::size_t> top = TopGrmReplans(replay, options.strip_replans);
  const std::vector<RenderFrame> frames = CommonFrames(d, top, options);
  constexpr double kGapPx = 16, kTitlePx = 30;
  double width = 0, height = 0;
  for (const RenderFrame& f : frames) width += f.width_px, height = std::max(height, f.height_px);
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
    WriteFrame(d, DescribeReplan(d, top[i], replay[top[i]]), frames[i], options,
               fmt::format("r{}", i), fmt::format("GRM rank {}", i + 1), &out);
    out += "</g>\n";
    x += frames[i].width_px + kGapPx;
  }
  out += "</svg>\n";
  return out;
}

std::string RenderSceneHtml(const Deployment& d, const RenderOptions& options,
                            const std::string& origin, std::optional<std::size_t> initial_replan) {
  CheckRenderOptions(options);
  RequireReplans(d, origin);
  if (initial_replan) CheckReplanIndex(d, *initial_replan);
  const std::vector<ReplanReplay> replay = ReplayScene(d, ToReplayOptions(options), origin);
  const std::size_t n = d.replans.size();
  const std::size_t initial = initial_replan ? *initial_replan : TopGrmReplans(replay, 1)[0];
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  const std::vector<RenderFrame> frames = CommonFrames(d, all, options);

  const StepAggregate grm = SummarizeGrm(replay);  // n >= 1 replans: both finite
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
                     n, PanelNumber(grm.avg, 3), PanelNumber(grm.wst, 3), options.beta,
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
  const double y_max = NiceCeil(grm.wst);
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
        SvgNumber(cy(g) + 4), PanelNumber(g, 3));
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
        PanelNumber(replay[i].regret.grm, 3));
  }
  out += "</svg>\n<div id=\"frames\">\n";

  for (std::size_t i = 0; i < n; ++i) {
    const Replan& r = d.replans[i];
    out += fmt::format("<div class=\"frame\" data-label=\"{}\"{}>\n",
                       EscapeXml(fmt::format("replan {}/{} · step {} · t = {:.2f} s · GRM {}",
                                             i + 1, n, r.step, static_cast<double>(r.step) * d.dt_s,
                                             PanelNumber(replay[i].regret.grm, 3))),
                       i == initial ? " style=\"display:block\"" : "");
    out += SvgOpen(frames[i].width_px, frames[i].height_px);
    WriteFrame(d, DescribeReplan(d, i, replay[i]), frames[i], options, fmt::format("f{}-", i), "",
               &out);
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
