// Feasibility and postures: the speed factor checked on an explicitly re-timed trajectory, and
// the posture study against single runs.
#include "cpmsim/study/feasibility.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

// Peak |F_i| of inverse dynamics along a trajectory, at n + 1 even times.
double peak_force(const Model& model, const Trajectory& tr, double duration, int n) {
  DynamicsData d;
  double peak = 0.0;
  for (int k = 0; k <= n; ++k) {
    const TrajectoryPoint p = tr.at(duration * k / n);
    Eigen::Vector3d F;
    EXPECT_EQ(inverse_dynamics(model, p.q, p.qd, p.qdd, d, F), KinematicsStatus::ok);
    peak = std::max(peak, F.cwiseAbs().maxCoeff());
  }
  return peak;
}

TEST(Feasibility, SpeedFactorOfThePaperCircle) {
  const Scenario sc = paper_scenario();
  const FeasibilityReport f = analyse_feasibility(sc);
  EXPECT_EQ(f.times, 40001u);
  EXPECT_TRUE(f.feasible);
  const Model model(sc.robot);
  EXPECT_NEAR(f.peak_force.maxCoeff(), peak_force(model, sc.trajectory, 4.0, 40000), 1e-9);
  ASSERT_GT(f.max_speed_factor, 1.0);
  ASSERT_TRUE(std::isfinite(f.max_speed_factor));
  // The same circle run s times faster: w s, duration 4 / s. At the limit factor the peak force
  // is max_force; 1% slower it is within, 1% faster beyond.
  const auto faster = [&](double s) {
    CircleTrajectory c;
    c.omega *= s;
    c.duration = 4.0 / s;
    return peak_force(model, c, c.duration, 40000);
  };
  EXPECT_NEAR(faster(f.max_speed_factor), 120.0, 1e-3);
  EXPECT_LT(faster(0.99 * f.max_speed_factor), 120.0);
  EXPECT_GT(faster(1.01 * f.max_speed_factor), 120.0);
  EXPECT_GT(f.min_singularity_measure, 0.0);
  EXPECT_LE(f.min_singularity_measure, 1.0);
}

TEST(Feasibility, SlowDownWhenTooFast) {
  Scenario sc = paper_scenario();
  CircleTrajectory c;
  c.omega = 4 * 3.14159265358979323846;  // 8x the paper's speed
  c.duration = 0.5;
  sc.trajectory = c;
  const FeasibilityReport f = analyse_feasibility(sc);
  EXPECT_FALSE(f.feasible);
  ASSERT_LT(f.max_speed_factor, 1.0);
  const FeasibilityReport nominal = analyse_feasibility(paper_scenario());
  // Re-timing is a property of the path: the same factor relative to the paper's speed.
  EXPECT_NEAR(f.max_speed_factor * 8.0, nominal.max_speed_factor, 1e-6 * nominal.max_speed_factor);
}

TEST(Feasibility, GravityAloneBeyondTheLimit) {
  Scenario sc = paper_scenario();
  sc.actuators.max_force = 30.0;  // |K_z| is about 40 N
  const FeasibilityReport f = analyse_feasibility(sc);
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.max_speed_factor, 0.0);
}

TEST(Postures, EightRowsMatchingSingleRuns) {
  const Scenario sc = paper_scenario(ControllerType::computed_torque);
  const PostureStudy st = study_postures(sc, std::nullopt);
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = st.rows[k];
    EXPECT_EQ(r.posture, posture_from_index(k));
    RobotParams p = sc.robot;
    p.posture = r.posture;
    const Model model(p);
    const SimulationResult alone = simulate(model, sc.trajectory, sc.controller, sc.simulation);
    EXPECT_EQ(alone.metrics.position_rsme, r.outcome.metrics.position_rsme) << k;
  }
  ASSERT_GE(st.best, 0);
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = st.rows[k];
    if (r.outcome.status.ok() && r.peak_inverse_dynamics_force <= 120.0) {
      EXPECT_LE(st.rows[st.best].outcome.metrics.position_rsme, r.outcome.metrics.position_rsme);
    }
  }
  EXPECT_FALSE(st.criterion.empty());
}

}  // namespace
}  // namespace cpmsim
