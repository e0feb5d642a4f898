#include "metrics/overlap.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::size_t> SortedUnique(std::span<const std::size_t> s) {
  std::vector<std::size_t> out(s.begin(), s.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double OverlapOfSortedUnique(const std::vector<std::size_t>& a, const std::vector<std::size_t>& b) {
  if (a.empty()) return kNaN;
  std::vector<std::size_t> both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return static_cast<double>(both.size()) / static_cast<double>(a.size());
}

// 1-based ranks, ties get the average of the ranks they span.
std::vector<double> AverageRanks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> ranks(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;  // mean of i+1 .. j+1
    for (std::size_t t = i; t <= j; ++t) ranks[order[t]] = rank;
    i = j + 1;
  }
  return ranks;
}

}  // namespace

double Overlap(std::span<const std::size_t> a, std::span<const std::size_t> b) {
  return OverlapOfSortedUnique(SortedUnique(a), SortedUnique(b));
}

OverlapMatrix ComputeOverlapMatrix(std::span<const FailureSet> sets) {
  OverlapMatrix m;
  std::vector<std::vector<std::size_t>> unique;
  for (const FailureSet& s : sets) {
    m.names.push_back(s.name);
    unique.push_back(SortedUnique(s.scenes));
  }
  const std::size_t n = sets.size();
  m.values.resize(n * n);
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t c = 0; c < n; ++c)
      m.values[r * n + c] = OverlapOfSortedUnique(unique[r], unique[c]);
  }
  return m;
}

double SpearmanCorrelation(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) {
    ThrowInvalid("SpearmanCorrelation: expected x and y of the same size, got {} and {}", x.size(),
                 y.size());
  }
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isnan(x[i]) || std::isnan(y[i])) continue;
    xs.push_back(x[i]);
    ys.push_back(y[i]);
  }
  if (xs.size() < 2) return kNaN;
  const std::vector<double> rx = AverageRanks(xs), ry = AverageRanks(ys);
  const double mean = 0.5 * static_cast<double>(rx.size() + 1);  // the mean rank, both sides
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const double dx = rx[i] - mean, dy = ry[i] - mean;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

std::vector<std::size_t> OnlyIn(const FailureSet& in, std::span<const FailureSet> not_in) {
  std::vector<std::size_t> out(in.scenes.begin(), in.scenes.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  std::erase_if(out, [&](std::size_t scene) {
    return std::any_of(not_in.begin(), not_in.end(), [&](const FailureSet& other) {
      return std::find(other.scenes.begin(), other.scenes.end(), scene) != other.scenes.end();
    });
  });
  return out;
}

}  // namespace hindsight
