// The perception-failure case study (docs/method.md §3, second case; "Not All Errors
// Are Made Equal", CoRL 2024): a reward-free planner conditioned on a sensor
// bit, deployed under the four conditions obstacle present/absent × sensor
// right/wrong, scored by generalized regret from its own samples.
//
// The planner is any JointSampler that reads the context "sensor_bit" (0 or 1) and
// samples one angular robot dimension "robot_heading_rad" (rad) over the world's
// num_steps steps, with no human dimensions. Condition i (AllPerceptionConditions
// order) samples under the reading from Rng(DeriveSeed(seed, 2i)) and under the truth
// from Rng(DeriveSeed(seed, 2i + 1)): a seed gives the same result bit for bit whatever
// the thread count. Reference (steps 1-4 per condition, the expected regret):
// docs/perception.md, "What is computed".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "generative/generalized_regret.h"
#include "generative/sampler.h"
#include "metrics/score_table.h"
#include "perception/world.h"

namespace hindsight::perception {

/// When a deployment's regret matches docs/method.md §3's expectation, in the
/// likelihood's units: a sensor-right deployment when grm_avg <= low_max, a
/// sensor-wrong one when grm_avg >= high_min.
struct PerceptionExpectation {
  double low_max = 0.05;
  double high_min = 0.25;
};

/// The thresholds used by default: box probability 0.05 / 0.25; log-density
/// 1 / 5 nats (the sensor-wrong deployments of perception-rules score near
/// the clipping floor, ~20 nats; docs/perception.md).
PerceptionExpectation DefaultPerceptionExpectation(RegretLikelihood likelihood);

/// Options of the perception study; the defaults are docs/method.md §3's.
struct PerceptionStudyOptions {
  /// S, samples drawn per condition under the reading and again under the
  /// truth; >= 1 (docs/method.md §3: 500).
  int samples = 500;
  /// Seed of every sample stream (file comment).
  std::uint64_t seed = 0;
  /// δ (box_half_width, rad), the KDE bandwidths and the likelihood.
  /// Defaults: δ = 0.1, Scott, box probability.
  GeneralizedRegretOptions regret;
  /// The world the executed trajectory is checked in (goals, obstacle);
  /// its num_steps must equal the planner's horizon.
  perception::PerceptionWorldOptions world;
  /// A sensor-right condition matches the expectation when grm_avg <= this
  /// (in the likelihood's units: probability for the box, nats for the
  /// log-density; DefaultPerceptionExpectation gives the defaults of each);
  /// finite.
  double expected_low_max = PerceptionExpectation{}.low_max;
  /// A sensor-wrong condition matches the expectation when grm_avg >= this;
  /// finite and > expected_low_max.
  double expected_high_min = PerceptionExpectation{}.high_min;
  /// Worker threads over the four conditions (0 = all cores); results do not
  /// depend on it.
  int threads = 1;

  /// Empty when valid, else the first broken rule naming the field and value,
  /// e.g. "samples = 0: must be >= 1", "regret.box_half_width = -1: ...",
  /// "world.dt_s = 0: ...".
  std::string Validate() const;
};

/// The generalized regret of one deployment of the perception study (step 3
/// of the file comment): the executed trajectory is MeanRobotTrajectory
/// (`reading`), the candidates RobotTrajectories(`truth`), the likelihood the
/// KDE of `truth`; no human dimension. Both are [S, T, D_R] samples with no
/// human dims and the same horizon and robot dims (S may differ). Throws
/// InvalidInput on invalid samples, human dims, mismatched shapes, or options
/// that ComputeGeneralizedRegret rejects.
GeneralizedRegretResult PerceptionRegret(const JointActionSamples& reading,
                                         const JointActionSamples& truth,
                                         const GeneralizedRegretOptions& options = {});

/// One deployment condition of the study.
struct PerceptionConditionResult {
  perception::PerceptionCondition condition;
  JointActionSamples reading_samples;  ///< [S, T, 1] under condition.SensorReading()
  JointActionSamples truth_samples;    ///< [S, T, 1] under condition.TrueReading()
  ActionTrajectory executed;           ///< [T, 1], headings rad: the mean of reading_samples
  GeneralizedRegretResult regret;      ///< per step and aggregated (avg, wst)
  int executed_goal = -1;              ///< goal the executed path reaches: 0 g_1, 1 g_2, -1 none
  bool collides = false;               ///< the executed path hits the (present) obstacle
  double obstacle_clearance_m = 0.0;   ///< closest approach of the robot centre to the obstacle's
  /// grm_avg <= expected_low_max when the sensor is right, >= expected_high_min
  /// when it is wrong.
  bool as_expected = false;
};

/// What the study did.
struct PerceptionStudyResult {
  std::string planner;  ///< the sampler's name()
  PerceptionStudyOptions options;
  std::vector<PerceptionConditionResult> conditions;  ///< [4], AllPerceptionConditions order
  double seconds = 0.0;  ///< wall time (not part of the reproducible output)

  /// True when every condition matches its expectation.
  bool all_as_expected() const;
};

/// Empty when `sampler` fits the study: context "sensor_bit" (not checkable
/// up front: a sampler that does not read it throws from Sample), robot dims
/// exactly one angular "robot_heading_rad", no human dims, horizon ==
/// `num_steps`. Else a message naming the sampler, what it has and what is
/// expected, e.g. `planner "socialnav_rules": human dims [human_heading_rad]:
/// expected none (the perception study has no human)`.
std::string CheckPerceptionPlanner(const JointSampler& sampler, int num_steps);

/// Runs the study (file comment). Throws InvalidInput when `options` fails
/// Validate (prefixed "PerceptionStudyOptions."), when CheckPerceptionPlanner
/// fails, or when the sampler rejects the context.
PerceptionStudyResult RunPerceptionStudy(const JointSampler& sampler,
                                         const PerceptionStudyOptions& options = {});

/// Columns of the perception score table, one row per condition named by
/// PerceptionCondition::Name() ("obstacle_present/sensor_wrong"):
namespace perception_columns {
inline constexpr const char* kGrmAvg = columns::kGrmAvg;         ///< mean_t GRM_t
inline constexpr const char* kGrmWst = columns::kGrmWst;         ///< max_t GRM_t
inline constexpr const char* kExecutedGoal = "executed_goal";    ///< 0 g_1, 1 g_2, -1 none
inline constexpr const char* kCollides = "collides";             ///< 1 / 0
inline constexpr const char* kSensorReading = "sensor_reading";  ///< the bit executed under
inline constexpr const char* kTrueReading = "true_reading";      ///< the bit of the truth
inline constexpr const char* kAsExpected = "as_expected";        ///< 1 / 0
/// Per-step table (PerceptionStepTable) columns.
inline constexpr const char* kGrm = "grm";                         ///< GRM_t
inline constexpr const char* kExecLikelihood = "exec_likelihood";  ///< P(â_t | truth)
inline constexpr const char* kBestLikelihood = "best_likelihood";  ///< max over candidates and â_t
}  // namespace perception_columns

/// The score table (driving/io/score_files.h, `hindsight.scores/1`) of a study: the
/// columns above in that order. params.metrics = "grm"; params.source
/// describes the run: "perception planner=<name> samples=500 seed=0
/// delta=0.1 bandwidth=scott likelihood=box" (beta, min_k, trfd_p keep their
/// defaults: they do not apply).
ScoreTable PerceptionScoreTable(const PerceptionStudyResult& result);

/// The per-step table (`hindsight.steps/1`): one row per condition and step,
/// scene = the condition's name, replan = step = t in [0, T) (action step t
/// spans [t·dt, (t+1)·dt]); columns grm, exec_likelihood, best_likelihood.
StepTable PerceptionStepTable(const PerceptionStudyResult& result);

}  // namespace hindsight::perception
