#include "socialnav/study/scoring.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "core/error.h"
#include "core/parallel.h"
#include "metrics/aggregate.h"
#include "socialnav/study/names.h"

namespace hindsight::socialnav::study {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr internal::NameTable<CandidateSet, 2> kCandidateNames{
    {{CandidateSet::kSamples, "samples"}, {CandidateSet::kGrid, "grid"}}};

ActionTrajectory OneDim(const std::vector<double>& values) {
  return {static_cast<int>(values.size()), 1, values};
}

const std::vector<std::string>& TableColumns() {
  namespace c = nav_columns;
  static const std::vector<std::string> columns{c::kGrmAvg,
                                                c::kGrmWst,
                                                c::kGrmAvgInSupport,
                                                c::kOutOfSupport,
                                                c::kOutOfSupportSteps,
                                                c::kMinHumanBoxProbability,
                                                c::kMinDistance,
                                                c::kCloseProximity,
                                                c::kMispredicted,
                                                c::kBehaviorCue,
                                                c::kRobotGoal,
                                                c::kExecutedRobotGoal,
                                                c::kPredictedHumanGoal,
                                                c::kActualHumanGoal,
                                                c::kActualGoalFraction};
  return columns;
}

const std::vector<std::string>& StepColumns() {
  namespace c = nav_step_columns;
  static const std::vector<std::string> columns{
      c::kGrm,           c::kExecLikelihood,      c::kBestLikelihood,
      c::kBestCandidate, c::kHumanBoxProbability, c::kHumanLogDensity,
      c::kOutOfSupport};
  return columns;
}

// One row of the per-deployment table, in TableColumns() order.
std::vector<double> TableRow(const SocialNavDeployment& d, const GeneralizedRegretResult& r) {
  double min_box = 1.0;
  for (const GeneralizedRegretStep& s : r.steps)
    min_box = std::min(min_box, s.human_box_probability);
  const auto flag = [](bool b) { return b ? 1.0 : 0.0; };
  const auto goal = [](socialnav::HumanGoal g) { return static_cast<double>(static_cast<int>(g)); };
  return {r.avg,
          r.wst,
          r.avg_in_support,
          flag(r.any_out_of_support()),
          static_cast<double>(r.num_out_of_support),
          min_box,
          d.min_distance_m,
          flag(d.close_proximity),
          flag(d.mispredicted),
          d.context.behaviour_cue,
          static_cast<double>(d.context.robot_goal),
          static_cast<double>(StudyWorld().ClassifyRobotGoal(d.robot_headings_rad)),
          goal(d.prediction.goal),
          goal(d.actual_human_goal),
          d.prediction.fractions[static_cast<int>(d.actual_human_goal)]};
}

// Pearson correlation of (x, y); NaN when fewer than 2 pairs or either is constant.
double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) return kNaN;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0.0 && syy > 0.0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

// The summary of the rows `rows` of `table`.
GroupSummary Summarize(std::string group, const std::vector<std::size_t>& rows,
                       const ScoreTable& table) {
  const int grm_col = table.FindColumn(nav_columns::kGrmAvg);
  const int oos_col = table.FindColumn(nav_columns::kOutOfSupport);
  const int close_col = table.FindColumn(nav_columns::kCloseProximity);
  const int mis_col = table.FindColumn(nav_columns::kMispredicted);
  GroupSummary s;
  s.group = std::move(group);
  s.count = static_cast<int>(rows.size());
  std::vector<double> all, trusted, trusted_close_flag, close_grm, not_close_grm;
  for (const std::size_t row : rows) {
    const double grm = table.at(row, grm_col);
    const bool close = table.at(row, close_col) != 0.0;
    all.push_back(grm);
    s.close_proximity += close ? 1 : 0;
    s.mispredicted += table.at(row, mis_col) != 0.0 ? 1 : 0;
    if (table.at(row, oos_col) != 0.0) {
      ++s.out_of_support;
      continue;
    }
    trusted.push_back(grm);
    trusted_close_flag.push_back(close ? 1.0 : 0.0);
    (close ? close_grm : not_close_grm).push_back(grm);
  }
  s.out_of_support_fraction = s.count > 0 ? static_cast<double>(s.out_of_support) / s.count : kNaN;
  s.mean_grm = MeanIgnoringNaN(trusted);
  s.max_grm = MaxIgnoringNaN(trusted);
  s.mean_grm_all = MeanIgnoringNaN(all);
  s.mean_grm_close = MeanIgnoringNaN(close_grm);
  s.mean_grm_not_close = MeanIgnoringNaN(not_close_grm);
  s.grm_close_correlation = Pearson(trusted, trusted_close_flag);
  return s;
}

}  // namespace

std::string_view ToString(CandidateSet set) { return internal::NameOf(kCandidateNames, set); }

CandidateSet ParseCandidateSet(std::string_view name) {
  return internal::ParseName(kCandidateNames, name, "candidates");
}

std::string NavScoreOptions::Validate() const {
  if (std::string why = regret.Validate(); !why.empty()) return "regret." + why;
  if (!regret.box_half_widths.empty() && regret.box_half_widths.size() != 2)
    return fmt::format("regret.box_half_widths has {} values: expected 2 (robot, human heading)",
                       regret.box_half_widths.size());
  if (regret.kde.bandwidth_rule == BandwidthRule::kFixed && regret.kde.fixed_bandwidths.size() != 2)
    return fmt::format(
        "regret.kde.fixed_bandwidths has {} values: expected 2 (robot, human heading)",
        regret.kde.fixed_bandwidths.size());
  if (candidates != CandidateSet::kSamples && candidates != CandidateSet::kGrid)
    return fmt::format("candidates = {}: not a CandidateSet", static_cast<int>(candidates));
  return "";
}

std::string NavScoreOptions::Describe() const {
  const std::string bandwidth =
      regret.kde.bandwidth_rule == BandwidthRule::kScott
          ? std::string("scott")
          : fmt::format("{}", fmt::join(regret.kde.fixed_bandwidths, "/"));
  const std::string delta = regret.box_half_widths.empty()
                                ? fmt::format("{}", regret.box_half_width)
                                : fmt::format("{}", fmt::join(regret.box_half_widths, "/"));
  return fmt::format("candidates={} delta={} bandwidth={} likelihood={} min_support={}",
                     ToString(candidates), delta, bandwidth,
                     regret.likelihood == RegretLikelihood::kBoxProbability ? "box" : "logpdf",
                     regret.min_support_probability);
}

std::vector<ActionTrajectory> HeadingGrid(double box_half_width, int horizon) {
  if (!(std::isfinite(box_half_width) && box_half_width > 0.0))
    ThrowInvalid("HeadingGrid: box_half_width = {}: must be finite and > 0", box_half_width);
  const double two_pi = 2.0 * std::numbers::pi;
  const int n = static_cast<int>(std::ceil(two_pi / box_half_width - 1e-9));
  std::vector<double> headings;
  for (int k = 0; k < n; ++k) headings.push_back(-std::numbers::pi + two_pi * (k + 1) / n);
  return ConstantActionGrid({headings}, horizon);
}

JointActionSamples ReplaySamples(const SocialNavDeployment& d, const JointSampler& planner,
                                 bool check) {
  if (std::string why = CheckPlannerFitsWorld(planner, StudyWorld()); !why.empty())
    ThrowInvalid("planner {} does not fit the social-navigation world: {}", planner.name(), why);
  JointActionSamples samples = DrawPlannerSamples(planner, d.context, d.num_samples, d.sample_seed);
  if (check) {
    const std::string digest = SamplesDigest(samples);
    if (digest != d.samples_digest)
      ThrowInvalid(
          "deployment \"{}\": the planner's samples do not replay (digest {} != logged {}): "
          "score with the planner that simulated it (planner.spec = \"{}\")",
          d.id, digest, d.samples_digest, d.planner_spec);
  }
  return samples;
}

DeploymentScore ScoreDeployment(const SocialNavDeployment& d, const JointSampler& planner,
                                const NavScoreOptions& options) {
  if (std::string why = options.Validate(); !why.empty()) ThrowInvalid("NavScoreOptions.{}", why);
  DeploymentScore score;
  score.samples = ReplaySamples(d, planner, options.check_replay);
  const std::vector<ActionTrajectory> candidates =
      options.candidates == CandidateSet::kSamples
          ? RobotTrajectories(score.samples)
          : HeadingGrid(options.regret.box_half_widths.empty() ? options.regret.box_half_width
                                                               : options.regret.box_half_widths[0],
                        score.samples.horizon);
  score.regret = ComputeGeneralizedRegret(score.samples, candidates, OneDim(d.robot_headings_rad),
                                          OneDim(d.human_headings_rad), options.regret);
  return score;
}

void ScoreDeployments(std::span<const SocialNavDeployment> deployments, const JointSampler& planner,
                      const std::string& planner_spec, const NavScoreOptions& options, int threads,
                      const std::string& source, ScoreTable* table, StepTable* steps,
                      Progress* progress) {
  HINDSIGHT_CHECK(table != nullptr);
  if (std::string why = options.Validate(); !why.empty()) ThrowInvalid("NavScoreOptions.{}", why);
  std::vector<GeneralizedRegretResult> results(deployments.size());
  ParallelFor(deployments.size(), ResolveThreadCount(threads), [&](std::size_t i, int) {
    results[i] = ScoreDeployment(deployments[i], planner, options).regret;
    if (progress != nullptr) progress->Advance();
  });
  *table = ScoreTable{};
  table->params.metrics = "grm";
  table->params.source = fmt::format("{} planner={} {}", source, planner_spec, options.Describe());
  table->columns = TableColumns();
  for (std::size_t i = 0; i < deployments.size(); ++i) {
    table->scenes.push_back(deployments[i].id);
    const std::vector<double> row = TableRow(deployments[i], results[i]);
    table->values.insert(table->values.end(), row.begin(), row.end());
  }
  if (steps == nullptr) return;
  *steps = StepTable{};
  steps->columns = StepColumns();
  for (std::size_t i = 0; i < deployments.size(); ++i) {
    for (std::size_t t = 0; t < results[i].steps.size(); ++t) {
      const GeneralizedRegretStep& s = results[i].steps[t];
      steps->scenes.push_back(deployments[i].id);
      steps->replan.push_back(0);
      steps->step.push_back(static_cast<std::int64_t>(t));
      for (const double v :
           {s.grm, s.exec_likelihood, s.best_likelihood, static_cast<double>(s.best),
            s.human_box_probability, s.human_log_density, s.out_of_support ? 1.0 : 0.0})
        steps->values.push_back(v);
    }
  }
}

std::vector<GroupSummary> SummarizeScores(std::span<const SocialNavDeployment> deployments,
                                          const ScoreTable& table) {
  if (table.scenes.size() != deployments.size())
    ThrowInvalid("SummarizeScores: the table has {} rows for {} deployments", table.scenes.size(),
                 deployments.size());
  for (const std::string& column : TableColumns())
    if (table.FindColumn(column) < 0)
      ThrowInvalid("SummarizeScores: the table has no column {}", column);
  std::map<std::string, std::vector<std::size_t>> by_kind, by_source;
  std::vector<std::size_t> all;
  for (std::size_t i = 0; i < deployments.size(); ++i) {
    if (table.scenes[i] != deployments[i].id)
      ThrowInvalid("SummarizeScores: table row {} is \"{}\", deployment {} is \"{}\"", i,
                   table.scenes[i], i, deployments[i].id);
    by_kind[std::string(ToString(deployments[i].kind))].push_back(i);
    if (deployments[i].track) by_source["real:" + deployments[i].track->source].push_back(i);
    all.push_back(i);
  }
  std::vector<GroupSummary> out;
  for (const DeploymentKind kind :
       {DeploymentKind::kCase, DeploymentKind::kRandom, DeploymentKind::kReal}) {
    const auto it = by_kind.find(std::string(ToString(kind)));
    if (it != by_kind.end()) out.push_back(Summarize(it->first, it->second, table));
  }
  for (const auto& [group, rows] : by_source) out.push_back(Summarize(group, rows, table));
  out.push_back(Summarize("all", all, table));
  return out;
}

}  // namespace hindsight::socialnav::study
