// Warnings: each trap warned about (and its message naming the key), the values next to it not
// warned about, and a run saturated most of the time counted from its own trace.
#include "cpmsim/study/warnings.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/study/paper.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

bool any_contains(const std::vector<std::string>& warnings, const std::string& text) {
  for (const std::string& w : warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

Trajectory circle_at(double omega, double phase = 0.0) {
  CircleTrajectory c;
  c.omega = omega;
  c.phase = phase;
  return c;
}

TEST(Warnings, RoundDegreeValuesLookLikeDegrees) {
  for (double v : {15.0, 30.0, 45.0, 60.0, 90.0, 180.0, 270.0, 360.0, -90.0, 720.0}) {
    EXPECT_TRUE(looks_like_degrees(v)) << v;
  }
  for (double v : {0.0, kPi / 4, kPi / 2, kPi, 2 * kPi, 4 * kPi, 1.0, 2.0, 10.0, 14.0, 22.5, 89.0,
                   90.5, std::nan("")}) {
    EXPECT_FALSE(looks_like_degrees(v)) << v;
  }
}

TEST(Warnings, OmegaOfNinetyWarnsAndPiOverTwoDoesNot) {
  const std::vector<std::string> w = trajectory_warnings(circle_at(90.0));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("trajectory.omega = 90 rad/s looks like degrees per second"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[0].find("1.5708 rad/s"), std::string::npos) << w[0];  // 90 deg/s
  for (double omega : {kPi / 2, kPi, 2 * kPi, -kPi / 2, 4 * kPi, 10.0}) {
    EXPECT_TRUE(trajectory_warnings(circle_at(omega)).empty()) << omega;
  }
  // Beyond 10 turns a second, round or not.
  EXPECT_TRUE(any_contains(trajectory_warnings(circle_at(100.0)), "trajectory.omega = 100"));
  EXPECT_TRUE(trajectory_warnings(circle_at(0.99 * kLargestPlausibleOmega)).empty());
  EXPECT_FALSE(trajectory_warnings(circle_at(1.01 * kLargestPlausibleOmega)).empty());
  // A phase of 90 (rad) is 90 degrees mistyped; pi/2 is not.
  EXPECT_TRUE(any_contains(trajectory_warnings(circle_at(kPi / 2, 90.0)), "trajectory.phase = 90"));
  EXPECT_TRUE(trajectory_warnings(circle_at(kPi / 2, kPi / 2)).empty());
  // Lines and waypoints have no angle.
  EXPECT_TRUE(trajectory_warnings(LineTrajectory{}).empty());
}

TEST(Warnings, SettleTimeAfterTheRunCoversNoSample) {
  const Trajectory circle = circle_at(kPi / 2);  // 4 s
  SimulationOptions o;
  o.settle_time = 5.0;
  const std::vector<std::string> w = simulation_warnings(o, circle);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("simulation.settle_time = 5 s is after the run's last sample (t = 4 s)"),
            std::string::npos)
      << w[0];
  // At the last sample the window holds that one sample: no warning (and the run agrees).
  o.settle_time = 4.0;
  EXPECT_TRUE(simulation_warnings(o, circle).empty());
  o.settle_time = 0.3;
  EXPECT_TRUE(simulation_warnings(o, circle).empty());
  // The run itself: settle_time 5 s leaves the window empty, 4 s holds the last sample.
  const Model model;
  for (double settle : {4.0, 5.0}) {
    o.settle_time = settle;
    o.sample_rate = 100.0;
    const SimulationResult r = simulate(model, circle, ControllerParams{}, o);
    ASSERT_TRUE(r.status.ok());
    std::size_t after = 0;
    for (double t : r.trace.t) after += t >= settle - 1e-9 ? 1 : 0;
    EXPECT_EQ(r.metrics.samples_after_settle, after) << settle;
    EXPECT_EQ(after, settle == 4.0 ? 1u : 0u);
    EXPECT_EQ(simulation_warnings(o, circle).empty(), after > 0);
  }
}

TEST(Warnings, FewSamples) {
  SimulationOptions o;
  o.sample_rate = 1.0;  // 5 samples over the 4 s circle
  EXPECT_TRUE(any_contains(simulation_warnings(o, circle_at(kPi / 2)), "only 5 planned samples"));
  o.sample_rate = 2.5;  // 11 samples
  EXPECT_TRUE(simulation_warnings(o, circle_at(kPi / 2)).empty());
}

TEST(Warnings, ZeroGains) {
  ControllerParams c;
  EXPECT_TRUE(controller_warnings(c).empty());
  c.kp.y() = 0.0;
  c.kd = Eigen::Vector3d::Zero();
  const std::vector<std::string> w = controller_warnings(c);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("controller.kp = 0 on y:"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("controller.kd = 0 on x, y, z:"), std::string::npos) << w[1];
}

// Velocity by difference: 1 um counts at 1 kHz are steps of 1 mm/s (0.4% of the circle's
// 0.275 m/s), 100 um counts 0.1 m/s (36%).
TEST(Warnings, CoarseVelocityByDifference) {
  SimulationOptions o;
  o.control_rate = 1000.0;
  o.sensors.velocity = VelocitySensing::difference;
  o.sensors.position_resolution = 1e-6;
  EXPECT_TRUE(sensor_warnings(o, CircleTrajectory{}).empty());
  o.sensors.position_resolution = 1e-4;
  const std::vector<std::string> w = sensor_warnings(o, CircleTrajectory{});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("steps of 0.1 m/s, 36% of the motion's peak speed 0.275 m/s"),
            std::string::npos)
      << w[0];
  o.sensors.velocity = VelocitySensing::exact;
  EXPECT_TRUE(sensor_warnings(o, CircleTrajectory{}).empty());
}

TEST(Warnings, ThePaperScenarioHasNone) {
  EXPECT_TRUE(scenario_warnings(paper_scenario()).empty());
  for (const Table3Result& r : run_table3()) {
    EXPECT_TRUE(run_warnings(r.result, SimulationOptions{}).empty())
        << controller_name(r.paper.type);
  }
}

TEST(Warnings, SaturatedMostOfTheTime) {
  // PD on one turn of the circle eight times faster with 41 N: gravity alone needs 40 N on z.
  Scenario sc = paper_scenario(ControllerType::pd);
  CircleTrajectory c;
  c.omega = 4 * kPi;
  c.duration = 0.5;
  sc.trajectory = c;
  sc.actuators.max_force = 41.0;
  const SimulationResult r = simulate(job_from_scenario(sc));
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  std::size_t saturated = 0;
  for (const auto& s : r.trace.saturated) saturated += (s[0] || s[1] || s[2]) ? 1 : 0;
  const double fraction = static_cast<double>(saturated) / static_cast<double>(r.trace.size());
  ASSERT_GT(fraction, 0.5);
  const std::vector<std::string> w = run_warnings(r, sc.simulation);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("at its force limit in"), std::string::npos) << w[0];
  // The threshold: more than half, not half.
  Metrics m;
  m.samples = 100;
  m.samples_after_settle = 70;
  m.saturated_fraction = 0.5;
  EXPECT_TRUE(run_warnings(m, SimulationStatus{}, sc.simulation).empty());
  m.saturated_fraction = 0.51;
  EXPECT_EQ(run_warnings(m, SimulationStatus{}, sc.simulation).size(), 1u);
}

TEST(Warnings, StoppedBeforeTheSettleWindow) {
  Metrics m;
  m.samples = 120;
  m.samples_after_settle = 0;
  SimulationStatus stop;
  stop.code = SimulationStatusCode::singular;
  stop.time = 0.12;
  SimulationOptions o;
  const std::vector<std::string> w = run_warnings(m, stop, o);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("the run stopped (singular) at t = 0.12 s, before its first sample at t >= "
                      "settle_time = 0.3 s"),
            std::string::npos)
      << w[0];
  // Stopped after the window opened: nothing to say beyond the status.
  m.samples_after_settle = 3;
  EXPECT_TRUE(run_warnings(m, stop, o).empty());
  // A complete run with an empty window is simulation_warnings' (no double warning).
  m.samples_after_settle = 0;
  EXPECT_TRUE(run_warnings(m, SimulationStatus{}, o).empty());
  // A job a cancelled batch never ran has no warnings.
  EXPECT_TRUE(run_warnings(BatchOutcome{}, o).empty());
}

// The step-size guard's estimate against the true integration error: the paper's computed
// torque on its exact model, continuous control, makes the error e = q_d - q follow
// e'' + Kd e' + Kp e = 0 exactly (Kp = 50.5^2, Kd = 2 x 50.5: critically damped), whose solution
// from the run's own e(0), e'(0) is (e0 + (e0' + a e0) t) exp(-a t). The run's distance from it
// is RK4's error at dt; step doubling (dt against dt / 2) must find 15/16 of it, within 10%.
TEST(Warnings, StepDoublingFindsTheIntegrationErrorOfAnExactSolution) {
  Scenario sc = paper_scenario(ControllerType::computed_torque);
  sc.simulation.dt = 4e-3;          // dt a = 0.2: RK4's error well above rounding
  sc.simulation.sample_rate = 250;  // a sample every step
  sc.simulation.duration = 1.0;
  // Started on the path's velocity, 1 mm off its position: no force near the 120 N limit, so
  // the loop stays the linear one above.
  sc.simulation.initial_position = sc.trajectory.at(0.0).q + Eigen::Vector3d(1e-3, -0.5e-3, 0.8e-3);
  sc.simulation.initial_velocity = sc.trajectory.at(0.0).qd;
  const SimulationResult r = simulate(job_from_scenario(sc));
  ASSERT_TRUE(r.status.ok());
  ASSERT_EQ(r.saturated_evaluations, 0);
  const double a = 50.5;
  const Eigen::Vector3d e0 = r.trace.e[0], e0d = r.trace.edot[0];
  double truth = 0.0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const double t = r.trace.t[k];
    const Eigen::Vector3d exact = (e0 + (e0d + a * e0) * t) * std::exp(-a * t);
    truth = std::max(truth, (r.trace.e[k] - exact).norm());
  }
  const std::optional<double> estimate = step_doubling_error(sc);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_GT(truth, 1e-9);  // an error to find
  EXPECT_NEAR(*estimate / truth, 15.0 / 16.0, 0.1) << *estimate << " " << truth;
}

// The trial's trap: dt = 0.05 s (20 Hz sampling) runs "ok" with millimetres of error that are
// the integrator's; warned about, naming simulation.dt. The paper's own dt is not, nor an exact
// model whose errors are 1e-14 m (rounding, below the floor).
TEST(Warnings, StepSizeGuardWarnsAtALargeStepOnly) {
  Scenario coarse = paper_scenario(ControllerType::computed_torque);
  coarse.simulation.dt = 0.05;
  coarse.simulation.sample_rate = 20;
  const SimulationResult rc = simulate(job_from_scenario(coarse));
  ASSERT_TRUE(rc.status.ok());
  const std::vector<std::string> w = step_size_warnings(coarse, std::nullopt, rc.metrics);
  ASSERT_EQ(w.size(), 1u);
  // The whole run's samples up to the window are the probe's at dt, bit for bit: given it, the
  // estimate is the same number (what simulate passes).
  EXPECT_EQ(*step_doubling_error(coarse, kStepProbeWindow, &rc.trace), *step_doubling_error(coarse));
  EXPECT_EQ(step_size_warnings(coarse, std::nullopt, rc.metrics, &rc.trace), w);
  EXPECT_TRUE(any_contains(w, "simulation.dt = 0.05 s")) << w[0];
  const Scenario paper = paper_scenario(ControllerType::computed_torque);
  const SimulationResult rp = simulate(job_from_scenario(paper));
  EXPECT_TRUE(step_size_warnings(paper, std::nullopt, rp.metrics).empty());
  EXPECT_EQ(*step_doubling_error(paper, kStepProbeWindow, &rp.trace), *step_doubling_error(paper));
  // A rest-to-rest line on the exact model: errors of 1e-14 m either way, below the floor.
  Scenario line = paper;
  line.trajectory = LineTrajectory{};
  const SimulationResult rl = simulate(job_from_scenario(line));
  ASSERT_TRUE(rl.status.ok());
  EXPECT_LT(rl.metrics.max_position_error_after_settle, 1e-12);
  EXPECT_TRUE(step_size_warnings(line, std::nullopt, rl.metrics).empty());
  // With a spec the guard judges against it: 3 mm of integration error against 1 m is no matter.
  EXPECT_TRUE(step_size_warnings(coarse, 1.0, rc.metrics).empty());
}

// A run shorter than its trajectory is warned about (its metrics cover the beginning only); as
// long or longer is not.
TEST(Warnings, ADurationShorterThanThePathIsWarnedAbout) {
  SimulationOptions o;
  CircleTrajectory c;  // 4 s
  o.duration = 2.0;
  EXPECT_TRUE(any_contains(simulation_warnings(o, c), "ends the run before the circle trajectory"));
  o.duration = 4.0;
  EXPECT_FALSE(any_contains(simulation_warnings(o, c), "ends the run before"));
  o.duration = 6.0;
  EXPECT_FALSE(any_contains(simulation_warnings(o, c), "ends the run before"));
  o.duration.reset();
  EXPECT_FALSE(any_contains(simulation_warnings(o, c), "ends the run before"));
}

}  // namespace
}  // namespace cpmsim
