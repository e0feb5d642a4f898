#include "driving/monitor/model.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "driving/monitor/features.h"
#include "storage/atomic_file.h"
#include "storage/json_guard.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;

double Sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// log(1 + exp(z)) without overflow.
double Softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }

// Solves A x = b for a symmetric positive definite A ([n][n]) by Cholesky;
// false when A is not positive definite.
bool SolveSpd(std::vector<std::vector<double>> a, std::vector<double> b, std::vector<double>* x) {
  const std::size_t n = b.size();
  for (std::size_t j = 0; j < n; ++j) {
    double s = a[j][j];
    for (std::size_t k = 0; k < j; ++k) s -= a[j][k] * a[j][k];
    if (!(s > 0)) return false;
    a[j][j] = std::sqrt(s);
    for (std::size_t i = j + 1; i < n; ++i) {
      double t = a[i][j];
      for (std::size_t k = 0; k < j; ++k) t -= a[i][k] * a[j][k];
      a[i][j] = t / a[j][j];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {  // L y = b
    for (std::size_t k = 0; k < i; ++k) b[i] -= a[i][k] * b[k];
    b[i] /= a[i][i];
  }
  for (std::size_t i = n; i-- > 0;) {  // Lᵀ x = y
    for (std::size_t k = i + 1; k < n; ++k) b[i] -= a[k][i] * b[k];
    b[i] /= a[i][i];
  }
  *x = std::move(b);
  return true;
}

[[noreturn]] void Bad(const std::string& source, const std::string& field,
                      const std::string& rule) {
  ThrowInvalid("{}: {}: {}", source, field, rule);
}

const Json& Field(const Json& j, const char* name, const std::string& source) {
  if (!j.is_object() || !j.contains(name)) Bad(source, name, "missing");
  return j.at(name);
}

double Number(const Json& j, const char* name, const std::string& source) {
  const Json& v = Field(j, name, source);
  if (!v.is_number()) Bad(source, name, "must be a number");
  return v.get<double>();
}

// A count field: a whole number in [0, 2^31).
double Count(const Json& j, const char* name, const std::string& source) {
  const double v = Number(j, name, source);
  if (!(v >= 0 && v < 2147483648.0 && v == std::floor(v)))
    Bad(source, name, "must be a whole number >= 0");
  return v;
}

std::vector<double> Numbers(const Json& j, const char* name, const std::string& source,
                            std::size_t size) {
  const Json& v = Field(j, name, source);
  if (!v.is_array() || v.size() != size)
    Bad(source, name, fmt::format("must be an array of {} numbers (one per feature)", size));
  std::vector<double> out;
  for (const Json& e : v) {
    if (!e.is_number()) Bad(source, name, "must hold numbers only");
    out.push_back(e.get<double>());
  }
  return out;
}

}  // namespace

std::string LogisticOptions::Validate() const {
  if (!(std::isfinite(l2) && l2 >= 0)) return fmt::format("l2 = {}: must be finite and >= 0", l2);
  if (max_iterations < 1) return fmt::format("max_iterations = {}: must be >= 1", max_iterations);
  if (!(tolerance > 0 && std::isfinite(tolerance)))
    return fmt::format("tolerance = {}: must be finite and > 0", tolerance);
  return {};
}

double LogisticModel::Predict(const std::vector<double>& x) const {
  double z = intercept;
  for (std::size_t f = 0; f < weights.size(); ++f)
    if (std::isfinite(x[f])) z += weights[f] * (x[f] - means[f]) / scales[f];
  return Sigmoid(z);
}

LogisticModel LogisticFit(const std::vector<std::vector<double>>& x, const std::vector<int>& y,
                          const LogisticOptions& options, LogisticSummary* summary) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("logistic regression options: {}", why);
  if (x.empty() || x.size() != y.size())
    ThrowInvalid(
        "logistic regression: expected rows and labels of one non-zero count, got {} and {}",
        x.size(), y.size());
  const std::size_t n = x.size(), F = x[0].size();
  std::size_t positives = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (x[i].size() != F)
      ThrowInvalid("logistic regression: row {} has {} features, row 0 has {}", i, x[i].size(), F);
    if (y[i] != 0 && y[i] != 1)
      ThrowInvalid("logistic regression: label {} = {}: must be 0 or 1", i, y[i]);
    positives += y[i];
  }
  if (positives == 0 || positives == n)
    ThrowInvalid("logistic regression: all {} labels are {}: both classes are needed", n,
                 positives == 0 ? 0 : 1);
  LogisticModel m;
  m.means.assign(F, 0.0);
  m.scales.assign(F, 1.0);
  m.weights.assign(F, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    double sum = 0.0, sq = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(x[i][f])) sum += x[i][f], ++count;
    if (count == 0) continue;  // never has a value: weight stays 0
    m.means[f] = sum / static_cast<double>(count);
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(x[i][f])) sq += (x[i][f] - m.means[f]) * (x[i][f] - m.means[f]);
    const double sd = std::sqrt(sq / static_cast<double>(count));
    m.scales[f] = sd > 0 ? sd : 1.0;
  }
  // The standardised design, column 0 the intercept.
  const std::size_t P = F + 1;
  std::vector<std::vector<double>> z(n, std::vector<double>(P, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    z[i][0] = 1.0;
    for (std::size_t f = 0; f < F; ++f)
      if (std::isfinite(x[i][f])) z[i][f + 1] = (x[i][f] - m.means[f]) / m.scales[f];
  }
  std::vector<double> beta(P, 0.0);
  beta[0] = std::log(static_cast<double>(positives) / static_cast<double>(n - positives));
  LogisticSummary s;
  auto loss_at = [&](const std::vector<double>& b) {
    double loss = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double eta = 0.0;
      for (std::size_t p = 0; p < P; ++p) eta += z[i][p] * b[p];
      loss += Softplus(eta) - y[i] * eta;
    }
    for (std::size_t p = 1; p < P; ++p) loss += 0.5 * options.l2 * b[p] * b[p];
    return loss;
  };
  s.loss = loss_at(beta);
  for (s.iterations = 0; s.iterations < options.max_iterations;) {
    std::vector<double> grad(P, 0.0);
    std::vector<std::vector<double>> hess(P, std::vector<double>(P, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
      double eta = 0.0;
      for (std::size_t p = 0; p < P; ++p) eta += z[i][p] * beta[p];
      const double mu = Sigmoid(eta), w = std::max(mu * (1 - mu), 1e-12);
      for (std::size_t p = 0; p < P; ++p) {
        grad[p] += (mu - y[i]) * z[i][p];
        for (std::size_t q = 0; q <= p; ++q) hess[p][q] += w * z[i][p] * z[i][q];
      }
    }
    for (std::size_t p = 1; p < P; ++p) {
      grad[p] += options.l2 * beta[p];
      hess[p][p] += options.l2;
    }
    hess[0][0] += 1e-9;  // an intercept-only direction never makes it singular
    for (std::size_t p = 0; p < P; ++p)
      for (std::size_t q = p + 1; q < P; ++q) hess[p][q] = hess[q][p];
    std::vector<double> step;
    if (!SolveSpd(hess, grad, &step)) break;
    // Newton step, halved until the penalised loss does not rise.
    double scale = 1.0, largest = 0.0, loss = 0.0;
    std::vector<double> next(P);
    for (int halvings = 0; halvings < 30; ++halvings, scale *= 0.5) {
      for (std::size_t p = 0; p < P; ++p) next[p] = beta[p] - scale * step[p];
      loss = loss_at(next);
      if (loss <= s.loss + 1e-12 * std::abs(s.loss)) break;
    }
    for (std::size_t p = 0; p < P; ++p) largest = std::max(largest, std::abs(next[p] - beta[p]));
    beta = next;
    s.loss = loss;
    ++s.iterations;
    if (largest < options.tolerance) {
      s.converged = true;
      break;
    }
  }
  m.intercept = beta[0];
  for (std::size_t f = 0; f < F; ++f) m.weights[f] = beta[f + 1];
  if (summary != nullptr) *summary = s;
  return m;
}

double MonitorModel::AlarmThreshold(const std::string& name) const {
  for (const auto& [n, v] : alarm_thresholds)
    if (n == name) return v;
  ThrowInvalid("monitor model: no alarm threshold for \"{}\"", name);
}

std::string MonitorModelToJson(const MonitorModel& m) {
  Json j;
  j["format"] = kMonitorModelFormat;
  j["features"] = m.features;
  j["means"] = m.model.means;
  j["scales"] = m.model.scales;
  j["weights"] = m.model.weights;
  j["intercept"] = m.model.intercept;
  j["grm_threshold"] = m.grm_threshold;
  j["beta"] = m.beta;
  j["alarm_fpr"] = m.alarm_fpr;
  Json alarms = Json::object();
  for (const auto& [name, v] : m.alarm_thresholds) alarms[name] = v;
  j["alarm_thresholds"] = alarms;
  j["options"] = {{"l2", m.options.l2},
                  {"max_iterations", m.options.max_iterations},
                  {"tolerance", m.options.tolerance}};
  j["fit"] = {{"iterations", m.summary.iterations},
              {"converged", m.summary.converged},
              {"loss", m.summary.loss}};
  j["trained_on"] = {{"inputs", m.trained_on},
                     {"scenes", m.scenes},
                     {"replans", m.replans},
                     {"positives", m.positives}};
  return j.dump(2) + "\n";
}

MonitorModel MonitorModelFromJson(const std::string& text, const std::string& source) {
  const Json j = ParseJsonText(text, source);
  if (!j.is_object() || !j.contains("format") || j["format"] != kMonitorModelFormat)
    Bad(source, "format",
        fmt::format("must be \"{}\" (a model of `hindsight monitor train`)", kMonitorModelFormat));
  MonitorModel m;
  const Json& names = Field(j, "features", source);
  if (!names.is_array() || names.empty()) Bad(source, "features", "must be a non-empty array");
  for (const Json& n : names) {
    if (!n.is_string()) Bad(source, "features", "must hold names");
    const std::string name = n.get<std::string>();
    if (MonitorFeatureIndex(name) < 0)
      Bad(source, "features", fmt::format("unknown feature \"{}\"", name));
    m.features.push_back(name);
  }
  const std::size_t F = m.features.size();
  m.model.means = Numbers(j, "means", source, F);
  m.model.scales = Numbers(j, "scales", source, F);
  m.model.weights = Numbers(j, "weights", source, F);
  for (double s : m.model.scales)
    if (!(s > 0)) Bad(source, "scales", "must be > 0");
  m.model.intercept = Number(j, "intercept", source);
  m.grm_threshold = Number(j, "grm_threshold", source);
  m.beta = Number(j, "beta", source);
  m.alarm_fpr = Number(j, "alarm_fpr", source);
  const Json& alarms = Field(j, "alarm_thresholds", source);
  if (!alarms.is_object()) Bad(source, "alarm_thresholds", "must be an object");
  for (const auto& [name, v] : alarms.items()) {
    if (!v.is_number()) Bad(source, "alarm_thresholds." + name, "must be a number");
    m.alarm_thresholds.emplace_back(name, v.get<double>());
  }
  if (j.contains("options")) {
    const Json& o = j["options"];
    m.options.l2 = Number(o, "l2", source);
    m.options.max_iterations = static_cast<int>(Count(o, "max_iterations", source));
    m.options.tolerance = Number(o, "tolerance", source);
  }
  if (j.contains("fit")) {
    const Json& f = j["fit"];
    m.summary.iterations = static_cast<int>(Count(f, "iterations", source));
    m.summary.loss = Number(f, "loss", source);
    m.summary.converged =
        f.contains("converged") && f["converged"].is_boolean() && f["converged"].get<bool>();
  }
  if (j.contains("trained_on")) {
    const Json& t = j["trained_on"];
    if (t.contains("inputs") && t["inputs"].is_string()) m.trained_on = t["inputs"];
    m.scenes = static_cast<std::size_t>(Count(t, "scenes", source));
    m.replans = static_cast<std::size_t>(Count(t, "replans", source));
    m.positives = static_cast<std::size_t>(Count(t, "positives", source));
  }
  return m;
}

void SaveMonitorModel(const MonitorModel& m, const std::string& path) {
  WriteFileAtomically(path, MonitorModelToJson(m));
}

MonitorModel LoadMonitorModel(const std::string& path) {
  return MonitorModelFromJson(ReadWholeFile(path), path);
}

}  // namespace hindsight
