// Feasibility and postures: the speed factor checked on an explicitly re-timed trajectory, and
// the posture study against single runs.
#include "cpmsim/study/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "cpmsim/io/scenario.hpp"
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
  FeasibilityOptions full;
  full.margin = 0.0;  // to max_force itself
  const FeasibilityReport f = analyse_feasibility(sc, full);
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
  // With the default 10% headroom: 108 N at its factor.
  const FeasibilityReport h = analyse_feasibility(sc);
  EXPECT_NEAR(faster(h.max_speed_factor), 108.0, 1e-3);
  EXPECT_TRUE(h.feasible_with_margin);
  EXPECT_NEAR(h.headroom, 1.0 - f.peak_force.maxCoeff() / 120.0, 1e-15);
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

// With friction the factor is the real one: the circle re-timed by it needs, by the plant's
// inverse dynamics plus its friction at the new speed (computed here), the limit to 0.1%; and at
// the boundary the verdict and the factor agree (the 1.0747x claimed, 1.0021x true).
TEST(Feasibility, WithFrictionTheFactorIsTheRealOneAndAgreesWithTheVerdict) {
  const Scenario sc = parse_scenario(
      "[plant.friction]\ncoulomb = [3, 3, 4]\nbreakaway = [4, 4, 5]\nviscous = [10, 10, 12]\n",
      "f.toml");
  FeasibilityOptions full;
  full.margin = 0.0;
  const FeasibilityReport f = analyse_feasibility(sc, full);
  ASSERT_TRUE(f.with_friction);
  ASSERT_GT(f.max_speed_factor, 1.0);
  const Model model(sc.plant.robot_for(sc.robot));
  const auto needed = [&](double s) {
    CircleTrajectory c;
    c.omega *= s;
    c.duration = 4.0 / s;
    DynamicsData d;
    double peak = 0.0;
    for (int k = 0; k <= 40000; ++k) {
      const TrajectoryPoint p = c.at(c.duration * k / 40000);
      Eigen::Vector3d F;
      EXPECT_EQ(inverse_dynamics(model, p.q, p.qd, p.qdd, d, F), KinematicsStatus::ok);
      for (int i = 0; i < 3; ++i) {
        peak = std::max(peak, std::abs(F[i] + stribeck_force(sc.plant.friction, i, p.qd[i])));
      }
    }
    return peak;
  };
  EXPECT_NEAR(needed(f.max_speed_factor) / 120.0, 1.0, 1e-3);
  EXPECT_GT(needed(1.01 * f.max_speed_factor), 120.0);
  // The boundary: max_force a hair above and below the peak.
  for (const double rel : {1.0 + 1e-9, 1.0 - 1e-9}) {
    Scenario b = sc;
    b.actuators.max_force = f.peak_force.maxCoeff() * rel;
    const FeasibilityReport r = analyse_feasibility(b, full);
    EXPECT_EQ(r.feasible_with_margin, rel > 1.0);
    EXPECT_EQ(r.max_speed_factor >= 1.0, rel > 1.0) << r.max_speed_factor;
  }
  // Of the controller's model: no friction, the model's peaks.
  FeasibilityOptions of_model = full;
  of_model.robot = ForceRobot::model;
  const FeasibilityReport m = analyse_feasibility(sc, of_model);
  EXPECT_FALSE(m.with_friction);
  EXPECT_EQ(m.robot, ForceRobot::model);
  EXPECT_LT(m.peak_force.x(), f.peak_force.x());
}

// Feasibility is the real robot's: [plant] m4 = 1.3 needs what a robot of m4 = 1.3 needs, and
// friction adds, at each time, at most its own largest value (Coulomb's tanh and the Stribeck
// term are bounded by the breakaway force; viscous by f_v |v|).
TEST(Feasibility, OfTheRealRobot) {
  const FeasibilityReport heavy_plant =
      analyse_feasibility(parse_scenario("[plant]\nm4 = 1.3\n", "p.toml"));
  const FeasibilityReport heavy_model =
      analyse_feasibility(parse_scenario("[robot]\nm4 = 1.3\n", "r.toml"));
  EXPECT_EQ(heavy_plant.peak_force, heavy_model.peak_force);
  EXPECT_EQ(heavy_plant.max_speed_factor, heavy_model.max_speed_factor);
  const FeasibilityReport paper = analyse_feasibility(parse_scenario("", "a.toml"));
  EXPECT_GT(heavy_plant.peak_force.z(), paper.peak_force.z() + 9.0);  // 1 kg more against g
  const FeasibilityReport rough = analyse_feasibility(parse_scenario(
      "[plant.friction]\ncoulomb = [3, 3, 4]\nbreakaway = [4, 4, 5]\nviscous = [10, 10, 12]\n",
      "f.toml"));
  // The circle's speed is 0.275 m/s: friction is at most breakaway + viscous 0.275 per axis.
  const Eigen::Vector3d bound(4 + 2.75, 4 + 2.75, 5 + 3.3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(rough.peak_force[i], paper.peak_force[i] + bound[i] + 1e-9) << i;
  }
  // The circle moves x and y (friction raises their peaks), never z (its slider stays put).
  EXPECT_GT(rough.peak_force.x(), paper.peak_force.x() + 1.0);
  EXPECT_GT(rough.peak_force.y(), paper.peak_force.y() + 1.0);
  EXPECT_EQ(rough.peak_force.z(), paper.peak_force.z());
  // Friction is in the speed factor too: the rough robot cannot run as fast.
  EXPECT_LT(rough.max_speed_factor, paper.max_speed_factor);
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

// Condition number lambda_max / lambda_min of a symmetric positive definite 3x3 matrix from the
// closed form of its eigenvalues (trigonometric solution of the characteristic cubic), another
// algorithm than the study's iterative eigensolver.
double condition_closed_form(const Eigen::Matrix3d& A) {
  const double p1 = A(0, 1) * A(0, 1) + A(0, 2) * A(0, 2) + A(1, 2) * A(1, 2);
  const double q = A.trace() / 3.0;
  const double p2 = (A(0, 0) - q) * (A(0, 0) - q) + (A(1, 1) - q) * (A(1, 1) - q) +
                    (A(2, 2) - q) * (A(2, 2) - q) + 2.0 * p1;
  const double p = std::sqrt(p2 / 6.0);
  if (p == 0.0) return 1.0;
  const Eigen::Matrix3d B = (A - q * Eigen::Matrix3d::Identity()) / p;
  const double r = std::clamp(B.determinant() / 2.0, -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  const double largest = q + 2.0 * p * std::cos(phi);
  const double smallest = q + 2.0 * p * std::cos(phi + 2.0 * 3.14159265358979323846 / 3.0);
  return largest / smallest;
}

// The singularity margin cannot tell the postures apart (an elbow flip mirrors the triangle
// A_i M_i B_i about A_i B_i); the condition number of M does.
TEST(Postures, MassConditionDiffersWhereTheMarginDoesNot) {
  const Scenario sc = paper_scenario(ControllerType::computed_torque);
  const PostureStudy st = study_postures(sc, std::nullopt);
  std::set<double> conditions;
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = st.rows[k];
    EXPECT_NEAR(r.min_singularity_measure, st.rows[0].min_singularity_measure, 1e-12) << k;
    EXPECT_GE(r.max_mass_condition, 1.0) << k;
    conditions.insert(r.max_mass_condition);
  }
  EXPECT_EQ(conditions.size(), 8u);
  // Posture (+1, -1, -1) at every 10th step time: the largest condition number of M.
  Scenario s = sc;
  s.robot.posture = {1, -1, -1};
  const Model model(s.robot);
  DynamicsData d;
  double largest = 0.0;
  for (int k = 0; k <= 40000; k += 10) {
    const TrajectoryPoint p = s.trajectory.at(1e-4 * k);
    Eigen::Vector3d F;
    ASSERT_EQ(inverse_dynamics(model, p.q, p.qd, p.qdd, d, F), KinematicsStatus::ok);
    largest = std::max(largest, condition_closed_form(d.terms.M));
  }
  const FeasibilityReport f = analyse_feasibility(s);
  EXPECT_EQ(f.max_mass_condition, st.rows[6].max_mass_condition);
  // Every 10th step of the 40000 sees the maximum up to its curvature over 1e-3 s (and the
  // closed form's rounding, about 1e-12 here).
  EXPECT_LE(largest, f.max_mass_condition * (1 + 1e-9));
  EXPECT_GT(largest, f.max_mass_condition * (1 - 1e-6));
}

// best_posture on constructed rows: qualifying rows only, lowest RSME, then lowest cond(M),
// then lowest index.
TEST(Postures, TiesBrokenByMassConditionThenIndex) {
  std::array<PostureResult, 8> rows;
  for (int k = 0; k < 8; ++k) {
    PostureResult& r = rows[k];
    r.posture = posture_from_index(k);
    r.outcome.ran = true;
    r.outcome.metrics.position_rsme = 1e-3 + 1e-4 * k;
    r.max_mass_condition = 2.0;
    r.peak_inverse_dynamics_force = 50.0;
  }
  EXPECT_EQ(best_posture(rows, 120.0), 0);
  // Rows 2 and 5 tie on the lowest RSME: the lower cond(M) wins, whichever index it has.
  rows[2].outcome.metrics.position_rsme = rows[5].outcome.metrics.position_rsme = 1e-4;
  rows[2].max_mass_condition = 1.9;
  rows[5].max_mass_condition = 1.8;
  EXPECT_EQ(best_posture(rows, 120.0), 5);
  rows[2].max_mass_condition = 1.7;
  EXPECT_EQ(best_posture(rows, 120.0), 2);
  // Equal on both: the lower index.
  rows[5].max_mass_condition = 1.7;
  EXPECT_EQ(best_posture(rows, 120.0), 2);
  // A lower RSME wins over a lower cond(M).
  rows[7].outcome.metrics.position_rsme = 0.9e-4;
  rows[7].max_mass_condition = 3.0;
  EXPECT_EQ(best_posture(rows, 120.0), 7);
  // Rows that need more than max_force, did not complete or did not run do not qualify.
  rows[7].peak_inverse_dynamics_force = 130.0;
  EXPECT_EQ(best_posture(rows, 120.0), 2);
  rows[2].outcome.status.code = SimulationStatusCode::singular;
  EXPECT_EQ(best_posture(rows, 120.0), 5);
  rows[5].outcome.ran = false;
  EXPECT_EQ(best_posture(rows, 120.0), 0);
  EXPECT_EQ(best_posture(rows, 40.0), -1);
}

}  // namespace
}  // namespace cpmsim
