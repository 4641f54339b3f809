// The compare engine (study/compare.hpp): the list of laws it runs (the paper's four with and
// without friction compensation, adaptive, sliding_mode, anfis_pd given a model), the gains each
// takes, and its runs judged against oracles that do not come from compare: exact tracking of a
// law that cancels the exact model's dynamics, the closed form of a sinusoid's total variation,
// the boundary layer's purpose (less chattering than sign(s)), common random numbers across laws.
#include "cpmsim/study/compare.hpp"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/chattering.hpp"

namespace cpmsim {
namespace {

const std::filesystem::path kRoot(CPMSIM_SOURCE_DIR);

std::string scenario_text(const char* name) {
  return read_scenario_text(kRoot / "scenarios" / name);
}

std::vector<std::string> labels(const ComparePlan& plan) {
  std::vector<std::string> out;
  for (const CompareEntry& e : plan.entries) out.push_back(e.label());
  return out;
}

TEST(Compare, AllRunsEveryLawAndLeavesAnfisOutWithoutAModel) {
  const CompareSelection all = parse_compare_controllers("all");
  EXPECT_TRUE(all.all);
  ASSERT_EQ(all.types.size(), kComparedControllers.size());
  const ComparePlan plan = plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml",
                                        {}, all, 0, 1);
  EXPECT_EQ(labels(plan),
            (std::vector<std::string>{"pd", "pd+fc", "pd_gravity", "pd_gravity+fc", "pd_feedforward",
                                      "pd_feedforward+fc", "computed_torque", "computed_torque+fc",
                                      "adaptive", "sliding_mode"}));
  ASSERT_EQ(plan.notes.size(), 1u);
  EXPECT_NE(plan.notes[0].find("anfis_pd left out"), std::string::npos) << plan.notes[0];
  EXPECT_NE(plan.notes[0].find("--anfis-model"), std::string::npos) << plan.notes[0];
  EXPECT_EQ(plan.nominal.size(), plan.entries.size());
  EXPECT_TRUE(plan.montecarlo.empty());
  EXPECT_EQ(compare_jobs(plan), 10u);

  // With a model file, anfis_pd is the last entry and its scenario holds the networks.
  const std::string model = (kRoot / "test/anfis/model.json").string();
  const ComparePlan with = plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml",
                                        {}, all, 0, 1, model);
  ASSERT_EQ(with.entries.size(), 11u);
  EXPECT_EQ(with.entries.back().label(), "anfis_pd");
  EXPECT_TRUE(with.notes.empty());
  EXPECT_EQ(with.nominal.back().base.controller.type, ControllerType::anfis_pd);
  EXPECT_TRUE(with.nominal.back().base.controller.anfis != nullptr);

  // Named without a model: an InputError naming the option.
  try {
    plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml", {},
                 parse_compare_controllers("pd,anfis_pd"), 0, 1);
    FAIL() << "anfis_pd without a model was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--anfis-model");
    EXPECT_NE(std::string(e.what()).find("anfis_pd needs an ANFIS model"), std::string::npos) << e.what();
  }
  // Unknown and repeated names.
  EXPECT_THROW(parse_compare_controllers("pd,pid"), InputError);
  EXPECT_THROW(parse_compare_controllers("adaptive,adaptive"), InputError);
  EXPECT_EQ(parse_compare_controllers("sliding_mode,pd").types,
            (std::vector<std::string>{"sliding_mode", "pd"}));
}

// The tables' name of a compensated entry selects that entry alone; a law and its +fc entry
// together, or +fc on a law compare runs without compensation, are refused naming them.
TEST(Compare, AnEntrysLabelSelectsThatEntryAlone) {
  const ComparePlan plan =
      plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml", {},
                   parse_compare_controllers("computed_torque+fc,pd"), 0, 1);
  EXPECT_EQ(labels(plan), (std::vector<std::string>{"computed_torque+fc", "pd", "pd+fc"}));
  EXPECT_TRUE(plan.entries[0].friction_compensation);
  EXPECT_EQ(plan.nominal[0].base.controller.type, ControllerType::computed_torque);
  EXPECT_TRUE(plan.nominal[0].base.controller.friction_compensation);
  const auto refused = [](const std::string& list, const std::string& text) {
    try {
      parse_compare_controllers(list);
      ADD_FAILURE() << list << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  refused("pd,pd+fc", "pd already runs pd+fc");
  refused("pd+fc,pd", "pd already runs pd+fc");
  refused("adaptive+fc", "'adaptive+fc' is not a compared law");
  refused("pd+fc,pd+fc", "'pd+fc' is given twice");
}

// A law keeps the scenario's settings when it is the scenario's own and takes its documented
// defaults otherwise: the oracle is a scenario naming only that type.
TEST(Compare, EachLawTakesTheScenariosGainsOnlyWhenItIsItsOwn) {
  const std::string text = scenario_text("sliding_mode_payload.toml");
  const ComparePlan plan = plan_compare(text, "sliding_mode_payload.toml", {},
                                        parse_compare_controllers("all"), 0, 1);
  const Scenario own = parse_scenario(text, "sliding_mode_payload.toml");
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    const CompareEntry& entry = plan.entries[e];
    const ControllerParams& c = plan.nominal[e].base.controller;
    EXPECT_EQ(c.friction_compensation, entry.friction_compensation) << entry.label();
    const ControllerParams defaults =
        parse_scenario("[controller]\ntype = \"" + entry.type + "\"\n", "d.toml").controller;
    if (entry.type == "sliding_mode") {
      EXPECT_EQ(*c.sliding_mode.rho, *own.controller.sliding_mode.rho);
      EXPECT_EQ(c.sliding_mode.phi, own.controller.sliding_mode.phi);
      EXPECT_EQ(c.sliding_mode.eta, own.controller.sliding_mode.eta);
    } else {
      EXPECT_EQ(c.kp, defaults.kp) << entry.label();
      EXPECT_EQ(c.kd, defaults.kd) << entry.label();
      EXPECT_EQ(c.lambda, defaults.lambda) << entry.label();
    }
  }
  // The paper's circle (computed torque, kp 2550.25, kd 101): computed_torque keeps them.
  const ComparePlan paper = plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml",
                                         {}, parse_compare_controllers("computed_torque,pd"), 0, 1);
  EXPECT_EQ(paper.nominal[0].base.controller.kp.x(), 2550.25);
  EXPECT_EQ(paper.nominal[0].base.controller.kd.x(), 101.0);
  EXPECT_EQ(paper.nominal[2].base.controller.kp,
            parse_scenario("[controller]\ntype = \"pd\"\n", "d.toml").controller.kp);
}

// On the exact model (plant = model), with no force limit and continuous control, computed
// torque and the adaptive law (starting from the model's parameters: s stays 0, nothing to
// adapt) cancel the dynamics: from e(0) = 0 and e'(0) = 0 (the robot starts on the circle at
// its velocity (0, r w, 0)) the error stays 0 but for the integrator's error and rounding: the
// runs give 1.3e-15 m (computed torque) and 5e-14 m (adaptive). The bound, 1e-11 m, leaves 200
// times that for other compilers and flags, and no more: a model force wrong by dF leaves a
// tracking error of about dF / (m Kp) (m about 1-4 kg, Kp = 2550.25 1/s^2), so an error of 1e-7 N
// in the law's model (a mass wrong in its 7th digit) fails it. 1e-5 m let 0.05 N through.
TEST(Compare, ExactModelComputedTorqueAndAdaptiveTrackToRounding) {
  constexpr double kRounding = 1e-11;  // [m]
  const double v0 = 0.175 * M_PI / 2.0;  // r w [m/s] along y at P1
  const ComparePlan plan =
      plan_compare(scenario_text("paper_circle.toml"), "paper_circle.toml",
                   {make_override("actuators.max_force", "inf", "test"),
                    make_override("simulation.initial_velocity", fmt::format("[0.0, {}, 0.0]", toml_float(v0)), "test")},
                   parse_compare_controllers("computed_torque,adaptive"), 0, 1);
  ASSERT_EQ(labels(plan), (std::vector<std::string>{"computed_torque", "computed_torque+fc", "adaptive"}));
  BatchOptions one;
  one.threads = 1;
  const CompareResult r = run_compare(plan, one, true);
  ASSERT_EQ(r.ran, 3u);
  for (std::size_t e = 0; e < 3; ++e) {
    const CompareRun& run = r.nominal[e];
    EXPECT_EQ(run.outcome.status, "ok") << plan.entries[e].label() << ": " << run.outcome.message;
    EXPECT_LT(run.outcome.metrics.max_position_error_after_settle, kRounding) << plan.entries[e].label();
    EXPECT_LT(run.outcome.metrics.position_rsme, kRounding) << plan.entries[e].label();
    EXPECT_EQ(run.outcome.metrics.saturated_fraction, 0.0);
  }
  // The adaptive law's trace has its estimates.
  const Trace& ta = r.nominal_results[2].trace;
  ASSERT_FALSE(ta.state_names.empty());
  EXPECT_EQ(ta.state_names[0], "A_hat");
}

// The chattering compare reports is sim/chattering.hpp's summed over the axes, and on a
// sinusoid a sin(w t) sampled finely it is the closed form 2 a w / pi per axis.
TEST(Compare, ChatteringOfASinusoidIsTwoAOmegaOverPi) {
  Trace t;
  const double a = 4.0, w = M_PI / 2.0, dt = 1e-4;
  for (int k = 0; k <= 80000; ++k) {  // 8 s: two periods of 4 s
    const double time = k * dt;
    t.t.push_back(time);
    t.force.push_back(Eigen::Vector3d(a * std::sin(w * time), 2.0 * a * std::cos(w * time), 0.0));
  }
  const double expected = 2.0 * a * w / M_PI + 2.0 * (2.0 * a) * w / M_PI;
  EXPECT_NEAR(force_chattering(t, 0.0), expected, 1e-6 * expected);
  EXPECT_EQ(force_chattering(t, 0.3), chattering(t, 0.3).sum());
  // A constant force scores 0; fewer than two samples after settle_time, 0.
  Trace c;
  for (int k = 0; k < 10; ++k) {
    c.t.push_back(0.1 * k);
    c.force.push_back(Eigen::Vector3d(1, 2, 3));
  }
  EXPECT_EQ(force_chattering(c, 0.0), 0.0);
  EXPECT_EQ(force_chattering(c, 0.9), 0.0);
  EXPECT_NEAR(force_rms(c), std::sqrt(14.0), 1e-12);
}

// The boundary layer exists against chattering: on a plant the model does not know (a 1.3 kg
// tool, friction), under sampled 1 kHz control, sliding_mode with its layer chatters less than
// the same law with sign(s) (phi = 0): at most half as much.
TEST(Compare, SlidingModeBoundaryLayerChattersLessThanSign) {
  const std::string text = scenario_text("sliding_mode_payload.toml");
  BatchOptions one;
  one.threads = 1;
  const auto run = [&](const char* phi) {
    const ComparePlan plan = plan_compare(
        text, "sliding_mode_payload.toml",
        {make_override("controller.phi", phi, "test"), make_override("trajectory.duration", "2.0", "test"),
         make_override("simulation.duration", "2.0", "test")},
        parse_compare_controllers("sliding_mode"), 0, 1);
    const CompareResult r = run_compare(plan, one);
    EXPECT_EQ(r.nominal[0].outcome.status, "ok") << r.nominal[0].outcome.message;
    return r.nominal[0].chattering;
  };
  const double layer = run("0.02");
  const double sign = run("0.0");
  EXPECT_LT(2.0 * layer, sign) << "layer " << layer << " N/s, sign " << sign << " N/s";
}

// Monte Carlo: run k is the same robot for every law (common random numbers), and the summary
// counts what ran.
TEST(Compare, MonteCarloRunKIsTheSameRobotForEveryLaw) {
  const ComparePlan plan =
      plan_compare(scenario_text("montecarlo_payload.toml"), "montecarlo_payload.toml", {},
                   parse_compare_controllers("pd_gravity,adaptive,sliding_mode"), 3, 7);
  ASSERT_EQ(plan.montecarlo.size(), plan.entries.size());
  for (std::size_t k = 0; k < 3; ++k) {
    std::vector<double> first;
    study_job_overrides(plan.montecarlo[0], k, &first);
    ASSERT_FALSE(first.empty());
    for (std::size_t e = 1; e < plan.entries.size(); ++e) {
      std::vector<double> d;
      study_job_overrides(plan.montecarlo[e], k, &d);
      EXPECT_EQ(d, first) << plan.entries[e].label() << " run " << k;
    }
  }
  EXPECT_EQ(compare_jobs(plan), 4u * 4u);
}

}  // namespace
}  // namespace cpmsim
