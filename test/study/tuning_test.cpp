// Tuning by the paper's procedure on its scenario: Table 3's Kd, Kp within 15%, and the
// criteria proved at their boundaries by independent simulations. With a sampled controller:
// the closed-form stability limit against the analysis the tuner's margins use, the margins of
// the gains found (analysed again), and simulations at the limit and at half of it.
#include "cpmsim/study/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/stability.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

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
  // The limit as the tuner states it: max_force x (1 + kForceTolerance), 0.012 N above 120 N.
  EXPECT_LE(r.outcome.peak_requested_force, 120.0 * (1.0 + kForceTolerance)) << r.message;
  EXPECT_NE(r.message.find("peak requested force <= max_force x (1 + 0.0001)"),
            std::string::npos)
      << r.message;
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

// The closed forms of a sampled loop against the stability analysis the tuner uses. Computed
// torque on an exact model, velocity exact, M = I in acceleration units, Kp = Kd^2 / 4: the
// discretised loop's spectral radius (loop_poles, by bisection) reaches 1 at Kd = 2 / T; the
// analysis of the robot's own linearised loop (analysis/stability.hpp) turns unstable there too.
TEST(SampledLoop, ClosedFormLimitMatchesTheAnalysisOfTheRobotsLoop) {
  for (const double rate : {1000.0, 500.0, 250.0}) {
    const double T = 1.0 / rate;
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
    EXPECT_NEAR(lo * T / 2.0, 1.0, 1e-6) << "rate " << rate;
    const Scenario sc = circle_scenario(ControllerType::computed_torque, rate);
    const StabilityProblem p = stability_problem(sc);
    const LoopTiming timing = loop_timing(sc.simulation, sc.actuators);
    for (double t : {0.0, 1.7}) {
      for (const auto& [factor, stable] : {std::pair{0.999, true}, std::pair{1.001, false}}) {
        const double kd = factor * 2.0 / T;
        LinearLoop l = linearize_plant(p, t);
        linearize_law(Model(sc.robot), with_gains(sc, ControllerType::computed_torque, kd * kd / 4, kd),
                      sc.trajectory, t, 1.0, l.L_q, l.L_v);
        EXPECT_EQ(analyze_loop(l, timing).stable, stable) << "rate " << rate << " x" << factor;
      }
    }
  }
}

// The tuner keeps the margins it promises: the analysis of the gains it returns (50 points,
// independent of the 20-point checker of the searches) reads at least 2 and 2 control periods,
// and the cap is tight (a little more gain is outside the margins).
TEST(SampledLoop, TuneKeepsItsMarginsAndTheCapIsTight) {
  const Scenario sc = line_scenario(1000.0);
  const TuneResult r = tune(sc, ControllerType::computed_torque, TuneObjective::paper);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.capped) << r.message;
  EXPECT_NE(r.message.find("within the margins"), std::string::npos) << r.message;
  EXPECT_EQ(r.outcome.saturated_evaluations, 0);
  Scenario tuned = sc;
  tuned.controller = with_gains(sc, r.type, r.kp, r.kd);
  const StabilityReport rep = analyze_stability(tuned);
  ASSERT_TRUE(rep.stable);
  ASSERT_TRUE(rep.gain_margin.has_value());
  EXPECT_GE(*rep.gain_margin, 2.0);
  EXPECT_GE(rep.delay_margin, 2e-3);
  EXPECT_EQ(*r.gain_margin, *rep.gain_margin);
  // Kd 2% higher (Kp = Kd^2 / 4) leaves the margins.
  const MarginChecker check(sc, MarginRequirement{});
  const double kd = 1.02 * r.kd;
  EXPECT_FALSE(check.met(with_gains(sc, r.type, kd * kd / 4, kd)));
  EXPECT_TRUE(check.met(with_gains(sc, r.type, r.kp, r.kd)));
  // The paper's circle at 1 kHz: the force limit binds first (Kd = 75 as with continuous
  // control), far inside the margins, and the message does not speak of them.
  const TuneResult c = tune(circle_scenario(ControllerType::computed_torque, 1000.0),
                            ControllerType::computed_torque, TuneObjective::paper);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_FALSE(c.capped);
  EXPECT_EQ(c.kd, 75.0);
  EXPECT_EQ(c.message.find("margins"), std::string::npos) << c.message;
  EXPECT_GT(*c.gain_margin, 2.0);
}

TEST(SampledLoop, PdFamilyKdStopsAtTheMarginsOfASlowController) {
  // At 100 Hz two periods of delay (20 ms) bind below the Kd that the force at t = 0 allows
  // (436).
  const Scenario sc = circle_scenario(ControllerType::pd_gravity, 100.0);
  TuneOptions loose;
  loose.spec = 3e-3;
  const TuneResult r = tune(sc, ControllerType::pd_gravity, TuneObjective::paper, loose);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.capped);
  EXPECT_LT(r.kd, 436.0);
  EXPECT_NE(r.message.find("Kd = 436 keeps |F| at t = 0 within 120 N, but Kd = "),
            std::string::npos)
      << r.message;
  EXPECT_TRUE(r.margins_ok);
  EXPECT_GE(*r.gain_margin, 2.0);
  EXPECT_GE(*r.delay_margin, 0.02);
  // A spec that no Kp within the margins meets: the search stops at the margins' cap and says so.
  TuneOptions opt;
  opt.spec = 1e-9;
  const TuneResult s = tune(sc, ControllerType::pd_gravity, TuneObjective::paper, opt);
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.capped);
  EXPECT_NE(s.message.find("the largest within the margins"), std::string::npos) << s.message;
  EXPECT_TRUE(s.margins_ok) << s.message;
}

TEST(SampledLoop, RsmeObjectiveStaysWithinTheMargins) {
  TuneOptions opt;
  opt.rel_tol = 1e-2;
  const Scenario sc = line_scenario(1000.0);
  const TuneResult r = tune(sc, ControllerType::computed_torque, TuneObjective::rsme, opt);
  ASSERT_TRUE(r.outcome.status.ok()) << r.message;
  EXPECT_TRUE(r.margins_ok) << r.message;
  EXPECT_GE(*r.gain_margin, 2.0) << r.message;
  EXPECT_GE(*r.delay_margin, 2e-3) << r.message;
  EXPECT_EQ(r.message.find("result code"), std::string::npos) << r.message;
}

// A run from 1 um off the path under computed torque at 1 kHz on the line. The first tick turns
// the offset into a velocity error Kp T e0; at Kd = 2 / T (the closed form above) a pole sits at
// z = -1 and that velocity error rings on, tick after tick; a little beyond, it grows; at half of
// it it is gone within a few ticks.
TEST(SampledLoop, SimulationRingsAtTheLimitAndIsWellDampedAtHalfOfIt) {
  const Scenario base = line_scenario(1000.0);
  const double period = 1e-3, kd_limit = 2.0 / period, kd_half = 0.5 * kd_limit;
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
  const auto [at_half, half_run] = late_error(kd_half, 0.05, 0.1);
  const auto [at_limit, limit_run] = late_error(kd_limit, 0.05, 0.1);
  const auto [beyond, beyond_run] = late_error(1.05 * kd_limit, 0.05, 0.1);
  const double kick = kd_limit * kd_limit / 4 * period * e0;  // [m/s]
  EXPECT_TRUE(half_run.status.ok());
  EXPECT_EQ(half_run.saturated_evaluations, 0);
  EXPECT_LT(at_half, 1e-3 * kick) << "at half the limit";
  EXPECT_EQ(limit_run.saturated_evaluations, 0);  // it rings by itself, not by saturating
  EXPECT_GT(at_limit, 0.1 * kick) << "at the limit";
  EXPECT_GT(beyond, kick) << "beyond the limit";
  EXPECT_GT(beyond_run.saturated_evaluations, 0);
}

// The pick-and-place loop (a 2 kg tool, Stribeck friction, 1 kHz, 1 um encoders,
// difference velocity, 2 ms lag): every law the tuner takes returns gains within the margins,
// analysed again independently, with a run that completes without saturating. The adaptive law
// is tuned too (by the rsme objective), and a spec is honoured or refused for every law.
TEST(Tuning, PickAndPlaceGainsKeepTheirMarginsForEveryLaw) {
  const Scenario sc =
      load_scenario(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios/pick_and_place.toml");
  TuneOptions opt;
  opt.rel_tol = 1e-2;
  for (const ControllerType type : {ControllerType::pd, ControllerType::computed_torque,
                                    ControllerType::adaptive, ControllerType::sliding_mode}) {
    const TuneResult r = tune(sc, type, TuneObjective::paper, opt);
    ASSERT_TRUE(r.outcome.ran) << controller_name(type) << ": " << r.message;
    EXPECT_TRUE(r.ok) << controller_name(type) << ": " << r.message;
    EXPECT_TRUE(r.outcome.status.ok()) << controller_name(type);
    EXPECT_EQ(r.outcome.saturated_evaluations, 0) << controller_name(type);
    Scenario tuned = sc;
    tuned.controller = with_gains(sc, type, r.kp, r.kd, r.lambda);
    const StabilityReport rep = analyze_stability(tuned);
    EXPECT_TRUE(rep.stable) << controller_name(type);
    EXPECT_GE(rep.gain_margin.value_or(1e9), 2.0) << controller_name(type);
    EXPECT_GE(rep.delay_margin, 2e-3) << controller_name(type);
    if (type == ControllerType::adaptive) {
      EXPECT_EQ(r.objective, TuneObjective::rsme);
      EXPECT_GT(r.lambda, 0.0);
      EXPECT_EQ(r.kp, r.lambda * r.kd);
    }
  }
  // Computed torque with a spec it meets, and one nothing within the margins meets.
  TuneOptions met = opt, unmet = opt;
  met.spec = 5e-4;
  unmet.spec = 1e-7;
  const TuneResult a = tune(sc, ControllerType::computed_torque, TuneObjective::paper, met);
  EXPECT_TRUE(a.ok) << a.message;
  EXPECT_LT(a.outcome.metrics.max_position_error_after_settle, 5e-4);
  const TuneResult b = tune(sc, ControllerType::computed_torque, TuneObjective::paper, unmet);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.message.find("the spec is NOT met"), std::string::npos) << b.message;
  const TuneResult c = tune(sc, ControllerType::sliding_mode, TuneObjective::rsme, unmet);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.message.find("the spec is NOT met"), std::string::npos) << c.message;
}

TEST(Tuning, PdFamilySearchesKdOnARestToRestPath) {
  // The line starts at rest on the path: the force at t = 0 does not bound Kd. The search takes
  // the largest Kd within the margins at critical damping, whatever the scenario's controller
  // (computed torque's Kd = 101 1/s is no Kd for PD, N s/m, and is not used).
  const Scenario sc = line_scenario(1000.0);
  ASSERT_EQ(sc.controller.type, ControllerType::computed_torque);
  const MarginChecker check(sc, MarginRequirement{});
  // Critical damping of the slowest mode: Kp = Kd^2 / (4 m), m the largest eigenvalue of M at
  // the start.
  DynamicsData data;
  ASSERT_EQ(compute_dynamics(Model(sc.robot), sc.trajectory.at(0.0).q, Eigen::Vector3d::Zero(),
                             data),
            KinematicsStatus::ok);
  const double m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(data.terms.M).eigenvalues()(2);
  const auto critical = [m](double kd) { return kd * kd / (4.0 * m); };
  for (const ControllerType type : {ControllerType::pd, ControllerType::pd_gravity}) {
    const TuneResult r = tune(sc, type, TuneObjective::paper);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_NE(r.message.find("the largest whole number within the margins at critical damping"),
              std::string::npos)
        << r.message;
    EXPECT_NE(r.kd, 101.0);
    EXPECT_TRUE(r.margins_ok);
    // Tight: 2% more Kd at critical damping is outside the margins.
    EXPECT_TRUE(check.met(with_gains(sc, type, critical(r.kd), r.kd)));
    EXPECT_FALSE(check.met(with_gains(sc, type, critical(1.02 * r.kd), 1.02 * r.kd)));
  }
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
