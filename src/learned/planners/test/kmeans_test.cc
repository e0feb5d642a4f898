#include "learned/planners/kmeans.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/test/error_of.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

KMeansOptions Options(int k, std::uint64_t seed = 0, int restarts = 4) {
  KMeansOptions o;
  o.num_clusters = k;
  o.seed = seed;
  o.restarts = restarts;
  return o;
}

// Labelled blobs: `sizes[c]` points around centre c, in 2-D, noise stddev 0.1.
struct Blobs {
  std::vector<double> points;
  std::vector<int> labels;
};
Blobs MakeBlobs(const std::vector<std::pair<double, double>>& centres,
                const std::vector<int>& sizes, std::uint64_t seed) {
  Rng rng(seed);
  Blobs b;
  for (std::size_t c = 0; c < centres.size(); ++c)
    for (int i = 0; i < sizes[c]; ++i) {
      b.points.push_back(centres[c].first + 0.1 * rng.Normal());
      b.points.push_back(centres[c].second + 0.1 * rng.Normal());
      b.labels.push_back(static_cast<int>(c));
    }
  return b;
}

// Whether `assignment` equals `labels` up to a renaming of the clusters.
bool SamePartition(const std::vector<int>& assignment, const std::vector<int>& labels) {
  std::map<int, int> label_of_cluster, cluster_of_label;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    auto [a, new_a] = label_of_cluster.emplace(assignment[i], labels[i]);
    auto [b, new_b] = cluster_of_label.emplace(labels[i], assignment[i]);
    if (a->second != labels[i] || b->second != assignment[i]) return false;
  }
  return true;
}

TEST(KMeansTest, DefaultOptionsAreValid) { EXPECT_EQ(KMeansOptions{}.Validate(), ""); }

TEST(KMeansTest, HandWorkedTwoClustersInOneDimension) {
  // {0, 1} and {10, 11}: centroids 0.5 and 10.5, inertia 4 * 0.5^2 = 1.
  const std::vector<double> points = {0.0, 10.0, 1.0, 11.0};
  const KMeansResult r = KMeans(points, 1, Options(2));
  ASSERT_EQ(r.centroids.size(), 2u);
  const double lo = std::min(r.centroids[0], r.centroids[1]);
  const double hi = std::max(r.centroids[0], r.centroids[1]);
  EXPECT_DOUBLE_EQ(lo, 0.5);
  EXPECT_DOUBLE_EQ(hi, 10.5);
  EXPECT_DOUBLE_EQ(r.inertia, 1.0);
  EXPECT_EQ(r.assignment[0], r.assignment[2]);
  EXPECT_EQ(r.assignment[1], r.assignment[3]);
  EXPECT_NE(r.assignment[0], r.assignment[1]);
  EXPECT_EQ(r.cluster_sizes, (std::vector<int>{2, 2}));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.num_clusters, 2);
  EXPECT_EQ(r.dims, 1);
}

TEST(KMeansTest, OneClusterIsTheMean) {
  // (0,0), (2,0), (1,3): mean (1, 1); inertia 2 + 2 + 4 = 8.
  const std::vector<double> points = {0, 0, 2, 0, 1, 3};
  const KMeansResult r = KMeans(points, 2, Options(1));
  EXPECT_DOUBLE_EQ(r.centroids[0], 1.0);
  EXPECT_DOUBLE_EQ(r.centroids[1], 1.0);
  EXPECT_DOUBLE_EQ(r.inertia, 8.0);
  EXPECT_EQ(r.assignment, (std::vector<int>{0, 0, 0}));
}

TEST(KMeansTest, AsManyClustersAsPointsHaveZeroInertia) {
  const std::vector<double> points = {0, 0, 5, 1, -3, 2, 7, 7};
  const KMeansResult r = KMeans(points, 2, Options(4));
  EXPECT_DOUBLE_EQ(r.inertia, 0.0);
  EXPECT_EQ(r.cluster_sizes, (std::vector<int>{1, 1, 1, 1}));
}

TEST(KMeansTest, RecoversUnequalSeparatedBlobsIncludingSmallOnes) {
  // Six blobs like the six joint outcomes: two of them ten times rarer.
  const Blobs b =
      MakeBlobs({{0, 0}, {3, 0}, {0, 3}, {3, 3}, {6, 0}, {6, 3}}, {300, 300, 170, 170, 30, 30}, 7);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const KMeansResult r = KMeans(b.points, 2, Options(6, seed, 8));
    EXPECT_TRUE(SamePartition(r.assignment, b.labels)) << "seed " << seed;
    EXPECT_TRUE(r.converged);
  }
}

TEST(KMeansTest, SameSeedReplaysBitForBit) {
  const Blobs b = MakeBlobs({{0, 0}, {1, 0}, {0, 1}}, {50, 50, 50}, 3);  // overlapping
  const KMeansResult x = KMeans(b.points, 2, Options(3, 11));
  const KMeansResult y = KMeans(b.points, 2, Options(3, 11));
  EXPECT_EQ(x.centroids, y.centroids);
  EXPECT_EQ(x.assignment, y.assignment);
  EXPECT_EQ(x.inertia, y.inertia);
  EXPECT_EQ(x.restart, y.restart);
}

TEST(KMeansTest, MoreRestartsNeverEndWorse) {
  // Restart 0 is the same draw in both runs, and the best restart wins.
  const Blobs b = MakeBlobs({{0, 0}, {1, 0}, {0, 1}, {1, 1}}, {40, 40, 40, 40}, 5);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const double one = KMeans(b.points, 2, Options(4, seed, 1)).inertia;
    const double many = KMeans(b.points, 2, Options(4, seed, 10)).inertia;
    EXPECT_LE(many, one) << "seed " << seed;
  }
}

TEST(KMeansTest, AssignmentIsTheNearestCentroid) {
  const Blobs b = MakeBlobs({{0, 0}, {1, 0}, {0, 1}}, {60, 60, 60}, 9);
  const KMeansResult r = KMeans(b.points, 2, Options(3, 2));
  double inertia = 0.0;
  for (std::size_t i = 0; i < b.labels.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    int best_c = -1;
    for (int c = 0; c < 3; ++c) {
      const double dx = b.points[2 * i] - r.centroids[2 * c];
      const double dy = b.points[2 * i + 1] - r.centroids[2 * c + 1];
      if (dx * dx + dy * dy < best) {
        best = dx * dx + dy * dy;
        best_c = c;
      }
    }
    EXPECT_EQ(r.assignment[i], best_c) << i;
    inertia += best;
  }
  EXPECT_NEAR(r.inertia, inertia, 1e-9);
}

TEST(KMeansTest, FewerDistinctPointsThanClustersStillWorks) {
  // Three copies of one point and one other point, k = 3: no crash, every
  // point at distance 0 from a centroid.
  const std::vector<double> points = {1, 1, 1, 1, 1, 1, 4, 4};
  const KMeansResult r = KMeans(points, 2, Options(3));
  EXPECT_DOUBLE_EQ(r.inertia, 0.0);
  EXPECT_EQ(r.assignment[0], r.assignment[1]);
  EXPECT_NE(r.assignment[0], r.assignment[3]);
}

TEST(KMeansTest, BadInputsAreRejected) {
  const std::vector<double> points = {0, 1, 2, 3};
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 1, Options(5)); }),
              HasSubstr("4 points: needs at least num_clusters = 5"));
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 0, Options(1)); }), HasSubstr("dims = 0"));
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 3, Options(1)); }),
              HasSubstr("points.size() = 4: must be a multiple of dims = 3"));
  const std::vector<double> nan = {0, 1, std::nan(""), 3};
  EXPECT_THAT(ErrorOf([&] { KMeans(nan, 2, Options(1)); }),
              HasSubstr("points[1, 0] = nan: must be finite"));
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 1, Options(0)); }),
              HasSubstr("KMeansOptions.num_clusters = 0"));
  KMeansOptions o = Options(1);
  o.restarts = 0;
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 1, o); }), HasSubstr("restarts = 0"));
  o = Options(1);
  o.max_iterations = 0;
  EXPECT_THAT(ErrorOf([&] { KMeans(points, 1, o); }), HasSubstr("max_iterations = 0"));
}

}  // namespace
}  // namespace hindsight::learned::planners
