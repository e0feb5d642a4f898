#include "driving/scenarios/scenarios.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/random.h"
#include "core/test/error_of.h"
#include "driving/map/lane_geometry.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr int kScenesPerTemplate = 16;

SuiteOptions OneTemplate(const std::string& name, const std::string& behavior = "deployment") {
  SuiteOptions o;
  o.suite = name;
  o.scenes = kScenesPerTemplate;
  o.behavior = behavior;
  return o;
}

// Every number of a scene, bit for bit (hex floats), for replay tests.
std::string Fingerprint(const Scenario& s) {
  std::string f = fmt::format("{}|{}|{}|{:a}|{:a}|{}|", s.id, s.template_name, s.seed, s.duration_s,
                              s.dt_s, s.behavior);
  for (const Lane& l : s.map.lanes) {
    f +=
        fmt::format("{}:{:a}:{}:{}:", l.id, l.width_m, l.left.value_or("-"), l.right.value_or("-"));
    for (const Point2& p : l.centerline) f += fmt::format("({:a},{:a})", p.x_m, p.y_m);
    for (const std::string& n : l.successors) f += n + ",";
    f += fmt::format("{:a};", l.speed_limit_mps.value_or(-1.0));
  }
  const State& e = s.ego_start;
  f += fmt::format("|ego {:a} {:a} {:a} {:a} {:a} {:a} {:a}|", e.x_m, e.y_m, e.heading_rad,
                   e.speed_mps, s.ego_size.length_m, s.ego_size.width_m, s.ego_speed_limit_mps);
  for (int lane : s.ego_route) f += fmt::format("{},", lane);
  for (const Vehicle& v : s.humans) {
    const DriverParams& p = v.params;
    f += fmt::format("|{} {} {:a} {:a} s{:a} l{:a} v{:a} pos{} lc{:a},{:a} ", v.id, v.type,
                     v.size.length_m, v.size.width_m, v.s_m, v.lateral_m, v.speed_mps, v.route_pos,
                     v.lane_change_elapsed_s, v.lane_change_from_m);
    for (int lane : v.route) f += fmt::format("{},", lane);
    f += fmt::format(
        " idm {:a} {:a} {:a} {:a} {:a} {:a} mobil {:a} {:a} {:a} {:a} {:a} {:a} {:a} {} {} {} {}",
        p.idm.desired_speed_mps, p.idm.max_accel_mps2, p.idm.comfort_decel_mps2, p.idm.time_gap_s,
        p.idm.min_gap_m, p.idm.exponent, p.mobil.politeness, p.mobil.gain_threshold_mps2,
        p.mobil.safe_braking_mps2, p.mobil.right_bias_mps2, p.lane_change_duration_s,
        p.critical_gap_s, p.reaction_gap_s, p.reacts_to_ego, p.stopped, p.may_change_lanes,
        p.style);
  }
  return f;
}

// The layout only: everything but the id, the seed, the driver parameters
// and the behavior.
std::string LayoutFingerprint(Scenario s) {
  s.id.clear();
  s.seed = 0;
  s.behavior.clear();
  for (Vehicle& v : s.humans) v.params = DriverParams{};
  return Fingerprint(s);
}

TEST(SuiteOptionsTest, DefaultsAreValidAndMatchTheIssue) {
  const SuiteOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.suite, "default");
  EXPECT_EQ(o.scenes, 96);
  EXPECT_EQ(o.behavior, "deployment");
  EXPECT_EQ(o.duration_s, 20.0);
  EXPECT_EQ(o.dt_s, 0.1);
  EXPECT_EQ(o.replicate, 0);
}

TEST(SuiteOptionsTest, BadOptionsAreNamed) {
  auto why = [](auto change) {
    SuiteOptions o;
    change(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](SuiteOptions& o) { o.suite = "highway"; }),
              HasSubstr("suite = \"highway\": unknown (known: default, stopped_truck"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.scenes = 0; }), HasSubstr("scenes = 0: must be >= 1"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.behavior = "mixed"; }),
              HasSubstr("behavior = \"mixed\": unknown (known: "));
  EXPECT_THAT(why([](SuiteOptions& o) { o.dt_s = 0; }),
              HasSubstr("dt_s = 0: must be finite and > 0"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.dt_s = std::nan(""); }), HasSubstr("dt_s = nan"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.duration_s = 0.05; }),
              HasSubstr("duration_s = 0.05: must be finite and >= dt_s = 0.1"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.duration_s = std::numeric_limits<double>::infinity(); }),
              HasSubstr("duration_s = inf"));
  EXPECT_THAT(why([](SuiteOptions& o) { o.replicate = -1; }),
              HasSubstr("replicate = -1: must be >= 0"));
}

TEST(ScenariosTest, BadOptionsAndIndicesThrowNamingThem) {
  SuiteOptions o;
  o.scenes = 0;
  EXPECT_THAT(ErrorOf([&] { MakeScenario(o, 0); }),
              HasSubstr("scenario options: scenes = 0: must be >= 1"));
  EXPECT_THAT(ErrorOf([&] { MakeSuite(o); }), HasSubstr("scenes = 0"));
  o.scenes = 4;
  EXPECT_THAT(ErrorOf([&] { MakeScenario(o, 4); }),
              HasSubstr("scene index 4: must be in [0, scenes = 4)"));
  EXPECT_THAT(ErrorOf([&] { MakeScenario(o, -1); }), HasSubstr("scene index -1"));
  EXPECT_THAT(ErrorOf([&] { MakeScenarioFromSeed("roundabout-0001", 5, o); }),
              HasSubstr("scene id \"roundabout-0001\": expected \"<template>-<index>\""));
  EXPECT_THAT(ErrorOf([&] { MakeScenarioFromSeed("merge", 5, o); }), HasSubstr("\"merge\""));
  EXPECT_THAT(ErrorOf([&] { MakeScenarioFromSeed("merge-x1", 5, o); }), HasSubstr("\"merge-x1\""));
  EXPECT_THAT(ErrorOf([] { SuiteTemplate("nope", 0); }), HasSubstr("suite = \"nope\": unknown"));
}

TEST(ScenariosTest, NamesAndInterleaving) {
  EXPECT_THAT(TemplateNames(), ElementsAre("stopped_truck", "intersection", "parked_cars",
                                           "lane_changes", "merge", "stop_and_go"));
  EXPECT_THAT(SuiteNames(), ElementsAre("default", "stopped_truck", "intersection", "parked_cars",
                                        "lane_changes", "merge", "stop_and_go"));
  EXPECT_EQ(SuiteTemplate("default", 0), "stopped_truck");
  EXPECT_EQ(SuiteTemplate("default", 7), "intersection");
  EXPECT_EQ(SuiteTemplate("default", 95), "stop_and_go");
  EXPECT_EQ(SuiteTemplate("merge", 3), "merge");
  EXPECT_EQ(ScenarioId("stopped_truck", 7), "stopped_truck-0007");
  EXPECT_EQ(ScenarioId("merge", 12345), "merge-12345");
}

TEST(ScenariosTest, DefaultSuiteIdsSeedsAndTiming) {
  SuiteOptions o;
  o.scenes = 12;
  o.seed = 42;
  const std::vector<Scenario> suite = MakeSuite(o);
  ASSERT_EQ(suite.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(suite[i].template_name, TemplateNames()[i % 6]);
    EXPECT_EQ(suite[i].id, ScenarioId(TemplateNames()[i % 6], i));
    EXPECT_EQ(suite[i].seed, DeriveSeed(42, static_cast<std::uint64_t>(i)));
    EXPECT_EQ(suite[i].duration_s, 20.0);
    EXPECT_EQ(suite[i].dt_s, 0.1);
    EXPECT_EQ(suite[i].behavior, "deployment");
  }
}

TEST(ScenariosTest, EverySceneReplaysBitForBit) {
  for (const std::string& t : SuiteNames()) {
    const SuiteOptions o = OneTemplate(t);
    for (int i = 0; i < 6; ++i) {
      const Scenario a = MakeScenario(o, i);
      const Scenario b = MakeScenario(o, i);
      EXPECT_EQ(Fingerprint(a), Fingerprint(b)) << a.id;
      // From the scene's own seed alone.
      EXPECT_EQ(Fingerprint(MakeScenarioFromSeed(a.id, a.seed, o)), Fingerprint(a)) << a.id;
    }
  }
}

TEST(ScenariosTest, DifferentSeedsGiveDifferentScenes) {
  for (const std::string& t : TemplateNames()) {
    SuiteOptions o = OneTemplate(t);
    std::set<std::string> seen;
    for (int i = 0; i < 8; ++i) seen.insert(LayoutFingerprint(MakeScenario(o, i)));
    EXPECT_EQ(seen.size(), 8u) << t;
    SuiteOptions other = o;
    other.seed = 2;
    EXPECT_NE(LayoutFingerprint(MakeScenario(o, 0)), LayoutFingerprint(MakeScenario(other, 0)))
        << t;
  }
}

TEST(ScenariosTest, SourceAndDeploymentShareTheLayoutNotTheDrivers) {
  int differing_scenes = 0;
  std::set<std::string> source_styles, deployment_styles;
  for (const std::string& t : TemplateNames()) {
    for (int i = 0; i < 4; ++i) {
      const Scenario src = MakeScenario(OneTemplate(t, "source"), i);
      const Scenario dep = MakeScenario(OneTemplate(t, "deployment"), i);
      EXPECT_EQ(src.behavior, "source");
      EXPECT_EQ(dep.behavior, "deployment");
      EXPECT_EQ(LayoutFingerprint(src), LayoutFingerprint(dep)) << src.id;
      bool differ = false;
      for (std::size_t v = 0; v < src.humans.size(); ++v) {
        differ = differ || src.humans[v].params.idm.desired_speed_mps !=
                               dep.humans[v].params.idm.desired_speed_mps;
      }
      differing_scenes += differ;
      for (const Vehicle& v : src.humans) source_styles.insert(v.params.style);
      for (const Vehicle& v : dep.humans) deployment_styles.insert(v.params.style);
    }
  }
  EXPECT_EQ(differing_scenes, 24);
  // The deployment traffic is the shifted mixture; the source one is not.
  EXPECT_EQ(source_styles.count("aggressive") + source_styles.count("hesitant"), 0u);
  EXPECT_EQ(deployment_styles.count("aggressive"), 1u);
  EXPECT_EQ(deployment_styles.count("hesitant"), 1u);
}

// Structural checks every scene must pass.
void ExpectWellFormed(const Scenario& s) {
  SCOPED_TRACE(s.id);
  const LaneNetwork net(s.map);
  EXPECT_GE(s.humans.size(), 6u);
  EXPECT_LE(s.humans.size(), 20u);
  auto expect_chain = [&](const std::vector<int>& route) {
    ASSERT_FALSE(route.empty());
    for (int lane : route) ASSERT_TRUE(lane >= 0 && lane < net.num_lanes());
    for (std::size_t i = 1; i < route.size(); ++i) {
      const std::vector<int>& next = net.successors(route[i - 1]);
      EXPECT_NE(std::find(next.begin(), next.end(), route[i]), next.end());
    }
  };
  expect_chain(s.ego_route);
  // The ego starts on its route's first lane, heading along it.
  const LaneCurve& ego_lane = net.curve(s.ego_route.front());
  const LaneCurve::Frenet f = ego_lane.Project(s.ego_start.position());
  EXPECT_NEAR(f.lateral_m, 0.0, 1e-6);
  EXPECT_GE(f.s_m, 0.0);
  EXPECT_NEAR(WrapAngle(s.ego_start.heading_rad - ego_lane.HeadingAt(f.s_m)), 0.0, 1e-9);
  EXPECT_GT(s.ego_start.speed_mps, 0.0);
  EXPECT_LE(s.ego_start.speed_mps, s.ego_speed_limit_mps);
  EXPECT_EQ(s.ego_speed_limit_mps, net.speed_limit_mps(s.ego_route.front(), -1.0));

  std::set<std::string> ids;
  for (const Vehicle& v : s.humans) {
    expect_chain(v.route);
    ids.insert(v.id);
    EXPECT_EQ(v.params.Validate(), "") << v.id;
  }
  EXPECT_EQ(ids.size(), s.humans.size());
  // The traffic model accepts the scene, and every box is on a lane and
  // clear of every other at t = 0.
  const TrafficWorld world(&net, s.humans);
  std::vector<OrientedBox> boxes{OrientedBox::FromState(s.ego_start, s.ego_size)};
  std::vector<std::string> names{"ego"};
  EXPECT_GE(net.LaneOf(s.ego_start), 0);
  for (int i = 0; i < static_cast<int>(s.humans.size()); ++i) {
    const State pose = world.Pose(i);
    EXPECT_GE(net.LaneOf(pose), 0) << s.humans[i].id << " is on no lane";
    boxes.push_back(OrientedBox::FromState(pose, s.humans[i].size));
    names.push_back(s.humans[i].id);
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      EXPECT_GT(SeparatingAxisGap(boxes[i], boxes[j]), 0.5) << names[i] << " vs " << names[j];
    }
  }
}

TEST(ScenariosTest, EveryTemplateGivesWellFormedScenesUnderBothBehaviors) {
  for (const char* behavior : {"deployment", "source"}) {
    for (const std::string& t : TemplateNames()) {
      const SuiteOptions o = OneTemplate(t, behavior);
      for (int i = 0; i < kScenesPerTemplate; ++i) ExpectWellFormed(MakeScenario(o, i));
    }
  }
}

TEST(ScenariosTest, ScenesFitShortAndLongDurations) {
  SuiteOptions o;
  o.scenes = 6;
  o.duration_s = 5.0;
  o.dt_s = 0.05;
  for (int i = 0; i < 6; ++i) {
    const Scenario s = MakeScenario(o, i);
    EXPECT_EQ(s.dt_s, 0.05);
    ExpectWellFormed(s);
  }
  o.duration_s = 60.0;
  for (int i = 0; i < 6; ++i) ExpectWellFormed(MakeScenario(o, i));
}

// ---------------------------------------------------------------------------
// Traffic replicates.

// The driver parameters of a scene and nothing else (Fingerprint's part).
std::string ParamsFingerprint(const Scenario& s) {
  const std::string f = Fingerprint(s);
  std::string params;
  for (std::size_t at = f.find(" idm "); at != std::string::npos; at = f.find(" idm ", at + 1))
    params += f.substr(at, f.find('|', at) - at);
  return params;
}

// FNV-1a, 64 bits: a short stable digest for golden values.
std::uint64_t Fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

SuiteOptions WithReplicate(SuiteOptions o, int replicate) {
  o.replicate = replicate;
  return o;
}

TEST(ReplicatesTest, ParameterSeedsAreTheDocumentedStreams) {
  EXPECT_EQ(ReplicateParamsSeed(42, 0), DeriveSeed(42, 2));
  EXPECT_EQ(ReplicateParamsSeed(42, 3), DeriveSeed(DeriveSeed(42, 2), kReplicateStream + 3));
  EXPECT_NE(ReplicateParamsSeed(42, 1), ReplicateParamsSeed(42, 2));
  EXPECT_THAT(ErrorOf([] { ReplicateParamsSeed(42, -1); }),
              HasSubstr("replicate = -1: must be >= 0"));
  EXPECT_THAT(ErrorOf([] { MakeScenario(WithReplicate(SuiteOptions{}, -2), 0); }),
              HasSubstr("scenario options: replicate = -2: must be >= 0"));
}

// Replicate 0 is the scene as it was drawn before replicates existed: the
// driver parameters of scene 0 of each template (seed 1, deployment), pinned
// from the generator of that time.
TEST(ReplicatesTest, ReplicateZeroIsTheSceneAsDrawnBefore) {
  const std::map<std::string, std::uint64_t> golden = {
      {"stopped_truck", 0x2c75dbc0eeeb45ccULL}, {"intersection", 0xba6f7b8ac94a8d5cULL},
      {"parked_cars", 0x5b65667e9dcea3a4ULL},   {"lane_changes", 0xc6c1bef3693d9b3eULL},
      {"merge", 0xad830713507ddf7fULL},         {"stop_and_go", 0x8ba2987b259b917fULL},
  };
  for (const std::string& t : TemplateNames()) {
    const Scenario s = MakeScenario(OneTemplate(t), 0);
    EXPECT_EQ(s.replicate, 0);
    EXPECT_EQ(Fingerprint(MakeScenario(WithReplicate(OneTemplate(t), 0), 0)), Fingerprint(s));
    EXPECT_EQ(Fnv1a(ParamsFingerprint(s)), golden.at(t)) << t;
  }
}

TEST(ReplicatesTest, KeepTheSceneAndRedrawEveryDriver) {
  for (const std::string& t : TemplateNames()) {
    for (int i = 0; i < 3; ++i) {
      const Scenario base = MakeScenario(OneTemplate(t), i);
      const Scenario r1 = MakeScenario(WithReplicate(OneTemplate(t), 1), i);
      const Scenario r2 = MakeScenario(WithReplicate(OneTemplate(t), 2), i);
      SCOPED_TRACE(base.id);
      for (const Scenario* r : {&r1, &r2}) {
        EXPECT_EQ(r->id, base.id);
        EXPECT_EQ(r->seed, base.seed);
        EXPECT_EQ(r->behavior, base.behavior);
        // Map, ego, vehicles, routes, initial states: all the same.
        EXPECT_EQ(LayoutFingerprint(*r), LayoutFingerprint(base));
        ExpectWellFormed(*r);
        // Roles are kept: parked / broken-down vehicles stay stopped.
        for (std::size_t v = 0; v < base.humans.size(); ++v)
          EXPECT_EQ(r->humans[v].params.stopped, base.humans[v].params.stopped) << v;
      }
      EXPECT_EQ(r1.replicate, 1);
      EXPECT_EQ(r2.replicate, 2);
      // Every moving driver is re-drawn (a desired speed is a continuous draw,
      // unless a role fixes it).
      int redrawn = 0, moving = 0;
      for (std::size_t v = 0; v < base.humans.size(); ++v) {
        const DriverParams &a = base.humans[v].params, &b = r1.humans[v].params,
                           &c = r2.humans[v].params;
        if (a.stopped) continue;
        ++moving;
        redrawn += a.idm.time_gap_s != b.idm.time_gap_s && b.idm.time_gap_s != c.idm.time_gap_s &&
                   a.idm.time_gap_s != c.idm.time_gap_s;
      }
      EXPECT_GT(moving, 0);
      EXPECT_EQ(redrawn, moving);
      EXPECT_NE(ParamsFingerprint(r1), ParamsFingerprint(base));
      EXPECT_NE(ParamsFingerprint(r2), ParamsFingerprint(r1));
    }
  }
}

TEST(ReplicatesTest, ReplayBitForBitAlsoFromTheSeed) {
  for (const std::string& t : TemplateNames()) {
    const SuiteOptions o = WithReplicate(OneTemplate(t, "source"), 2);
    for (int i = 0; i < 2; ++i) {
      const Scenario a = MakeScenario(o, i);
      EXPECT_EQ(Fingerprint(MakeScenario(o, i)), Fingerprint(a)) << a.id;
      const Scenario b = MakeScenarioFromSeed(a.id, a.seed, o);
      EXPECT_EQ(Fingerprint(b), Fingerprint(a)) << a.id;
      EXPECT_EQ(b.replicate, 2);
    }
  }
}

// The ego lane's arc length of a human ahead, when it is on that lane.
struct Ahead {
  const Vehicle* vehicle;
  double distance_m;  ///< centre to centre along the ego lane
};
std::vector<Ahead> OnEgoLane(const Scenario& s, const LaneNetwork& net) {
  std::vector<Ahead> out;
  const double ego_s = net.curve(s.ego_route.front()).Project(s.ego_start.position()).s_m;
  for (const Vehicle& v : s.humans) {
    if (v.lane() == s.ego_route.front() && v.lane_change_elapsed_s < 0)
      out.push_back({&v, v.s_m - ego_s});
  }
  return out;
}

TEST(ScenarioTemplatesTest, StoppedTruckAheadInTheEgoLaneWithTrafficNextToIt) {
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("stopped_truck"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    int trucks = 0;
    for (const Ahead& a : OnEgoLane(s, net)) {
      if (a.vehicle->type != "truck") continue;
      ++trucks;
      EXPECT_TRUE(a.vehicle->params.stopped);
      EXPECT_EQ(a.vehicle->speed_mps, 0.0);
      EXPECT_GE(a.vehicle->size.length_m, 10.0);
      EXPECT_LE(a.vehicle->size.length_m, 12.0);
      EXPECT_GE(a.distance_m, 60.0);
      EXPECT_LE(a.distance_m, 120.0);
    }
    EXPECT_EQ(trucks, 1);
    const int next_lane = net.left(s.ego_route.front());
    ASSERT_GE(next_lane, 0);
    int beside = 0;
    for (const Vehicle& v : s.humans) beside += v.lane() == next_lane && v.speed_mps > 5.0;
    EXPECT_GE(beside, 3);
  }
}

// The layout stream of stopped_truck replayed by hand, draw by draw in the
// order the template writes them, up to the first car of the next-lane
// stream. Pins the draw order: C++ leaves the order of function arguments
// unspecified, so a call drawing twice in its argument list (GCC evaluates
// them right to left, Clang left to right) fails here on some compiler.
TEST(ScenarioTemplatesTest, StoppedTruckDrawsInTheOrderWritten) {
  int first_cars_checked = 0;
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("stopped_truck"), i);
    SCOPED_TRACE(s.id);
    Rng rng(DeriveSeed(s.seed, 1));  // the layout stream (kLayoutStream)
    const int lanes = rng.Bernoulli(0.6) ? 3 : 2;
    const double limit = std::array{13.9, 16.7, 20.0}[rng.Below(3)];
    const double ego_s = rng.Uniform(40.0, 70.0);
    if (rng.Bernoulli(0.3)) {  // curved: lead-in, radius, sign, arc
      for (int k = 0; k < 4; ++k) rng.Uniform();
    }
    const int e = static_cast<int>(rng.Below(static_cast<std::uint64_t>(lanes - 1)));
    const double ego_speed = rng.Uniform(0.6, 0.9) * limit;
    const double truck_length = rng.Uniform(10.0, 12.0);
    const double truck_s = ego_s + rng.Uniform(60.0, 120.0);
    const double stream_from = ego_s - rng.Uniform(40.0, 80.0);
    rng.Below(4);  // the stream's count, 5..8
    const bool van = rng.Bernoulli(0.1);
    const double car_length = van ? rng.Uniform(5.2, 5.9) : rng.Uniform(4.1, 4.9);
    const double car_width = van ? rng.Uniform(2.0, 2.1) : rng.Uniform(1.75, 1.95);
    const double car_s = stream_from + rng.Uniform(10.0, 40.0) + 0.5 * car_length;
    const double car_speed = rng.Uniform(0.75 * limit, 1.0 * limit);

    const LaneNetwork net(s.map);
    EXPECT_EQ(s.ego_route.front(), net.Find(fmt::format("l{}", e)));
    EXPECT_DOUBLE_EQ(s.ego_speed_limit_mps, limit);
    EXPECT_DOUBLE_EQ(s.ego_start.speed_mps, ego_speed);
    ASSERT_GE(s.humans.size(), 2u);
    const Vehicle& truck = s.humans[0];
    EXPECT_EQ(truck.type, "truck");
    EXPECT_DOUBLE_EQ(truck.size.length_m, truck_length);
    EXPECT_DOUBLE_EQ(truck.s_m, truck_s);
    // The first stream car is placed unless it falls off the lane's start.
    if (car_s < 0.5 * car_length) continue;
    const Vehicle& car = s.humans[1];
    EXPECT_EQ(car.lane(), net.Find(fmt::format("l{}", e + 1)));
    EXPECT_DOUBLE_EQ(car.size.length_m, car_length);
    EXPECT_DOUBLE_EQ(car.size.width_m, car_width);
    EXPECT_DOUBLE_EQ(car.s_m, car_s);
    EXPECT_DOUBLE_EQ(car.speed_mps, car_speed);
    ++first_cars_checked;
  }
  EXPECT_GE(first_cars_checked, 4);
}

TEST(ScenarioTemplatesTest, IntersectionHasCrossingTrafficTimedToTheEgo) {
  std::set<int> turns;
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("intersection"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    ASSERT_GE(s.ego_route.size(), 3u);  // in, through the box, out
    EXPECT_EQ(net.id(s.ego_route[0]).rfind("s_in", 0), 0u);
    const LaneCurve& c = net.curve(s.ego_route[1]);
    const double turn = WrapAngle(c.HeadingAt(c.length_m()) - c.HeadingAt(0.0));
    turns.insert(turn > 0.3 ? 1 : (turn < -0.3 ? -1 : 0));
    int crossing = 0;
    for (const Vehicle& v : s.humans) {
      const std::string& lane = net.id(v.lane());
      crossing += lane.rfind("e_in", 0) == 0 || lane.rfind("w_in", 0) == 0;
    }
    EXPECT_GE(crossing, 4);
  }
  EXPECT_EQ(turns.size(), 3u);  // straight, left and right all occur
}

TEST(ScenarioTemplatesTest, ParkedCarsStandAlongTheCurb) {
  int ego_in_curb_lane = 0;
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("parked_cars"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    const int curb = net.Find("l0");
    int parked = 0;
    for (const Vehicle& v : s.humans) {
      if (!v.params.stopped) continue;
      ++parked;
      EXPECT_EQ(v.lane(), curb);
      EXPECT_LT(v.lateral_m, -0.5);  // towards the curb, still inside the lane
      EXPECT_LE(-v.lateral_m + 0.5 * v.size.width_m, 0.5 * net.width_m(curb));
      EXPECT_EQ(v.speed_mps, 0.0);
    }
    EXPECT_GE(parked, 3);
    ego_in_curb_lane += s.ego_route.front() == curb;
  }
  EXPECT_GT(ego_in_curb_lane, 0);
  EXPECT_LT(ego_in_curb_lane, kScenesPerTemplate);
}

TEST(ScenarioTemplatesTest, LaneChangesHaveSlowVehiclesBesideTheEgoLane) {
  int cut_ins = 0;
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("lane_changes"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    EXPECT_EQ(s.ego_route.front(), net.Find("l1"));
    for (const char* lane : {"l0", "l2"}) {
      int slow = 0;
      for (const Vehicle& v : s.humans) {
        slow += v.lane() == net.Find(lane) && !v.params.may_change_lanes &&
                v.params.idm.desired_speed_mps < 0.6 * s.ego_speed_limit_mps;
      }
      EXPECT_EQ(slow, 1) << lane;
    }
    for (const Vehicle& v : s.humans) {
      if (v.lane_change_elapsed_s < 0) continue;
      ++cut_ins;
      EXPECT_EQ(v.lane(), s.ego_route.front());
      EXPECT_NEAR(std::abs(v.lateral_m), net.width_m(v.lane()), 1e-12);
      EXPECT_EQ(v.lane_change_from_m, v.lateral_m);
    }
  }
  EXPECT_GT(cut_ins, 0);
}

TEST(ScenarioTemplatesTest, MergeHasRampTrafficAndTheEgoOnTheMainRoad) {
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("merge"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    EXPECT_EQ(s.ego_route.front(), net.Find("m0"));
    int ramp = 0;
    for (const Vehicle& v : s.humans) {
      ramp += v.lane() == net.Find("ramp") || v.lane() == net.Find("accel");
    }
    EXPECT_GE(ramp, 2);
  }
}

TEST(ScenarioTemplatesTest, StopAndGoHasQueuesAheadAndASlowHead) {
  for (int i = 0; i < kScenesPerTemplate; ++i) {
    const Scenario s = MakeScenario(OneTemplate("stop_and_go"), i);
    SCOPED_TRACE(s.id);
    const LaneNetwork net(s.map);
    EXPECT_GE(s.humans.size(), 12u);
    int queued = 0, moving = 0;
    double head_m = -1e9;
    const Vehicle* head = nullptr;
    for (const Ahead& a : OnEgoLane(s, net)) {
      if (a.distance_m <= 0) continue;
      (a.vehicle->speed_mps <= 0.5 ? queued : moving) += 1;
      if (a.distance_m > head_m) head_m = a.distance_m, head = a.vehicle;
    }
    EXPECT_GE(queued, 3);
    EXPECT_GE(queued + moving, 6);
    ASSERT_NE(head, nullptr);
    EXPECT_LE(head->params.idm.desired_speed_mps, 6.0);
  }
}

// Runs the traffic of a scene for `seconds` with the ego driving its lane at
// constant speed (a stand-in for the planner), and returns the world.
TrafficWorld RunTraffic(const Scenario& s, const LaneNetwork& net, double seconds) {
  TrafficWorld world(&net, s.humans);
  const LaneCurve& lane = net.curve(s.ego_route.front());
  const double s0 = lane.Project(s.ego_start.position()).s_m;
  const int steps = static_cast<int>(std::lround(seconds / s.dt_s));
  for (int k = 0; k < steps; ++k) {
    const double along = s0 + s.ego_start.speed_mps * k * s.dt_s;
    const Point2 p = lane.PointAt(along);
    const State ego{p.x_m, p.y_m, lane.HeadingAt(along), s.ego_start.speed_mps};
    world.Step(EgoView{ego, s.ego_size, true}, s.dt_s, (k + 1) * s.dt_s);
  }
  return world;
}

TEST(ScenarioTemplatesTest, InClosedLoopParkedStayAndNeighboursChangeIntoTheEgoLane) {
  // lane_changes: across the seeds, vehicles from the neighbour lanes end up
  // in the ego lane (MOBIL or the scripted cut-in); parked cars never move.
  int scenes_with_changes = 0;
  for (int i = 0; i < 8; ++i) {
    const Scenario s = MakeScenario(OneTemplate("lane_changes", "source"), i);
    const LaneNetwork net(s.map);
    const TrafficWorld world = RunTraffic(s, net, 8.0);
    int joined = 0;
    for (std::size_t v = 0; v < s.humans.size(); ++v) {
      const bool started_beside =
          s.humans[v].lane() != s.ego_route.front() || s.humans[v].lane_change_elapsed_s >= 0;
      joined += started_beside && world.vehicles()[v].lane() == s.ego_route.front();
    }
    scenes_with_changes += joined > 0;
  }
  EXPECT_GE(scenes_with_changes, 5);

  for (int i = 0; i < 4; ++i) {
    const Scenario s = MakeScenario(OneTemplate("parked_cars"), i);
    const LaneNetwork net(s.map);
    const TrafficWorld world = RunTraffic(s, net, 5.0);
    for (std::size_t v = 0; v < s.humans.size(); ++v) {
      if (!s.humans[v].params.stopped) continue;
      EXPECT_EQ(world.vehicles()[v].s_m, s.humans[v].s_m);
      EXPECT_EQ(world.vehicles()[v].speed_mps, 0.0);
    }
  }
}

}  // namespace
}  // namespace hindsight
