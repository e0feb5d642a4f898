// The ego perturbation of source data (EgoNoiseOptions): the OU step, the
// perturbation model, and the closed loop with it on and with replans left
// out of the log.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "driving/prediction/registry.h"
#include "driving/sim/closed_loop.h"
#include "driving/sim/suite_runner.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

std::string ProvenanceOf(const Deployment& d, const std::string& key) {
  for (const auto& [k, v] : d.provenance)
    if (k == key) return v;
  return "";
}

double Measure(const Deployment& d, const std::string& name) {
  for (const auto& [k, v] : d.closed_loop)
    if (k == name) return v;
  return std::nan("");
}

SuiteOptions SourceSuite(int scenes, double duration_s) {
  SuiteOptions o;
  o.scenes = scenes;
  o.duration_s = duration_s;
  o.seed = 7;
  o.behavior = "source";
  return o;
}

SimulationOptions WithNoise(double scale) {
  SimulationOptions o;
  o.ego_noise.scale = scale;
  return o;
}

// ---------------------------------------------------------------------------
// OrnsteinUhlenbeckStep

TEST(OrnsteinUhlenbeckStepTest, IsTheExactDiscretisationWorkedByHand) {
  // θ = 1, dt = ln 2: e^{−θdt} = 1/2, (1 − e^{−2θdt}) / (2θ) = (1 − 1/4) / 2 = 3/8.
  // 3 · 1/2 + 2 · sqrt(3/8) · 0.5 = 1.5 + sqrt(3/8).
  EXPECT_NEAR(OrnsteinUhlenbeckStep(3.0, 1.0, 2.0, std::numbers::ln2, 0.5), 1.5 + std::sqrt(0.375),
              1e-14);
  // θ = 0: Brownian motion, X + σ·sqrt(dt)·ξ = 1 + 2 · 0.5 · (−1).
  EXPECT_DOUBLE_EQ(OrnsteinUhlenbeckStep(1.0, 0.0, 2.0, 0.25, -1.0), 0.0);
  // dt = 0: nothing happens, whatever the draw.
  EXPECT_EQ(OrnsteinUhlenbeckStep(0.7, 0.5, 0.8, 0.0, 3.0), 0.7);
  // σ = 0: pure decay.
  EXPECT_DOUBLE_EQ(OrnsteinUhlenbeckStep(2.0, 0.5, 0.0, 2.0, 1.0), 2.0 * std::exp(-1.0));
  // Tiny θ·dt: the variance factor tends to dt (no cancellation).
  EXPECT_NEAR(OrnsteinUhlenbeckStep(0.0, 1e-12, 1.0, 0.1, 1.0), std::sqrt(0.1), 1e-12);
}

TEST(OrnsteinUhlenbeckStepTest, RejectsNegativeOrNonFiniteParameters) {
  EXPECT_THROW(OrnsteinUhlenbeckStep(0, -1, 1, 0.1, 0), InvalidInput);
  EXPECT_THROW(OrnsteinUhlenbeckStep(0, 1, -1, 0.1, 0), InvalidInput);
  EXPECT_THROW(OrnsteinUhlenbeckStep(0, 1, 1, -0.1, 0), InvalidInput);
  EXPECT_THROW(OrnsteinUhlenbeckStep(0, std::nan(""), 1, 0.1, 0), InvalidInput);
}

// The stationary spread σ/sqrt(2θ) and lag-one correlation e^{−θ·dt}, at the
// simulation step and at a step longer than the process's memory, where an
// Euler step (X − θX·dt + σ·sqrt(dt)·ξ) would be far off: with θ·dt = 1.5 its
// stationary spread is σ·sqrt(dt / (1 − (1 − θdt)²)) = 2x the true one.
TEST(OrnsteinUhlenbeckStepTest, HasTheStationarySpreadAndCorrelationOfTheProcess) {
  const double theta = 0.5, sigma = 0.8;
  for (const double dt : {0.1, 3.0}) {
    Rng rng(DeriveSeed(5, static_cast<std::uint64_t>(dt * 10)));
    double x = 0.0;
    for (int i = 0; i < 1000; ++i) x = OrnsteinUhlenbeckStep(x, theta, sigma, dt, rng.Normal());
    const int n = 400000;
    double sum = 0, sum_sq = 0, sum_lag = 0;
    for (int i = 0; i < n; ++i) {
      const double next = OrnsteinUhlenbeckStep(x, theta, sigma, dt, rng.Normal());
      sum += next;
      sum_sq += next * next;
      sum_lag += x * next;
      x = next;
    }
    const double var = sum_sq / n - (sum / n) * (sum / n);
    const double expected_std = sigma / std::sqrt(2.0 * theta);  // 0.8
    // Effective samples ≥ n·θ·dt / 2 = 2000 at dt = 0.1: the std's relative
    // error is about 1/sqrt(2·2000) = 1.6 %; 5 % is three of those.
    EXPECT_NEAR(std::sqrt(var), expected_std, 0.05 * expected_std) << "dt " << dt;
    EXPECT_NEAR(std::abs(sum / n), 0.0, 0.05) << "dt " << dt;
    EXPECT_NEAR(sum_lag / n / var, std::exp(-theta * dt), 0.03) << "dt " << dt;
  }
}

// ---------------------------------------------------------------------------
// EgoNoiseOptions and EgoNoise

TEST(EgoNoiseOptionsTest, DefaultsAreValidAndOffAndBadFieldsAreNamed) {
  EXPECT_EQ(EgoNoiseOptions{}.Validate(), "");
  EXPECT_FALSE(EgoNoiseOptions{}.enabled());
  EXPECT_EQ(SimulationOptions{}.Validate(), "");
  EXPECT_TRUE(SimulationOptions{}.log_replans);
  EgoNoiseOptions o;
  o.scale = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("scale = -1"));
  o = {};
  o.lateral_sigma_mps_per_sqrt_s = std::nan("");
  EXPECT_THAT(o.Validate(), HasSubstr("lateral_sigma_mps_per_sqrt_s = nan"));
  o = {};
  o.longitudinal_theta_per_s = -0.5;
  EXPECT_THAT(o.Validate(), HasSubstr("longitudinal_theta_per_s = -0.5"));
  o = {};
  o.smoothing_time_s = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("smoothing_time_s = -1"));
  o = {};
  o.fade_speed_mps = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("fade_speed_mps = 0: must be finite and > 0"));
  SimulationOptions s;
  s.ego_noise.scale = -2;
  EXPECT_THAT(s.Validate(), HasSubstr("ego_noise.scale = -2"));
  EXPECT_THROW(EgoNoise(o, 1), InvalidInput);
}

TEST(EgoNoiseTest, ScaleZeroReturnsThePlanUnchanged) {
  EgoNoise noise(EgoNoiseOptions{}, 3);
  const State planned{1.5, -2.0, 0.3, 7.0};
  for (int i = 0; i < 10; ++i) {
    const State s = noise.Apply(planned, 0.1);
    EXPECT_EQ(s.x_m, planned.x_m);
    EXPECT_EQ(s.y_m, planned.y_m);
    EXPECT_EQ(s.heading_rad, planned.heading_rad);
    EXPECT_EQ(s.speed_mps, planned.speed_mps);
  }
  EXPECT_EQ(noise.speed_offset_mps(), 0.0);
}

// The first step replayed by hand from the documented draw order
// (longitudinal, then lateral) on a plan heading north at 10 m/s.
TEST(EgoNoiseTest, FirstStepFollowsTheModelFromTheSeed) {
  EgoNoiseOptions o;
  o.scale = 2.0;
  const double dt = 0.1;
  EgoNoise noise(o, 99);
  Rng rng(99);
  const double xi_lon = rng.Normal(), xi_lat = rng.Normal();
  // The OU targets, then the offsets one lag step (τ = 1 s) from 0 towards them.
  const double z_u = OrnsteinUhlenbeckStep(0.0, 0.5, 2.0 * 0.8, dt, xi_lon);
  const double z_y = OrnsteinUhlenbeckStep(0.0, 1.0, 2.0 * 0.5, dt, xi_lat);
  const double u = z_u * (1.0 - std::exp(-dt));
  const double vy = z_y * (1.0 - std::exp(-dt));
  const State planned{10.0, 20.0, std::numbers::pi / 2, 10.0};
  const State s = noise.Apply(planned, dt);
  EXPECT_DOUBLE_EQ(noise.speed_target_mps(), z_u);
  EXPECT_DOUBLE_EQ(noise.lateral_target_mps(), z_y);
  EXPECT_NEAR(noise.speed_offset_mps(), u, 1e-15);
  EXPECT_NEAR(noise.lateral_velocity_mps(), vy, 1e-15);
  // Heading north: along the plan is +y, its left is −x.
  EXPECT_NEAR(s.x_m, 10.0 - dt * vy, 1e-12);
  EXPECT_NEAR(s.y_m, 20.0 + dt * u, 1e-12);
  EXPECT_NEAR(s.speed_mps, std::hypot(10.0 + u, vy), 1e-12);
  EXPECT_NEAR(s.heading_rad, std::numbers::pi / 2 + std::atan2(vy, 10.0 + u), 1e-12);
}

// The lagged offsets' stationary spread σ/sqrt(2θ(1 + θτ)) and acceleration
// spread σ/sqrt(2τ(1 + θτ)) (the header's figures: 0.65 m/s and 0.46 m/s²
// longitudinal, 0.25 m/s and 0.25 m/s² lateral), and without the lag (τ = 0)
// the OU process itself, whose per-step change is white: an acceleration
// spread of about σ/sqrt(dt), ten times larger.
TEST(EgoNoiseTest, OffsetsHaveTheSpreadsOfTheLaggedProcess) {
  for (const double tau : {1.0, 0.0}) {
    EgoNoiseOptions o;
    o.scale = 1.0;
    o.smoothing_time_s = tau;
    EgoNoise noise(o, 17);
    const double dt = 0.1;
    const State planned{0.0, 0.0, 0.0, 10.0};  // the plan's row does not matter here
    for (int i = 0; i < 1000; ++i) noise.Apply(planned, dt);
    const int n = 300000;
    double su = 0, suu = 0, sy = 0, syy = 0, sau = 0, say = 0;
    for (int i = 0; i < n; ++i) {
      const double u0 = noise.speed_offset_mps(), y0 = noise.lateral_velocity_mps();
      noise.Apply(planned, dt);
      const double u = noise.speed_offset_mps(), y = noise.lateral_velocity_mps();
      su += u;
      suu += u * u;
      sy += y;
      syy += y * y;
      sau += (u - u0) * (u - u0) / (dt * dt);
      say += (y - y0) * (y - y0) / (dt * dt);
    }
    auto spread = [&](double s, double ss) { return std::sqrt(ss / n - (s / n) * (s / n)); };
    const double theta_u = 0.5, sigma_u = 0.8, theta_y = 1.0, sigma_y = 0.5;
    EXPECT_NEAR(spread(su, suu), sigma_u / std::sqrt(2 * theta_u * (1 + theta_u * tau)), 0.02)
        << tau;
    EXPECT_NEAR(spread(sy, syy), sigma_y / std::sqrt(2 * theta_y * (1 + theta_y * tau)), 0.01)
        << tau;
    if (tau > 0) {
      // The discrete lag with dt = τ/10 is within a few % of the continuous figure.
      EXPECT_NEAR(std::sqrt(sau / n), sigma_u / std::sqrt(2 * tau * (1 + theta_u * tau)), 0.015);
      EXPECT_NEAR(std::sqrt(say / n), sigma_y / std::sqrt(2 * tau * (1 + theta_y * tau)), 0.01);
    } else {
      // Exactly, Var(Δz) = 2·Var(z)·(1 − e^{−θ·dt}): 2.50 and 1.54 m/s².
      auto white = [&](double theta, double sigma) {
        return std::sqrt(sigma * sigma / theta * -std::expm1(-theta * dt)) / dt;
      };
      EXPECT_NEAR(std::sqrt(sau / n), white(theta_u, sigma_u), 0.03);
      EXPECT_NEAR(std::sqrt(say / n), white(theta_y, sigma_y), 0.02);
    }
  }
}

// On one straight plan every step moves the ego by speed·dt along its
// heading: the perturbed states are a drivable path, not jitter.
TEST(EgoNoiseTest, StatesAreKinematicallyConsistentOnAStraightPlan) {
  EgoNoiseOptions o;
  o.scale = 3.0;
  EgoNoise noise(o, 4);
  const double dt = 0.1, v = 8.0, heading = 0.4;
  State prev{0.0, 0.0, heading, v};
  double max_offset_m = 0.0;
  for (int i = 1; i <= 200; ++i) {
    const State planned{v * dt * i * std::cos(heading), v * dt * i * std::sin(heading), heading, v};
    const State s = noise.Apply(planned, dt);
    ASSERT_TRUE(std::isfinite(s.x_m) && std::isfinite(s.heading_rad));
    EXPECT_NEAR(s.x_m - prev.x_m, dt * s.speed_mps * std::cos(s.heading_rad), 1e-9) << i;
    EXPECT_NEAR(s.y_m - prev.y_m, dt * s.speed_mps * std::sin(s.heading_rad), 1e-9) << i;
    max_offset_m = std::max(max_offset_m, std::hypot(s.x_m - planned.x_m, s.y_m - planned.y_m));
    prev = s;
  }
  EXPECT_GT(max_offset_m, 0.5);  // scale 3 over 20 s without replans: clearly off the plan
}

TEST(EgoNoiseTest, AStoppedEgoNeitherCreepsNorSlides) {
  EgoNoiseOptions o;
  o.scale = 5.0;
  EgoNoise noise(o, 8);
  const State stopped{3.0, 4.0, 1.0, 0.0};
  for (int i = 0; i < 100; ++i) {
    const State s = noise.Apply(stopped, 0.1);
    EXPECT_EQ(s.x_m, 3.0);
    EXPECT_EQ(s.y_m, 4.0);
    EXPECT_EQ(s.speed_mps, 0.0);
    EXPECT_EQ(s.heading_rad, 1.0);
  }
  EXPECT_NE(noise.speed_offset_mps(), 0.0);  // the processes still run
}

// After Replan() only what the processes do from then on displaces the ego:
// the first step lands within dt·(|Δu| + |Δv_y|) of the new plan's row.
TEST(EgoNoiseTest, ReplanRestartsTheOffsetsButNotTheProcesses) {
  EgoNoiseOptions o;
  o.scale = 3.0;
  EgoNoise noise(o, 21);
  Rng draws(21);  // the same stream, replayed by hand
  const double dt = 0.1, v = 10.0;
  State planned;
  for (int i = 1; i <= 50; ++i) {
    planned = State{v * dt * i, 0.0, 0.0, v};
    noise.Apply(planned, dt);
    draws.Normal();
    draws.Normal();
  }
  const double u_before = noise.speed_offset_mps(), vy_before = noise.lateral_velocity_mps();
  const double zu_before = noise.speed_target_mps(), zy_before = noise.lateral_target_mps();
  ASSERT_GT(std::abs(u_before) + std::abs(vy_before), 0.1);
  noise.Replan();
  const State next_row{planned.x_m + 1.0, 0.0, 0.0, v};
  const State s = noise.Apply(next_row, dt);
  // The processes carried on: one step from where they were, not from 0.
  const double xi_lon = draws.Normal(), xi_lat = draws.Normal();
  const double z_u = OrnsteinUhlenbeckStep(zu_before, 0.5, 3.0 * 0.8, dt, xi_lon);
  const double z_y = OrnsteinUhlenbeckStep(zy_before, 1.0, 3.0 * 0.5, dt, xi_lat);
  EXPECT_DOUBLE_EQ(noise.speed_offset_mps(), z_u + (u_before - z_u) * std::exp(-dt));
  EXPECT_DOUBLE_EQ(noise.lateral_velocity_mps(), z_y + (vy_before - z_y) * std::exp(-dt));
  // The offsets restarted: only the step's change displaces the ego.
  const double du = noise.speed_offset_mps() - u_before;
  const double dvy = noise.lateral_velocity_mps() - vy_before;
  EXPECT_NEAR(s.x_m, next_row.x_m + dt * du, 1e-12);
  EXPECT_NEAR(s.y_m, dt * dvy, 1e-12);
  EXPECT_NEAR(s.speed_mps, std::hypot(v + du, dvy), 1e-12);
}

// ---------------------------------------------------------------------------
// The closed loop

TEST(EgoNoiseClosedLoopTest, OffLeavesTheLogAsWithDefaultOptions) {
  const auto cv = MakePredictorFactory("cv")();
  SimulationOptions off;  // scale 0 with other model parameters changed
  off.ego_noise.lateral_sigma_mps_per_sqrt_s = 3.0;
  off.ego_noise.longitudinal_theta_per_s = 0.1;
  for (int index : {0, 1, 4}) {
    const Scenario s = MakeScenario(SourceSuite(6, 4.0), index);
    const Deployment a = SimulateScenario(s, *cv).log;
    const Deployment b = SimulateScenario(s, *cv, off).log;
    EXPECT_TRUE(a == b) << s.id;
    EXPECT_EQ(ProvenanceOf(a, "ego_noise"), "");
    EXPECT_EQ(ProvenanceOf(a, "replans"), "");
  }
}

TEST(EgoNoiseClosedLoopTest, OnReplaysBitForBitAndDrivesDifferently) {
  const auto cv = MakePredictorFactory("cv")();
  for (int index : {0, 3, 5}) {
    const Scenario s = MakeScenario(SourceSuite(6, 6.0), index);
    const Deployment a = SimulateScenario(s, *cv, WithNoise(1.0)).log;
    const Deployment b = SimulateScenario(s, *cv, WithNoise(1.0)).log;
    EXPECT_TRUE(a == b) << s.id;
    EXPECT_EQ(ProvenanceOf(a, "ego_noise"), "1");
    EXPECT_THAT(ProvenanceOf(a, "ego_noise_model"), HasSubstr("sigma 0.5"));
    const Deployment off = SimulateScenario(s, *cv).log;
    ASSERT_EQ(a.agents[0].rows.size(), off.agents[0].rows.size());
    EXPECT_EQ(a.agents[0].rows[0].x_m, off.agents[0].rows[0].x_m);  // same start
    double max_gap_m = 0.0;
    for (std::size_t r = 0; r < a.agents[0].rows.size(); ++r)
      max_gap_m =
          std::max(max_gap_m, std::hypot(a.agents[0].rows[r].x_m - off.agents[0].rows[r].x_m,
                                         a.agents[0].rows[r].y_m - off.agents[0].rows[r].y_m));
    EXPECT_GT(max_gap_m, 0.2) << s.id;
    // The scene's layout and drivers are the same: only the ego's driving differs.
    EXPECT_EQ(a.agents.size(), off.agents.size());
    // Each new plan starts from the perturbed state: the logged rows follow
    // the executed candidate: one step after a replan they are within
    // dt·(|Δu| + |Δv_y|) of its first row, millimetres.
    for (const Replan& rp : a.replans) {
      const State& row = a.agents[0].rows[rp.step + 1];
      const State& planned = rp.candidate(rp.executed, 0);
      EXPECT_LT(std::hypot(row.x_m - planned.x_m, row.y_m - planned.y_m), 0.02) << rp.step;
    }
  }
}

// Six 20 s scenes (one per template) at the default noise: finite, on the
// road, driving at plausible speeds, and the noise stream independent of
// the thread count.
TEST(EgoNoiseClosedLoopTest, PerturbedScenesStayFiniteOnTheRoadAndThreadIndependent) {
  auto run = [](int threads) {
    std::vector<Deployment> logs;
    SimulationOptions o = WithNoise(1.0);
    o.log_replans = false;
    SimulateSuite(
        SourceSuite(6, 20.0), o, MakePredictorFactory("cv"), threads, nullptr,
        [&](SimulationResult&& r) { logs.push_back(std::move(r.log)); }, nullptr);
    return logs;
  };
  const std::vector<Deployment> one = run(1);
  const std::vector<Deployment> two = run(2);
  ASSERT_EQ(one.size(), 6u);
  EXPECT_TRUE(one == two);
  for (const Deployment& d : one) {
    const auto& rows = d.agents[0].rows;
    for (const State& s : rows) {
      ASSERT_TRUE(std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.heading_rad) &&
                  std::isfinite(s.speed_mps))
          << d.scene;
      EXPECT_GE(s.speed_mps, 0.0);
      EXPECT_LE(s.speed_mps, 32.0) << d.scene;
    }
    EXPECT_LE(Measure(d, "off_road_frames"), 4.0) << d.scene;  // of 200 frames
    EXPECT_GT(Measure(d, "progress_m"), 20.0) << d.scene;
  }
}

TEST(EgoNoiseClosedLoopTest, WithoutReplanLoggingTheDriveIsTheSameAndTheLogHasNoReplans) {
  const auto cv = MakePredictorFactory("cv")();
  const Scenario s = MakeScenario(SourceSuite(6, 3.0), 2);
  SimulationOptions quiet = WithNoise(1.0);
  quiet.log_replans = false;
  const SimulationResult with = SimulateScenario(s, *cv, WithNoise(1.0));
  const SimulationResult without = SimulateScenario(s, *cv, quiet);
  EXPECT_TRUE(without.log.replans.empty());
  EXPECT_EQ(without.replans, 0);
  EXPECT_EQ(with.replans, 6);
  EXPECT_EQ(without.planner_calls, with.planner_calls);  // it still replans
  EXPECT_NO_THROW(ValidateDeployment(without.log, "test"));
  EXPECT_EQ(ProvenanceOf(without.log, "replans"), "not logged");
  ASSERT_EQ(without.log.agents.size(), with.log.agents.size());
  for (std::size_t i = 0; i < with.log.agents.size(); ++i)
    EXPECT_TRUE(without.log.agents[i] == with.log.agents[i]) << with.log.agents[i].id;
  EXPECT_EQ(without.log.closed_loop, with.log.closed_loop);
}

}  // namespace
}  // namespace hindsight
