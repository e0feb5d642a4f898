// The lane kernel (driving/reward/lane_kernel.h): on every instruction-set build the
// same bits as LaneLocator::Query summed step by step, on maps with lanes of
// different widths, exact ties, points outside the grid and in cells answered
// by the full scan, points inside the band (the early stop) and beyond it,
// and candidate counts that are not a multiple of the block.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "driving/map/road_map.h"
#include "driving/reward/simd.h"

namespace hindsight {
namespace {

using lane_kernel::kBlock;

// The lane term's Σ_h per candidate the way the scalar reward used to
// compute it, one LaneLocator::Query a point: the kernel's oracle.
std::vector<double> QuerySums(const LaneLocator& lanes, const std::vector<Point2>& points, int K,
                              int H, double ego_width) {
  std::vector<double> sums(K, 0.0);
  for (int k = 0; k < K; ++k) {
    for (int h = 0; h < H; ++h) {
      const LaneLocator::Nearest n = lanes.Query(points[static_cast<std::size_t>(k) * H + h]);
      if (n.lane >= 0) sums[k] += std::max(0.0, n.distance_m - 0.5 * (n.width_m - ego_width));
    }
  }
  return sums;
}

// The same sums by the kernel of `isa`; points are [K][H].
std::vector<double> KernelSums(const LaneLocator& lanes, const std::vector<Point2>& points, int K,
                               int H, double ego_width, SimdIsa isa) {
  const int P = (K + kBlock - 1) / kBlock * kBlock;
  std::vector<double> x(static_cast<std::size_t>(P) * H), y(x.size());
  for (int h = 0; h < H; ++h) {
    for (int k = 0; k < P; ++k) {
      const Point2& p = points[static_cast<std::size_t>(std::min(k, K - 1)) * H + h];
      x[static_cast<std::size_t>(h) * P + k] = p.x_m;
      y[static_cast<std::size_t>(h) * P + k] = p.y_m;
    }
  }
  lane_kernel::Input in;
  in.grid = lanes.grid();
  in.lane_width = lanes.widths_m();
  in.min_lane_width = lanes.min_width_m();
  in.ego_width = ego_width;
  in.candidates = K;
  in.padded_candidates = P;
  in.horizon = H;
  in.x = x.data(), in.y = y.data();
  std::vector<double> sums(P);
  LaneExcessSums(in, sums.data(), isa);
  sums.resize(K);
  return sums;
}

void ExpectSameBits(const std::vector<double>& want, const std::vector<double>& got,
                    const std::string& what) {
  ASSERT_EQ(want.size(), got.size()) << what;
  for (std::size_t k = 0; k < want.size(); ++k)
    ASSERT_EQ(std::memcmp(&want[k], &got[k], sizeof(double)), 0)
        << what << ": candidate " << k << ": " << want[k] << " vs " << got[k];
}

TEST(LaneKernelTest, HandWorkedExcessOnEveryIsa) {
  // One straight lane 4 m wide along y = 0; ego 2 m wide: the free half
  // width is (4 - 2) / 2 = 1 m. Points at y = 0.5, 3, -2.5 and 1 m past the
  // end at (11, 1.75): excesses 0, 2, 1.5 and |(1, 1.75)| - 1.
  RoadMap map;
  map.lanes.push_back({"l0", {{0, 0}, {10, 0}}, 4.0, {}, {}, {}, {}});
  const LaneLocator lanes(map);
  const std::vector<Point2> points{{2, 0.5}, {5, 3}, {8, -2.5}, {11, 1.75}};
  const double want = 0 + 2 + 1.5 + (std::hypot(1.0, 1.75) - 1);
  for (SimdIsa isa : AvailableSimdIsas()) {
    const std::vector<double> sums = KernelSums(lanes, points, 1, 4, 2.0, isa);
    EXPECT_NEAR(sums[0], want, 1e-12) << SimdIsaName(isa);
  }
}

// Random roads: lanes of different widths, some sharing a centreline (exact
// ties, broken by the lower lane index), candidates spread far enough that
// some points leave the grid and some land in cells answered by the scan.
TEST(LaneKernelTest, EveryIsaGivesTheQueryBits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t points_checked = 0;
  for (int trial = 0; trial < 120; ++trial) {
    RoadMap map;
    const int num_lanes = 1 + static_cast<int>(rng() % 4);
    for (int l = 0; l < num_lanes; ++l) {
      std::vector<Point2> line;
      const double offset = 3.5 * l, bend = 3 * u(rng);
      for (int i = 0; i <= 30; ++i)
        line.push_back({i * 4.0 - 60, offset + bend * std::sin(i * 0.15)});
      const double width = trial % 3 == 0 ? 3.5 : 3.0 + 0.8 * (u(rng) + 1) / 2;
      map.lanes.push_back({"l" + std::to_string(l), line, width, {}, {}, {}, {}});
    }
    if (trial % 5 == 0) {  // a duplicate of lane 0, wider: ties everywhere along it
      Lane twin = map.lanes[0];
      twin.id = "twin", twin.width_m += 1.0;
      map.lanes.push_back(twin);
    }
    const LaneLocator lanes(map);
    const int K = 1 + static_cast<int>(rng() % 40), H = 1 + static_cast<int>(rng() % 30);
    const double spread = trial % 4 == 0 ? 60.0 : 6.0;  // far: outside the grid's margin
    const double ego_width = trial % 7 == 0 ? 4.5 : 1.8 + 0.4 * (u(rng) + 1) / 2;  // 4.5: no band
    std::vector<Point2> points;
    for (int k = 0; k < K; ++k) {
      const double lateral = spread * u(rng), start = 50 * u(rng);
      for (int h = 0; h < H; ++h) points.push_back({start + 1.2 * h, lateral + 0.05 * h * u(rng)});
    }
    const std::vector<double> want = QuerySums(lanes, points, K, H, ego_width);
    for (SimdIsa isa : AvailableSimdIsas())
      ExpectSameBits(want, KernelSums(lanes, points, K, H, ego_width, isa),
                     std::string(SimdIsaName(isa)) + " trial " + std::to_string(trial));
    points_checked += points.size();
  }
  EXPECT_GT(points_checked, 10000u);
}

// A point that is neither in the grid nor in a listed cell takes the scan;
// the index's lists are empty exactly for the cells answered by the scan
// (geometry/polyline_grid.h), which the AVX-512 build relies on.
TEST(LaneKernelTest, ScanCellsAreExactlyTheCellsWithoutAList) {
  RoadMap map;
  map.lanes.push_back({"a", {{0, 0}, {5, 0}}, 3.5, {}, {}, {}, {}});
  map.lanes.push_back({"b", {{300, 300}, {305, 300}}, 3.5, {}, {}, {}, {}});
  const LaneLocator lanes(map);
  const PolylineGrid g = lanes.grid();
  std::size_t scan_cells = 0;
  for (long c = 0; c < g.nx * g.ny; ++c) {
    const bool empty = g.cell_start[c + 1] == g.cell_start[c];
    ASSERT_EQ(empty, g.cell_scan[c] != 0) << "cell " << c;
    scan_cells += empty;
  }
  EXPECT_GT(scan_cells, 0u);  // the 300 m between the two lanes
  std::vector<Point2> points;
  for (double t = 0; t <= 1.0; t += 1.0 / 64) points.push_back({-40 + 380 * t, -40 + 380 * t});
  const int H = static_cast<int>(points.size());
  const std::vector<double> want = QuerySums(lanes, points, 1, H, 2.0);
  for (SimdIsa isa : AvailableSimdIsas())
    ExpectSameBits(want, KernelSums(lanes, points, 1, H, 2.0, isa), std::string(SimdIsaName(isa)));
}

}  // namespace
}  // namespace hindsight
