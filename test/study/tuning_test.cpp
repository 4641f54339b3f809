// Tuning by the paper's procedure on its scenario: Table 3's Kd, Kp within 15%, and the
// criteria proved at their boundaries by independent simulations. With a sampled controller:
// the stability limits against the eigenvalues of the discretised loop, the caps they give the
// searches, and simulations at the limit and at the cap.
#include "cpmsim/study/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A full run of the paper's scenario with other gains.
SimulationResult run(ControllerType type, double kp, double kd) {
  Scenario sc = paper_scenario(type);
  sc.controller.kp.setConstant(kp);
  sc.controller.kd.setConstant(kd);
  const Model model(sc.robot);
  return simulate(model, sc.trajectory, sc.controller, sc.simulation);
}

class PaperTuning : public ::testing::TestWithParam<ControllerType> {};

TEST_P(PaperTuning, MeetsTheSpecAndOnePercentLessDoesNot) {
  const ControllerType type = GetParam();
  const PaperTable3Row& row = paper_table3_row(type);
  const TuneResult r = tune(paper_scenario(type), type, TuneObjective::paper);
  ASSERT_TRUE(r.ok) << r.message;
  // Kd = floor(120 N / e_dot0), e_dot0 = 0.175 pi / 2 (Section 5.3): 436.
  EXPECT_EQ(r.kd, std::floor(120.0 / (0.175 * kPi / 2)));
  EXPECT_EQ(r.kd, 436.0);
  EXPECT_NEAR(r.kp / row.kp, 1.0, 0.15) << "Kp = " << r.kp << ", Table 3: " << row.kp;
  const double spec = *row.error_spec;
  const SimulationResult at = run(type, r.kp, r.kd);
  EXPECT_LT(at.metrics.max_position_error_after_settle, spec);
  const SimulationResult below = run(type, 0.99 * r.kp, r.kd);
  EXPECT_GE(below.metrics.max_position_error_after_settle, spec);
  // Whole-number Kp: one less already fails.
  EXPECT_EQ(r.kp, std::round(r.kp));
  EXPECT_GE(run(type, r.kp - 1, r.kd).metrics.max_position_error_after_settle, spec);
  // Kd + 1 breaks the force limit at t = 0, Kd keeps it.
  const Scenario sc = paper_scenario(type);
  EXPECT_LE(force_at_start(sc, type, r.kp, r.kd), 120.0);
  EXPECT_GT(force_at_start(sc, type, r.kp, r.kd + 1), 120.0);
  EXPECT_GT(run(type, r.kp, r.kd + 1).saturated_evaluations, 0);
  EXPECT_EQ(at.saturated_evaluations, 0);
  EXPECT_GT(r.simulations, 2);
}

INSTANTIATE_TEST_SUITE_P(PdFamily, PaperTuning,
                         ::testing::Values(ControllerType::pd, ControllerType::pd_gravity,
                                           ControllerType::pd_feedforward),
                         [](const auto& info) { return std::string(controller_name(info.param)); });

// The force at t = 0 of PD, from e(0) = 0 and e_dot(0) = (0, 0.175 w, 0): Kd e_dot0.
TEST(Tuning, ForceAtStartOfPdIsKdTimesInitialVelocityError) {
  const Scenario sc = paper_scenario(ControllerType::pd);
  EXPECT_NEAR(force_at_start(sc, ControllerType::pd, 12691, 436), 436 * 0.175 * kPi / 2, 1e-12);
}

TEST(Tuning, ComputedTorqueCriticallyDampedWithinTheForceLimit) {
  const TuneResult r = tune(paper_scenario(), ControllerType::computed_torque, TuneObjective::paper);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.kp, r.kd * r.kd / 4);
  EXPECT_EQ(r.kd, std::round(r.kd));
  const SimulationResult at = run(ControllerType::computed_torque, r.kp, r.kd);
  EXPECT_TRUE(at.status.ok());
  EXPECT_EQ(at.saturated_evaluations, 0);
  EXPECT_LE(at.peak_requested_force, 120.0);
  const double k1 = r.kd + 1;
  EXPECT_GT(run(ControllerType::computed_torque, k1 * k1 / 4, k1).saturated_evaluations, 0);
}

TEST(Tuning, UnmeetableSpecGetsAClearAnswer) {
  TuneOptions opt;
  opt.spec = 1e-12;
  opt.kp_max = 1e6;
  const TuneResult r = tune(paper_scenario(ControllerType::pd), ControllerType::pd,
                            TuneObjective::paper, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no Kp up to"), std::string::npos) << r.message;
  EXPECT_LT(r.simulations, 30);
}

TEST(Tuning, InfeasibleWhenGravityAloneExceedsTheLimit) {
  Scenario sc = paper_scenario(ControllerType::pd_gravity);
  sc.actuators.max_force = 30.0;  // K_z(q_d(0)) is about -40 N along z
  const TuneResult r = tune(sc, ControllerType::pd_gravity, TuneObjective::paper);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos) << r.message;
}

TEST(Tuning, RsmeObjectiveStaysWithinTheForceLimit) {
  TuneOptions opt;
  opt.rel_tol = 1e-2;
  const TuneResult r = tune(paper_scenario(ControllerType::pd_feedforward),
                            ControllerType::pd_feedforward, TuneObjective::rsme, opt);
  ASSERT_TRUE(r.outcome.status.ok());
  EXPECT_LE(r.outcome.peak_requested_force, 120.0) << r.message;
  EXPECT_TRUE(r.ok) << r.message;
  // No worse than the paper's gains, which also respect the limit here.
  const SimulationResult paper = run(ControllerType::pd_feedforward, 7053, 436);
  EXPECT_LE(r.outcome.metrics.position_rsme, paper.metrics.position_rsme * (1 + 1e-9));
}

// ---- Sampled controllers (zero-order hold) ----

Scenario line_scenario(double control_rate) {
  Scenario sc = load_scenario(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios/line.toml");
  sc.simulation.control_rate = control_rate;
  return sc;
}

Scenario circle_scenario(ControllerType type, double control_rate) {
  Scenario sc = paper_scenario(type);
  sc.simulation.control_rate = control_rate;
  return sc;
}

// The largest |eigenvalue| of the loop over one control period T: the error dynamics
// e'' = -M^-1 (Kp e_k + Kd e_dot_k) with the command held from the tick k, discretised by the
// exponential of the augmented matrix [[A, B], [0, 0]] T (Eigen's Pade approximant: no closed
// form of the code under test), closed by u_k = (Kp e_k + Kd e_dot_k).
Eigen::Matrix<std::complex<double>, 6, 1> loop_poles(const Eigen::Matrix3d& M, double kp, double kd,
                                                    double T) {
  Eigen::Matrix<double, 9, 9> aug = Eigen::Matrix<double, 9, 9>::Zero();
  aug.block<3, 3>(0, 3).setIdentity();  // e' = e_dot
  aug.block<3, 3>(3, 6) = -M.inverse();  // e_dot' = -M^-1 u
  const Eigen::Matrix<double, 9, 9> E = (aug * T).exp();
  const Eigen::Matrix<double, 6, 6> Ad = E.block<6, 6>(0, 0);
  const Eigen::Matrix<double, 6, 3> Bd = E.block<6, 3>(0, 6);
  Eigen::Matrix<double, 3, 6> K;
  K << kp * Eigen::Matrix3d::Identity(), kd * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 6, 6> Phi = Ad + Bd * K;  // Bd already holds -M^-1
  return Phi.eigenvalues();
}

double spectral_radius(const Eigen::Matrix3d& M, double kp, double kd, double T) {
  return loop_poles(M, kp, kd, T).cwiseAbs().maxCoeff();
}

// The distance of the pole nearest z = -1, where the loop at its Kd limit loses stability.
double distance_to_minus_one(const Eigen::Matrix3d& M, double kp, double kd, double T) {
  return (loop_poles(M, kp, kd, T).array() + 1.0).abs().minCoeff();
}

// Computed torque on an exact model: M = I in acceleration units, Kp = Kd^2 / 4. The Kd where the
// discretised loop's spectral radius reaches 1, found by bisection, is the analytic limit 2 / T;
// at the cap (half of it) the poles are well inside the unit circle.
TEST(SampledLoop, ComputedTorqueLimitMatchesTheEigenvaluesOfTheDiscretisedLoop) {
  for (const double rate : {1000.0, 500.0, 250.0}) {
    const SampledLoopLimit lim =
        sampled_loop_limit(circle_scenario(ControllerType::computed_torque, rate),
                           ControllerType::computed_torque);
    ASSERT_TRUE(lim.sampled);
    const double T = 1.0 / rate;
    EXPECT_NEAR(lim.period, T, 1e-15);
    EXPECT_EQ(lim.mass, 1.0);
    const auto radius = [&](double kd) {
      return spectral_radius(Eigen::Matrix3d::Identity(), kd * kd / 4, kd, T);
    };
    double lo = 0.1 / T, hi = 10.0 / T;  // stable, unstable
    ASSERT_LT(radius(lo), 1.0);
    ASSERT_GT(radius(hi), 1.0);
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (radius(mid) < 1.0 ? lo : hi) = mid;
    }
    EXPECT_NEAR(lim.kd_limit / lo, 1.0, 1e-6) << "rate " << rate;
    EXPECT_DOUBLE_EQ(lim.kd_cap, 0.5 * lim.kd_limit);
    // At the cap the slowest pole is at 0.695 (z^2 - 7/8 z + 1/8 = 0): an error shrinks by 2
    // orders of magnitude in 13 ticks.
    EXPECT_LT(radius(lim.kd_cap), 0.70);
  }
  // Continuous control: no limit.
  const SampledLoopLimit cont = sampled_loop_limit(paper_scenario(), ControllerType::computed_torque);
  EXPECT_FALSE(cont.sampled);
  EXPECT_TRUE(std::isinf(cont.kd_cap));
  EXPECT_TRUE(std::isinf(cont.kp_cap(100.0)));
}

// The PD family: the robot's own M(q) along the path, every tick. Just below kd_limit every
// point of the path is stable, just above it one is not (the limit is tight); Kp's limit 2 Kd / T
// holds at any M.
TEST(SampledLoop, PdFamilyLimitMatchesTheEigenvaluesAlongThePath) {
  const double rate = 100.0, T = 1.0 / rate;
  const Scenario sc = circle_scenario(ControllerType::pd, rate);
  const SampledLoopLimit lim = sampled_loop_limit(sc, ControllerType::pd);
  ASSERT_TRUE(lim.sampled);
  const Model model(sc.robot);
  EXPECT_GE(lim.mass, 2.0 * model.A());      // M = 2A I + 2B Gamma^T Gamma >= 2A I
  EXPECT_LT(lim.mass, 1.1 * 2.0 * model.A());
  EXPECT_NEAR(lim.kd_limit, 2.0 * lim.mass / T, 1e-9 * lim.kd_limit);
  DynamicsData data;
  const double kp = 1000.0;
  double worst_below = 0.0, worst_above = 0.0, nearest_at_cap = 2.0;
  std::vector<Eigen::Matrix3d> masses;
  for (int k = 0; k * T <= sc.trajectory.duration() + 1e-12; ++k) {
    ASSERT_EQ(compute_dynamics(model, sc.trajectory.at(k * T).q, Eigen::Vector3d::Zero(), data),
              KinematicsStatus::ok);
    const Eigen::Matrix3d& M = data.terms.M;
    masses.push_back(M);
    worst_below = std::max(worst_below, spectral_radius(M, kp, (1 - 1e-4) * lim.kd_limit, T));
    worst_above = std::max(worst_above, spectral_radius(M, kp, (1 + 1e-4) * lim.kd_limit, T));
    nearest_at_cap = std::min(nearest_at_cap, distance_to_minus_one(M, kp, lim.kd_cap, T));
  }
  EXPECT_LT(worst_below, 1.0);
  EXPECT_GT(worst_above, 1.0);
  // At the cap the fast pole is near z = 0, far from -1 (the slow pole near 1 is the continuous
  // loop's own, Kp / Kd small).
  EXPECT_GT(nearest_at_cap, 0.9);
  // Kp: at Kd = 436, the complex pair reaches the unit circle at 2 Kd / T whatever M.
  const double kd = 436.0;
  EXPECT_DOUBLE_EQ(lim.kp_limit(kd), 2.0 * kd / T);
  for (const Eigen::Matrix3d& M : {masses.front(), masses[masses.size() / 3]}) {
    EXPECT_LT(spectral_radius(M, (1 - 1e-4) * lim.kp_limit(kd), kd, T), 1.0);
    EXPECT_GT(spectral_radius(M, (1 + 1e-4) * lim.kp_limit(kd), kd, T), 1.0);
  }
}

// The case: computed torque on a 1 kHz controller went to Kd = 2003, past the limit
// 2 / T = 2000. Now it stops at the cap, 1 / T = 1000, and says so.
TEST(SampledLoop, TuneOnAOneKilohertzControllerStaysBelowTheCap) {
  const Scenario sc = line_scenario(1000.0);
  const TuneResult r = tune(sc, ControllerType::computed_torque, TuneObjective::paper);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.capped);
  EXPECT_LE(r.kd, r.limit.kd_cap);
  EXPECT_EQ(r.kd, 1000.0);
  EXPECT_EQ(r.kp, 250000.0);
  EXPECT_NE(r.message.find("stability cap"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("2000"), std::string::npos) << r.message;
  EXPECT_EQ(r.outcome.saturated_evaluations, 0);
  // The paper's circle at 1 kHz: the force limit binds first (Kd = 75 as with continuous
  // control), far below the cap, and the message does not mention it.
  const TuneResult c = tune(circle_scenario(ControllerType::computed_torque, 1000.0),
                            ControllerType::computed_torque, TuneObjective::paper);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_FALSE(c.capped);
  EXPECT_LT(c.kd, c.limit.kd_cap);
  EXPECT_EQ(c.message.find("stability cap"), std::string::npos) << c.message;
}

TEST(SampledLoop, PdFamilyKdStopsAtTheCapOfASlowController) {
  // At 100 Hz the cap m / T (about 385 N s/m) is below the Kd that the force at t = 0 allows
  // (436).
  const Scenario sc = circle_scenario(ControllerType::pd_gravity, 100.0);
  const TuneResult r = tune(sc, ControllerType::pd_gravity, TuneObjective::paper);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.capped);
  EXPECT_EQ(r.kd, std::floor(r.limit.kd_cap));
  EXPECT_LT(r.kd, 436.0);
  EXPECT_LE(r.kp, r.limit.kp_cap(r.kd));
  EXPECT_NE(r.message.find("Kd = 436 keeps |F| at t = 0 within 120 N, but Kd = "),
            std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("stability cap"), std::string::npos) << r.message;
  // A spec that no Kp up to the cap meets: the search stops at the cap, Kd / T, and says so.
  TuneOptions opt;
  opt.spec = 1e-9;
  const TuneResult s = tune(sc, ControllerType::pd_gravity, TuneObjective::paper, opt);
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.capped);
  EXPECT_EQ(s.kp, std::floor(s.kd / 0.01));
  EXPECT_NE(s.message.find("no Kp up to the sampled loop's stability cap"), std::string::npos)
      << s.message;
}

TEST(SampledLoop, RsmeObjectiveStaysWithinTheCaps) {
  TuneOptions opt;
  opt.rel_tol = 1e-2;
  const Scenario sc = line_scenario(1000.0);
  const TuneResult r = tune(sc, ControllerType::computed_torque, TuneObjective::rsme, opt);
  ASSERT_TRUE(r.outcome.status.ok()) << r.message;
  EXPECT_LE(r.kd, r.limit.kd_cap * (1 + 1e-12)) << r.message;
  EXPECT_LE(r.kp, r.limit.kp_cap(r.kd) * (1 + 1e-12)) << r.message;
}

// A run from 1 um off the path under computed torque at 1 kHz on the line. The first tick turns
// the offset into a velocity error Kp T e0; at Kd = 2 / T a pole sits at z = -1 and that
// velocity error rings on, tick after tick; a little beyond, it grows; at the cap it is gone
// within a few ticks.
TEST(SampledLoop, SimulationRingsAtTheLimitAndIsWellDampedAtTheCap) {
  const Scenario base = line_scenario(1000.0);
  const SampledLoopLimit lim = sampled_loop_limit(base, ControllerType::computed_torque);
  const double e0 = 1e-6;
  // max |e_dot| over [t0, t1], from a start e0 off q_d(0) along x.
  const auto late_error = [&](double kd, double t0, double t1) {
    Scenario sc = base;
    sc.controller.kd.setConstant(kd);
    sc.controller.kp.setConstant(kd * kd / 4);
    sc.simulation.initial_position = sc.trajectory.at(0.0).q + Eigen::Vector3d(e0, 0, 0);
    const SimulationResult res = simulate(job_from_scenario(sc));
    double m = 0.0;
    for (std::size_t i = 0; i < res.trace.size(); ++i) {
      if (res.trace.t[i] >= t0 && res.trace.t[i] <= t1) m = std::max(m, res.trace.edot[i].norm());
    }
    return std::pair<double, SimulationResult>(m, res);
  };
  const auto [at_cap, cap_run] = late_error(lim.kd_cap, 0.05, 0.1);
  const auto [at_limit, limit_run] = late_error(lim.kd_limit, 0.05, 0.1);
  const auto [beyond, beyond_run] = late_error(1.05 * lim.kd_limit, 0.05, 0.1);
  const double kick = lim.kd_limit * lim.kd_limit / 4 * lim.period * e0;  // [m/s]
  EXPECT_TRUE(cap_run.status.ok());
  EXPECT_EQ(cap_run.saturated_evaluations, 0);
  EXPECT_LT(at_cap, 1e-3 * kick) << "at the cap";
  EXPECT_EQ(limit_run.saturated_evaluations, 0);  // it rings by itself, not by saturating
  EXPECT_GT(at_limit, 0.1 * kick) << "at the limit";
  EXPECT_GT(beyond, kick) << "beyond the limit";
  EXPECT_GT(beyond_run.saturated_evaluations, 0);
}

TEST(Tuning, PdFamilyDoesNotTakeKdFromAComputedTorqueScenario) {
  // The line starts at rest on the path: the force at t = 0 does not bound Kd. Its scenario's
  // controller is computed torque (Kd = 101 1/s), which is no Kd for PD (N s/m): Table 3's is
  // used.
  const Scenario sc = line_scenario(0.0);
  ASSERT_EQ(sc.controller.type, ControllerType::computed_torque);
  for (const ControllerType type :
       {ControllerType::pd, ControllerType::pd_gravity, ControllerType::pd_feedforward}) {
    const TuneResult r = tune(sc, type, TuneObjective::paper);
    EXPECT_EQ(r.kd, paper_table3_row(type).kd) << controller_name(type);
    EXPECT_NE(r.message.find("from the paper's Table 3"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("from the scenario"), std::string::npos) << r.message;
    EXPECT_TRUE(r.ok) << r.message;
    if (type == ControllerType::pd_feedforward) {
      // The feedforward of the exact model tracks the line by itself: Kp = 0 meets the spec, in
      // a few simulations (narrowing towards 0 took 1361).
      EXPECT_EQ(r.kp, 0.0) << r.message;
      EXPECT_LT(r.simulations, 10);
    }
  }
  // A PD scenario's own Kd is kept.
  Scenario pd = sc;
  pd.controller.type = ControllerType::pd;
  pd.controller.kp.setConstant(10000.0);
  pd.controller.kd.setConstant(250.0);
  const TuneResult r = tune(pd, ControllerType::pd, TuneObjective::paper);
  EXPECT_EQ(r.kd, 250.0);
  EXPECT_NE(r.message.find("Kd = 250 from the scenario"), std::string::npos) << r.message;
}

TEST(Tuning, DeterministicWhateverTheThreadCount) {
  TuneOptions one, two;
  one.batch.threads = 1;
  two.batch.threads = 2;
  const Scenario sc = paper_scenario(ControllerType::pd_gravity);
  const TuneResult a = tune(sc, ControllerType::pd_gravity, TuneObjective::paper, one);
  const TuneResult b = tune(sc, ControllerType::pd_gravity, TuneObjective::paper, two);
  EXPECT_EQ(a.kp, b.kp);
  EXPECT_EQ(a.kd, b.kd);
  EXPECT_EQ(a.simulations, b.simulations);
}

}  // namespace
}  // namespace cpmsim
