// Health verdicts (study/health.hpp): the metrics they read recomputed from the trace, a
// healthy run, the unstable gains a tuner once returned (saturation, instability), an adaptive
// estimate held on its bound, and a study that no longer counts such runs as meeting a spec.
#include "cpmsim/study/health.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {
namespace {

std::string read(const char* name) {
  std::ifstream in(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios" / name);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scenario pick_and_place(const std::vector<Override>& o = {}) {
  return parse_scenario(read("pick_and_place.toml"), "pick_and_place.toml", o);
}

bool has(const Health& h, const std::string& name) {
  return std::find(h.violations.begin(), h.violations.end(), name) != h.violations.end();
}

// The two metrics health reads, from the trace by their definitions (independent loops).
TEST(Health, MetricsAfterSettleAreWhatTheTraceSays) {
  const Scenario sc = pick_and_place({parse_override("controller.kp=436000")});
  const SimulationResult r = simulate(job_from_scenario(sc));
  const Trace& tr = r.trace;
  std::size_t after = 0, saturated = 0, steps = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (tr.t[k] < sc.simulation.settle_time - 1e-12) continue;
    ++after;
    if (tr.saturated[k][0] || tr.saturated[k][1] || tr.saturated[k][2]) ++saturated;
    if (k > 0 && tr.t[k - 1] >= sc.simulation.settle_time - 1e-12) {
      for (int i = 0; i < 3; ++i) sum[i] += std::abs(tr.force[k][i] - tr.force[k - 1][i]);
      ++steps;
    }
  }
  ASSERT_GT(steps, 100u);
  EXPECT_EQ(r.metrics.samples_after_settle, after);
  EXPECT_DOUBLE_EQ(r.metrics.saturated_fraction_after_settle,
                   static_cast<double>(saturated) / static_cast<double>(after));
  EXPECT_NEAR(r.metrics.force_step_after_settle, sum.maxCoeff() / static_cast<double>(steps),
              1e-12 * sum.maxCoeff());
}

TEST(Health, ShippedLoopIsHealthyAndUnstableGainsAreNot) {
  const Scenario good = pick_and_place();
  const Health h = assess_health(good, simulate(job_from_scenario(good)));
  EXPECT_TRUE(h.healthy()) << h.label();
  EXPECT_EQ(h.label(), "healthy");
  // Kp = 436000 with Kd = 800: the loop is unstable by the analysis and the run saturates,
  // though it ends "ok".
  const Scenario bad = pick_and_place({parse_override("controller.kp=436000")});
  const SimulationResult r = simulate(job_from_scenario(bad));
  ASSERT_TRUE(r.status.ok());
  const Health b = assess_health(bad, r);
  EXPECT_FALSE(b.healthy());
  EXPECT_TRUE(has(b, "saturation")) << b.label();
  EXPECT_TRUE(has(b, "unstable")) << b.label();
  EXPECT_EQ(b.details.size(), b.violations.size());
  // Gains 1.2x inside a gain margin of 1.5 or less: stable, but flagged.
  const Scenario close = pick_and_place({parse_override("controller.kp=240000"),
                                         parse_override("controller.kd=4800")});
  std::string detail;
  EXPECT_EQ(stability_violations(close, &detail), std::vector<std::string>{"low_margin"}) << detail;
}

// A limit cycle: the applied force jumping by 10% of max_force every sample after settle_time,
// on a trace made by hand.
TEST(Health, ForceJumpingEverySampleIsALimitCycle) {
  Scenario sc = pick_and_place();
  Metrics m;
  m.samples = 1000;
  m.samples_after_settle = 700;
  m.force_step_after_settle = 0.10 * sc.actuators.max_force;
  const Health h = assess_health(sc, SimulationStatus{}, m, {});
  EXPECT_EQ(h.violations, std::vector<std::string>{"limit_cycle"});
  m.force_step_after_settle = 0.04 * sc.actuators.max_force;
  EXPECT_TRUE(assess_health(sc, SimulationStatus{}, m, {}).healthy());
}

TEST(Health, AdaptiveEstimateHeldOnItsUpperBoundIsFlagged) {
  // E (entry 3) boxed just above the model's value while the plant carries 2 kg more: the
  // estimate climbs to the bound and stays there.
  const Scenario sc = pick_and_place(
      {parse_override("controller.type=adaptive"),
       parse_override("controller.upper_bounds=[18.9, 1.22, 63.5, 40.0, 1892, 1892, 1892, 370, 370, 370]")});
  const SimulationResult r = simulate(job_from_scenario(sc));
  const Health h = assess_health(sc, r);
  EXPECT_TRUE(has(h, "estimates_at_bound")) << h.label();
  bool named = false;
  for (const std::string& d : h.details) named = named || d.find("E_hat") != std::string::npos;
  EXPECT_TRUE(named);
}

// A study of unstable gains under a spec their error happens to meet: none counts as meeting it.
TEST(Health, StudyCountsOnlyHealthyRunsAsMeetingTheSpec) {
  const StudyPlan plan =
      plan_study(read("pick_and_place.toml"), "pick_and_place.toml", {},
                 {{"controller.kp", {"40000", "436000"}, "--set"}}, 0, 1);
  std::vector<StudyOutcome> out;
  run_study(plan, {0, 1}, out);
  EXPECT_EQ(out[0].health, "healthy");
  EXPECT_NE(out[1].health.find("unstable"), std::string::npos) << out[1].health;
  const nlohmann::json j = study_json(plan, out, "cpmsim-sweep/1");
  const nlohmann::json s = summarize_study_rows(j["results"], 1.0);  // 1 m: any error meets it
  EXPECT_DOUBLE_EQ(s["meeting_spec"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["unhealthy_within_spec"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["healthy"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["unhealthy"]["unstable"].get<double>(), 0.5);
  // The CSV carries the verdict, and reads back.
  const std::string csv = study_csv(plan, out);
  EXPECT_NE(csv.find(",status,health,"), std::string::npos);
}

}  // namespace
}  // namespace cpmsim
