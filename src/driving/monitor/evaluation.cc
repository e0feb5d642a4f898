#include "driving/monitor/evaluation.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "core/error.h"
#include "storage/json_guard.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckScores(std::span<const double> scores, std::span<const int> labels, const char* what) {
  if (scores.size() != labels.size())
    ThrowInvalid("{}: {} scores but {} labels", what, scores.size(), labels.size());
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (std::isnan(scores[i])) ThrowInvalid("{}: score {} is NaN", what, i);
}

// Indices of `scores` from the highest score to the lowest (stable).
std::vector<std::size_t> Descending(std::span<const double> scores) {
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  return order;
}

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The 2.5 % and 97.5 % percentiles (linear interpolation); NaN when empty.
std::pair<double, double> Interval(std::vector<double> v) {
  if (v.empty()) return {kNaN, kNaN};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  return {at(0.025), at(0.975)};
}

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

double ReadNumber(const Json& j, const char* name, const std::string& source) {
  if (!j.is_object() || !j.contains(name)) ThrowInvalid("{}: {}: missing", source, name);
  const Json& v = j.at(name);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) ThrowInvalid("{}: {}: must be a number or null", source, name);
  return v.get<double>();
}

// A count field: a whole number in [0, 2^53].
std::size_t ReadCount(const Json& j, const char* name, const std::string& source) {
  const double v = ReadNumber(j, name, source);
  if (!(v >= 0 && v <= 9007199254740992.0 && v == std::floor(v)))
    ThrowInvalid("{}: {}: must be a whole number >= 0", source, name);
  return static_cast<std::size_t>(v);
}

}  // namespace

double Auroc(std::span<const double> scores, std::span<const int> labels) {
  CheckScores(scores, labels, "AUROC");
  const std::size_t n = scores.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  // Midranks (1-based) of tied groups; the positives' rank sum.
  double rank_sum = 0.0;
  std::size_t positives = 0;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && scores[order[j]] == scores[order[i]]) ++j;
    const double midrank = 0.5 * static_cast<double>(i + 1 + j);
    for (std::size_t k = i; k < j; ++k)
      if (labels[order[k]] != 0) rank_sum += midrank, ++positives;
    i = j;
  }
  const std::size_t negatives = n - positives;
  if (positives == 0 || negatives == 0) return kNaN;
  const double p = static_cast<double>(positives), q = static_cast<double>(negatives);
  return (rank_sum - p * (p + 1) / 2) / (p * q);
}

double Auprc(std::span<const double> scores, std::span<const int> labels) {
  CheckScores(scores, labels, "AUPRC");
  const std::vector<std::size_t> order = Descending(scores);
  const std::size_t positives = static_cast<std::size_t>(
      std::count_if(labels.begin(), labels.end(), [](int l) { return l != 0; }));
  if (positives == 0) return kNaN;
  double ap = 0.0;
  std::size_t tp = 0, seen = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i, group_tp = 0;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) {
      group_tp += labels[order[j]] != 0;
      ++j;
    }
    tp += group_tp;
    seen = j;
    if (group_tp > 0)
      ap += static_cast<double>(group_tp) / static_cast<double>(positives) *
            static_cast<double>(tp) / static_cast<double>(seen);
    i = j;
  }
  return ap;
}

double AlarmThresholdAtFpr(std::vector<double> negative_scores, double fpr) {
  if (negative_scores.empty()) ThrowInvalid("alarm threshold: no negative scores");
  if (!(fpr >= 0 && fpr <= 1)) ThrowInvalid("alarm threshold: fpr = {}: must be in [0, 1]", fpr);
  std::sort(negative_scores.begin(), negative_scores.end(), std::greater<>());
  const std::size_t allowed =
      static_cast<std::size_t>(std::floor(fpr * static_cast<double>(negative_scores.size())));
  const double above_all =
      std::nextafter(negative_scores[0], std::numeric_limits<double>::infinity());
  if (allowed == 0) return above_all;
  if (allowed >= negative_scores.size()) return negative_scores.back();
  // The lowest threshold firing at most `allowed`: a tie across the cut is
  // left out whole.
  double t = negative_scores[allowed - 1];
  if (negative_scores[allowed] == t) {
    std::size_t i = allowed - 1;
    while (i > 0 && negative_scores[i - 1] == t) --i;
    t = i == 0 ? above_all : negative_scores[i - 1];
  }
  return t;
}

const std::vector<std::string>& MonitorScoreNames() {
  static const std::vector<std::string> names{"monitor", "trfd_q", "runtime_ade_m",
                                              "hindsight_ade_m"};
  return names;
}

bool IsRuntimeScore(const std::string& name) {
  return name == "monitor" || name == "runtime_ade_m";
}

std::vector<double> MonitorScores(const MonitorDataset& data, const MonitorModel& model,
                                  const std::string& name) {
  std::vector<double> out;
  out.reserve(data.rows.size());
  std::vector<int> columns;
  for (const std::string& f : model.features) {
    const auto it = std::find(data.feature_names.begin(), data.feature_names.end(), f);
    if (it == data.feature_names.end()) ThrowInvalid("monitor model: unknown feature \"{}\"", f);
    columns.push_back(static_cast<int>(it - data.feature_names.begin()));
  }
  const int runtime_ade = MonitorFeatureIndex("runtime_ade_m");
  std::vector<double> x(columns.size());
  for (const MonitorRow& row : data.rows) {
    double s = kNaN;
    if (name == "monitor") {
      for (std::size_t c = 0; c < columns.size(); ++c) x[c] = row.features[columns[c]];
      s = model.model.Predict(x);
    } else if (name == "trfd_q") {
      s = row.trfd_q;
    } else if (name == "runtime_ade_m") {
      s = row.features[runtime_ade];
    } else if (name == "hindsight_ade_m") {
      s = row.hindsight_ade_m;
    } else {
      ThrowInvalid("monitor: unknown score \"{}\" (known: {})", name,
                   fmt::join(MonitorScoreNames(), ", "));
    }
    out.push_back(std::isnan(s) ? -std::numeric_limits<double>::infinity() : s);
  }
  return out;
}

std::string MonitorTrainOptions::Validate() const {
  if (!(grm_threshold >= 0 && grm_threshold < 1))
    return fmt::format("grm_threshold = {}: must be in [0, 1)", grm_threshold);
  if (!(alarm_fpr >= 0 && alarm_fpr <= 1))
    return fmt::format("alarm_fpr = {}: must be in [0, 1]", alarm_fpr);
  for (const std::string& f : features)
    if (MonitorFeatureIndex(f) < 0)
      return fmt::format("features = {}: unknown feature (known: {})", f,
                         fmt::join(MonitorFeatureNames(), ", "));
  return fit.Validate();
}

std::vector<int> MonitorLabels(const MonitorDataset& data, double grm_threshold) {
  std::vector<int> y;
  y.reserve(data.rows.size());
  for (const MonitorRow& row : data.rows) y.push_back(row.grm > grm_threshold ? 1 : 0);
  return y;
}

MonitorModel TrainMonitor(const MonitorDataset& data, const MonitorTrainOptions& options,
                          double beta, const std::string& trained_on) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("monitor train options: {}", why);
  if (data.rows.empty() || data.replans_without_predictions == data.rows.size())
    ThrowInvalid(
        "{}: none of its {} replans has predictions: the monitor's features need the planner's "
        "predictions (simulate logs them)",
        trained_on, data.rows.size());
  MonitorModel m;
  m.features = options.features.empty() ? MonitorFeatureNames() : options.features;
  std::vector<int> columns;
  for (const std::string& f : m.features) columns.push_back(MonitorFeatureIndex(f));
  std::vector<std::vector<double>> x;
  x.reserve(data.rows.size());
  for (const MonitorRow& row : data.rows) {
    std::vector<double>& r = x.emplace_back();
    for (int c : columns) r.push_back(row.features[c]);
  }
  const std::vector<int> y = MonitorLabels(data, options.grm_threshold);
  try {
    m.model = LogisticFit(x, y, options.fit, &m.summary);
  } catch (const InvalidInput& e) {
    ThrowInvalid("{}: {} (grm_threshold = {})", trained_on, e.what(), options.grm_threshold);
  }
  m.grm_threshold = options.grm_threshold;
  m.beta = beta;
  m.alarm_fpr = options.alarm_fpr;
  m.options = options.fit;
  m.trained_on = trained_on;
  m.scenes = data.scenes.size();
  m.replans = data.rows.size();
  m.positives = static_cast<std::size_t>(std::accumulate(y.begin(), y.end(), 0));
  for (const std::string& name : MonitorScoreNames()) {
    const std::vector<double> s = MonitorScores(data, m, name);
    std::vector<double> negatives;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (y[i] == 0) negatives.push_back(s[i]);
    m.alarm_thresholds.emplace_back(name, AlarmThresholdAtFpr(negatives, options.alarm_fpr));
  }
  return m;
}

std::string MonitorEvalOptions::Validate() const {
  if (bootstrap < 0) return fmt::format("bootstrap = {}: must be >= 0", bootstrap);
  return {};
}

MonitorEvaluation EvaluateMonitor(const MonitorDataset& data, const MonitorModel& model,
                                  const MonitorEvalOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("monitor eval options: {}", why);
  MonitorEvaluation out;
  out.scenes = data.scenes.size();
  out.replans = data.rows.size();
  out.grm_threshold = model.grm_threshold;
  out.alarm_fpr = model.alarm_fpr;
  out.bootstrap = options.bootstrap;
  const std::vector<int> y = MonitorLabels(data, model.grm_threshold);
  out.positives = static_cast<std::size_t>(std::accumulate(y.begin(), y.end(), 0));
  for (const MonitorScene& s : data.scenes) out.collision_scenes += s.first_collision_step >= 0;
  // The rows of each scene, for the bootstrap and the lead times.
  std::vector<std::vector<std::size_t>> by_scene(data.scenes.size());
  for (std::size_t i = 0; i < data.rows.size(); ++i) by_scene[data.rows[i].scene].push_back(i);
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<std::size_t>> resamples(options.bootstrap);
  std::uniform_int_distribution<std::size_t> pick(0,
                                                  data.scenes.empty() ? 0 : data.scenes.size() - 1);
  for (auto& sample : resamples)
    for (std::size_t k = 0; k < data.scenes.size(); ++k)
      for (std::size_t i : by_scene[pick(rng)]) sample.push_back(i);

  for (const std::string& name : MonitorScoreNames()) {
    ScoreEvaluation e;
    e.name = name;
    e.runtime = IsRuntimeScore(name);
    const std::vector<double> s = MonitorScores(data, model, name);
    e.auroc = Auroc(s, y);
    e.auprc = Auprc(s, y);
    std::vector<double> aurocs, auprcs, bs;
    std::vector<int> by;
    for (const auto& sample : resamples) {
      bs.clear(), by.clear();
      for (std::size_t i : sample) bs.push_back(s[i]), by.push_back(y[i]);
      const double a = Auroc(bs, by), p = Auprc(bs, by);
      if (std::isfinite(a)) aurocs.push_back(a);
      if (std::isfinite(p)) auprcs.push_back(p);
    }
    std::tie(e.auroc_lo, e.auroc_hi) = Interval(aurocs);
    std::tie(e.auprc_lo, e.auprc_hi) = Interval(auprcs);
    e.threshold = model.AlarmThreshold(name);
    std::size_t fired_pos = 0, fired_neg = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      (y[i] ? fired_pos : fired_neg) += s[i] >= e.threshold;
    e.recall = out.positives > 0 ? static_cast<double>(fired_pos) / out.positives : kNaN;
    e.alarm_rate = out.replans > out.positives
                       ? static_cast<double>(fired_neg) / (out.replans - out.positives)
                       : kNaN;
    std::vector<double> leads;
    std::size_t clean = 0, clean_fired = 0;
    for (std::size_t k = 0; k < data.scenes.size(); ++k) {
      const MonitorScene& scene = data.scenes[k];
      if (scene.first_collision_step < 0) {
        ++clean;
        clean_fired += std::any_of(by_scene[k].begin(), by_scene[k].end(),
                                   [&](std::size_t i) { return s[i] >= e.threshold; });
        continue;
      }
      ++e.collision_scenes;
      for (std::size_t i : by_scene[k]) {
        if (data.rows[i].step > scene.first_collision_step) break;
        if (s[i] >= e.threshold) {
          leads.push_back(static_cast<double>(scene.first_collision_step - data.rows[i].step) *
                          scene.dt_s);
          break;
        }
      }
    }
    e.warned = leads.size();
    e.median_lead_s = Median(leads);
    e.mean_lead_s = leads.empty() ? kNaN
                                  : std::accumulate(leads.begin(), leads.end(), 0.0) /
                                        static_cast<double>(leads.size());
    e.false_alarm_scenes = clean > 0 ? static_cast<double>(clean_fired) / clean : kNaN;
    out.scores.push_back(e);
  }
  for (std::size_t f = 0; f < model.features.size(); ++f)
    out.importances.emplace_back(model.features[f], model.model.weights[f]);
  std::stable_sort(
      out.importances.begin(), out.importances.end(),
      [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
  return out;
}

std::string MonitorEvaluationToJson(const MonitorEvaluation& e) {
  Json j;
  j["format"] = "hindsight.monitor-eval/1";
  j["inputs"] = e.inputs;
  j["model"] = e.model;
  j["scenes"] = e.scenes;
  j["replans"] = e.replans;
  j["positives"] = e.positives;
  j["collision_scenes"] = e.collision_scenes;
  j["grm_threshold"] = e.grm_threshold;
  j["alarm_fpr"] = e.alarm_fpr;
  j["bootstrap"] = e.bootstrap;
  Json scores = Json::array();
  for (const ScoreEvaluation& s : e.scores) {
    scores.push_back({{"name", s.name},
                      {"runtime", s.runtime},
                      {"auroc", Number(s.auroc)},
                      {"auroc_lo", Number(s.auroc_lo)},
                      {"auroc_hi", Number(s.auroc_hi)},
                      {"auprc", Number(s.auprc)},
                      {"auprc_lo", Number(s.auprc_lo)},
                      {"auprc_hi", Number(s.auprc_hi)},
                      {"threshold", Number(s.threshold)},
                      {"recall", Number(s.recall)},
                      {"alarm_rate", Number(s.alarm_rate)},
                      {"collision_scenes", s.collision_scenes},
                      {"warned", s.warned},
                      {"median_lead_s", Number(s.median_lead_s)},
                      {"mean_lead_s", Number(s.mean_lead_s)},
                      {"false_alarm_scenes", Number(s.false_alarm_scenes)}});
  }
  j["scores"] = scores;
  Json imp = Json::array();
  for (const auto& [name, w] : e.importances)
    imp.push_back({{"feature", name}, {"coefficient", w}});
  j["importances"] = imp;
  return j.dump(2) + "\n";
}

MonitorEvaluation MonitorEvaluationFromJson(const std::string& text, const std::string& source) {
  const Json j = ParseJsonText(text, source);
  if (!j.is_object() || !j.contains("format") || j["format"] != "hindsight.monitor-eval/1")
    ThrowInvalid(
        "{}: format: must be \"hindsight.monitor-eval/1\" (the --out of `hindsight monitor eval`)",
        source);
  MonitorEvaluation e;
  if (j.contains("inputs") && j["inputs"].is_string()) e.inputs = j["inputs"];
  if (j.contains("model") && j["model"].is_string()) e.model = j["model"];
  e.scenes = ReadCount(j, "scenes", source);
  e.replans = ReadCount(j, "replans", source);
  e.positives = ReadCount(j, "positives", source);
  e.collision_scenes = ReadCount(j, "collision_scenes", source);
  e.grm_threshold = ReadNumber(j, "grm_threshold", source);
  e.alarm_fpr = ReadNumber(j, "alarm_fpr", source);
  e.bootstrap = static_cast<int>(std::min<std::size_t>(ReadCount(j, "bootstrap", source), 1 << 30));
  if (!j.contains("scores") || !j["scores"].is_array())
    ThrowInvalid("{}: scores: must be an array", source);
  for (const Json& s : j["scores"]) {
    ScoreEvaluation v;
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string())
      ThrowInvalid("{}: scores[].name: must be a string", source);
    v.name = s["name"];
    v.runtime = s.contains("runtime") && s["runtime"].is_boolean() && s["runtime"].get<bool>();
    v.auroc = ReadNumber(s, "auroc", source);
    v.auroc_lo = ReadNumber(s, "auroc_lo", source);
    v.auroc_hi = ReadNumber(s, "auroc_hi", source);
    v.auprc = ReadNumber(s, "auprc", source);
    v.auprc_lo = ReadNumber(s, "auprc_lo", source);
    v.auprc_hi = ReadNumber(s, "auprc_hi", source);
    v.threshold = ReadNumber(s, "threshold", source);
    v.recall = ReadNumber(s, "recall", source);
    v.alarm_rate = ReadNumber(s, "alarm_rate", source);
    v.collision_scenes = ReadCount(s, "collision_scenes", source);
    v.warned = ReadCount(s, "warned", source);
    v.median_lead_s = ReadNumber(s, "median_lead_s", source);
    v.mean_lead_s = ReadNumber(s, "mean_lead_s", source);
    v.false_alarm_scenes = ReadNumber(s, "false_alarm_scenes", source);
    e.scores.push_back(v);
  }
  if (j.contains("importances") && j["importances"].is_array())
    for (const Json& i : j["importances"])
      e.importances.emplace_back(i.value("feature", std::string()),
                                 ReadNumber(i, "coefficient", source));
  return e;
}

}  // namespace hindsight
