// Tuning by the paper's procedure on its scenario: Table 3's Kd, Kp within 15%, and the
// criteria proved at their boundaries by independent simulations.
#include "cpmsim/study/tuning.hpp"

#include <cmath>

#include <gtest/gtest.h>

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
