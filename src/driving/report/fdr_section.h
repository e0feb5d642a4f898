// The calibrated failure set as a section of the report page
// (driving/report/dataset_report.h; `hindsight report --fdr PVALUES.csv`):
// what `mine --reference --fdr --pvalues` selected (q, m, n_ref, how many
// flagged and the score threshold that implies) next to the report's top-N
// set by GRM: one table of every scene in either set with its score,
// conformal p-value, BH-adjusted p-value and which set holds it
// [fdr, fdr-table]. docs/fdr.md explains the method.
#pragma once

#include <map>
#include <string>

#include "driving/io/fdr_file.h"
#include "metrics/failure_sets.h"
#include "metrics/score_table.h"

namespace hindsight {

/// The section's HTML. `top` is the report's failure set (MineTable over
/// `scores`); `scene_pages` maps scene ids to their page links (a scene
/// without one is listed without a link). Scenes of `fdr` that are not in
/// `scores` are counted in a warning (was it mined from another table?).
std::string RenderFdrSection(const FdrFile& fdr, const std::string& fdr_path,
                             const ScoreTable& scores, const MineResult& top,
                             const std::map<std::string, std::string>& scene_pages);

}  // namespace hindsight
