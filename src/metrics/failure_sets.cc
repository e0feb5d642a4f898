#include "metrics/failure_sets.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace hindsight {
namespace {

bool IsRankingMetric(std::string_view metric) {
  return std::find(kRankingMetrics.begin(), kRankingMetrics.end(), metric) != kRankingMetrics.end();
}

}  // namespace

Aggregate ParseAggregate(std::string_view text) {
  if (text == "mean") return Aggregate::kMean;
  if (text == "worst") return Aggregate::kWorst;
  ThrowInvalid("{}: not an aggregate (known: mean, worst)", text);
}

std::string_view AggregateName(Aggregate aggregate) {
  return aggregate == Aggregate::kWorst ? "worst" : "mean";
}

std::string RankingColumn(std::string_view metric, Aggregate aggregate) {
  if (!IsRankingMetric(metric)) {
    ThrowInvalid("{}: not a metric (known: {})", metric, fmt::join(kRankingMetrics, ", "));
  }
  if (metric == "trfd") return columns::kTrfdMaxQ;
  return fmt::format("{}{}", metric, aggregate == Aggregate::kWorst ? "_wst" : "_avg");
}

std::vector<std::string> ParseMetricList(std::string_view text) {
  std::vector<std::string> metrics;
  std::string item;
  auto flush = [&] {
    if (item.empty()) return;
    RankingColumn(item, Aggregate::kMean);  // throws InvalidInput naming an unknown item
    metrics.push_back(item);
    item.clear();
  };
  for (char ch : text) {
    if (ch == ',') {
      flush();
    } else if (ch != ' ') {
      item += ch;
    }
  }
  flush();
  return metrics;
}

std::vector<double> ScoreColumn(const ScoreTable& table, std::string_view column) {
  const int c = table.FindColumn(std::string(column));
  if (c < 0) {
    ThrowInvalid("has no column {} (it has: {}); score with the metric first", column,
                 fmt::join(table.columns, ", "));
  }
  std::vector<double> values(table.scenes.size());
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = table.at(i, c);
  return values;
}

std::vector<std::string> AvailableMetrics(const ScoreTable& table, Aggregate aggregate) {
  std::vector<std::string> metrics;
  for (std::string_view m : kRankingMetrics) {
    bool has = table.FindColumn(RankingColumn(m, aggregate)) >= 0;
    if (m == "trfd") has = has && table.FindColumn(columns::kTrfdFlag) >= 0;
    if (has) metrics.emplace_back(m);
  }
  return metrics;
}

MineResult MineTable(const ScoreTable& table, std::string_view metric, const TopSpec& top,
                     Aggregate aggregate) {
  MineResult result;
  result.column = RankingColumn(metric, aggregate);
  const std::vector<double> score = ScoreColumn(table, result.column);
  result.num_scored = static_cast<std::size_t>(
      std::count_if(score.begin(), score.end(), [](double v) { return !std::isnan(v); }));
  for (std::size_t i : MineTop(score, table.scenes, top)) result.scenes.push_back({i, score[i]});
  return result;
}

std::vector<FailureSet> BuildFailureSets(const ScoreTable& table,
                                         std::span<const std::string> metrics, const TopSpec& top,
                                         Aggregate aggregate) {
  std::vector<FailureSet> sets;
  for (const std::string& m : metrics) {
    const std::string column = RankingColumn(m, aggregate);
    if (m == "trfd") {
      sets.push_back({m, MineFlagged(ScoreColumn(table, columns::kTrfdFlag))});
    } else {
      sets.push_back({m, MineTop(ScoreColumn(table, column), table.scenes, top)});
    }
  }
  return sets;
}

CorrelationMatrix RankCorrelationMatrix(const ScoreTable& table,
                                        std::span<const std::string> metrics, Aggregate aggregate) {
  CorrelationMatrix m;
  std::vector<std::vector<double>> scores;
  for (const std::string& metric : metrics) {
    m.names.push_back(metric);
    scores.push_back(ScoreColumn(table, RankingColumn(metric, aggregate)));
  }
  const std::size_t n = metrics.size();
  m.values.resize(n * n);
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t c = 0; c < n; ++c)
      m.values[r * n + c] = SpearmanCorrelation(scores[r], scores[c]);
  }
  return m;
}

std::vector<std::size_t> ParseOnlySpec(std::string_view spec,
                                       std::span<const std::string> metrics) {
  std::vector<std::size_t> picked;
  for (std::size_t start = 0;;) {
    const std::size_t dash = spec.find('-', start);
    const std::string_view name = spec.substr(start, dash - start);
    const auto it = std::find(metrics.begin(), metrics.end(), name);
    if (it == metrics.end())
      ThrowInvalid("{}: \"{}\" is not one of the compared metrics ({})", spec, name,
                   fmt::join(metrics, ", "));
    picked.push_back(static_cast<std::size_t>(it - metrics.begin()));
    if (dash == std::string_view::npos) break;
    start = dash + 1;
  }
  if (picked.size() < 2) ThrowInvalid("{}: expected A-B[-C...]", spec);
  return picked;
}

}  // namespace hindsight
