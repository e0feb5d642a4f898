// Internal to the driving pages: what the replan renders (render.h) share
// across their files: the frame of one replan (its view and its PixelFrame,
// report/canvas.h), the points of a scene that a frame shows, the frame
// writer and the SVG preamble. World metres, picture pixels (y down).
//   replan_view.cc  options, closest approaches, replan facts, FitView, frames
//   frame_writer.cc one replan's frame: lanes, candidates, humans, labels, panel
//   scene_page.cc   the standalone SVGs and the animated HTML page
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/report/render.h"
#include "driving/scoring/replay.h"
#include "report/canvas.h"

namespace hindsight {

inline constexpr double kMarginM = 4.0;            // around the fitted content
inline constexpr double kMinViewHeightM = 28.0;    // a frame shows at least this much road across
inline constexpr double kMinFrameWidthPx = 820.0;  // what the text panel and legend need
inline constexpr double kPanelHeightPx = 132.0;    // text panel under the map
inline constexpr double kRelevanceMarginM = 10.0;  // agents this close to the view are drawn
inline constexpr double kShowApproachGapM = 3.0;   // closest approaches nearer than this are drawn
inline constexpr double kShowAdeM = 0.1;  // humans predicted at least this badly show their ADE

inline constexpr std::string_view kExecutedColor = "#1452c8";
inline constexpr std::string_view kBestColor = "#11923a";

// Throws InvalidInput "render options: ..." for invalid options.
void CheckRenderOptions(const RenderOptions& options);
// Throws InvalidInput when `replan` is out of range.
void CheckReplanIndex(const Deployment& d, std::size_t replan);
// The error message prefix of a scene from `origin`.
std::string SceneWhere(const Deployment& d, const std::string& origin);
ReplayOptions ToReplayOptions(const RenderOptions& o);
// Number formats of the text panel.
std::string PanelNumber(double v, int digits);
// Throws InvalidInput when the scene has no replans.
void RequireReplans(const Deployment& d, const std::string& origin);

// The geometry of one frame: a world rectangle drawn at pixels_per_m, y up;
// its map is width_px x map_height_px with the text panel below it.
struct RenderFrame {
  RenderFrame(const ViewRect& v, double pixels_per_m);

  ViewRect view;
  PixelFrame canvas;  ///< the view's top-left corner at pixel (0, 0)
  double width_px = 0.0, map_height_px = 0.0, height_px = 0.0;
};

// The common frame of several replans: every view grown to the largest width
// and height among them, about its own centre.
std::vector<RenderFrame> CommonFrames(const Deployment& d, std::span<const std::size_t> replans,
                                      const RenderOptions& o);

// The points of a scene a frame shows (world metres).
std::vector<Point2> BoxCorners(const State& s, const BoxSize& size);
ViewRect Expanded(const ViewRect& v, double by_m);
// One contiguous observed stretch of an agent's future, as world points;
// starts at the agent's state at the step when that is observed and the
// first horizon row is too.
std::vector<std::vector<Point2>> ObservedRuns(const Agent& a, const Replan& r);
// The last observed row of the horizon, or -1.
int LastObservedRow(const Agent& a, const Replan& r);
const HumanPrediction* PredictionOf(const Replan& r, int agent);
// Mode m of a prediction as world points, from the agent's state at the step
// when observed.
std::vector<Point2> ModePoints(const Agent& a, const Replan& r, const HumanPrediction& p, int m);
// Candidate k as world points, from the ego's state at the step.
std::vector<Point2> CandidatePoints(const Deployment& d, const Replan& r, int k);
// Every point of a human that should be in view: box at the step, observed
// future, predicted modes.
std::vector<Point2> HumanPoints(const Deployment& d, const Replan& r, int j);
bool AnyInside(const std::vector<Point2>& pts, const ViewRect& v);

// The <svg> start tag of a width x height px document.
std::string SvgOpen(double width, double height);
// The <style> element every frame's classes need.
std::string StyleElement();
// The frame's CSS (also inlined into the HTML page).
extern const std::string_view kSvgStyle;

// Writes the frame of one replan to *out: the clipped map and the text panel
// below it. `id` prefixes the frame's element ids (unique in a document),
// `heading` (may be empty) prefixes its title.
void WriteFrame(const Deployment& d, const ReplanFacts& facts, const RenderFrame& frame,
                const RenderOptions& options, std::string id, std::string heading,
                std::string* out);

}  // namespace hindsight
