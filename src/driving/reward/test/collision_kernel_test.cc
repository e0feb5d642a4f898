// The float32 collision kernel (driving/reward/collision_kernel.h): hand-worked gaps,
// every instruction-set build bit for bit against the scalar one, and the
// float32 reward within the 1e-5 tolerance of the float64 reference
// (docs/method.md §4.2) on random traffic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "driving/reward/simd.h"
#include "driving/reward/test/random_traffic.h"
#include "driving/reward/tpp.h"

namespace hindsight {
namespace {

using collision_kernel::kBlock;

// Owns the arrays of a collision_kernel::Input.
struct KernelCase {
  int K = 0, H = 0;
  std::vector<float> ex, ey, eh, bx, by, bc, bs, bhl, bhw;
  std::vector<std::int32_t> start{0};
  float kappa = 4.0f, ego_hl = 2.0f, ego_hw = 1.0f;
  float skip_beyond = std::numeric_limits<float>::infinity();

  int Padded() const { return (K + kBlock - 1) / kBlock * kBlock; }
  collision_kernel::Input In() const {
    collision_kernel::Input in;
    in.padded_candidates = Padded();
    in.horizon = H;
    in.ego_x = ex.data(), in.ego_y = ey.data(), in.ego_heading = eh.data();
    in.box_start = start.data();
    in.box_x = bx.data(), in.box_y = by.data(), in.box_cos = bc.data(), in.box_sin = bs.data();
    in.box_hl = bhl.data(), in.box_hw = bhw.data();
    in.kappa = kappa, in.ego_hl = ego_hl, in.ego_hw = ego_hw, in.skip_beyond = skip_beyond;
    return in;
  }
  void AddBox(double x, double y, double heading, double hl, double hw) {
    bx.push_back(static_cast<float>(x)), by.push_back(static_cast<float>(y));
    bc.push_back(static_cast<float>(std::cos(heading)));
    bs.push_back(static_cast<float>(std::sin(heading)));
    bhl.push_back(static_cast<float>(hl)), bhw.push_back(static_cast<float>(hw));
  }
};

std::vector<double> Sums(const KernelCase& c, SimdIsa isa) {
  std::vector<double> sums(c.Padded());
  CollisionSums(c.In(), sums.data(), isa);
  return sums;
}

// One candidate, one step, one box: the ego (4 m x 2 m) at the origin with
// heading `ego_heading`, the other box (4 m x 2 m) where it says.
KernelCase OnePair(double ego_heading, double x, double y, double heading) {
  KernelCase c;
  c.K = 1, c.H = 1;
  c.ex.assign(kBlock, 0.0f), c.ey.assign(kBlock, 0.0f);
  c.eh.assign(kBlock, static_cast<float>(ego_heading));
  c.AddBox(x, y, heading, 2.0, 1.0);
  c.start.push_back(1);
  return c;
}

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

TEST(CollisionKernelTest, HandWorkedGapsOnEveryIsa) {
  constexpr double kPi = std::numbers::pi;
  struct Case {
    double ego_heading, x, y, heading, gap;
  };
  const Case cases[] = {
      {0, 4, 0, 0, 0},               // nose to tail, touching: σ(0) = 1/2
      {0, 10, 0, 0, 6},              // 10 - 2 - 2
      {0, 10, 0, kPi / 2, 7},        // the other turned across: 10 - 2 - 1
      {0, 0, 5, 0, 3},               // side by side: 5 - 1 - 1
      {kPi / 2, 0, 10, kPi / 2, 6},  // both heading +y
      {-kPi, -10, 0, 0, 6},          // ego heading -x (quadrant -2)
      {0, 1, 0, 0, -2},              // overlapping: 3 m along x, 2 m across; the smaller
      // Centres equal, ego turned 3π/4: on every axis |Δ·u| = 0, and the
      // other's extent projected on the ego's axes (and the ego's on its) is
      // (2 + 1)/√2; the largest of the four terms is on a width axis.
      {3 * kPi / 4, 0, 0, 0, -(1.0 + 3.0 / std::numbers::sqrt2)},
  };
  for (SimdIsa isa : AvailableSimdIsas()) {
    for (const Case& k : cases) {
      const KernelCase c = OnePair(k.ego_heading, k.x, k.y, k.heading);
      const double gap = k.gap;
      const double expected = Sigmoid(-4.0 * gap);
      EXPECT_NEAR(Sums(c, isa)[0], expected, 1e-5 * expected) << SimdIsaName(isa) << " gap " << gap;
    }
  }
}

TEST(CollisionKernelTest, PairsBeyondTheSkipDistanceAddExactlyZero) {
  for (SimdIsa isa : AvailableSimdIsas()) {
    KernelCase c = OnePair(0, 40, 0, 0);  // cheap bound: 40 - 2 = 38 m
    c.skip_beyond = 37.9f;
    EXPECT_EQ(Sums(c, isa)[0], 0.0) << SimdIsaName(isa);
    c.skip_beyond = 38.1f;  // computed: σ(-4·36) ≈ 2.9e-63 underflows float32, the
    EXPECT_GE(Sums(c, isa)[0], 0.0) << SimdIsaName(isa);  // clamp keeps it finite
  }
}

// Random traffic: candidates fanning out from the origin, boxes near and far,
// some overlapping, headings anywhere in [-π, π], K not a multiple of 16.
KernelCase RandomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KernelCase c;
  c.K = 1 + static_cast<int>(rng() % 100);
  c.H = 1 + static_cast<int>(rng() % 30);
  const int P = c.Padded();
  c.kappa = static_cast<float>(2.0 + 3.0 * (u(rng) + 1.0));
  c.skip_beyond = (rng() % 3 == 0) ? std::numeric_limits<float>::infinity() : 12.0f;
  for (int h = 0; h < c.H; ++h) {
    for (int k = 0; k < P; ++k) {
      const double t = (h + 1) * 0.1, v = 10.0 + 3.0 * u(rng);
      c.ex.push_back(static_cast<float>(v * t));
      c.ey.push_back(static_cast<float>(3.0 * u(rng) * t));
      c.eh.push_back(static_cast<float>(std::numbers::pi * u(rng)));
    }
    const int boxes = static_cast<int>(rng() % 13);
    for (int j = 0; j < boxes; ++j)
      c.AddBox(30 * u(rng), 15 * u(rng), std::numbers::pi * u(rng), 1.0 + u(rng) * 0.5 + 1.2,
               0.95 + 0.2 * u(rng));
    c.start.push_back(static_cast<std::int32_t>(c.bx.size()));
  }
  return c;
}

TEST(CollisionKernelTest, EveryIsaGivesTheScalarBits) {
  const std::vector<SimdIsa> isas = AvailableSimdIsas();
  std::mt19937_64 rng(7);
  std::size_t compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const KernelCase c = RandomCase(rng);
    const std::vector<double> scalar = Sums(c, SimdIsa::kScalar);
    for (SimdIsa isa : isas) {
      const std::vector<double> other = Sums(c, isa);
      ASSERT_EQ(std::memcmp(scalar.data(), other.data(), scalar.size() * sizeof(double)), 0)
          << SimdIsaName(isa) << " differs from scalar on trial " << trial;
      compared += isa != SimdIsa::kScalar;
    }
  }
  std::string names;
  for (SimdIsa isa : isas) names += " " + std::string(SimdIsaName(isa));
  std::printf("compared with scalar on this CPU:%s\n", names.c_str());
  if (compared == 0) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512: only scalar ran";
}

// The float32 reward against the float64 reference on random traffic with a
// lane map, contacts included: within 1e-5 relative to max(1, |r|), and the
// same bits whichever build runs.
TEST(CollisionKernelTest, Float32RewardWithinToleranceOfReferenceOnEveryIsa) {
  RoadMap map;
  map.lanes.push_back({"l0", {{50, 20}, {150, 20}, {250, 21}}, 3.5});
  map.lanes.push_back({"l1", {{50, 23.5}, {150, 23.5}, {250, 24.5}}, 3.5});
  const LaneLocator lanes(map);
  TppReward reward(TppParams{});
  std::mt19937_64 rng(11);
  double worst = 0.0;
  int contacts = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int H = 30, K = 1 + static_cast<int>(rng() % 100);
    test::RandomTrafficOptions o;
    o.candidates = K, o.origin = {100.0, 20.0}, o.lane_y = 1.75, o.lane_spread = 4;
    o.other_heading = 0.2, o.candidate_heading = 0.1, o.unwrapped_every = 7;
    const test::RandomTraffic t = test::DrawTraffic(rng, o);
    const std::vector<AgentFuture>& others = t.others;
    const std::vector<State>& cands = t.candidates;
    RewardContext ctx;
    ctx.ego_now = {100.0, 20.0, 0, 10};
    ctx.ego_size = {4.5, 1.9};
    ctx.horizon = H;
    ctx.others = others;
    ctx.lanes = &lanes;
    std::vector<double> exact(K);
    reward.EvaluateExact(ctx, cands, exact);
    std::vector<double> first;
    for (SimdIsa isa : AvailableSimdIsas()) {
      ForceSimdIsa(isa);
      std::vector<double> f32(K);
      reward.EvaluateFloat32(ctx, cands, f32);
      for (int k = 0; k < K; ++k) {
        const double err = std::abs(f32[k] - exact[k]) / std::max(1.0, std::abs(exact[k]));
        worst = std::max(worst, err);
        contacts += isa == SimdIsa::kScalar &&
                    reward.Terms(ctx, std::span(cands).subspan(k * H, H)).collision > 1e-3;
      }
      if (first.empty()) first = f32;
      EXPECT_EQ(std::memcmp(first.data(), f32.data(), K * sizeof(double)), 0) << SimdIsaName(isa);
    }
    ForceSimdIsa(std::nullopt);
  }
  std::printf("float32 vs reference: worst relative error %.3g; %d candidates near contact\n",
              worst, contacts);
  EXPECT_GT(contacts, 50);  // the test exercises the kernel where it matters
  EXPECT_LE(worst, 1e-5);
}

TEST(SimdIsaTest, NamesRoundTripAndScalarIsAlwaysAvailable) {
  for (SimdIsa isa : {SimdIsa::kScalar, SimdIsa::kAvx2, SimdIsa::kAvx512})
    EXPECT_EQ(ParseSimdIsa(SimdIsaName(isa)), isa);
  EXPECT_FALSE(ParseSimdIsa("sse9"));
  EXPECT_TRUE(SimdIsaAvailable(SimdIsa::kScalar));
  EXPECT_EQ(AvailableSimdIsas().front(), SimdIsa::kScalar);
}

}  // namespace
}  // namespace hindsight
