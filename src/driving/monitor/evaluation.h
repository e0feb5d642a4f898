// Training and evaluating the runtime monitor (docs/monitor.md): labels from
// hindsight GRM, the ranking measures (AUROC, AUPRC), the lead time of the
// first alarm before a collision, bootstrap intervals over scenes, and the
// same measures for the baselines (TRFD's q, the ADE known at runtime, the
// hindsight ADE as an oracle reference).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "driving/monitor/features.h"
#include "driving/monitor/model.h"

namespace hindsight {

/// Area under the ROC curve of `scores` for the 0 / 1 `labels`: the
/// probability that a random positive scores above a random negative, ties
/// counting one half (the Mann-Whitney statistic, by midranks). NaN when
/// either class is absent. Throws InvalidInput when the sizes differ or a
/// score is NaN (-inf and +inf are scores).
double Auroc(std::span<const double> scores, std::span<const int> labels);

/// Area under the precision-recall curve as average precision: over the
/// distinct scores from high to low (tied scores form one threshold),
/// Σ (recall_t - recall_{t-1}) · precision_t. NaN without positives.
/// Throws as Auroc.
double Auprc(std::span<const double> scores, std::span<const int> labels);

/// The alarm threshold (an alarm is score >= threshold) at which at most a
/// fraction `fpr` of `negative_scores` fire: the highest such that fires
/// floor(fpr · N) of them or fewer (ties are never split; above every
/// score when even one would be too many). Throws InvalidInput when
/// negative_scores is empty or fpr is not in [0, 1].
double AlarmThresholdAtFpr(std::vector<double> negative_scores, double fpr);

/// The scores a monitor is compared with, by name: "monitor" (the model's
/// probability), "trfd_q" (TRFD's q, hindsight), "runtime_ade_m" (the
/// runtime ADE proxy), "hindsight_ade_m" (the oracle ADE). NaN (no value)
/// becomes -inf: ranked below everything.
const std::vector<std::string>& MonitorScoreNames();
/// True for the scores known at planning time (monitor, runtime_ade_m).
bool IsRuntimeScore(const std::string& name);
/// Score `name` of every row of `data` (MonitorScoreNames).
std::vector<double> MonitorScores(const MonitorDataset& data, const MonitorModel& model,
                                  const std::string& name);

/// How `monitor train` labels and fits.
struct MonitorTrainOptions {
  /// A replan is a failure when its GRM > this ([0, 1)). 0.05: about the top
  /// 5 % of the replans of the default simulated suite (docs/monitor.md).
  double grm_threshold = 0.05;
  double alarm_fpr = 0.1;  ///< alarm thresholds: this false-positive rate on training ([0, 1])
  std::vector<std::string> features;  ///< MonitorFeatureNames() subset; empty = all
  LogisticOptions fit;

  /// Empty when valid, else "grm_threshold = 1: must be in [0, 1)" or
  /// "features = x: unknown feature (known: ...)".
  std::string Validate() const;
};

/// The labels of `data`: grm > grm_threshold.
std::vector<int> MonitorLabels(const MonitorDataset& data, double grm_threshold);

/// Fits the monitor on `data` (every replan of it), fixes the alarm
/// thresholds of the monitor and the baselines on it. `beta` is what the
/// data set was built with; `trained_on` names the inputs. Throws
/// InvalidInput for bad options, a data set without any replan with
/// predictions, or labels all of one class.
MonitorModel TrainMonitor(const MonitorDataset& data, const MonitorTrainOptions& options,
                          double beta, const std::string& trained_on);

/// One score's measures on an evaluation set.
struct ScoreEvaluation {
  std::string name;
  bool runtime = false;  ///< known at planning time (else hindsight: a reference)
  double auroc = 0.0, auroc_lo = 0.0, auroc_hi = 0.0;  ///< with bootstrap 95% interval
  double auprc = 0.0, auprc_lo = 0.0, auprc_hi = 0.0;
  double threshold = 0.0;   ///< the alarm threshold fixed on training data
  double recall = 0.0;      ///< failures (replans) that raise an alarm
  double alarm_rate = 0.0;  ///< non-failures that raise one (false-positive rate)
  std::size_t collision_scenes = 0;
  std::size_t warned = 0;      ///< collision scenes with an alarm at or before the collision
  double median_lead_s = 0.0;  ///< over the warned scenes (NaN when none)
  double mean_lead_s = 0.0;
  /// Fraction of the collision-free scenes with any alarm (NaN when none).
  double false_alarm_scenes = 0.0;
};

/// How EvaluateMonitor runs.
struct MonitorEvalOptions {
  int bootstrap = 200;     ///< resamples of the scenes for the intervals (0 = none)
  std::uint64_t seed = 1;  ///< of the resampling
  std::string Validate() const;
};

/// What EvaluateMonitor found.
struct MonitorEvaluation {
  std::string inputs;  ///< what was evaluated
  std::string model;   ///< the model file
  std::size_t scenes = 0, replans = 0, positives = 0, collision_scenes = 0;
  double grm_threshold = 0.0, alarm_fpr = 0.0;
  int bootstrap = 0;
  std::vector<ScoreEvaluation> scores;  ///< MonitorScoreNames() order
  /// (feature, standardised coefficient), largest |coefficient| first.
  std::vector<std::pair<std::string, double>> importances;
};

/// Evaluates `model` and the baselines on `data` (held-out scenes).
MonitorEvaluation EvaluateMonitor(const MonitorDataset& data, const MonitorModel& model,
                                  const MonitorEvalOptions& options);

/// The evaluation as JSON ("hindsight.monitor-eval/1"), and back (for the
/// report; throws InvalidInput naming `source` and the field).
std::string MonitorEvaluationToJson(const MonitorEvaluation& e);
MonitorEvaluation MonitorEvaluationFromJson(const std::string& text, const std::string& source);

}  // namespace hindsight
