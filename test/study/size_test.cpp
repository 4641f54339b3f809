// Actuator sizing: the limit found meets the spec with a healthy run and one step lower does
// not, each checked by a run of its own (the definition, not size's search); the Monte Carlo
// share at both; bad options refused.
#include "cpmsim/study/size.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/study/health.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {
namespace {

std::string read(const std::string& name) {
  std::ifstream f(std::string(CPMSIM_SOURCE_DIR) + "/scenarios/" + name);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The scenario with max_force = force: whether its run meets the spec with a healthy verdict.
bool run_meets(const std::string& text, std::vector<Override> ov, double force, double spec) {
  ov.push_back(make_override("actuators.max_force", toml_float(force), "test"));
  const Scenario sc = parse_scenario(text, "test.toml", ov);
  const SimulationResult r = simulate(job_from_scenario(sc));
  return r.status.ok() && assess_health(sc, r).healthy() &&
         r.metrics.max_position_error_after_settle < spec;
}

TEST(Size, TheLimitMeetsTheSpecAndOneStepLowerDoesNot) {
  const std::string text = read("paper_circle.toml");
  // Two seconds of the circle, PD with feedforward and its paper spec (1e-5 m).
  const std::vector<Override> ov = {make_override("simulation.duration", "2.0", "test"),
                                    make_override("controller.type", "\"pd_feedforward\"", "test")};
  SizeOptions o;
  const SizeResult r = size_actuators(text, "paper_circle.toml", ov, o);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.spec, 1e-5);
  EXPECT_EQ(r.step, 0.5);
  // On the 0.5 N grid.
  EXPECT_EQ(r.at.max_force, 0.5 * std::round(r.at.max_force / 0.5));
  ASSERT_TRUE(r.below.has_value());
  EXPECT_EQ(r.below->max_force, r.at.max_force - 0.5);
  EXPECT_TRUE(r.at.meets);
  EXPECT_FALSE(r.below->meets);
  EXPECT_TRUE(run_meets(text, ov, r.at.max_force, 1e-5));
  EXPECT_FALSE(run_meets(text, ov, r.at.max_force - 0.5, 1e-5));
  // Below the paper's 120 N (the circle needs less once it is under way), and every probe says
  // what its own run says.
  EXPECT_LE(r.at.max_force, 120.0);
  for (const SizeProbe& p : r.probes) {
    EXPECT_EQ(p.meets, p.status == "ok" && p.health == "healthy" && p.max_error < 1e-5)
        << p.max_force;
  }
  // The speed needed: the run's own peak slider speeds.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.needed_speed[i], r.at.metrics.actuators[static_cast<std::size_t>(i)].peak_speed);
  }
  EXPECT_GT(r.needed_speed.head<2>().minCoeff(), 0.2);  // 0.275 m/s on the circle
}

TEST(Size, MonteCarloShareAtTheLimitAndBelow) {
  const std::string text = read("montecarlo_payload.toml");
  const std::vector<Override> ov = {make_override("simulation.duration", "1.0", "test")};
  SizeOptions o;
  o.runs = 8;
  o.quantile = 0.75;
  o.spec = 2e-3;
  o.step = 2.0;
  const SizeResult r = size_actuators(text, "montecarlo_payload.toml", ov, o);
  ASSERT_TRUE(r.found);
  EXPECT_GE(r.at.share, 0.75);
  ASSERT_TRUE(r.below.has_value());
  EXPECT_LT(r.below->share, 0.75);
  EXPECT_EQ(r.at.runs, 8u);
  // The share at the limit, recomputed from the study's own rows.
  std::vector<Override> at = ov;
  at.push_back(make_override("actuators.max_force", toml_float(r.at.max_force), "test"));
  const StudyPlan plan = plan_study(text, "montecarlo_payload.toml", at, {}, 8, 1);
  std::vector<std::size_t> jobs = {0, 1, 2, 3, 4, 5, 6, 7};
  std::vector<StudyOutcome> out;
  run_study(plan, jobs, out);
  int good = 0;
  for (const StudyOutcome& s : out) {
    good += s.status == "ok" && s.health == "healthy" &&
            s.metrics.max_position_error_after_settle < 2e-3;
  }
  EXPECT_EQ(r.at.share, good / 8.0);
}

TEST(Size, BadOptionsAreRefused) {
  const std::string text = read("paper_circle.toml");
  const auto key = [&](SizeOptions o, std::vector<Override> ov = {}) {
    try {
      size_actuators(text, "paper_circle.toml", ov, o);
      return std::string("accepted");
    } catch (const InputError& e) {
      return e.key();
    }
  };
  SizeOptions o;
  o.step = 0.0;
  EXPECT_EQ(key(o), "step");
  o = {};
  o.quantile = 1.5;
  EXPECT_EQ(key(o), "quantile");
  o = {};
  o.spec = 1e-3;
  o.runs = 4;  // paper_circle.toml has no [uncertainty]
  EXPECT_EQ(key(o), "runs");
  o = {};
  o.spec = -1.0;
  EXPECT_EQ(key(o), "spec");
  // Computed torque has no paper spec.
  EXPECT_EQ(key(SizeOptions{}), "spec");
}

}  // namespace
}  // namespace cpmsim
