// The study runner (study/study.hpp): which keys leave the trajectory's reachability unchanged,
// and that a study checks it per job exactly when a swept or drawn key can change it.
#include "cpmsim/study/study.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/io/scenario.hpp"

namespace cpmsim {
namespace {

std::string paper_circle_text() {
  return read_scenario_text(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios/paper_circle.toml");
}

TEST(Study, KeysThatCannotChangeReachability) {
  for (const char* k : {"robot.m1", "robot.m4", "robot.g", "robot.gravity", "plant.m4",
                        "plant.friction.coulomb", "plant.friction", "plant.actuators.time_constant",
                        "controller.type", "controller.kp", "actuators.max_force",
                        "sensors.position_resolution"}) {
    EXPECT_TRUE(key_keeps_reachability(k)) << k;
  }
  // Lengths, the posture, the motion, the options and anything unknown: checked per job.
  for (const char* k : {"robot.L", "robot.L1", "robot.L2", "robot.D", "robot.posture", "plant.L1",
                        "plant.D", "plant", "plant.kind", "trajectory.radius", "trajectory",
                        "simulation.dt", "simulation.duration", "simulation.initial_position",
                        "simulation.singularity_margin", "uncertainty", "robot"}) {
    EXPECT_FALSE(key_keeps_reachability(k)) << k;
  }
}

// L1 = 0.45 m and a 0.25 m radius are each fine with the other at its first value, but not
// together: the combination's job must be checked and reported invalid, naming the lengths.
TEST(Study, AGeometrySweepChecksEachJob) {
  const StudyPlan plan = plan_study(
      paper_circle_text(), "paper_circle.toml", {},
      {{"robot.L1", {"0.5", "0.45"}, "--set"}, {"trajectory.radius", {"0.175", "0.25"}, "--set"}},
      0, 1);
  EXPECT_TRUE(plan.check_reachability_per_job);
  ASSERT_EQ(study_jobs(plan), 4u);
  for (std::size_t job = 0; job < 3; ++job) EXPECT_EQ(run_study_job(plan, job).status, "ok") << job;
  const StudyOutcome bad = run_study_job(plan, 3);
  EXPECT_EQ(bad.status, "invalid");
  EXPECT_NE(bad.message.find("robot.L1 = 0.45 m"), std::string::npos) << bad.message;
}

// Masses and the controller vary: the base's check holds for every job, and skipping it changes
// no result (the same runs, bit for bit, as with the check repeated).
TEST(Study, AMassSweepChecksOnceWithTheSameResults) {
  StudyPlan plan = plan_study(
      paper_circle_text(), "paper_circle.toml", {},
      {{"robot.m4", {"0.3", "1.3"}, "--set"}, {"controller.type", {"pd", "computed_torque"}, "--set"}},
      0, 1);
  EXPECT_FALSE(plan.check_reachability_per_job);
  StudyPlan checked = plan;
  checked.check_reachability_per_job = true;
  for (std::size_t job = 0; job < study_jobs(plan); ++job) {
    const StudyOutcome a = run_study_job(plan, job);
    const StudyOutcome b = run_study_job(checked, job);
    EXPECT_EQ(a.status, "ok");
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.metrics.position_rsme, b.metrics.position_rsme);
    EXPECT_EQ(a.metrics.max_position_error_after_settle, b.metrics.max_position_error_after_settle);
    EXPECT_EQ(a.metrics.peak_force, b.metrics.peak_force);
  }
}

// Drawn keys count too: a drawn length is checked per job.
TEST(Study, DrawnLengthsAreCheckedPerJob) {
  const std::string text = paper_circle_text() +
                           "\n[uncertainty]\n\"robot.L1\" = {uniform = [0.49, 0.51]}\n";
  const StudyPlan plan = plan_study(text, "drawn.toml", {}, {}, 4, 1);
  EXPECT_TRUE(plan.check_reachability_per_job);
  const std::string masses = paper_circle_text() +
                             "\n[uncertainty]\n\"plant.m4\" = {uniform = [0.3, 1.3]}\n";
  EXPECT_FALSE(plan_study(masses, "drawn.toml", {}, {}, 4, 1).check_reachability_per_job);
}

}  // namespace
}  // namespace cpmsim
