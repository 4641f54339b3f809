// Simulation: energy conservation and RK4 order with no input, the analytic computed-torque
// error (eq. 50), sampling, zero-order hold, safety stops and determinism.
#include "cpmsim/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;
using test_constants::kInf;

// Largest |E(t) - E(0)| over a trace, E = T + V, relative to the largest kinetic energy.
double relative_energy_drift(const Model& model, const Trace& trace) {
  KinematicsData kin;
  double E0 = 0, drift = 0, Tmax = 0;
  for (std::size_t k = 0; k < trace.size(); ++k) {
    inverse_kinematics(model, trace.q[k], kin);
    const double T = kinetic_energy(model, kin, trace.q[k], trace.qd[k]);
    const double E = T + potential_energy(model, kin, trace.q[k]);
    if (k == 0) E0 = E;
    drift = std::max(drift, std::abs(E - E0));
    Tmax = std::max(Tmax, T);
  }
  return drift / Tmax;
}

ControllerParams zero_force() {
  ControllerParams p;
  p.type = ControllerType::pd;
  p.kp.setZero();
  p.kd.setZero();
  return p;
}

// Free motion (F = 0) from a point of the workspace with gravity on along an arbitrary
// direction. Its magnitude is small so that the platform stays in the workspace for 2 s.
struct FreeMotion {
  Model model;
  SimulationOptions opt;
  FreeMotion(double dt, double sample_rate) : model(params()) {
    opt.dt = dt;
    opt.sample_rate = sample_rate;
    opt.duration = 2.0;
    opt.initial_position = Eigen::Vector3d(0.5, 0.45, 0.35);
    opt.initial_velocity = Eigen::Vector3d(0.05, -0.04, -0.06);
  }
  static RobotParams params() {
    RobotParams p;
    p.gravity = Eigen::Vector3d(0.01, -0.02, 0.05);
    return p;
  }
  double relative_drift() const {
    const SimulationResult r = simulate(model, CircleTrajectory{}, zero_force(), opt);
    EXPECT_TRUE(r.status.ok()) << r.status.message();
    return relative_energy_drift(model, r.trace);
  }
};

TEST(Simulation, EnergyConservedWithoutInput) {
  const FreeMotion fm(1e-4, 1000.0);
  EXPECT_LT(fm.relative_drift(), 1e-8);
}

// RK4 is fourth order: halving dt divides the energy drift by about 2^4. Coarse steps keep the
// drift far above rounding.
TEST(Simulation, EnergyDriftShrinksSixteenfoldWhenDtHalves) {
  const double d1 = FreeMotion(0.02, 50.0).relative_drift();
  const double d2 = FreeMotion(0.01, 50.0).relative_drift();
  const double d3 = FreeMotion(0.005, 50.0).relative_drift();
  EXPECT_GT(d1, 1e-12);
  EXPECT_NEAR(d1 / d2, 16.0, 3.0) << d1 << " " << d2;
  EXPECT_NEAR(d2 / d3, 16.0, 3.0) << d2 << " " << d3;
}

// The paper's gravity along +z, from rest at P1, for as long as it stays in the workspace.
TEST(Simulation, EnergyConservedUnderPaperGravity) {
  const Model model;
  SimulationOptions opt;
  opt.duration = 0.2;
  const SimulationResult r = simulate(model, CircleTrajectory{}, zero_force(), opt);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_GT(r.trace.q.back().z(), 0.35);  // it fell along +z
  EXPECT_LT(relative_energy_drift(model, r.trace), 1e-8);
}

// Eq. 50: with computed torque, critical damping and no saturation, e(t) = e_dot0 t exp(-Kd t/2).
TEST(Simulation, ComputedTorqueFollowsAnalyticError) {
  const Model model;
  ControllerParams ct;  // Kp = 2550.25, Kd = 101
  const SimulationResult r =
      simulate(model, CircleTrajectory{}, ct, SimulationOptions{}, ActuatorParams{kInf});
  ASSERT_TRUE(r.status.ok());
  const double ed0 = 0.175 * kPi / 2, kd = 101.0;
  std::size_t checked = 0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const double t = r.trace.t[k];
    const double e = ed0 * t * std::exp(-kd * t / 2);
    const double edot = ed0 * (1 - kd * t / 2) * std::exp(-kd * t / 2);
    EXPECT_LT(std::abs(r.trace.e[k].x()), 1e-12);
    EXPECT_LT(std::abs(r.trace.e[k].z()), 1e-12);
    if (t > 0 && t <= 0.3) {
      EXPECT_NEAR(r.trace.e[k].y(), e, 1e-6 * e) << "t = " << t;
      EXPECT_NEAR(r.trace.edot[k].y(), edot, 1e-6 * ed0) << "t = " << t;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 300u);
}

// Computed torque on the exact model, starting at rest at the spline's first point: the error
// obeys e'' + Kd e' + Kp e = 0 with e(0) = e'(0) = 0, so it stays at zero up to the integrator's
// error (RK4, dt = 1e-4 s, on a reference smooth up to its snap, also across the points).
TEST(Simulation, ComputedTorqueTracksASpline) {
  const Model model;
  const std::vector<Eigen::Vector3d> pts{
      {0.5, 0.35, 0.3}, {0.5, 0.5, 0.3}, {0.35, 0.5, 0.32}, {0.35, 0.35, 0.3}, {0.5, 0.35, 0.3}};
  const SplineTrajectory spline(pts, {1.0, 0.8, 1.2, 1.0});
  ControllerParams ct;  // computed torque, Kp = 2550.25, Kd = 101
  const SimulationResult r =
      simulate(model, spline, ct, SimulationOptions{}, ActuatorParams{kInf});
  ASSERT_TRUE(r.status.ok());
  EXPECT_DOUBLE_EQ(r.trace.t.back(), 4.0);
  double max_e = 0.0, max_edot = 0.0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    max_e = std::max(max_e, r.trace.e[k].norm());
    max_edot = std::max(max_edot, r.trace.edot[k].norm());
  }
  EXPECT_LT(max_e, 1e-9);
  EXPECT_LT(max_edot, 1e-8);
}

TEST(Simulation, SamplesIncludeBothEnds) {
  const Model model;
  Simulator sim(model, CircleTrajectory{}, ControllerParams{}, SimulationOptions{});
  EXPECT_EQ(sim.plan().total_steps, 40000);
  EXPECT_EQ(sim.plan().steps_per_sample, 10);
  const SimulationResult& r = sim.run();
  ASSERT_EQ(r.trace.size(), 4001u);
  EXPECT_TRUE(r.trace.complete);
  EXPECT_EQ(r.steps, 40000);
  EXPECT_EQ(r.trace.t.front(), 0.0);
  EXPECT_DOUBLE_EQ(r.trace.t.back(), 4.0);
  EXPECT_DOUBLE_EQ(r.trace.t[1234], 1.234);
  // At rest at P1: e(0) = 0, e_dot(0) = (0, 0.175 w, 0).
  EXPECT_EQ(r.trace.e.front(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.trace.edot.front().y(), 0.175 * kPi / 2, 1e-15);
  // Four stages a step, plus the final sample.
  EXPECT_EQ(r.controller_evaluations, 4 * 40000 + 1);
  EXPECT_EQ(r.metrics.samples, 4001u);
}

// The closed loop converges at fourth order in dt.
TEST(Simulation, ClosedLoopConvergesAtFourthOrder) {
  const Model model;
  ControllerParams ct;
  Eigen::Vector3d q[3];
  const double dts[3] = {1e-3, 5e-4, 2.5e-4};
  for (int k = 0; k < 3; ++k) {
    SimulationOptions o;
    o.dt = dts[k];
    o.sample_rate = 100.0;
    o.duration = 0.5;
    o.initial_velocity = Eigen::Vector3d(0.3, -0.2, 0.1);
    const SimulationResult r = simulate(model, CircleTrajectory{}, ct, o, ActuatorParams{kInf});
    q[k] = r.trace.q.back();
  }
  const double ratio = (q[0] - q[1]).norm() / (q[1] - q[2]).norm();
  EXPECT_NEAR(ratio, 16.0, 3.0);
}

TEST(Simulation, ZeroOrderHoldEvaluatesAtControlTicks) {
  const Model model;
  SimulationOptions o;
  o.control_rate = 1000.0;
  o.sample_rate = 10000.0;  // ten samples a control period
  Simulator sim(model, CircleTrajectory{}, ControllerParams{}, o);
  const SimulationResult& r = sim.run();
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.controller_evaluations, 4001);
  // The force is held from one tick to the next and changes at the ticks.
  int changes_inside = 0, changes_at_ticks = 0;
  for (std::size_t k = 1; k < r.trace.size(); ++k) {
    const bool changed = r.trace.force[k] != r.trace.force[k - 1];
    if (k % 10 == 0) changes_at_ticks += changed;
    else changes_inside += changed;
  }
  EXPECT_EQ(changes_inside, 0);
  EXPECT_GT(changes_at_ticks, 3900);
  // A hold at every RK4 step approaches continuous control.
  const SimulationResult cont = simulate(model, CircleTrajectory{}, ControllerParams{}, {});
  o.control_rate = 1e4;
  o.sample_rate = 1000.0;
  const SimulationResult fine = simulate(model, CircleTrajectory{}, ControllerParams{}, o);
  EXPECT_NEAR(fine.metrics.position_rsme, cont.metrics.position_rsme,
              0.05 * cont.metrics.position_rsme);
}

// The trace's desired acceleration is the circle's centripetal q_d'' = -omega^2 (q_d - c) (and
// the rest-to-rest line's, by central differences of its desired velocity); what the law read is
// the plant's state at each sample when continuous, and the state of the last tick when held.
TEST(Simulation, TraceRecordsTheDesiredAccelerationAndWhatTheLawRead) {
  const Model model;
  const CircleTrajectory circle;
  const SimulationResult r = simulate(model, circle, ControllerParams{}, SimulationOptions{});
  ASSERT_TRUE(r.status.ok());
  ASSERT_EQ(r.trace.qdd_des.size(), r.trace.size());
  const double w2 = circle.omega * circle.omega;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const Eigen::Vector3d& a = r.trace.qdd_des[k];
    const Eigen::Vector3d& q = r.trace.q_des[k];
    ASSERT_NEAR(a.x(), -w2 * (q.x() - circle.center.x()), 1e-12) << k;
    ASSERT_NEAR(a.y(), -w2 * (q.y() - circle.center.y()), 1e-12) << k;
    ASSERT_EQ(a.z(), 0.0) << k;
    ASSERT_EQ(r.trace.q_sensed[k], r.trace.q[k]) << k;
    ASSERT_EQ(r.trace.qd_sensed[k], r.trace.qd[k]) << k;
  }
  SimulationOptions o;
  o.sample_rate = 10000.0;
  const LineTrajectory line;
  const SimulationResult l = simulate(model, line, ControllerParams{}, o);
  ASSERT_TRUE(l.status.ok());
  const double h = 1e-4;
  for (std::size_t k = 1; k + 1 < l.trace.size(); ++k) {
    const Eigen::Vector3d fd = (l.trace.qd_des[k + 1] - l.trace.qd_des[k - 1]) / (2 * h);
    // A central difference of the quintic errs by h^2 / 6 times its third derivative (at most
    // 60 x 0.175 m/s^3 an axis here): below 2e-8 m/s^2.
    ASSERT_LT((fd - l.trace.qdd_des[k]).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
  o.control_rate = 1000.0;  // ten samples a tick
  const SimulationResult held = simulate(model, circle, ControllerParams{}, o);
  ASSERT_TRUE(held.status.ok());
  for (std::size_t k = 0; k < held.trace.size(); ++k) {
    const std::size_t tick = k - k % 10;
    ASSERT_EQ(held.trace.q_sensed[k], held.trace.q[tick]) << k;
    ASSERT_EQ(held.trace.qd_sensed[k], held.trace.qd[tick]) << k;
  }
}

TEST(Simulation, StopsWhenLeavingTheWorkspace) {
  const Model model;  // gravity along +z drives the unpowered platform out through the top
  SimulationOptions o;
  o.duration = 2.0;
  o.singularity_margin = 0.0;
  Simulator sim(model, CircleTrajectory{}, zero_force(), o);
  const SimulationResult& r = sim.run();
  EXPECT_EQ(r.status.code, SimulationStatusCode::left_workspace) << r.status.message();
  EXPECT_FALSE(r.trace.complete);
  EXPECT_LT(r.trace.size(), 2001u);
  EXPECT_GT(r.status.time, 0.0);
  EXPECT_GE(r.status.limb, 0);
  EXPECT_FALSE(is_reachable(model, r.status.position));
  EXPECT_NE(r.status.message().find("outside the workspace"), std::string::npos);
  // The trace ends at the last good sample, before the stop.
  EXPECT_LE(r.trace.t.back(), r.status.time);
  EXPECT_TRUE(r.trace.q.back().allFinite());
}

TEST(Simulation, StopsNearASingularity) {
  const Model model;
  SimulationOptions o;
  o.duration = 2.0;
  o.singularity_margin = 0.5;  // reached on the way out
  const SimulationResult r = simulate(model, CircleTrajectory{}, zero_force(), o);
  ASSERT_EQ(r.status.code, SimulationStatusCode::singular) << r.status.message();
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(model, r.status.position, kin), KinematicsStatus::ok);
  EXPECT_NEAR(singularity_measure(kin, r.status.limb), r.status.singularity_measure, 1e-15);
  EXPECT_LT(r.status.singularity_measure, 0.5);
}

TEST(Simulation, StopsOnNonFiniteState) {
  const Model model;
  SimulationOptions o;
  o.initial_velocity = Eigen::Vector3d(1e308, 0, 0);
  o.singularity_margin = 0.0;
  const SimulationResult r = simulate(model, CircleTrajectory{}, ControllerParams{}, o);
  EXPECT_FALSE(r.status.ok());
  EXPECT_FALSE(r.trace.complete);
}

TEST(Simulation, RejectsBadOptions) {
  const Model model;
  const auto make = [&](SimulationOptions o) {
    Simulator s(model, CircleTrajectory{}, ControllerParams{}, o);
  };
  SimulationOptions o;
  o.dt = 0.0;
  EXPECT_THROW(make(o), InputError);
  o = {};
  o.dt = 3e-4;  // 1 ms is not a whole multiple
  EXPECT_THROW(make(o), InputError);
  o = {};
  o.dt = 2e-3;  // larger than the sample period
  EXPECT_THROW(make(o), InputError);
  o = {};
  o.control_rate = 3000.0;
  EXPECT_THROW(make(o), InputError);
  o = {};
  o.duration = 1e9;
  EXPECT_THROW(make(o), InputError);
  o = {};
  o.initial_velocity = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_THROW(make(o), InputError);
  try {
    o = {};
    o.dt = 3e-4;
    make(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "simulation.sample_rate");
    EXPECT_NE(std::string(e.what()).find("multiple of dt = 0.0003"), std::string::npos) << e.what();
  }
}

TEST(Simulation, TrajectoryCheckNamesTimeAndPoint) {
  const Model model;
  CircleTrajectory big;
  big.radius = 0.6;
  try {
    check_trajectory(model, big, SimulationOptions{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "trajectory");
    EXPECT_NE(std::string(e.what()).find("q_d(t = "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the workspace"), std::string::npos);
  }
  EXPECT_NO_THROW(check_trajectory(model, CircleTrajectory{}, SimulationOptions{}));
}

TEST(Simulation, BitIdenticalAcrossRuns) {
  const Model model;
  const SimulationResult a = simulate(model, CircleTrajectory{}, ControllerParams{}, {});
  const SimulationResult b = simulate(model, CircleTrajectory{}, ControllerParams{}, {});
  ASSERT_EQ(a.trace.size(), b.trace.size());
  EXPECT_EQ(std::memcmp(a.trace.q.data(), b.trace.q.data(), a.trace.size() * sizeof(Eigen::Vector3d)), 0);
  EXPECT_EQ(std::memcmp(a.trace.force.data(), b.trace.force.data(), a.trace.size() * sizeof(Eigen::Vector3d)), 0);
}

// Stepping by hand (reset, step) is the run: bit-identical traces and counts, time() advancing by
// dt, and no step past the end or a stop.
TEST(Simulation, StepByStepEqualsRun) {
  const Model model;
  for (ControllerType type : kAllControllers) {
    ControllerParams c;
    c.type = type;
    SimulationOptions o;
    o.duration = 0.05;
    o.control_rate = type == ControllerType::pd ? 2000.0 : 0.0;
    const SimulationResult ref = simulate(model, CircleTrajectory{}, c, o);
    Simulator sim(model, CircleTrajectory{}, c, o);
    sim.reset();
    std::int64_t steps = 0;
    while (sim.step()) {
      ++steps;
      EXPECT_EQ(sim.time(), static_cast<double>(steps) * o.dt);
    }
    EXPECT_FALSE(sim.step());
    EXPECT_EQ(steps, 500);
    const SimulationResult& r = sim.result();
    EXPECT_TRUE(r.status.ok());
    EXPECT_EQ(r.steps, ref.steps);
    EXPECT_EQ(r.controller_evaluations, ref.controller_evaluations);
    ASSERT_EQ(r.trace.size(), ref.trace.size());
    EXPECT_EQ(std::memcmp(r.trace.q.data(), ref.trace.q.data(), r.trace.size() * sizeof(Eigen::Vector3d)), 0);
    EXPECT_EQ(std::memcmp(r.trace.force.data(), ref.trace.force.data(), r.trace.size() * sizeof(Eigen::Vector3d)), 0);
    EXPECT_EQ(r.metrics.position_rsme, ref.metrics.position_rsme);
    EXPECT_EQ(sim.position(), ref.trace.q.back());
    // After release_result() no step is taken; reset() makes the same run again.
    const SimulationResult taken = sim.release_result();
    EXPECT_EQ(taken.trace.size(), ref.trace.size());
    EXPECT_FALSE(sim.step());
    EXPECT_EQ(sim.run().metrics.position_rsme, ref.metrics.position_rsme);
  }
}

TEST(Simulation, StepStopsAtASafetyStop) {
  const Model model;
  SimulationOptions o;
  o.initial_position = Eigen::Vector3d(0.6, 0.425, 0.3);
  o.initial_velocity = Eigen::Vector3d(0.0, 0.0, 50.0);  // flung upwards: leaves the workspace
  ControllerParams c = zero_force();
  Simulator sim(model, CircleTrajectory{}, c, o);
  sim.reset();
  int steps = 0;
  while (sim.step()) ++steps;
  EXPECT_FALSE(sim.result().status.ok());
  EXPECT_FALSE(sim.result().trace.complete);
  EXPECT_LT(steps, 40000);
  EXPECT_FALSE(sim.step());
}

}  // namespace
}  // namespace cpmsim
