// The runtime monitor's model (docs/monitor.md): L2-regularised logistic
// regression on standardised features, fit by Newton's method (IRLS), and
// its JSON file `hindsight.monitor/1`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace hindsight {

/// The format name of a monitor model file.
inline constexpr const char* kMonitorModelFormat = "hindsight.monitor/1";

/// How the logistic regression is fit.
struct LogisticOptions {
  /// L2 penalty λ on the standardised weights (not the intercept): the fit
  /// minimises Σ_i logloss_i + (λ/2) ||w||² (>= 0, finite).
  double l2 = 1.0;
  int max_iterations = 50;  ///< Newton steps (>= 1)
  double tolerance = 1e-9;  ///< stop when the largest step of a coefficient is below (> 0)

  /// Empty when valid, else "l2 = -1: must be finite and >= 0".
  std::string Validate() const;
};

/// What LogisticFit did.
struct LogisticSummary {
  int iterations = 0;
  bool converged = false;
  double loss = 0.0;  ///< penalised negative log-likelihood at the end
};

/// A fitted logistic regression over standardised features:
///   z_f = (x_f - mean_f) / scale_f   (a NaN x_f counts as the mean: z_f = 0)
///   P(y = 1 | x) = σ(intercept + Σ_f weight_f z_f)
struct LogisticModel {
  std::vector<double> means;    ///< [F] training means (over the finite values)
  std::vector<double> scales;   ///< [F] training standard deviations (1 where 0)
  std::vector<double> weights;  ///< [F] standardised coefficients
  double intercept = 0.0;

  /// P(y = 1 | x) for one row of F features.
  double Predict(const std::vector<double>& x) const;
};

/// Fits the model to rows `x` ([N][F], NaN = missing) and labels `y` (0 / 1):
/// standardises each feature on these rows, then Newton steps on the
/// penalised log-likelihood. Throws InvalidInput for bad options, no rows,
/// rows of different widths, or labels all one class.
LogisticModel LogisticFit(const std::vector<std::vector<double>>& x, const std::vector<int>& y,
                          const LogisticOptions& options, LogisticSummary* summary = nullptr);

/// A saved monitor: the model, which features it reads, how the labels were
/// made and the alarm thresholds fixed on the training data.
struct MonitorModel {
  std::vector<std::string> features;  ///< names (MonitorFeatureNames), in the model's order
  LogisticModel model;
  double grm_threshold = 0.05;  ///< label: hindsight GRM > this
  double beta = 1.0;            ///< Luce-Shepard beta of the labels and features
  double alarm_fpr = 0.1;       ///< the alarm thresholds' false-positive rate on training
  /// Alarm thresholds (a score >= threshold fires), fixed on training data:
  /// (name, threshold) for "monitor" and each baseline score.
  std::vector<std::pair<std::string, double>> alarm_thresholds;
  LogisticOptions options;
  LogisticSummary summary;
  /// What it was trained on: the store(s), scenes, replans, positives.
  std::string trained_on;
  std::size_t scenes = 0, replans = 0, positives = 0;

  /// The alarm threshold of `name`; throws InvalidInput when absent.
  double AlarmThreshold(const std::string& name) const;
};

/// The model as its JSON document (pretty-printed).
std::string MonitorModelToJson(const MonitorModel& m);
/// Parses a model document; throws InvalidInput "<source>: <field>: <rule>"
/// for a wrong format, a missing or mistyped field, sizes that disagree or
/// an unknown feature name.
MonitorModel MonitorModelFromJson(const std::string& text, const std::string& source);
/// Writes the model atomically (storage/atomic_file.h); IoError when it cannot.
void SaveMonitorModel(const MonitorModel& m, const std::string& path);
/// Reads and parses a model file; IoError / InvalidInput.
MonitorModel LoadMonitorModel(const std::string& path);

}  // namespace hindsight
