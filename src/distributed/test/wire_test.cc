#include "distributed/wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"

namespace hindsight {
namespace {

// A scene with every kind of field, odd values included (-0.0, subnormals,
// optional fields both ways).
Deployment OddScene() {
  Deployment d;
  d.scene = "odd scene \xc3\xa9";
  d.dt_s = 0.1;
  d.seed = -7;
  Lane a;
  a.id = "a";
  a.centerline = {{0.0, -0.0}, {1e-310, 3.5}};
  a.width_m = 3.25;
  a.left = "b";
  a.successors = {"b", "a"};
  a.speed_limit_mps = 13.9;
  Lane b;
  b.id = "b";
  b.centerline = {{1, 2}};
  d.map.lanes = {a, b};
  Agent ego;
  ego.id = "ego";
  ego.is_ego = true;
  ego.size = {4.5, 1.9};
  ego.rows = {{0, 0, 0.1, 5}, {0.5, 0, 0.1, 5}};
  ego.observed = {1, 1};
  Agent h;
  h.id = "h";
  h.type = "pedestrian";
  h.rows = {{1, 1, 0, 0}, {}, {2, 2, 0, 0}};
  h.observed = {1, 0, 1};
  d.agents = {ego, h};
  d.reward = {"tpp", {{"w_progress", 0.5}, {"w_collision", -2}}};
  Replan r;
  r.step = 1;
  r.num_candidates = 2;
  r.horizon = 1;
  r.candidates = {{1, 0, 0, 5}, {1, 0.5, 0.2, 4}};
  r.executed = 1;
  r.predictions = {{1, 2, 1, {0.25, 0.75}, {{2, 2}, {2.5, 2}}}};
  r.predicted_rewards = std::vector<double>{-1.5, 0.0};
  Replan bare = r;
  bare.step = 0;
  bare.predictions.clear();
  bare.predicted_rewards.reset();
  d.replans = {bare, r};
  d.closed_loop = {{"frames_in_collision", 0}, {"progress_m", 12.5}};
  d.provenance = {{"template", "cut_in"}, {"predictor", "idm"}};
  return d;
}

TEST(WireTest, DeploymentRoundTripsExactly) {
  const Deployment d = OddScene();
  WireWriter out;
  WriteDeployment(d, &out);
  WireReader in(out.bytes(), "test");
  const Deployment back = ReadDeployment(&in);
  in.Finish();
  EXPECT_EQ(back, d);
  EXPECT_TRUE(std::signbit(back.map.lanes[0].centerline[0].y_m));  // -0.0 stays -0.0
}

TEST(WireTest, ValuesRoundTrip) {
  WireWriter out;
  out.U64(std::numeric_limits<std::uint64_t>::max());
  out.I64(-3);
  out.F64(std::numeric_limits<double>::quiet_NaN());
  out.Text("");
  out.F64s(std::vector<double>{1.5, -2});
  WireReader in(out.bytes(), "test");
  EXPECT_EQ(in.U64(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(in.I64(), -3);
  EXPECT_TRUE(std::isnan(in.F64()));
  EXPECT_EQ(in.Text(), "");
  EXPECT_EQ(in.F64s(), (std::vector<double>{1.5, -2}));
  EXPECT_NO_THROW(in.Finish());
}

TEST(WireTest, EveryTruncationIsOneLineError) {
  WireWriter out;
  WriteDeployment(OddScene(), &out);
  const std::string& bytes = out.bytes();
  for (std::size_t n = 0; n < bytes.size(); n += 7) {
    WireReader in(std::string_view(bytes).substr(0, n), "rank 3");
    try {
      ReadDeployment(&in);
      in.Finish();
      ADD_FAILURE() << "a prefix of " << n << " bytes was read as a whole scene";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(std::string(e.what()), "rank 3: message truncated") << n;
    }
  }
}

TEST(WireTest, LeftoverBytesAreReported) {
  WireWriter out;
  out.U64(1);
  out.U64(2);
  WireReader in(out.bytes(), "rank 1");
  in.U64();
  try {
    in.Finish();
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "rank 1: message has 8 bytes left over");
  }
}

TEST(WireTest, HugeCountsAreRefusedBeforeAllocating) {
  WireWriter out;
  out.U64(std::uint64_t{1} << 60);  // a text of 2^60 bytes in a 8-byte message
  WireReader in(out.bytes(), "rank 2");
  EXPECT_THROW(in.Text(), InvalidInput);
}

}  // namespace
}  // namespace hindsight
