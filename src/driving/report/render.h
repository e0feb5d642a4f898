// Pictures of a deployment scene in hindsight (SVG, and an HTML page that
// animates them): the lanes, the agents as oriented boxes, the candidate set
// coloured by its hindsight Luce-Shepard probability P(a_k), the executed and
// the hindsight-best candidate, and each human's observed future against the
// modes the planner predicted for the executed candidate; with a text panel
// of GRM, RM, rewards, probabilities and ADE. What a researcher looks at to
// see *why* a replan has high regret. docs/render.md shows what is drawn.
//
// Output is deterministic: the same scene and options give the same bytes.
// Coordinates are written in pixels with 0.1 px resolution; world +y points
// up in the picture (the SVG y axis is flipped), with equal scale on both axes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/scoring/replay.h"

namespace hindsight {

/// How scenes are drawn.
struct RenderOptions {
  double beta = 1.0;  ///< Luce-Shepard rationality of P(a_k) and GRM (finite, >= 0)
  /// Replay rewards by the float32 kernel (default), float64 or the reference.
  RewardPrecision precision = RewardPrecision::kFloat32;
  /// The view keeps to ego ± view_radius_m (m, > 0): agents farther than this
  /// from the ego do not enlarge the view, and the view is clipped to it
  /// (it may still be wider when the frame's minimum size asks for it).
  double view_radius_m = 60.0;
  double pixels_per_m = 10.0;  ///< scale of the map, px per metre (in [0.5, 100])
  bool horizon_boxes = true;   ///< faint boxes of the humans at their last observed horizon row
  int strip_replans = 3;       ///< replans in a strip (RenderStripSvg), >= 1
  int play_interval_ms = 600;  ///< HTML animation: milliseconds per frame, >= 20
  /// Highlight the replan's responsible agent: the log-based top contributor
  /// of its RM (driving/scoring/attribution.h, what `hindsight explain`
  /// and `score --steps` top_agent name), outlined in red and labelled
  /// with its share; nothing when RM = 0 or the reward is not `tpp`.
  bool explain = false;

  /// Empty when valid, else "view_radius_m = 0: must be > 0".
  std::string Validate() const;
};

/// A world-frame rectangle, metres.
struct ViewRect {
  double x_min_m = 0.0;
  double y_min_m = 0.0;
  double width_m = 0.0;
  double height_m = 0.0;
  bool Contains(const Point2& p) const {
    return p.x_m >= x_min_m && p.x_m <= x_min_m + width_m && p.y_m >= y_min_m &&
           p.y_m <= y_min_m + height_m;
  }
};

/// The closest approach of one ego candidate to the observed humans over its
/// horizon, by the separating-axis gap of the two boxes (geometry/box.h, the
/// distance of the `tpp` collision term).
struct ClosestApproach {
  int agent = -1;  ///< index into Deployment::agents; -1 when no human is observed in the horizon
  int row = -1;    ///< horizon row h of the candidate (the state at step + h + 1)
  double gap_m = std::numeric_limits<double>::infinity();  ///< < 0: the boxes overlap
};

/// ClosestApproach of candidate `k` of replan `r` against every non-ego
/// agent's observed rows (ties to the earlier row, then the lower agent).
/// Preconditions: `d` valid, `r` one of its replans, 0 <= k < K.
ClosestApproach FindClosestApproach(const Deployment& d, const Replan& r, int k);

/// Everything a frame shows about one replan, besides the geometry.
struct ReplanFacts {
  std::size_t replan = 0;  ///< index into Deployment::replans
  ReplanReplay replay;     ///< rewards, P(a_k), GRM, RM, executed and best index
  /// Per human with predictions and an observed row in the horizon
  /// (HumanDisplacements with k = 1: ADE of the most likely mode).
  std::vector<HumanReplanDisplacement> humans;
  std::optional<DisplacementErrors> ade;  ///< their mean; nullopt when none
  ClosestApproach executed_approach;      ///< of the executed candidate
  ClosestApproach best_approach;          ///< of the hindsight-best candidate
};

/// The facts of replan `replan` given its replay (ReplayScene). Throws
/// InvalidInput when `replan` is out of range.
ReplanFacts DescribeReplan(const Deployment& d, std::size_t replan, const ReplanReplay& replay);

/// The part of the world a frame of replan `replan` shows: the bounding box
/// of the ego's box, its candidates and the humans (box, observed future,
/// predicted modes) within view_radius_m of the ego, clipped to ego ±
/// view_radius_m, with a 4 m margin, grown symmetrically to the frame's
/// minimum size (width: what the text panel needs at pixels_per_m; height
/// 28 m). Throws InvalidInput when `replan` is out of range or options are
/// invalid.
ViewRect FitView(const Deployment& d, std::size_t replan, const RenderOptions& options);

/// Index of the replan at simulation step `step`, or nullopt.
std::optional<std::size_t> FindReplanAtStep(const Deployment& d, std::int64_t step);

/// The `count` replan steps nearest to `step` (by |difference|, ties to the
/// earlier step), in ascending order; fewer when the scene has fewer replans.
std::vector<std::int64_t> NearestReplanSteps(const Deployment& d, std::int64_t step, int count);

/// One replan as a standalone SVG document: the map fitted by FitView above a
/// text panel (scene, step, time, GRM, RM, r_exec, r_best, p_exec, p_best,
/// ADE, closest approaches) and a legend of the colour scale. `origin` (the
/// scene's file, may be empty) prefixes error messages. Throws InvalidInput
/// for invalid options, a `replan` out of range or an unregistered reward.
std::string RenderReplanSvg(const Deployment& d, std::size_t replan, const RenderOptions& options,
                            const std::string& origin = "");

/// The options.strip_replans replans with the highest GRM (TopGrmReplans,
/// driving/scoring/scene_grm.h),
/// side by side in one SVG document, the highest first, all at the same scale
/// and view size. Throws as RenderReplanSvg, and InvalidInput when the scene
/// has no replans.
std::string RenderStripSvg(const Deployment& d, const RenderOptions& options,
                           const std::string& origin = "");

/// A self-contained HTML page (no external resources, plain inline
/// JavaScript) with every replan as an SVG frame, a slider, play / previous /
/// next buttons (and the arrow keys), and a chart of GRM over time whose
/// points jump to their frame. Opens at `initial_replan`, or by default at
/// the highest-GRM replan. The page is also well-formed XML. Throws as
/// RenderStripSvg, and InvalidInput when `initial_replan` is out of range.
std::string RenderSceneHtml(const Deployment& d, const RenderOptions& options,
                            const std::string& origin = "",
                            std::optional<std::size_t> initial_replan = std::nullopt);

}  // namespace hindsight
