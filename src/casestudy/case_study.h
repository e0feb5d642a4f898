// `hindsight casestudy`: the paper's central experiment (its §6) in one call.
// Deploy a base predictor closed loop on a suite, score it, mine the
// high-regret scenes, hold out a stratified evaluation set, fine-tune copies
// of the predictor on the sets the protocol names (protocol.h), re-deploy
// every model on the held-out scenes with traffic replicates, measure open-
// and closed-loop errors, and write the tables (summary.h) with the paper's
// numbers beside ours, and the report page. docs/casestudy.md describes every step and file.
//
// Resumable: every artefact lives under `dir` and is reused when present
// (stores keep their scenes, models and open-loop results are files written
// whole); a killed run loses at most the jobs in flight.
//   dir/options.json          the options; a resumed run must give the same
//   dir/deploy.db             the base deployment (hindsight.store/1)
//   dir/scores.csv            its score table (with closed-loop columns)
//   dir/split.json            held-out high / low, the pool, the fine-tuning sets
//   dir/models/<model>.pt     fine-tuned checkpoints ("high-s2.pt", ...)
//   dir/redeploy/<model>-r<R>.db   re-deployments on the held-out scenes
//   dir/openloop/<model>.json open-loop errors per split
//   dir/tables.json, dir/tables.md   the results, and the rows they come from
//   dir/report.html, dir/renders/     the page over the base deployment with the
//                             tables (driving/report/dataset_report.h), its failure scenes' pages
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "casestudy/protocol.h"
#include "casestudy/summary.h"

namespace hindsight::casestudy {

/// How the deployment's tail looked before any fine-tuning (the issue's
/// check that there are enough failures to learn from).
struct Tail {
  int scenes = 0;
  int with_collision = 0;   ///< scenes with a frame in collision
  int grm_above = 0;        ///< scenes with AvgReg above the threshold
  int either = 0;           ///< the union
  double threshold = 0.01;  ///< the GRM threshold
};

/// Wall time of each stage (s) and how many jobs ran now vs were reused.
struct StageTime {
  std::string stage;
  double seconds = 0.0;
  int ran = 0;
  int reused = 0;
};

struct CaseStudyResult {
  Tail tail;
  std::string unfreeze;             ///< the groups that trained
  double trainable_fraction = 0.0;  ///< their share of the parameters
  std::vector<FineTuneJob> jobs;
  std::vector<SceneRow> rows;
  std::vector<OpenLoopRow> open_loop;
  Tables tables;
  std::vector<StageTime> stages;
  std::string tables_json;  ///< path of the written tables.json
  std::string report_html;  ///< path of the written report.html
};

/// Runs (or resumes) the case study of `base_model` (a hindsight.predictor/1
/// checkpoint) in `dir` (created when missing). Progress lines go to `log`
/// (nullptr = none). Throws InvalidInput for bad options, a base model that
/// is not a checkpoint, or a `dir` made with other options; IoError when a
/// file cannot be written.
CaseStudyResult RunCaseStudy(const std::string& base_model, const std::string& dir,
                             const CaseStudyOptions& options, std::FILE* log = stderr);

/// The tail of a deployment store and its score table: scenes with a
/// collision frame (closed-loop measure frames_in_collision > 0) or with
/// grm_avg > threshold.
Tail MeasureTail(const std::string& store, const std::string& scores_csv, double threshold);

}  // namespace hindsight::casestudy
