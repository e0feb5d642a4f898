// The perception study's figure: one SVG of the four deployments (panels in
// world metres scaled to pixels on report/canvas.h's frame).
#pragma once

#include <string>

#include "perception/study.h"

namespace hindsight::perception {

/// How the study's figure is drawn.
struct PerceptionFigureOptions {
  /// Samples drawn per set (truth, reading) and panel: the first ones, in
  /// sample order; >= 0 (0 draws none, the mean and world only).
  int max_drawn_samples = 100;
  /// Scale of each panel's map, px per metre; in [10, 400].
  double pixels_per_m = 90.0;
  /// Empty when valid, else the field, its value and the rule.
  std::string Validate() const;
};

/// The study as one SVG document: a 2 × 2 grid of panels, rows obstacle
/// present / absent, columns sensor right / wrong. Each panel draws the
/// world (start, g_1, g_2 with their goal tolerance, the obstacle filled when
/// present and dashed when absent), the paths of the samples under the truth
/// (thin, faint green) and under the reading (thin, faint orange), the
/// executed mean path (bold blue; a red mark and the robot's disc at its
/// closest approach when it collides), GRM avg / worst in its title, the
/// bits, the outcome, and a bar strip of GRM_t per step. Deterministic: the
/// same result and options give the same bytes. Throws InvalidInput when
/// `options` fails Validate or `result` does not hold the four conditions.
std::string RenderPerceptionFigure(const PerceptionStudyResult& result,
                                   const PerceptionFigureOptions& options = {});

}  // namespace hindsight::perception
