// The social-navigation figure (like Figure 3 of "Not All Errors Are Made
// Equal", CoRL 2024): one panel per deployment, side by side, each with
//   - a title: the kind and case (or id), δ, g^R, GRM avg and worst, the
//     predicted and the actual human goal, the minimum distance, close
//     proximity and the out-of-support flag;
//   - the scene (socialnav/world/world.h frame): the robot's and the human's start,
//     the two robot goals (g^R filled, the backup hollow) and the three human
//     goals;
//   - the planner's samples, thin and faint: each sample's robot path (solid)
//     and human path (dashed), coloured by the human goal the sample's human
//     goes to (left purple, straight olive, right orange);
//   - the executed robot plan (bold blue) and the observed human trajectory
//     (bold, near black), with their positions at each step;
//   - the closest approach: a line between the two agents at the time of the
//     minimum distance, red with a ring of the proximity radius when they
//     come into close proximity;
//   - a bar chart of GRM_t per step (probability 0..1, or nats for the
//     log-density likelihood), out-of-support steps hatched grey.
// Output is deterministic: the same inputs give the same bytes (coordinates
// at 0.1 px, report/svg.h). World +y points up in the picture.
#pragma once

#include <span>
#include <string>

#include "socialnav/study/format.h"
#include "socialnav/study/scoring.h"

namespace hindsight::socialnav::study {

/// How the figure is drawn.
struct SocialNavFigureOptions {
  /// Scale of the scene, px per metre; in [10, 200].
  double pixels_per_m = 48.0;
  /// How many of each panel's samples are drawn (the first ones), >= 0; all
  /// by default (the paper draws all 250).
  int max_samples_drawn = 1000;

  /// Empty when valid, else "pixels_per_m = 5: must be in [10, 200]".
  std::string Validate() const;
};

/// One panel: a deployment and its replayed, scored samples.
struct SocialNavPanel {
  const socialnav::study::SocialNavDeployment* deployment = nullptr;  ///< valid, not null
  const socialnav::study::DeploymentScore* score = nullptr;  ///< ScoreDeployment of it, not null
  /// The GRM is in nats (the log-density likelihood), not a probability.
  bool grm_in_nats = false;
};

/// The panels side by side in one SVG document. Throws InvalidInput when
/// `panels` is empty or has a null entry, when a panel's samples or regret do
/// not have the deployment's horizon, or when `options` are invalid.
std::string RenderSocialNavSvg(std::span<const SocialNavPanel> panels,
                               const SocialNavFigureOptions& options = {});

}  // namespace hindsight::socialnav::study
