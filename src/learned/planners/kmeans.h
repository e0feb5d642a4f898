// k-means clustering (torch-free): seeded k-means++ initialisation (Arthur
// and Vassilvitskii 2007) followed by Lloyd iterations, best of several
// restarts. The VQ-VAE initialises its codebook with it (vqvae.h): the
// centroids of the encoder outputs of the training set, so that each code
// starts as one cluster of trajectories, i.e. one joint outcome.
//
// Points are [N, D] row-major doubles. Distances are squared Euclidean.
// Determinism: restart r draws only from Rng(DeriveSeed(seed, r)); ties
// (equal distances) go to the lower centroid index; so the result replays bit
// for bit from the seed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace hindsight::learned::planners {

/// Options of KMeans.
struct KMeansOptions {
  /// k, the number of clusters; in [1, 100000] and <= the number of points.
  int num_clusters = 6;
  /// Lloyd iterations per restart at most (stops earlier when no assignment
  /// changes); in [1, 100000].
  int max_iterations = 100;
  /// Independent k-means++ seedings, each refined by Lloyd; the lowest
  /// inertia wins (ties to the earlier restart); in [1, 1000].
  int restarts = 4;
  /// Seed of the k-means++ draws.
  std::uint64_t seed = 0;

  /// Empty when valid, else "num_clusters = 0: must be in [1, 100000]".
  std::string Validate() const;
};

/// The clustering that KMeans found.
struct KMeansResult {
  int num_clusters = 0;            ///< k
  int dims = 0;                    ///< D
  std::vector<double> centroids;   ///< [k, D] row-major
  std::vector<int> assignment;     ///< [N], the nearest centroid of each point
  std::vector<int> cluster_sizes;  ///< [k], points assigned to each centroid
  double inertia = 0.0;            ///< Σ_n ||x_n − c_{assignment[n]}||²
  int iterations = 0;              ///< Lloyd iterations of the winning restart
  bool converged = false;          ///< its assignments stopped changing
  int restart = 0;                 ///< which restart won
};

/// Clusters the N = points.size() / dims points of `points` ([N, D]
/// row-major) into k = options.num_clusters clusters.
///
/// k-means++: the first centre is point rng.Below(N); each next one is point
/// i with probability D(i)² / Σ D² (one rng.Uniform() per centre, searched
/// in the cumulative sums), D(i) the distance to the nearest centre chosen
/// so far; when every D(i) is 0 (fewer than k distinct points) it is
/// rng.Below(N). Lloyd: assign each point to its nearest centroid, move each
/// centroid to the mean of its points; a centroid left without points moves
/// to the point farthest from its own centroid (lowest index on ties), which
/// is then reassigned to it. The returned assignment is the nearest centroid
/// of each point under the returned centroids.
///
/// Throws InvalidInput when options fail Validate, dims < 1, points.size() is
/// not a multiple of dims, N < k, or a coordinate is not finite.
KMeansResult KMeans(std::span<const double> points, int dims, const KMeansOptions& options);

}  // namespace hindsight::learned::planners
