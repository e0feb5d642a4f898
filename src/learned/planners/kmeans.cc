#include "learned/planners/kmeans.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/random.h"

namespace hindsight::learned::planners {
namespace {

struct Points {
  std::span<const double> values;
  int n = 0, d = 0;
  const double* row(int i) const { return values.data() + static_cast<std::size_t>(i) * d; }
};

double SquaredDistance(const double* a, const double* b, int d) {
  double s = 0.0;
  for (int j = 0; j < d; ++j) {
    const double diff = a[j] - b[j];
    s += diff * diff;
  }
  return s;
}

// The nearest centroid of point `x` (ties to the lower index) and its squared distance.
std::pair<int, double> Nearest(const double* x, const std::vector<double>& centroids, int k,
                               int d) {
  int best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int c = 0; c < k; ++c) {
    const double d2 = SquaredDistance(x, centroids.data() + static_cast<std::size_t>(c) * d, d);
    if (d2 < best_d2) {
      best = c;
      best_d2 = d2;
    }
  }
  return {best, best_d2};
}

std::vector<double> KMeansPlusPlus(const Points& p, int k, Rng& rng) {
  std::vector<double> centroids;
  centroids.reserve(static_cast<std::size_t>(k) * p.d);
  auto add = [&](int i) { centroids.insert(centroids.end(), p.row(i), p.row(i) + p.d); };
  add(static_cast<int>(rng.Below(static_cast<std::uint64_t>(p.n))));
  std::vector<double> d2(p.n);
  for (int i = 0; i < p.n; ++i) d2[i] = SquaredDistance(p.row(i), centroids.data(), p.d);
  for (int c = 1; c < k; ++c) {
    double total = 0.0;
    for (double v : d2) total += v;
    int chosen = -1;
    if (total > 0.0) {
      const double target = rng.Uniform() * total;
      double cumulative = 0.0;
      for (int i = 0; i < p.n; ++i) {
        cumulative += d2[i];
        if (d2[i] > 0.0 && cumulative > target) {
          chosen = i;
          break;
        }
      }
      if (chosen < 0)  // rounding: the last point with weight
        for (int i = p.n - 1; i >= 0 && chosen < 0; --i)
          if (d2[i] > 0.0) chosen = i;
    } else {
      chosen = static_cast<int>(rng.Below(static_cast<std::uint64_t>(p.n)));
    }
    add(chosen);
    const double* newest = centroids.data() + static_cast<std::size_t>(c) * p.d;
    for (int i = 0; i < p.n; ++i) d2[i] = std::min(d2[i], SquaredDistance(p.row(i), newest, p.d));
  }
  return centroids;
}

// Assigns every point to its nearest centroid; returns whether any assignment changed.
bool Assign(const Points& p, const std::vector<double>& centroids, int k,
            std::vector<int>* assignment) {
  bool changed = false;
  for (int i = 0; i < p.n; ++i) {
    const int c = Nearest(p.row(i), centroids, k, p.d).first;
    if ((*assignment)[i] != c) {
      (*assignment)[i] = c;
      changed = true;
    }
  }
  return changed;
}

// Moves each centroid to the mean of its points; an empty cluster takes the
// point farthest from its centroid (which then belongs to it).
void Update(const Points& p, int k, std::vector<int>* assignment, std::vector<double>* centroids) {
  std::vector<double> sums(static_cast<std::size_t>(k) * p.d, 0.0);
  std::vector<int> sizes(k, 0);
  for (int i = 0; i < p.n; ++i) {
    const int c = (*assignment)[i];
    ++sizes[c];
    for (int j = 0; j < p.d; ++j) sums[static_cast<std::size_t>(c) * p.d + j] += p.row(i)[j];
  }
  for (int c = 0; c < k; ++c)
    if (sizes[c] > 0)
      for (int j = 0; j < p.d; ++j)
        (*centroids)[static_cast<std::size_t>(c) * p.d + j] =
            sums[static_cast<std::size_t>(c) * p.d + j] / sizes[c];
  for (int c = 0; c < k; ++c) {
    if (sizes[c] > 0) continue;
    int farthest = -1;
    double farthest_d2 = -1.0;
    for (int i = 0; i < p.n; ++i) {
      const int own = (*assignment)[i];
      if (sizes[own] <= 1) continue;  // do not empty another cluster
      const double d2 =
          SquaredDistance(p.row(i), centroids->data() + static_cast<std::size_t>(own) * p.d, p.d);
      if (d2 > farthest_d2) {
        farthest = i;
        farthest_d2 = d2;
      }
    }
    if (farthest < 0) continue;  // every cluster has one point: nothing to take
    --sizes[(*assignment)[farthest]];
    (*assignment)[farthest] = c;
    sizes[c] = 1;
    std::copy(p.row(farthest), p.row(farthest) + p.d,
              centroids->begin() + static_cast<std::ptrdiff_t>(c) * p.d);
  }
}

KMeansResult Finish(const Points& p, int k, std::vector<double> centroids) {
  KMeansResult r;
  r.num_clusters = k;
  r.dims = p.d;
  r.assignment.assign(p.n, 0);
  r.cluster_sizes.assign(k, 0);
  for (int i = 0; i < p.n; ++i) {
    const auto [c, d2] = Nearest(p.row(i), centroids, k, p.d);
    r.assignment[i] = c;
    ++r.cluster_sizes[c];
    r.inertia += d2;
  }
  r.centroids = std::move(centroids);
  return r;
}

}  // namespace

std::string KMeansOptions::Validate() const {
  if (num_clusters < 1 || num_clusters > 100000)
    return fmt::format("num_clusters = {}: must be in [1, 100000]", num_clusters);
  if (max_iterations < 1 || max_iterations > 100000)
    return fmt::format("max_iterations = {}: must be in [1, 100000]", max_iterations);
  if (restarts < 1 || restarts > 1000)
    return fmt::format("restarts = {}: must be in [1, 1000]", restarts);
  return "";
}

KMeansResult KMeans(std::span<const double> points, int dims, const KMeansOptions& options) {
  if (const std::string e = options.Validate(); !e.empty()) ThrowInvalid("KMeansOptions.{}", e);
  if (dims < 1) ThrowInvalid("KMeans: dims = {}: must be >= 1", dims);
  if (points.size() % static_cast<std::size_t>(dims) != 0)
    ThrowInvalid("KMeans: points.size() = {}: must be a multiple of dims = {}", points.size(),
                 dims);
  const Points p{points, static_cast<int>(points.size() / dims), dims};
  const int k = options.num_clusters;
  if (p.n < k) ThrowInvalid("KMeans: {} points: needs at least num_clusters = {}", p.n, k);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i]))
      ThrowInvalid("KMeans: points[{}, {}] = {}: must be finite", i / dims, i % dims, points[i]);

  KMeansResult best;
  for (int restart = 0; restart < options.restarts; ++restart) {
    Rng rng(DeriveSeed(options.seed, static_cast<std::uint64_t>(restart)));
    std::vector<double> centroids = KMeansPlusPlus(p, k, rng);
    std::vector<int> assignment(p.n, -1);
    int iterations = 0;
    bool converged = false;
    while (iterations < options.max_iterations) {
      ++iterations;
      if (!Assign(p, centroids, k, &assignment) && iterations > 1) {
        converged = true;
        break;
      }
      Update(p, k, &assignment, &centroids);
    }
    KMeansResult r = Finish(p, k, std::move(centroids));
    r.iterations = iterations;
    r.converged = converged;
    r.restart = restart;
    if (restart == 0 || r.inertia < best.inertia) best = std::move(r);
  }
  return best;
}

}  // namespace hindsight::learned::planners
