// Scenario files: defaults against the paper's Tables 1-3 and Section 5, parsing of every key,
// messages of rejected inputs (source, line:col, dotted key, value, what was expected),
// load_scenario on bad paths, scenario_to_json, and the example files under scenarios/.
#include "cpmsim/io/scenario.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/study/batch.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

namespace fs = std::filesystem;

using test_constants::kPi;

// Parses text; on InputError returns its message, else fails the calling test.
::testing::AssertionResult ThrowsInputErrorWith(const std::string& text,
                                                const std::vector<std::string>& pieces,
                                                const std::string& source = "sc.toml") {
  try {
    (void)parse_scenario(text, source);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    std::string missing;
    for (const std::string& p : pieces) {
      if (msg.find(p) == std::string::npos) missing += "\n    missing: \"" + p + "\"";
    }
    if (missing.empty()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "message: " << msg << missing;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure()
           << "threw something other than InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw; input:\n" << text;
}

void ExpectVec(const Eigen::Vector3d& v, double x, double y, double z) {
  EXPECT_DOUBLE_EQ(v.x(), x);
  EXPECT_DOUBLE_EQ(v.y(), y);
  EXPECT_DOUBLE_EQ(v.z(), z);
}

void ExpectDefaults(const Scenario& sc) {
  // Table 1 [m]
  EXPECT_DOUBLE_EQ(sc.robot.L, 0.105);
  EXPECT_DOUBLE_EQ(sc.robot.L1, 0.5);
  EXPECT_DOUBLE_EQ(sc.robot.L2, 0.373);
  EXPECT_DOUBLE_EQ(sc.robot.D, 0.9144);
  // Table 2 [kg]
  EXPECT_DOUBLE_EQ(sc.robot.m1, 1.892994);
  EXPECT_DOUBLE_EQ(sc.robot.m2, 0.695528);
  EXPECT_DOUBLE_EQ(sc.robot.m3, 0.2);
  EXPECT_DOUBLE_EQ(sc.robot.m4, 0.3);
  // Gravity along +z (docs/paper-notes.md), posture (+1, -1, -1).
  ExpectVec(sc.robot.gravity, 0.0, 0.0, 9.81);
  EXPECT_EQ(sc.robot.posture, (Posture{1, -1, -1}));
  // Section 5.1: the circle.
  const auto* c = std::get_if<CircleTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(c, nullptr) << "default trajectory is not a circle";
  ExpectVec(c->center, 0.425, 0.425, 0.3);
  EXPECT_DOUBLE_EQ(c->radius, 0.175);
  EXPECT_DOUBLE_EQ(c->omega, kPi / 2.0);
  EXPECT_DOUBLE_EQ(c->phase, 0.0);
  EXPECT_DOUBLE_EQ(c->duration, 4.0);
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 4.0);
  // Table 3, computed torque; Section 5.3: 120 N.
  EXPECT_EQ(sc.controller.type, ControllerType::computed_torque);
  ExpectVec(sc.controller.kp, 2550.25, 2550.25, 2550.25);
  ExpectVec(sc.controller.kd, 101.0, 101.0, 101.0);
  EXPECT_DOUBLE_EQ(sc.actuators.max_force, 120.0);
  // Simulation options.
  EXPECT_DOUBLE_EQ(sc.simulation.dt, 1e-4);
  EXPECT_DOUBLE_EQ(sc.simulation.sample_rate, 1000.0);
  EXPECT_DOUBLE_EQ(sc.simulation.settle_time, 0.3);
  EXPECT_DOUBLE_EQ(sc.simulation.control_rate, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Defaults and accepted values

TEST(ScenarioParse, EmptyDocumentGivesThePapersValues) {
  const Scenario sc = parse_scenario("", "empty.toml");
  ExpectDefaults(sc);
  EXPECT_EQ(sc.source, "empty.toml");
  EXPECT_FALSE(sc.simulation.duration.has_value());
  EXPECT_FALSE(sc.simulation.initial_position.has_value());
  EXPECT_FALSE(sc.simulation.initial_velocity.has_value());
}

TEST(ScenarioParse, EmptySectionsGiveThePapersValues) {
  ExpectDefaults(parse_scenario(
      "[robot]\n[actuators]\n[trajectory]\n[controller]\n[simulation]\n", "sections.toml"));
}

TEST(ScenarioParse, ControllerTypeWithoutGainsTakesTable3Gains) {
  struct Row {
    const char* name;
    ControllerType type;
    double kp, kd;
  };
  // Table 3 (docs/paper-notes.md).
  for (const Row& r : {Row{"pd", ControllerType::pd, 12691.0, 436.0},
                       Row{"pd_gravity", ControllerType::pd_gravity, 8507.0, 436.0},
                       Row{"pd_feedforward", ControllerType::pd_feedforward, 7053.0, 436.0},
                       Row{"computed_torque", ControllerType::computed_torque, 2550.25, 101.0}}) {
    SCOPED_TRACE(r.name);
    const Scenario sc =
        parse_scenario(std::string("[controller]\ntype = \"") + r.name + "\"\n", "sc.toml");
    EXPECT_EQ(sc.controller.type, r.type);
    ExpectVec(sc.controller.kp, r.kp, r.kp, r.kp);
    ExpectVec(sc.controller.kd, r.kd, r.kd, r.kd);
    EXPECT_DOUBLE_EQ(sc.actuators.max_force, 120.0);
  }
}

TEST(ScenarioParse, ScalarAndArrayGains) {
  const Scenario a = parse_scenario("[controller]\ntype = \"pd\"\nkp = 5000\nkd = 200.5\n", "a");
  ExpectVec(a.controller.kp, 5000.0, 5000.0, 5000.0);
  ExpectVec(a.controller.kd, 200.5, 200.5, 200.5);
  const Scenario b = parse_scenario(
      "[controller]\ntype = \"pd_gravity\"\nkp = [8000, 9000.5, 10000]\nkd = [400, 410, 420.25]\n",
      "b");
  EXPECT_EQ(b.controller.type, ControllerType::pd_gravity);
  ExpectVec(b.controller.kp, 8000.0, 9000.5, 10000.0);
  ExpectVec(b.controller.kd, 400.0, 410.0, 420.25);
  // Only one gain given: the other keeps the controller's Table 3 value.
  const Scenario c = parse_scenario("[controller]\ntype = \"pd\"\nkp = 1000\n", "c");
  ExpectVec(c.controller.kp, 1000.0, 1000.0, 1000.0);
  ExpectVec(c.controller.kd, 436.0, 436.0, 436.0);
  // Zero gains are allowed (>= 0).
  const Scenario d = parse_scenario("[controller]\ntype = \"pd_feedforward\"\nkp = 0\nkd = [0, 0, 0]\n", "d");
  ExpectVec(d.controller.kp, 0.0, 0.0, 0.0);
  ExpectVec(d.controller.kd, 0.0, 0.0, 0.0);
}

TEST(ScenarioParse, RobotValues) {
  const Scenario sc = parse_scenario(
      "[robot]\nL = 0.1\nL1 = 0.55\nL2 = 0.4\nD = 0.95\nm1 = 2\nm2 = 0.7\nm3 = 0.25\nm4 = 0.5\n"
      "posture = [-1, 1, -1]\n",
      "sc.toml");
  EXPECT_DOUBLE_EQ(sc.robot.L, 0.1);
  EXPECT_DOUBLE_EQ(sc.robot.L1, 0.55);
  EXPECT_DOUBLE_EQ(sc.robot.L2, 0.4);
  EXPECT_DOUBLE_EQ(sc.robot.D, 0.95);
  EXPECT_DOUBLE_EQ(sc.robot.m1, 2.0);
  EXPECT_DOUBLE_EQ(sc.robot.m2, 0.7);
  EXPECT_DOUBLE_EQ(sc.robot.m3, 0.25);
  EXPECT_DOUBLE_EQ(sc.robot.m4, 0.5);
  EXPECT_EQ(sc.robot.posture, (Posture{-1, 1, -1}));
}

TEST(ScenarioParse, GravityMagnitudeOrVector) {
  ExpectVec(parse_scenario("[robot]\ng = 9.0\n", "g").robot.gravity, 0.0, 0.0, 9.0);
  ExpectVec(parse_scenario("[robot]\ng = 0\n", "g0").robot.gravity, 0.0, 0.0, 0.0);
  ExpectVec(parse_scenario("[robot]\ngravity = [0.5, -1, 9.7]\n", "gv").robot.gravity, 0.5, -1.0,
            9.7);
}

TEST(ScenarioParse, CircleValues) {
  const Scenario sc = parse_scenario(
      "[trajectory]\ntype = \"circle\"\ncenter = [0.4, 0.45, 0.35]\nradius = 0.1\nomega = 2.0\n"
      "phase = 0.5\nduration = 3.0\n",
      "sc.toml");
  const auto* c = std::get_if<CircleTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(c, nullptr);
  ExpectVec(c->center, 0.4, 0.45, 0.35);
  EXPECT_DOUBLE_EQ(c->radius, 0.1);
  EXPECT_DOUBLE_EQ(c->omega, 2.0);
  EXPECT_DOUBLE_EQ(c->phase, 0.5);
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 3.0);
}

TEST(ScenarioParse, LineValues) {
  const Scenario sc = parse_scenario(
      "[trajectory]\ntype = \"line\"\nstart = [0.6, 0.425, 0.3]\nend = [0.45, 0.55, 0.35]\n"
      "duration = 1.5\n[simulation]\nduration = 2.0\n",
      "sc.toml");
  const auto* l = std::get_if<LineTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(l, nullptr);
  EXPECT_STREQ(sc.trajectory.type_name(), "line");
  ExpectVec(l->start, 0.6, 0.425, 0.3);
  ExpectVec(l->end, 0.45, 0.55, 0.35);
  EXPECT_DOUBLE_EQ(l->duration, 1.5);
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 1.5);
  ASSERT_TRUE(sc.simulation.duration.has_value());
  EXPECT_DOUBLE_EQ(*sc.simulation.duration, 2.0);
}

constexpr const char* kSquare =
    "points = [[0.5, 0.35, 0.3], [0.5, 0.5, 0.3], [0.35, 0.5, 0.3], [0.35, 0.35, 0.3]]\n";

TEST(ScenarioParse, WaypointsWithSegmentDuration) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"waypoints\"\n") + kSquare + "segment_duration = 0.5\n",
      "sc.toml");
  const auto* w = std::get_if<WaypointTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->points().size(), 4u);
  ExpectVec(w->points()[0], 0.5, 0.35, 0.3);
  ExpectVec(w->points()[1], 0.5, 0.5, 0.3);
  ExpectVec(w->points()[2], 0.35, 0.5, 0.3);
  ExpectVec(w->points()[3], 0.35, 0.35, 0.3);
  EXPECT_EQ(w->durations(), (std::vector<double>{0.5, 0.5, 0.5}));
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 1.5);
}

TEST(ScenarioParse, WaypointsWithDurations) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"waypoints\"\n") + kSquare + "durations = [0.5, 1, 0.25]\n",
      "sc.toml");
  const auto* w = std::get_if<WaypointTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->durations(), (std::vector<double>{0.5, 1.0, 0.25}));
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 1.75);
}

TEST(ScenarioParse, SplineWithDurations) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"spline\"\n") + kSquare + "durations = [0.5, 1, 0.25]\n",
      "sc.toml");
  const auto* w = std::get_if<SplineTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(w, nullptr);
  EXPECT_STREQ(sc.trajectory.type_name(), "spline");
  ASSERT_EQ(w->points().size(), 4u);
  ExpectVec(w->points()[2], 0.35, 0.5, 0.3);
  EXPECT_EQ(w->durations(), (std::vector<double>{0.5, 1.0, 0.25}));
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 1.75);
  // Through the points at their times.
  EXPECT_LT((sc.trajectory.at(1.5).q - Eigen::Vector3d(0.35, 0.5, 0.3)).norm(), 1e-14);
}

TEST(ScenarioParse, SplineWithSegmentDuration) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"spline\"\n") + kSquare + "segment_duration = 0.5\n",
      "sc.toml");
  const auto* w = std::get_if<SplineTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->durations(), (std::vector<double>{0.5, 0.5, 0.5}));
}

TEST(ScenarioParse, ActuatorsAndSimulationValues) {
  const Scenario sc = parse_scenario(
      "[actuators]\nmax_force = 80\n"
      "[simulation]\ndt = 2e-4\nsample_rate = 500\nsettle_time = 0.5\ncontrol_rate = 1000\n"
      "duration = 3.0\ninitial_position = [0.59, 0.43, 0.31]\ninitial_velocity = [0.1, 0, -0.2]\n"
      "singularity_margin = 0.05\n",
      "sc.toml");
  EXPECT_DOUBLE_EQ(sc.actuators.max_force, 80.0);
  EXPECT_DOUBLE_EQ(sc.simulation.dt, 2e-4);
  EXPECT_DOUBLE_EQ(sc.simulation.sample_rate, 500.0);
  EXPECT_DOUBLE_EQ(sc.simulation.settle_time, 0.5);
  EXPECT_DOUBLE_EQ(sc.simulation.control_rate, 1000.0);
  ASSERT_TRUE(sc.simulation.duration.has_value());
  EXPECT_DOUBLE_EQ(*sc.simulation.duration, 3.0);
  ASSERT_TRUE(sc.simulation.initial_position.has_value());
  ExpectVec(*sc.simulation.initial_position, 0.59, 0.43, 0.31);
  ASSERT_TRUE(sc.simulation.initial_velocity.has_value());
  ExpectVec(*sc.simulation.initial_velocity, 0.1, 0.0, -0.2);
  EXPECT_DOUBLE_EQ(sc.simulation.singularity_margin, 0.05);
}

TEST(ScenarioParse, InfiniteMaxForceDisablesSaturation) {
  EXPECT_TRUE(std::isinf(parse_scenario("[actuators]\nmax_force = inf\n", "sc").actuators.max_force));
}

// ---------------------------------------------------------------------------------------------
// Rejected inputs: each must throw InputError whose message holds every piece.

struct BadInput {
  const char* name;
  std::string toml;
  std::vector<std::string> pieces;
};

std::ostream& operator<<(std::ostream& os, const BadInput& b) { return os << b.name; }

const std::string kLineHead = "[trajectory]\ntype = \"line\"\n";
const std::string kWaypointsHead = "[trajectory]\ntype = \"waypoints\"\n";
const std::string kSplineHead = "[trajectory]\ntype = \"spline\"\n";
const std::string kFourierHead = "[trajectory]\ntype = \"fourier\"\n";

// Columns are 1-based and point at the first character of the value (or of the key for
// unknown keys); a message about a whole section points at its header.
const std::vector<BadInput>& BadInputs() {
  static const std::vector<BadInput> cases = {
      // Malformed TOML.
      {"malformed_double_equals", "[robot]\nL1 = = 0.5\n", {"sc.toml:2:", "TOML"}},
      {"malformed_unclosed_array", "[trajectory]\ncenter = [0.4, 0.4\n", {"sc.toml:2:", "TOML"}},
      {"malformed_unclosed_header", "[robot\nL1 = 0.5\n", {"sc.toml:1:", "TOML"}},
      {"malformed_duplicate_key", "[robot]\nL1 = 0.5\nL1 = 0.6\n", {"sc.toml:3:", "TOML"}},
      // Wrong types.
      {"string_where_number", "[robot]\nL1 = \"half a metre\"\n",
       {"sc.toml:2:6:", "robot.L1", "half a metre", "expected a number"}},
      {"string_where_number_sim", "[simulation]\ndt = \"1e-4\"\n",
       {"sc.toml:2:6:", "simulation.dt", "1e-4", "expected a number"}},
      {"number_where_array", "[trajectory]\ncenter = 0.4\n",
       {"sc.toml:2:10:", "trajectory.center", "0.4", "array of 3 numbers"}},
      {"number_where_array_initial_velocity", "[simulation]\ninitial_velocity = 0\n",
       {"sc.toml:2:20:", "simulation.initial_velocity", "0", "array of 3 numbers"}},
      {"array_of_two_where_three", "[trajectory]\ncenter = [0.4, 0.4]\n",
       {"sc.toml:2:10:", "trajectory.center", "array of 3 numbers"}},
      {"string_in_array", "[robot]\ngravity = [0, \"down\", 9.81]\n",
       {"sc.toml:2:15:", "robot.gravity[1]", "down", "expected a number"}},
      {"table_where_value", "[robot]\nL = { a = 1 }\n",
       {"sc.toml:2:5:", "robot.L", "table", "expected a number"}},
      {"table_where_gain", "[controller]\nkp = { x = 1 }\n",
       {"sc.toml:2:6:", "controller.kp", "table", "number or an array of 3 numbers"}},
      {"string_where_gain", "[controller]\nkd = \"high\"\n",
       {"sc.toml:2:6:", "controller.kd", "high", "number"}},
      {"number_where_string", "[controller]\ntype = 3\n",
       {"sc.toml:2:8:", "controller.type", "3", "expected a string"}},
      {"value_where_section", "robot = 3\n", {"sc.toml:1:9:", "robot", "3", "table"}},
      {"bool_where_number", "[actuators]\nmax_force = true\n",
       {"sc.toml:2:13:", "actuators.max_force", "true", "number"}},
      // Unknown keys.
      {"unknown_top_level_section", "[robots]\nL = 0.1\n",
       {"sc.toml:1:", "robots", "robot", "actuators", "trajectory", "controller", "simulation"}},
      {"unknown_top_level_value", "verbose = true\n",
       {"sc.toml:1:1:", "verbose", "robot", "simulation"}},
      {"unknown_key_robot", "[robot]\nL1 = 0.5\nlength = 0.5\n",
       {"sc.toml:3:1:", "robot.length", "L1", "L2", "m4", "posture"}},
      {"unknown_key_actuators", "[actuators]\nmax_torque = 5\n",
       {"sc.toml:2:1:", "actuators.max_torque", "max_force"}},
      {"unknown_key_circle", "[trajectory]\nradius = 0.1\nspeed = 1\n",
       {"sc.toml:3:1:", "trajectory.speed", "center", "radius", "omega", "phase", "duration"}},
      {"unknown_key_line", kLineHead + "start = [0.6, 0.425, 0.3]\nend = [0.5, 0.5, 0.3]\n"
                                       "duration = 1\nradius = 0.1\n",
       {"sc.toml:6:1:", "trajectory.radius", "start", "end", "duration"}},
      {"unknown_key_waypoints", kWaypointsHead + kSquare + "segment_duration = 1\nduration = 3\n",
       {"sc.toml:5:1:", "trajectory.duration", "points", "segment_duration", "durations"}},
      {"unknown_key_controller", "[controller]\nki = 5\n",
       {"sc.toml:2:1:", "controller.ki", "type", "kp", "kd"}},
      {"unknown_key_simulation", "[simulation]\nstep = 1e-4\n",
       {"sc.toml:2:1:", "simulation.step", "dt", "sample_rate", "settle_time", "control_rate",
        "initial_position", "initial_velocity"}},
      {"unknown_subtable_robot", "[robot.extra]\nx = 1\n", {"sc.toml:", "robot.extra", "L1"}},
      // NaN and inf.
      {"nan_length", "[robot]\nL1 = nan\n", {"sc.toml:2:6:", "robot.L1", "nan", "finite"}},
      {"inf_length", "[robot]\nD = inf\n", {"sc.toml:2:5:", "robot.D", "inf", "finite"}},
      {"nan_mass", "[robot]\nm2 = nan\n", {"sc.toml:2:6:", "robot.m2", "nan", "finite"}},
      {"inf_mass", "[robot]\nm4 = inf\n", {"sc.toml:2:6:", "robot.m4", "inf", "finite"}},
      {"nan_g", "[robot]\ng = nan\n", {"sc.toml:2:5:", "robot.g", "nan", "finite"}},
      {"minus_inf_gravity_entry", "[robot]\ngravity = [0, 0, -inf]\n",
       {"sc.toml:2:18:", "robot.gravity[2]", "inf", "finite"}},
      {"nan_center_entry", "[trajectory]\ncenter = [0.425, nan, 0.3]\n",
       {"sc.toml:2:18:", "trajectory.center[1]", "nan", "finite"}},
      {"nan_radius", "[trajectory]\nradius = nan\n",
       {"sc.toml:2:10:", "trajectory.radius", "nan", "finite"}},
      {"inf_omega", "[trajectory]\nomega = inf\n",
       {"sc.toml:2:9:", "trajectory.omega", "inf", "finite"}},
      {"overflowing_mass", "[robot]\nm2 = 1e308\n",
       {"sc.toml:2:6:", "robot.m2", "1e+308", "overflow"}},
      {"overflowing_weight", "[robot]\nm4 = 1.7e308\n",
       {"sc.toml:2:6:", "robot.m4", "1.7e+308", "overflow"}},
      {"overflowing_length", "[robot]\nL1 = 1e200\n",
       {"sc.toml:2:6:", "robot.L1", "1e+200", "square overflows"}},
      {"reference_acceleration_overflows", "[trajectory]\nomega = 1e200\n",
       {"sc.toml:", "q_d_ddot(t = 0 s)", "not finite", "omega"}},
      {"endless_run", "[simulation]\nduration = 1.7e308\n",
       {"sc.toml:2:12:", "simulation.duration", "1.7e+308", "exceed the limit of 10000000 samples"}},
      {"nan_phase", "[trajectory]\nphase = nan\n",
       {"sc.toml:2:9:", "trajectory.phase", "nan", "finite"}},
      {"inf_duration", "[trajectory]\nduration = inf\n",
       {"sc.toml:2:12:", "trajectory.duration", "inf", "finite"}},
      {"nan_kp", "[controller]\nkp = nan\n", {"sc.toml:2:6:", "controller.kp", "nan", "finite"}},
      {"inf_kd_entry", "[controller]\nkd = [1, 2, inf]\n",
       {"sc.toml:2:13:", "controller.kd[2]", "inf", "finite"}},
      {"nan_max_force", "[actuators]\nmax_force = nan\n",
       {"sc.toml:2:13:", "actuators.max_force", "nan", "> 0"}},
      {"inf_dt", "[simulation]\ndt = inf\n", {"sc.toml:2:6:", "simulation.dt", "inf", "finite"}},
      {"nan_sample_rate", "[simulation]\nsample_rate = nan\n",
       {"sc.toml:2:15:", "simulation.sample_rate", "nan", "finite"}},
      {"inf_settle_time", "[simulation]\nsettle_time = inf\n",
       {"sc.toml:2:15:", "simulation.settle_time", "inf", "finite"}},
      {"nan_control_rate", "[simulation]\ncontrol_rate = nan\n",
       {"sc.toml:2:16:", "simulation.control_rate", "nan", "finite"}},
      {"nan_initial_position", "[simulation]\ninitial_position = [nan, 0.425, 0.3]\n",
       {"sc.toml:2:21:", "simulation.initial_position[0]", "nan", "finite"}},
      {"inf_initial_velocity", "[simulation]\ninitial_velocity = [0, inf, 0]\n",
       {"sc.toml:2:24:", "simulation.initial_velocity[1]", "inf", "finite"}},
      {"nan_singularity_margin", "[simulation]\nsingularity_margin = nan\n",
       {"sc.toml:2:22:", "simulation.singularity_margin", "nan"}},
      // Zero and negative lengths and masses.
      {"zero_L", "[robot]\nL = 0\n", {"sc.toml:2:5:", "robot.L = 0", "> 0"}},
      {"zero_L1", "[robot]\nL1 = 0.0\n", {"sc.toml:2:6:", "robot.L1 = 0", "> 0"}},
      {"negative_L1", "[robot]\nL1 = -0.5\n", {"sc.toml:2:6:", "robot.L1 = -0.5", "> 0"}},
      {"negative_L2", "[robot]\nL2 = -0.373\n", {"sc.toml:2:6:", "robot.L2 = -0.373", "> 0"}},
      {"zero_D", "[robot]\nD = 0\n", {"sc.toml:2:5:", "robot.D = 0", "> 0"}},
      {"negative_D", "[robot]\nD = -1\n", {"sc.toml:2:5:", "robot.D = -1", "> 0"}},
      {"zero_mass_m1", "[robot]\nm1 = 0\n", {"sc.toml:2:6:", "robot.m1 = 0", "> 0"}},
      {"zero_mass_m4", "[robot]\nm4 = 0.0\n", {"sc.toml:2:6:", "robot.m4 = 0", "> 0"}},
      {"negative_mass_m2", "[robot]\nm2 = -0.5\n", {"sc.toml:2:6:", "robot.m2 = -0.5", "must be"}},
      {"negative_mass_m3", "[robot]\nm3 = -1\n", {"sc.toml:2:6:", "robot.m3 = -1", "must be"}},
      {"all_masses_zero", "[robot]\nm1 = 0\nm2 = 0\nm3 = 0\nm4 = 0\n", {"sc.toml", "m1"}},
      {"zero_radius", "[trajectory]\nradius = 0\n",
       {"sc.toml:2:10:", "trajectory.radius = 0", "> 0"}},
      {"negative_radius", "[trajectory]\nradius = -0.175\n",
       {"sc.toml:2:10:", "trajectory.radius = -0.175", "> 0"}},
      // Posture.
      {"posture_entry_0", "[robot]\nposture = [1, 0, -1]\n",
       {"sc.toml:2:15:", "robot.posture[1]", "0", "+1 or -1"}},
      {"posture_entry_2", "[robot]\nposture = [1, -1, 2]\n",
       {"sc.toml:2:19:", "robot.posture[2]", "2", "+1 or -1"}},
      {"posture_entry_float", "[robot]\nposture = [1.0, -1, -1]\n",
       {"sc.toml:2:12:", "robot.posture[0]", "1.0", "+1 or -1"}},
      {"posture_too_short", "[robot]\nposture = [1, -1]\n",
       {"sc.toml:2:11:", "robot.posture", "3 entries", "+1 or -1"}},
      {"posture_too_long", "[robot]\nposture = [1, -1, -1, 1]\n",
       {"sc.toml:2:11:", "robot.posture", "3 entries"}},
      {"posture_scalar", "[robot]\nposture = 1\n", {"sc.toml:2:11:", "robot.posture", "3 entries"}},
      // Time step and sampling.
      {"zero_dt", "[simulation]\ndt = 0\n", {"sc.toml:2:6:", "simulation.dt = 0", "> 0"}},
      {"negative_dt", "[simulation]\ndt = -1e-4\n",
       {"sc.toml:2:6:", "simulation.dt", "-0.0001", "> 0"}},
      {"dt_larger_than_sample_period", "[simulation]\ndt = 0.01\nsample_rate = 1000\n",
       {"sc.toml:2:6:", "simulation.dt", "0.01", "sample period", "0.001"}},
      {"sample_period_not_multiple_of_dt", "[simulation]\ndt = 3e-4\nsample_rate = 1000\n",
       {"sc.toml:3:15:", "simulation.sample_rate", "1000", "multiple", "dt"}},
      {"zero_sample_rate", "[simulation]\nsample_rate = 0\n",
       {"sc.toml:2:15:", "simulation.sample_rate = 0", "> 0"}},
      {"negative_settle_time", "[simulation]\nsettle_time = -0.1\n",
       {"sc.toml:2:15:", "simulation.settle_time = -0.1", ">= 0"}},
      {"negative_control_rate", "[simulation]\ncontrol_rate = -500\n",
       {"sc.toml:2:16:", "simulation.control_rate = -500", ">= 0"}},
      {"control_period_not_multiple_of_dt", "[simulation]\ncontrol_rate = 3000\n",
       {"sc.toml:2:16:", "simulation.control_rate", "3000", "multiple", "dt"}},
      // Durations.
      {"zero_trajectory_duration", "[trajectory]\nduration = 0\n",
       {"sc.toml:2:12:", "trajectory.duration = 0", "> 0"}},
      {"negative_trajectory_duration", "[trajectory]\nduration = -4.0\n",
       {"sc.toml:2:12:", "trajectory.duration = -4.0", "> 0"}},
      {"zero_simulation_duration", "[simulation]\nduration = 0.0\n",
       {"sc.toml:2:12:", "simulation.duration = 0.0", "> 0"}},
      {"zero_line_duration",
       kLineHead + "start = [0.6, 0.425, 0.3]\nend = [0.5, 0.5, 0.3]\nduration = 0\n",
       {"sc.toml:5:12:", "trajectory.duration = 0", "> 0"}},
      {"huge_simulation_duration", "[simulation]\nduration = 1e9\n",
       {"sc.toml:2:12:", "simulation.duration", "samples", "limit"}},
      {"huge_trajectory_duration", "[trajectory]\nduration = 1e9\n",
       {"sc.toml:2:12:", "trajectory.duration", "samples", "limit"}},
      {"duration_not_multiple_of_sample_period", "[simulation]\nduration = 4.0005\n",
       {"sc.toml:2:12:", "simulation.duration", "4.0005", "multiple", "sample period"}},
      // The sample rate at fault (scenario.cpp, blame_sample_rate): its period 1/0.001 = 1000 s
      // (a period in seconds taken for Hz) is longer than the 4 s run, which needs at least
      // 1/4 = 0.25 Hz.
      {"sample_rate_in_seconds", "[simulation]\nsample_rate = 0.001\n",
       {"sc.toml:2:15:", "simulation.sample_rate = 0.001 Hz", "1000 s is longer than the run",
        "4 s (trajectory.duration, the default)", "at least 0.25 Hz"}},
      // 1/3.2 = 0.3125 s (3125 steps of dt) does not divide the line's 1 s, which 1000 Hz does.
      {"sample_rate_not_dividing_the_run",
       kLineHead + "start = [0.6, 0.425, 0.3]\nend = [0.5, 0.5, 0.3]\nduration = 1\n"
                   "[simulation]\nsample_rate = 3.2\n",
       {"sc.toml:7:15:", "simulation.sample_rate = 3.2 Hz",
        "1 s (trajectory.duration, sc.toml:5:12)", "0.3125 s", "whole number", "1000 Hz"}},
      // 4.0005 s is no whole number of 1 ms periods either: the duration stays at fault.
      {"duration_not_multiple_of_default_sample_period",
       "[simulation]\nsample_rate = 1000\nduration = 4.0005\n",
       {"sc.toml:3:12:", "simulation.duration = 4.0005", "multiple", "sample period"}},
      // Gains.
      {"negative_kp_scalar", "[controller]\nkp = -1\n",
       {"sc.toml:2:6:", "controller.kp = -1", ">= 0"}},
      {"negative_kd_scalar", "[controller]\nkd = -101.0\n",
       {"sc.toml:2:6:", "controller.kd = -101.0", ">= 0"}},
      {"negative_kd_entry", "[controller]\nkd = [101, -5, 101]\n",
       {"sc.toml:2:12:", "controller.kd[1]", "-5", ">= 0"}},
      {"negative_kp_entry", "[controller]\nkp = [1, 2, -3.5]\n",
       {"sc.toml:2:13:", "controller.kp[2]", "-3.5", ">= 0"}},
      {"gain_array_wrong_length", "[controller]\nkp = [1, 2]\n",
       {"sc.toml:2:6:", "controller.kp", "array of 3 numbers"}},
      // Types of controller and trajectory.
      {"unknown_controller_type", "[controller]\ntype = \"pid\"\n",
       {"sc.toml:2:8:", "controller.type", "pid", "pd", "pd_gravity", "pd_feedforward",
        "computed_torque", "\"adaptive\", \"sliding_mode\" or \"anfis_pd\""}},
      {"unknown_trajectory_type", "[trajectory]\ntype = \"spiral\"\n",
       {"sc.toml:2:8:", "trajectory.type", "spiral", "circle", "line", "waypoints", "spline",
        "fourier"}},
      // Line.
      {"line_missing_end", kLineHead + "start = [0.6, 0.425, 0.3]\nduration = 1.0\n",
       {"sc.toml:1:1:", "trajectory.end", "required", "line"}},
      {"line_missing_start", kLineHead + "end = [0.6, 0.425, 0.3]\nduration = 1.0\n",
       {"sc.toml:1:1:", "trajectory.start", "required", "line"}},
      {"line_missing_duration", kLineHead + "start = [0.6, 0.425, 0.3]\nend = [0.5, 0.5, 0.3]\n",
       {"sc.toml:1:1:", "trajectory.duration", "required", "line"}},
      // Below other tables: the message points at the [trajectory] header (line 5), not at the
      // file's start, and at the type that requires the key (line 6, column 8).
      {"line_missing_end_below_other_tables",
       "# a comment\n[robot]\nL1 = 0.5\n\n[trajectory]\ntype = \"line\"\n"
       "start = [0.6, 0.425, 0.3]\nduration = 1.0\n",
       {"sc.toml:5:1:", "trajectory.end is required for type = \"line\" (sc.toml:6:8)",
        "missing from this [trajectory] table", "end = [x, y, z] [m]"}},
      {"waypoints_missing_points_below_other_tables",
       "[simulation]\ndt = 1e-4\n[trajectory]\ntype = \"waypoints\"\nsegment_duration = 1\n",
       {"sc.toml:3:1:", "trajectory.points is required", "(sc.toml:4:8)"}},
      // Waypoints.
      {"waypoints_one_point", kWaypointsHead + "points = [[0.6, 0.425, 0.3]]\nsegment_duration = 1\n",
       {"sc.toml:3:10:", "trajectory.points", "at least 2"}},
      {"waypoints_bad_point", kWaypointsHead + "points = [[0.6, 0.425, 0.3], [0.5, 0.5]]\nsegment_duration = 1\n",
       {"sc.toml:3:30:", "trajectory.points[1]", "array of 3 numbers"}},
      {"waypoints_missing_points", kWaypointsHead + "segment_duration = 1\n",
       {"sc.toml:1:1:", "trajectory.points", "required", "waypoints"}},
      {"waypoints_both_durations",
       kWaypointsHead + kSquare + "segment_duration = 1\ndurations = [1, 1, 1]\n",
       {"sc.toml:1:1:", "trajectory.segment_duration", "trajectory.durations", "exactly one"}},
      {"waypoints_no_durations", kWaypointsHead + kSquare,
       {"sc.toml:1:1:", "trajectory.segment_duration", "trajectory.durations", "exactly one"}},
      {"waypoints_durations_wrong_length", kWaypointsHead + kSquare + "durations = [1, 1]\n",
       {"sc.toml:4:13:", "trajectory.durations", "3 durations"}},
      {"waypoints_negative_duration_entry", kWaypointsHead + kSquare + "durations = [1, -1, 1]\n",
       {"sc.toml:4:17:", "trajectory.durations[1]", "-1", "> 0"}},
      {"waypoints_zero_segment_duration", kWaypointsHead + kSquare + "segment_duration = 0\n",
       {"sc.toml:4:20:", "trajectory.segment_duration = 0", "> 0"}},
      // Spline: the keys and checks of waypoints.
      {"spline_one_point", kSplineHead + "points = [[0.6, 0.425, 0.3]]\nsegment_duration = 1\n",
       {"sc.toml:3:10:", "trajectory.points", "at least 2"}},
      {"spline_missing_points", kSplineHead + "segment_duration = 1\n",
       {"sc.toml:1:1:", "trajectory.points", "required", "spline"}},
      {"spline_non_finite_point",
       kSplineHead + "points = [[0.6, 0.425, 0.3], [0.5, nan, 0.3]]\nsegment_duration = 1\n",
       {"sc.toml:3:", "trajectory.points[1]"}},
      // Fourier.
      {"fourier_periods_not_whole", kFourierHead + "periods = 1.5\n",
       {"sc.toml:3:11:", "trajectory.periods = 1.5", "whole number"}},
      {"fourier_zero_frequency", kFourierHead + "base_frequency = 0\n",
       {"sc.toml:3:18:", "trajectory.base_frequency = 0", "> 0"}},
      {"fourier_rows_of_unequal_length", kFourierHead + "a = [[0.1, -0.1], [0.1], [0, 0]]\n",
       {"sc.toml:3:19:", "trajectory.a[1]", "2 coefficients"}},
      {"fourier_two_rows", kFourierHead + "b = [[0.1, -0.05], [0, 0]]\n",
       {"sc.toml:3:5:", "trajectory.b", "3 arrays (x, y, z)"}},
      {"fourier_not_at_rest",
       kFourierHead + "a = [[0.1, -0.1], [0.1, -0.05], [0, 0]]\nb = [[0, 0], [0, 0], [0, 0]]\n",
       {"sc.toml:3:5:", "trajectory.a[1]", "axis y", "0.05 m/s", "start at rest"}},
      {"fourier_harmonics_differ", kFourierHead + "a = [[0.1, -0.1], [0, 0], [0, 0]]\n"
                                                  "b = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n",
       {"sc.toml:4:5:", "trajectory.b: 3 harmonic(s)", "trajectory.a has 2"}},
      {"fourier_non_finite", kFourierHead + "a = [[0.1, -0.1], [0, nan], [0, 0]]\n",
       {"sc.toml:3:", "trajectory.a[1][1]", "finite"}},
      {"fourier_unknown_key", kFourierHead + "duration = 10\n",
       {"sc.toml:3:1:", "trajectory.duration", "base_frequency", "periods"}},
      {"fourier_unreachable", kFourierHead + "center = [0.47, 0.41, 1.5]\n",
       {"trajectory", "q_d(t = 0 s)"}},
      {"spline_no_durations", kSplineHead + kSquare,
       {"sc.toml:1:1:", "a spline", "trajectory.segment_duration", "trajectory.durations",
        "exactly one"}},
      {"spline_durations_wrong_length", kSplineHead + kSquare + "durations = [1, 1]\n",
       {"sc.toml:4:13:", "trajectory.durations", "3 durations"}},
      {"spline_zero_duration_entry", kSplineHead + kSquare + "durations = [1, 0, 1]\n",
       {"sc.toml:4:17:", "trajectory.durations[1]", "0", "> 0"}},
      {"spline_negative_segment_duration", kSplineHead + kSquare + "segment_duration = -2\n",
       {"sc.toml:4:20:", "trajectory.segment_duration = -2", "> 0"}},
      {"spline_unknown_key", kSplineHead + kSquare + "segment_duration = 1\nradius = 0.1\n",
       {"trajectory.radius"}},
      {"spline_point_out_of_reach",
       kSplineHead + "points = [[0.5, 0.35, 0.3], [1.5, 0.35, 0.3]]\nsegment_duration = 1\n",
       {"sc.toml:1:1:", "trajectory", "outside the workspace"}},
      // Reachability. P1 + radius 1.0 along x: (1.425, 0.425, 0.3); limb 2 needs
      // |(z, x - L)| = |(0.3, 1.32)| = 1.354 m > L1 + L2 = 0.873 m.
      {"circle_leaves_workspace", "[trajectory]\nradius = 1.0\n",
       {"sc.toml:1:1:", "trajectory", "t = 0", "(1.425, 0.425, 0.3)", "outside the workspace"}},
      // The radius-0.31 circle passes through reach 0.5731 + 0.31 = 0.883 m > 0.873 m of limb 3
      // (base (0, D - L) in the x-y plane) near t = 3.5 s, between the 1 Hz samples
      // t = 0, 1, 2, 3, 4 s, which are all reachable: the run would otherwise end in a safety
      // stop instead of an input error.
      {"circle_leaves_workspace_between_samples",
       "[trajectory]\nradius = 0.31\n[simulation]\nsample_rate = 1\n",
       {"sc.toml", "trajectory", "t = ", "singularity of limb 3"}},
      // L1 + L2 = 0.3 m < the reach 0.4386 m limb 1 needs at P1, which the paper's lengths reach:
      // the lengths set are at fault, each named with its line; the message is at L2's line,
      // the length farthest from the paper's proportion (0.1 / 0.373 against 0.2 / 0.5).
      {"links_too_short", "[robot]\nL1 = 0.2\nL2 = 0.1\n",
       {"sc.toml:3:6:", "robot.L1 = 0.2 m (sc.toml:2:6)", "robot.L2 = 0.1 m (sc.toml:3:6)",
        "trajectory", "t = 0", "(0.6, 0.425, 0.3)", "outside the workspace", "L1 + L2", "0.3"}},
      // Lengths out of scale (scenario.cpp, "Lengths out of scale"): 20 times or more off the
      // paper's proportion to D, and in that proportion the scenario is valid. L1 = 500 (mm for
      // m): L1/D = 500 / 0.9144 = 546.8 against the paper's 0.5 / 0.9144 = 0.5468, and the
      // proportion gives back 0.5 m; limb 1 needs a reach of 0.4386 m at P1, inside
      // [0.127, 0.873] m but not [499.627, 500.373] m.
      {"L1_in_millimetres", "[robot]\nL1 = 500\n",
       {"sc.toml:2:6:", "robot.L1 = 500 m is out of scale", "L1/D = 546.8", "0.5468",
        "outside the workspace", "[499.627, 500.373]", "with L1 = 0.5 m"}},
      {"links_in_millimetres", "# lengths in mm\n[robot]\nL1 = 500\nL2 = 373\n",
       {"sc.toml:3:6:", "robot.L1 = 500 m is out of scale", "robot.L2 = 373 m is out of scale",
        "with L1 = 0.5 m and L2 = 0.373 m"}},
      // D = 914.4 (mm): the links the file does not set are off against it, so D is; limb 3 needs
      // |(x, D - L - y)| = |(0.6, 913.87)| at P1.
      {"D_in_millimetres", "[robot]\nD = 914.4\n",
       {"sc.toml:2:5:", "robot.D = 914.4 m is out of scale", "913.87", "with D = 0.9144 m"}},
      // Out of scale, but the circle (radius 1.0) is out of reach with any of these lengths: the
      // trajectory stays at fault, with a note on L1.
      {"L1_in_millimetres_and_circle_too_large", "[robot]\nL1 = 500\n[trajectory]\nradius = 1.0\n",
       {"sc.toml:3:1:", "trajectory: q_d(t = 0 s) = (1.425, 0.425, 0.3)", "outside the workspace",
        "(note: robot.L1 = 500 m is out of scale"}},
      // A line from P1 along +x: limb 3 needs |(x, D - L - y)| = |(x, 0.3844)| <= 0.873 m, so
      // x <= 0.78381 m; x(t) = 0.6 + 1.4 s(t) with the quintic s gives x(0.2747) = 0.78376 and
      // x(0.2748) = 0.78393: the first RK4 step time (dt = 1e-4 s) outside is t = 0.2748 s.
      {"line_leaves_workspace_later",
       kLineHead + "start = [0.6, 0.425, 0.3]\nend = [2.0, 0.425, 0.3]\nduration = 1\n",
       {"sc.toml:1:1:", "trajectory", "t = 0.2748 s", "limb 3", "outside the workspace"}},
      {"initial_position_outside", "[simulation]\ninitial_position = [2.0, 0.425, 0.3]\n",
       {"sc.toml:2:20:", "simulation.initial_position", "(2, 0.425, 0.3)", "outside the workspace"}},
      // Actuators.
      {"zero_max_force", "[actuators]\nmax_force = 0\n",
       {"sc.toml:2:13:", "actuators.max_force = 0", "> 0"}},
      {"negative_max_force", "[actuators]\nmax_force = -120.0\n",
       {"sc.toml:2:13:", "actuators.max_force = -120.0", "> 0"}},
      // Gravity given twice.
      {"g_and_gravity", "[robot]\ng = 9.81\ngravity = [0, 0, 9.81]\n",
       {"sc.toml:3:11:", "robot.g", "robot.gravity", "not both"}},
      {"gravity_wrong_length", "[robot]\ngravity = [0, 9.81]\n",
       {"sc.toml:2:11:", "robot.gravity", "array of 3 numbers"}},
      // Singularity margin.
      {"singularity_margin_one", "[simulation]\nsingularity_margin = 1.0\n",
       {"sc.toml:2:22:", "simulation.singularity_margin = 1.0", "[0, 1)"}},
      {"singularity_margin_above_one", "[simulation]\nsingularity_margin = 2\n",
       {"sc.toml:2:22:", "simulation.singularity_margin = 2", "[0, 1)"}},
      {"negative_singularity_margin", "[simulation]\nsingularity_margin = -0.1\n",
       {"sc.toml:2:22:", "simulation.singularity_margin = -0.1", ">= 0"}},
      // The paper's start point P1 is at |sin| ~ 0.3-1 for every limb: a margin of 0.999 rejects it.
      {"singularity_margin_rejects_trajectory", "[simulation]\nsingularity_margin = 0.999\n",
       {"sc.toml", "trajectory", "t = 0", "singularity", "0.999"}},
      // Base parameters, the model's friction, friction compensation.
      {"masses_and_base_parameters", "[robot]\nA = 2.4\nm4 = 1.3\n",
       {"sc.toml:3:6:", "robot.m4 = 1.3", "masses m1-m4 or the base parameters A, B, C, E, not both", "robot.A is set at sc.toml:2:5"}},
      {"negative_base_A", "[robot]\nA = -1\n",
       {"sc.toml:2:5:", "robot.A = -1", "finite number > 0 [kg]"}},
      {"zero_base_B", "[robot]\nB = 0\n",
       {"sc.toml:2:5:", "robot.B = 0", "finite number > 0 [kg m^2]"}},
      {"nan_base_C", "[robot]\nC = nan\n",
       {"sc.toml:2:5:", "robot.C = nan", "finite"}},
      {"inf_base_E", "[robot]\nE = inf\n",
       {"sc.toml:2:5:", "robot.E = inf", "finite"}},
      {"base_parameters_without_gravity", "[robot]\nE = 40\ngravity = [0, 0, 0]\n",
       {"sc.toml:3:11:", "robot.gravity", "direction of the weight", "C = E = 0"}},
      {"negative_model_viscous", "[robot]\nviscous = [1, -2, 1]\n",
       {"sc.toml:2:15:", "robot.viscous[1] = -2", ">= 0 [N s/m]"}},
      {"model_coulomb_wrong_length", "[robot]\ncoulomb = [3, 3]\n",
       {"sc.toml:2:11:", "robot.coulomb", "array of 3 numbers"}},
      {"friction_compensation_not_boolean", "[controller]\nfriction_compensation = 1\n",
       {"sc.toml:2:25:", "controller.friction_compensation = 1", "true or false"}},
      {"unknown_friction_velocity", "[controller]\nfriction_velocity = \"actual\"\n",
       {"sc.toml:2:21:", "controller.friction_velocity", "\"desired\" or \"measured\""}},
      {"zero_friction_smoothing", "[controller]\nfriction_smoothing = 0\n",
       {"sc.toml:2:22:", "controller.friction_smoothing = 0", "> 0 [m/s]"}},
      {"plant_masses_and_base_parameters", "[plant]\nB = 0.1\nm1 = 2\n",
       {"sc.toml:3:6:", "plant.m1 = 2", "not both"}},
      // The adaptive and sliding-mode laws' own keys.
      {"adaptive_kp", "[controller]\ntype = \"adaptive\"\nkp = 100\n",
       {"sc.toml:3:1:", "controller.kp", "lambda", "kd", "gain", "initial_estimates"}},
      {"adaptive_gain_length", "[controller]\ntype = \"adaptive\"\ngain = [1, 2]\n",
       {"sc.toml:3:8:", "controller.gain", "[1, 2]", "10 numbers", "coulomb x, y, z [N]"}},
      {"adaptive_negative_gain",
       "[controller]\ntype = \"adaptive\"\ngain = [1, 1, 1, -1, 1, 1, 1, 1, 1, 1]\n",
       {"sc.toml:3:18:", "controller.gain[3] = -1", ">= 0"}},
      {"adaptive_nan_initial",
       "[controller]\ntype = \"adaptive\"\ninitial_estimates = [1, 1, nan, 1, 1, 1, 1, 1, 1, 1]\n",
       {"sc.toml:3:28:", "controller.initial_estimates[2]", "nan", "finite"}},
      {"adaptive_zero_lambda", "[controller]\ntype = \"adaptive\"\nlambda = 0\n",
       {"sc.toml:3:10:", "controller.lambda[0] = 0", "> 0 [1/s]"}},
      {"adaptive_negative_dead_zone", "[controller]\ntype = \"adaptive\"\ndead_zone = -0.1\n",
       {"sc.toml:3:13:", "controller.dead_zone = -0.1", ">= 0"}},
      {"adaptive_zero_lower_B",
       "[controller]\ntype = \"adaptive\"\nlower_bounds = [0.1, 0, -100, -400, 0, 0, 0, 0, 0, 0]\n",
       {"sc.toml:3:16:", "controller.lower_bounds[1] = 0 (B)", "must be > 0", "positive definite"}},
      {"adaptive_negative_friction_floor",
       "[controller]\ntype = \"adaptive\"\nlower_bounds = [0.1, 0.01, -100, -400, 0, 0, 0, -1, 0, 0]\n",
       {"sc.toml:3:16:", "controller.lower_bounds[7] = -1 (coulomb_x)", ">= 0"}},
      {"adaptive_initial_outside_box",
       "[controller]\ntype = \"adaptive\"\ninitial_estimates = [100, 0.12, 6, 37, 0, 0, 0, 0, 0, 0]\n",
       {"sc.toml:3:21:", "controller.initial_estimates[0] = 100 (A)", "projection bounds"}},
      {"adaptive_upper_below_lower",
       "[controller]\ntype = \"adaptive\"\nupper_bounds = [10, 1, 60, 400, 100, 100, 100, 100, 100, -1]\n",
       {"sc.toml:3:16:", "controller.upper_bounds[9] = -1 (coulomb_z)", ">= controller.lower_bounds[9]"}},
      {"sliding_mode_kp", "[controller]\ntype = \"sliding_mode\"\nkp = 100\n",
       {"sc.toml:3:1:", "controller.kp", "lambda", "rho", "eta", "phi"}},
      {"sliding_mode_negative_phi", "[controller]\ntype = \"sliding_mode\"\nphi = -0.01\n",
       {"sc.toml:3:7:", "controller.phi = -0.01", ">= 0"}},
      {"sliding_mode_rho_entry", "[controller]\ntype = \"sliding_mode\"\nrho = [1, -2, 3]\n",
       {"sc.toml:3:11:", "controller.rho[1]", "-2", ">= 0"}},
      // Design limits.
      {"stroke_min_above_max", "[robot]\nstroke = [0.6, 0.2]\n",
       {"sc.toml:2:10:", "robot.stroke = [0.6, 0.2]", "minimum must be below the maximum [m]"}},
      {"stroke_axis_min_above_max", "[robot]\nstroke = [[0, 1], [0.5, 0.5], [0, 1]]\n",
       {"sc.toml:2:19:", "robot.stroke[1] = [0.5, 0.5]", "minimum must be below"}},
      {"stroke_scalar", "[robot]\nstroke = 0.5\n",
       {"sc.toml:2:10:", "robot.stroke = 0.5", "expected [min, max]", "[[min, max], [min, max], [min, max]]"}},
      {"stroke_two_axes", "[robot]\nstroke = [[0, 1], [0, 1]]\n",
       {"sc.toml:2:10:", "robot.stroke", "expected [min, max]"}},
      {"stroke_nan", "[robot]\nstroke = [nan, 0.5]\n",
       {"sc.toml:2:11:", "robot.stroke[0] = nan", "finite", "[m]"}},
      {"design_margin_one", "[robot]\ndesign_margin = 1.0\n",
       {"sc.toml:2:17:", "robot.design_margin = 1.0", "[0, 1)"}},
      {"circle_leaves_stroke", "[robot]\nstroke = [[0.3, 0.7], [0, 1], [0, 1]]\n",
       {"sc.toml:2:10:", "trajectory: q_d(t = 1.50", "slider 1 (x) at 0.2999",
        "outside its stroke robot.stroke[0] = [0.3, 0.7] m"}},
  };
  return cases;
}

class BadScenario : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadScenario, ThrowsInputErrorNamingTheInput) {
  EXPECT_TRUE(ThrowsInputErrorWith(GetParam().toml, GetParam().pieces)) << GetParam().toml;
}

INSTANTIATE_TEST_SUITE_P(Table, BadScenario, ::testing::ValuesIn(BadInputs()),
                         [](const ::testing::TestParamInfo<BadInput>& info) {
                           return std::string(info.param.name);
                         });

TEST(BadScenarioTable, NamesAreUnique) {
  std::set<std::string> names;
  for (const BadInput& b : BadInputs()) EXPECT_TRUE(names.insert(b.name).second) << b.name;
}

// The fuzzer's seeds (fuzz/corpus/, scripts/fuzz.sh) hold this table: case <name> is the file
// bad_<name>.toml with exactly the case's text, and every bad_*.toml there is a case of the table.
TEST(BadScenarioTable, EveryCaseIsAFuzzSeed) {
  const fs::path corpus = fs::path(CPMSIM_SOURCE_DIR) / "fuzz" / "corpus";
  std::set<std::string> names;
  for (const BadInput& b : BadInputs()) {
    names.insert(b.name);
    const fs::path seed = corpus / ("bad_" + std::string(b.name) + ".toml");
    std::ifstream in(seed, std::ios::binary);
    if (!in) {
      ADD_FAILURE() << "no seed " << seed << " for case " << b.name;
      continue;
    }
    std::ostringstream bytes;
    bytes << in.rdbuf();
    EXPECT_EQ(bytes.str(), b.toml) << seed << " differs from case " << b.name;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(corpus)) {
    const std::string file = e.path().filename().string();
    const std::string prefix = "bad_", suffix = ".toml";
    if (file.rfind(prefix, 0) != 0 || file.size() < prefix.size() + suffix.size() ||
        file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string name = file.substr(prefix.size(), file.size() - prefix.size() - suffix.size());
    EXPECT_EQ(names.count(name), 1u) << e.path() << " is not a case of the table";
  }
}

// The huge duration is rejected up front, without walking 1e12 samples.
TEST(ScenarioParse, HugeDurationIsRejectedQuickly) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(parse_scenario("[simulation]\nduration = 1e9\n", "sc.toml"), InputError);
  EXPECT_THROW(parse_scenario("[trajectory]\nduration = 1e9\n", "sc.toml"), InputError);
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 5.0);
}

TEST(ScenarioParse, ErrorKeyNamesTheInput) {
  const auto key_of = [](const std::string& text) -> std::string {
    try {
      (void)parse_scenario(text, "sc.toml");
    } catch (const InputError& e) {
      return e.key();
    }
    return "<no throw>";
  };
  EXPECT_EQ(key_of("[robot]\nL1 = -1\n"), "robot.L1");
  EXPECT_EQ(key_of("[simulation]\ndt = 0.01\n"), "simulation.dt");
  EXPECT_EQ(key_of("[controller]\nkd = [1, -1, 1]\n"), "controller.kd[1]");
  EXPECT_EQ(key_of("[trajectory]\nradius = 1.0\n"), "trajectory");
  EXPECT_EQ(key_of("[simulation]\ninitial_position = [2.0, 0.425, 0.3]\n"),
            "simulation.initial_position");
  // The key the file sets that is at fault, not the one the validation checked.
  EXPECT_EQ(key_of("[robot]\nL1 = 500\n"), "robot.L1");
  EXPECT_EQ(key_of("[robot]\nD = 914.4\n"), "robot.D");
  EXPECT_EQ(key_of("[robot]\nL1 = 0.2\nL2 = 0.1\n"), "robot.L2");
  EXPECT_EQ(key_of("[robot]\nL1 = 500\n[trajectory]\nradius = 1.0\n"), "trajectory");
  EXPECT_EQ(key_of("[robot]\nL1 = 500\n[simulation]\ninitial_position = [0.6, 0.425, 0.3]\n"),
            "robot.L1");
  EXPECT_EQ(key_of("[simulation]\nsample_rate = 0.001\n"), "simulation.sample_rate");
  EXPECT_EQ(key_of("[simulation]\nduration = 4.0005\n"), "simulation.duration");
}

// A robot of other proportions that can follow the motion is accepted: the scale rule only
// decides where a failure is reported. Twice the paper's lengths on the paper's circle moved
// by the same factor, and a robot 10 times the paper's (within 20x of its proportions,
// everything scaled alike) on a circle 10 times the paper's.
TEST(ScenarioParse, OtherProportionsAreAccepted) {
  EXPECT_NO_THROW(parse_scenario(
      "[robot]\nL = 0.21\nL1 = 1.0\nL2 = 0.746\nD = 1.8288\n"
      "[trajectory]\ncenter = [0.85, 0.85, 0.6]\nradius = 0.35\n"
      "[simulation]\nsingularity_margin = 0\n",
      "sc.toml"));
  EXPECT_NO_THROW(parse_scenario(
      "[robot]\nL = 1.05\nL1 = 5.0\nL2 = 3.73\nD = 9.144\n"
      "[trajectory]\ncenter = [4.25, 4.25, 3.0]\nradius = 1.75\n"
      "[simulation]\nsingularity_margin = 0\n",
      "sc.toml"));
}

// ---------------------------------------------------------------------------------------------
// validate_scenario on scenarios built in code.

TEST(ValidateScenario, AcceptsThePapersScenario) { EXPECT_NO_THROW(validate_scenario(Scenario{})); }

TEST(ValidateScenario, RejectsBadFieldsWithTheirKey) {
  const auto key_of = [](const Scenario& sc) -> std::string {
    try {
      validate_scenario(sc);
    } catch (const InputError& e) {
      return e.key();
    }
    return "<no throw>";
  };
  {
    Scenario sc;
    sc.robot.L1 = -0.5;
    EXPECT_EQ(key_of(sc), "robot.L1");
  }
  {
    Scenario sc;
    sc.robot.posture = {1, 0, -1};
    EXPECT_EQ(key_of(sc), "robot.posture[1]");
  }
  {
    Scenario sc;
    sc.controller.kp = Eigen::Vector3d(1.0, -1.0, 1.0);
    EXPECT_EQ(key_of(sc), "controller.kp[1]");
  }
  {
    Scenario sc;
    sc.actuators.max_force = 0.0;
    EXPECT_EQ(key_of(sc), "actuators.max_force");
  }
  {
    Scenario sc;
    sc.simulation.dt = 0.0;
    EXPECT_EQ(key_of(sc), "simulation.dt");
  }
  {
    Scenario sc;
    sc.simulation.sample_rate = 1000.0;
    sc.simulation.dt = 3e-4;
    EXPECT_EQ(key_of(sc), "simulation.sample_rate");
  }
  {
    Scenario sc;
    sc.trajectory = CircleTrajectory{{0.425, 0.425, 0.3}, 1.0, kPi / 2, 0.0, 4.0};
    EXPECT_EQ(key_of(sc), "trajectory");
  }
  {
    Scenario sc;
    sc.simulation.initial_position = Eigen::Vector3d(2.0, 0.425, 0.3);
    EXPECT_EQ(key_of(sc), "simulation.initial_position");
  }
}

// ---------------------------------------------------------------------------------------------
// load_scenario

class ScenarioDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("cpmsim_scenario_test_") + info->name() + "_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

using LoadScenario = ScenarioDir;

TEST_F(LoadScenario, MissingFileNamesThePath) {
  const fs::path p = dir_ / "no_such_scenario.toml";
  try {
    (void)load_scenario(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST_F(LoadScenario, DirectoryNamesThePath) {
  try {
    (void)load_scenario(dir_);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST_F(LoadScenario, MessagesNameTheFileAndLine) {
  const fs::path p = dir_ / "bad.toml";
  std::ofstream(p) << "# comment\n[robot]\nL1 = -0.5\n";
  try {
    (void)load_scenario(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string() + ":3:6:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("robot.L1"), std::string::npos) << msg;
  }
}

TEST_F(LoadScenario, ReadsAFile) {
  const fs::path p = dir_ / "ok.toml";
  std::ofstream(p) << "[controller]\ntype = \"pd\"\n";
  const Scenario sc = load_scenario(p);
  EXPECT_EQ(sc.source, p.string());
  EXPECT_EQ(sc.controller.type, ControllerType::pd);
}

// ---------------------------------------------------------------------------------------------
// scenario_to_json

void ExpectJsonVec(const nlohmann::json& j, const Eigen::Vector3d& v) {
  ASSERT_TRUE(j.is_array()) << j.dump();
  ASSERT_EQ(j.size(), 3u) << j.dump();
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(j[static_cast<std::size_t>(i)].get<double>(), v[i]);
}

TEST(ScenarioToJson, DefaultsFilledIn) {
  const Scenario sc = parse_scenario("", "empty.toml");
  const nlohmann::json j = scenario_to_json(sc);
  EXPECT_EQ(j.at("source"), "empty.toml");
  const auto& r = j.at("robot");
  EXPECT_DOUBLE_EQ(r.at("L").get<double>(), 0.105);
  EXPECT_DOUBLE_EQ(r.at("L1").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(r.at("L2").get<double>(), 0.373);
  EXPECT_DOUBLE_EQ(r.at("D").get<double>(), 0.9144);
  EXPECT_DOUBLE_EQ(r.at("m1").get<double>(), 1.892994);
  EXPECT_DOUBLE_EQ(r.at("m2").get<double>(), 0.695528);
  EXPECT_DOUBLE_EQ(r.at("m3").get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(r.at("m4").get<double>(), 0.3);
  ExpectJsonVec(r.at("gravity"), {0.0, 0.0, 9.81});
  EXPECT_EQ(r.at("posture"), nlohmann::json::array({1, -1, -1}));
  EXPECT_DOUBLE_EQ(j.at("actuators").at("max_force").get<double>(), 120.0);
  const auto& t = j.at("trajectory");
  EXPECT_EQ(t.at("type"), "circle");
  ExpectJsonVec(t.at("center"), {0.425, 0.425, 0.3});
  EXPECT_DOUBLE_EQ(t.at("radius").get<double>(), 0.175);
  EXPECT_DOUBLE_EQ(t.at("omega").get<double>(), kPi / 2.0);
  EXPECT_DOUBLE_EQ(t.at("phase").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(t.at("duration").get<double>(), 4.0);
  const auto& c = j.at("controller");
  EXPECT_EQ(c.at("type"), "computed_torque");
  ExpectJsonVec(c.at("kp"), Eigen::Vector3d::Constant(2550.25));
  ExpectJsonVec(c.at("kd"), Eigen::Vector3d::Constant(101.0));
  const auto& s = j.at("simulation");
  EXPECT_DOUBLE_EQ(s.at("dt").get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(s.at("sample_rate").get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(s.at("settle_time").get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(s.at("control_rate").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(s.at("duration").get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(s.at("singularity_margin").get<double>(), 0.01);
  // q_d(0) of the circle: center + radius along x = P1.
  ExpectJsonVec(s.at("initial_position"), {0.6, 0.425, 0.3});
  ExpectJsonVec(s.at("initial_velocity"), Eigen::Vector3d::Zero());
}

TEST(ScenarioToJson, FieldsEqualTheParsedValues) {
  const Scenario sc = parse_scenario(
      "[robot]\nL = 0.1\nL1 = 0.55\nL2 = 0.4\nD = 0.95\nm1 = 2\nm2 = 0.7\nm3 = 0.25\nm4 = 0.5\n"
      "gravity = [0.1, 0.2, 9.7]\nposture = [-1, 1, -1]\n"
      "[actuators]\nmax_force = 90.5\n"
      "[trajectory]\ntype = \"line\"\nstart = [0.6, 0.425, 0.3]\nend = [0.45, 0.55, 0.35]\n"
      "duration = 1.5\n"
      "[controller]\ntype = \"pd_feedforward\"\nkp = [7000, 7100, 7200]\nkd = 400\n"
      "[simulation]\ndt = 2e-4\nsample_rate = 500\nsettle_time = 0.2\ncontrol_rate = 1000\n"
      "duration = 2.0\nsingularity_margin = 0.02\n",
      "sc.toml");
  const nlohmann::json j = scenario_to_json(sc);
  const auto& r = j.at("robot");
  EXPECT_DOUBLE_EQ(r.at("L").get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(r.at("L1").get<double>(), 0.55);
  EXPECT_DOUBLE_EQ(r.at("L2").get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(r.at("D").get<double>(), 0.95);
  EXPECT_DOUBLE_EQ(r.at("m1").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(r.at("m2").get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(r.at("m3").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(r.at("m4").get<double>(), 0.5);
  ExpectJsonVec(r.at("gravity"), {0.1, 0.2, 9.7});
  EXPECT_EQ(r.at("posture"), nlohmann::json::array({-1, 1, -1}));
  EXPECT_DOUBLE_EQ(j.at("actuators").at("max_force").get<double>(), 90.5);
  const auto& t = j.at("trajectory");
  EXPECT_EQ(t.at("type"), "line");
  ExpectJsonVec(t.at("start"), {0.6, 0.425, 0.3});
  ExpectJsonVec(t.at("end"), {0.45, 0.55, 0.35});
  EXPECT_DOUBLE_EQ(t.at("duration").get<double>(), 1.5);
  const auto& c = j.at("controller");
  EXPECT_EQ(c.at("type"), "pd_feedforward");
  ExpectJsonVec(c.at("kp"), {7000.0, 7100.0, 7200.0});
  ExpectJsonVec(c.at("kd"), Eigen::Vector3d::Constant(400.0));
  const auto& s = j.at("simulation");
  EXPECT_DOUBLE_EQ(s.at("dt").get<double>(), 2e-4);
  EXPECT_DOUBLE_EQ(s.at("sample_rate").get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(s.at("settle_time").get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s.at("control_rate").get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(s.at("duration").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s.at("singularity_margin").get<double>(), 0.02);
  ExpectJsonVec(s.at("initial_position"), {0.6, 0.425, 0.3});  // q_d(0) = start
  ExpectJsonVec(s.at("initial_velocity"), Eigen::Vector3d::Zero());
}

TEST(ScenarioToJson, Spline) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"spline\"\n") + kSquare + "durations = [0.5, 1, 0.25]\n",
      "sc.toml");
  const nlohmann::json j = scenario_to_json(sc);
  const auto& t = j.at("trajectory");
  EXPECT_EQ(t.at("type"), "spline");
  ASSERT_EQ(t.at("points").size(), 4u);
  ExpectJsonVec(t.at("points")[1], {0.5, 0.5, 0.3});
  EXPECT_EQ(t.at("durations").get<std::vector<double>>(), (std::vector<double>{0.5, 1.0, 0.25}));
  EXPECT_DOUBLE_EQ(j.at("simulation").at("duration").get<double>(), 1.75);
}

TEST(ScenarioParse, FourierAloneRunsWithItsDefaults) {
  const Scenario sc = parse_scenario("[trajectory]\ntype = \"fourier\"\n", "sc.toml");
  const auto* f = std::get_if<FourierTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->harmonics(), 2);
  EXPECT_DOUBLE_EQ(sc.trajectory.duration(), 5.0);  // one period at 0.2 Hz
  // The default simulation starts at q_d(0), at rest.
  const SimulationResult r = simulate(job_from_scenario(sc));
  EXPECT_TRUE(r.status.ok()) << r.status.message();
}

TEST(ScenarioParse, FourierKeys) {
  const Scenario sc = parse_scenario(std::string(kFourierHead) +
                                         "center = [0.45, 0.4, 0.33]\nbase_frequency = 0.5\n"
                                         "periods = 3\na = [[0.1, -0.1], [0, 0], [0.02, -0.02]]\n",
                                     "sc.toml");
  const auto* f = std::get_if<FourierTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(f, nullptr);
  ExpectVec(f->center(), 0.45, 0.4, 0.33);
  EXPECT_DOUBLE_EQ(f->duration(), 6.0);
  EXPECT_EQ(f->a()(2, 1), -0.02);
  EXPECT_EQ(f->b(), FourierTrajectory::Coefficients::Zero(3, 2));  // b alone omitted: zero
  // Echoed under the same keys, and read back to the same trajectory.
  const nlohmann::json j = scenario_to_json(sc);
  const auto& t = j.at("trajectory");
  EXPECT_EQ(t.at("type"), "fourier");
  EXPECT_EQ(t.at("periods"), 3);
  EXPECT_DOUBLE_EQ(t.at("base_frequency").get<double>(), 0.5);
  EXPECT_EQ(t.at("a").at(0).get<std::vector<double>>(), (std::vector<double>{0.1, -0.1}));
  EXPECT_DOUBLE_EQ(j.at("simulation").at("duration").get<double>(), 6.0);
}

TEST(ScenarioToJson, ExplicitInitialStateAndWaypoints) {
  const Scenario sc = parse_scenario(
      std::string("[trajectory]\ntype = \"waypoints\"\n") + kSquare +
          "durations = [0.5, 1, 0.25]\n"
          "[simulation]\ninitial_position = [0.51, 0.36, 0.31]\ninitial_velocity = [0.1, -0.1, 0]\n",
      "sc.toml");
  const nlohmann::json j = scenario_to_json(sc);
  const auto& t = j.at("trajectory");
  EXPECT_EQ(t.at("type"), "waypoints");
  ASSERT_EQ(t.at("points").size(), 4u);
  ExpectJsonVec(t.at("points")[0], {0.5, 0.35, 0.3});
  ExpectJsonVec(t.at("points")[3], {0.35, 0.35, 0.3});
  EXPECT_EQ(t.at("durations").get<std::vector<double>>(), (std::vector<double>{0.5, 1.0, 0.25}));
  EXPECT_DOUBLE_EQ(j.at("simulation").at("duration").get<double>(), 1.75);
  ExpectJsonVec(j.at("simulation").at("initial_position"), {0.51, 0.36, 0.31});
  ExpectJsonVec(j.at("simulation").at("initial_velocity"), {0.1, -0.1, 0.0});
}

// The JSON is "in the layout of the TOML file": written back as TOML (without "source") it parses
// to the same scenario.
void TableToToml(const std::string& name, const nlohmann::json& table, std::ostringstream& os) {
  os << "[" << name << "]\n";
  for (const auto& [key, value] : table.items()) {
    if (!value.is_object()) os << key << " = " << value.dump() << "\n";
  }
  for (const auto& [key, value] : table.items()) {
    if (value.is_object()) TableToToml(name + "." + key, value, os);
  }
}

std::string JsonToToml(const nlohmann::json& j) {
  std::ostringstream os;
  for (const auto& [section, table] : j.items()) {
    if (!table.is_object()) continue;  // "source"
    TableToToml(section, table, os);
  }
  return os.str();
}

TEST(ScenarioToJson, WrittenBackAsTomlGivesTheSameScenario) {
  for (const char* text :
       {"",
        "[controller]\ntype = \"pd\"\nkp = [12000, 12100, 12200]\n[simulation]\ncontrol_rate = 500\n",
        "[trajectory]\ntype = \"line\"\nstart = [0.6, 0.425, 0.3]\nend = [0.45, 0.55, 0.35]\n"
        "duration = 1.5\n[simulation]\nduration = 2.0\n",
        "[plant]\nm4 = 1.3\n[plant.friction]\nmodel = \"lugre\"\ncoulomb = [3, 3, 4]\n"
        "breakaway = 5\nviscous = 10\n[plant.actuators]\ntime_constant = 0.002\ndelay = 0.001\n"
        "[simulation]\ncontrol_rate = 1000\n[sensors]\nposition_resolution = 1e-6\n"
        "position_noise = 2e-7\nseed = 7\nvelocity = \"difference\"\nvelocity_cutoff = 100\n"}) {
    SCOPED_TRACE(text);
    const nlohmann::json j1 = scenario_to_json(parse_scenario(text, "a.toml"));
    const std::string toml = JsonToToml(j1);
    nlohmann::json j2;
    ASSERT_NO_THROW(j2 = scenario_to_json(parse_scenario(toml, "a.toml"))) << toml;
    EXPECT_EQ(j1, j2) << toml;
  }
}

// ---------------------------------------------------------------------------------------------
// The example scenario files.

const fs::path kScenarios = fs::path(CPMSIM_SOURCE_DIR) / "scenarios";

TEST(ScenarioFiles, EveryExampleLoads) {
  ASSERT_TRUE(fs::is_directory(kScenarios)) << kScenarios;
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".toml") continue;
    names.insert(entry.path().filename().string());
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW({
      try {
        (void)load_scenario(entry.path());
      } catch (const InputError& e) {
        ADD_FAILURE() << e.what();
        throw;
      }
    });
  }
  for (const char* expected :
       {"paper_circle.toml", "pd_circle.toml", "line.toml", "waypoints.toml", "zoh_500hz.toml"}) {
    EXPECT_EQ(names.count(expected), 1u) << expected;
  }
}

TEST(ScenarioFiles, PaperCircleIsThePapersScenario) {
  const Scenario sc = load_scenario(kScenarios / "paper_circle.toml");
  ExpectDefaults(sc);
  ASSERT_TRUE(sc.simulation.initial_position.has_value());
  ExpectVec(*sc.simulation.initial_position, 0.6, 0.425, 0.3);
  ASSERT_TRUE(sc.simulation.initial_velocity.has_value());
  ExpectVec(*sc.simulation.initial_velocity, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(sc.simulation.duration.value_or(0.0), 4.0);
  EXPECT_DOUBLE_EQ(sc.simulation.singularity_margin, 0.01);
}

TEST(ScenarioFiles, PdCircleUsesTable3Gains) {
  const Scenario sc = load_scenario(kScenarios / "pd_circle.toml");
  EXPECT_EQ(sc.controller.type, ControllerType::pd);
  ExpectVec(sc.controller.kp, 12691.0, 12691.0, 12691.0);
  ExpectVec(sc.controller.kd, 436.0, 436.0, 436.0);
}

TEST(ScenarioFiles, ZeroOrderHoldAt500Hz) {
  const Scenario sc = load_scenario(kScenarios / "zoh_500hz.toml");
  EXPECT_EQ(sc.controller.type, ControllerType::computed_torque);
  EXPECT_DOUBLE_EQ(sc.simulation.control_rate, 500.0);
}

}  // namespace
}  // namespace cpmsim

// ---------------------------------------------------------------------------------------------
// The real robot: [plant] robot keys, [plant.friction], [plant.actuators], [sensors].

namespace cpmsim {
namespace {

TEST(ScenarioPlant, RobotKeysDefaultToTheModelsAndFollowItsPosture) {
  const Scenario sc = parse_scenario(
      "[robot]\nm4 = 0.5\nposture = [1, 1, -1]\n[plant]\nm4 = 1.3\nm3 = 0.25\n", "p.toml");
  ASSERT_TRUE(sc.plant.robot.has_value());
  const RobotParams real = sc.plant.robot_for(sc.robot);
  EXPECT_EQ(real.m4, 1.3);
  EXPECT_EQ(real.m3, 0.25);
  EXPECT_EQ(real.m1, sc.robot.m1);
  EXPECT_EQ(real.posture, sc.robot.posture);
  EXPECT_EQ(sc.robot.m4, 0.5);  // the controller's model is untouched
  // Friction: a scalar is the same on the three sliders; breakaway defaults to coulomb.
  const Scenario f = parse_scenario("[plant.friction]\ncoulomb = 2\nviscous = [1, 2, 3]\n", "f.toml");
  EXPECT_EQ(f.plant.friction.coulomb, Eigen::Vector3d(2, 2, 2));
  EXPECT_EQ(f.plant.friction.breakaway, Eigen::Vector3d(2, 2, 2));
  EXPECT_EQ(f.plant.friction.viscous, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(f.plant.robot.has_value());
}

TEST(ScenarioPlant, BadValuesNameTheirKey) {
  EXPECT_TRUE(ThrowsInputErrorWith("[plant]\nm4 = -1\n", {"p.toml:2:6", "plant.m4 = -1", "> 0"},
                                   "p.toml"));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant]\nposture = [1, 1, 1]\n",
                                   {"unknown key 'plant.posture'"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\ncoulomb = [3, 3, 4]\nbreakaway = [4, 2, 5]\n",
                                   {"sc.toml:3:17", "plant.friction.breakaway[1] = 2",
                                    "must be >= plant.friction.coulomb = 3 N on slider y"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\nviscous = -2\n",
                                   {"plant.friction.viscous = -2", ">= 0 [N s/m]"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\ncoulomb = [1, 2]\n",
                                   {"plant.friction.coulomb", "array of 3 numbers"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\nbreakaway_velocity = 0\n",
                                   {"plant.friction.breakaway_velocity = 0", "> 0 [m/s]"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\nmodel = \"dahl\"\n",
                                   {"plant.friction.model", "\"stribeck\" or \"lugre\""}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\nbristle_stiffness = 1e5\n",
                                   {"plant.friction.bristle_stiffness", "LuGre"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.friction]\nstiction = 1\n",
                                   {"unknown key 'plant.friction.stiction'"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.actuators]\ndelay = 0.00015\n",
                                   {"sc.toml:2:9", "plant.actuators.delay = 0.00015 s",
                                    "whole multiple", "simulation.dt = 0.0001 s"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant.actuators]\ntime_constant = -0.1\n",
                                   {"plant.actuators.time_constant = -0.1"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[sensors]\nposition_resolution = 1e-6\n",
                                   {"sc.toml:2:23", "sensors.position_resolution",
                                    "simulation.control_rate > 0"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[simulation]\ncontrol_rate = 1000\n[sensors]\nvelocity = \"difference\"\n"
      "velocity_cutoff = 500\n",
      {"sensors.velocity_cutoff = 500 Hz", "Nyquist", "500 Hz"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[simulation]\ncontrol_rate = 1000\n[sensors]\nvelocity_cutoff = 50\n",
      {"sensors.velocity_cutoff", "velocity = \"difference\""}));
  EXPECT_TRUE(ThrowsInputErrorWith("[simulation]\ncontrol_rate = 1000\n[sensors]\nseed = -1\n",
                                   {"sensors.seed", "integer >= 0"}));
  EXPECT_TRUE(ThrowsInputErrorWith("[plant]\ntype = \"mujoco\"\n[plant.friction]\ncoulomb = 3\n"
                                   "breakaway = 4\n",
                                   {"plant.friction.breakaway[0] = 4 N", "no Stribeck peak"}));
}

}  // namespace
}  // namespace cpmsim

namespace cpmsim {
namespace {

TEST(ScenarioPlant, DescribeTheRealRobot) {
  EXPECT_EQ(describe_real_robot(parse_scenario("", "a.toml")), "");
  EXPECT_EQ(describe_real_robot(parse_scenario(
                "[plant]\nm4 = 1.3\n[plant.friction]\ncoulomb = [3, 3, 4]\nviscous = 10\n"
                "[plant.actuators]\ndelay = 0.001\n[simulation]\ncontrol_rate = 1000\n"
                "[sensors]\nposition_resolution = 1e-6\n",
                "b.toml")),
            "its own robot: m4 = 1.3 kg (model 0.3); Stribeck friction: coulomb [3, 3, 4] N, "
            "breakaway [3, 3, 4] N, viscous 10 N s/m; actuators: lag 0 s, delay 0.001 s; "
            "sensors: encoders of 1e-06 m");
}

// ---------------------------------------------------------------------------------------------
// [robot] by base parameters, the model's friction, friction compensation.

TEST(ScenarioBaseParameters, ReadsThemAndDefaultsTheRestToThePapers) {
  const Scenario sc = parse_scenario("[robot]\nA = 2.4\nB = 0.1\nC = 8\nE = 47\n", "b.toml");
  ASSERT_TRUE(sc.robot.base.has_value());
  EXPECT_EQ(*sc.robot.base, (DynamicBaseParameters{2.4, 0.1, 8.0, 47.0}));
  EXPECT_FALSE(sc.plant.robot.has_value());  // the plant is the model, base parameters and all
  EXPECT_TRUE(sc.plant.robot_for(sc.robot).base.has_value());
  // Only A given: B, C, E are the paper's (Tables 1-2, PAPER-NOTES' formulas at |g| = 9.81).
  const double m1 = 1.892994, m2 = 0.695528, m3 = 0.2, m4 = 0.3, L1 = 0.5, g = 9.81;
  const Scenario a = parse_scenario("[robot]\nA = 2.4\n", "a.toml");
  ASSERT_TRUE(a.robot.base.has_value());
  EXPECT_EQ(a.robot.base->A, 2.4);
  EXPECT_NEAR(a.robot.base->B, (m1 / 6 + m2 / 4) * L1 * L1, 1e-15);
  EXPECT_NEAR(a.robot.base->C, (m1 + m2) * g * L1 / 2, 1e-13);
  EXPECT_NEAR(a.robot.base->E, (m1 + 2 * m2 + m3 + m4) * g, 1e-13);
  // The model's friction: a scalar or one value per slider.
  const Scenario f = parse_scenario("[robot]\nviscous = [10, 10, 12]\ncoulomb = 3\n", "f.toml");
  EXPECT_EQ(f.robot.viscous, Eigen::Vector3d(10, 10, 12));
  EXPECT_EQ(f.robot.coulomb, Eigen::Vector3d(3, 3, 3));
  EXPECT_FALSE(f.robot.base.has_value());
  // Compensation keys, with their defaults.
  const Scenario c = parse_scenario("[controller]\nfriction_compensation = true\n", "c.toml");
  EXPECT_TRUE(c.controller.friction_compensation);
  EXPECT_EQ(c.controller.friction_velocity, FrictionVelocity::desired);
  EXPECT_EQ(c.controller.friction_smoothing, 1e-3);
  const Scenario m = parse_scenario(
      "[controller]\nfriction_compensation = true\nfriction_velocity = \"measured\"\n"
      "friction_smoothing = 0.01\n",
      "m.toml");
  EXPECT_EQ(m.controller.friction_velocity, FrictionVelocity::measured);
  EXPECT_EQ(m.controller.friction_smoothing, 0.01);
}

// [plant] masses replace [robot]'s base parameters (the masses not given are the paper's);
// [plant] base parameters default to [robot]'s.
TEST(ScenarioBaseParameters, PlantMassesOrBaseParametersOverTheModels) {
  const Scenario sc = parse_scenario("[robot]\nA = 2.4\nB = 0.1\nC = 8\nE = 47\n[plant]\nm4 = 1.3\n",
                                     "p.toml");
  ASSERT_TRUE(sc.plant.robot.has_value());
  EXPECT_FALSE(sc.plant.robot->base.has_value());
  EXPECT_EQ(sc.plant.robot->m4, 1.3);
  EXPECT_EQ(sc.plant.robot->m1, RobotParams{}.m1);
  const Scenario b = parse_scenario("[plant]\nE = 50\n", "q.toml");
  ASSERT_TRUE(b.plant.robot.has_value());
  ASSERT_TRUE(b.plant.robot->base.has_value());
  const Model paper;
  EXPECT_EQ(b.plant.robot->base->A, paper.A());
  EXPECT_EQ(b.plant.robot->base->C, paper.C());
  EXPECT_EQ(b.plant.robot->base->E, 50.0);
  EXPECT_NE(describe_real_robot(b).find("E = 50 N (model "), std::string::npos)
      << describe_real_robot(b);
}

TEST(ScenarioBaseParameters, TheMujocoPlantNeedsMasses) {
  if (!plant_available(PlantKind::mujoco)) GTEST_SKIP() << "built without MuJoCo";
  EXPECT_TRUE(ThrowsInputErrorWith("[robot]\nA = 2.4\n[plant]\ntype = \"mujoco\"\n",
                                   {"sc.toml:4:8", "plant.type = mujoco", "needs the masses m1-m4"}));
  // With the plant's own masses it runs on MuJoCo while the controller keeps its base parameters.
  EXPECT_NO_THROW(parse_scenario("[robot]\nA = 2.4\n[plant]\ntype = \"mujoco\"\nm4 = 0.3\n", "ok.toml"));
}

// The echo: base parameters in place of the masses, the model's friction and the compensation
// keys when they are used; a scenario without them echoes as before (the golden outputs).
TEST(ScenarioBaseParameters, JsonEchoesWhatTheModelIs) {
  const nlohmann::json plain = scenario_to_json(parse_scenario("", "a.toml"));
  EXPECT_TRUE(plain["robot"].contains("m1"));
  EXPECT_FALSE(plain["robot"].contains("A"));
  EXPECT_FALSE(plain["robot"].contains("viscous"));
  EXPECT_FALSE(plain["controller"].contains("friction_compensation"));
  const nlohmann::json j = scenario_to_json(parse_scenario(
      "[robot]\nA = 2.4\nB = 0.1\nC = 8\nE = 47\nviscous = [10, 10, 12]\ncoulomb = [3, 3, 4]\n"
      "[controller]\nfriction_compensation = true\n",
      "b.toml"));
  EXPECT_EQ(j["robot"]["A"], 2.4);
  EXPECT_EQ(j["robot"]["E"], 47.0);
  EXPECT_FALSE(j["robot"].contains("m1"));
  EXPECT_EQ(j["robot"]["viscous"], nlohmann::json::array({10.0, 10.0, 12.0}));
  EXPECT_EQ(j["plant"]["A"], 2.4);  // the plant is the model
  EXPECT_FALSE(j["plant"].contains("viscous"));  // the plant's friction is [plant.friction]'s
  EXPECT_EQ(j["controller"]["friction_compensation"], true);
  EXPECT_EQ(j["controller"]["friction_velocity"], "desired");
  EXPECT_EQ(j["controller"]["friction_smoothing"], 1e-3);
}

// [uncertainty]'s relative entries and correlations as read, and their errors located.
TEST(ScenarioParse, UncertaintyRelativeEntriesAndCorrelations) {
  const Scenario sc = parse_scenario(
      "[uncertainty]\n\"plant.friction.coulomb\" = {uniform = [1, 4]}\n"
      "\"plant.friction.breakaway\" = {relative_to = \"plant.friction.coulomb\", uniform = [1.1, 1.5]}\n"
      "\"plant.m4\" = {normal = [0.8, 0.2]}\n"
      "correlation = [[\"plant.m4\", \"plant.friction.coulomb\", 0.6]]\n",
      "sc.toml");
  ASSERT_EQ(sc.uncertainty.entries.size(), 3u);
  // In the order of their keys: breakaway, coulomb, m4.
  const Distribution& b = sc.uncertainty.entries[0];
  EXPECT_EQ(b.key, "plant.friction.breakaway");
  EXPECT_EQ(b.relative_to, "plant.friction.coulomb");
  EXPECT_EQ(b.kind, DistributionKind::uniform);
  ASSERT_EQ(sc.uncertainty.correlations.size(), 1u);
  EXPECT_EQ(sc.uncertainty.correlations[0].a, "plant.m4");
  EXPECT_EQ(sc.uncertainty.correlations[0].rho, 0.6);
  EXPECT_EQ(sc.uncertainty.correlations[0].origin, "sc.toml:5:16");
  // The centres the reader checks: the breakaway at 1.3 times the coulomb's midpoint 2.5.
  EXPECT_DOUBLE_EQ(sc.uncertainty.centres()[0], 1.3 * 2.5);
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {relative_to = \"plant.m3\", normal = [1, 0.1]}\n",
      {"sc.toml:2:1", "uncertainty.\"plant.m4\"", "relative_to = \"plant.m3\" is not an entry"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {relative_to = 3, normal = [1, 0.1]}\n",
      {"sc.toml:2:1", "relative_to expects a key of [uncertainty] as a string"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {relative_to = \"plant.m3\"}\n",
      {"sc.toml:2:1", "expected one distribution"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {normal = [1, 0.1], uniform = [1, 2]}\n",
      {"sc.toml:2:1", "expected one distribution"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {normal = [1, 0.1]}\ncorrelation = [[\"plant.m4\", 0.5]]\n",
      {"sc.toml:3:16", "uncertainty.correlation", "[\"KEY_A\", \"KEY_B\", rho] triples"}));
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.m4\" = {normal = [1, 0.1]}\n\"plant.m3\" = {normal = [0.2, 0.01]}\n"
      "correlation = [[\"plant.m4\", \"plant.m3\", 1.5]]\n",
      {"sc.toml:4:16", "is 1.5; expected a number in (-1, 1)"}));
  // A breakaway drawn relative to the coulomb cannot fall below it: its centre is checked.
  EXPECT_TRUE(ThrowsInputErrorWith(
      "[uncertainty]\n\"plant.friction.coulomb\" = {uniform = [1, 4]}\n"
      "\"plant.friction.breakaway\" = {relative_to = \"plant.friction.coulomb\", uniform = [0.5, 0.9]}\n",
      {"sc.toml:3:1", "centre relative to \"plant.friction.coulomb\""}));
}

// scenario_to_toml reads back to the same scenario (compared through scenario_to_json) for every
// example file and for scenarios using the new keys.
TEST(ScenarioToToml, ReadsBackToTheSameScenario) {
  std::vector<std::pair<std::string, std::string>> texts = {
      {"base.toml", "[robot]\nA = 2.39271\nB = 0.1078\nC = 7.93\nE = 46.93\n"
                    "gravity = [0, 0, 9.81]\nviscous = [10.01, 9.99, 12]\ncoulomb = [3, 2.99, 4.01]\n"
                    "[plant]\nm4 = 1.3\n[plant.friction]\ncoulomb = [3, 3, 4]\nbreakaway = [4, 4, 5]\n"
                    "viscous = [10, 10, 12]\n[controller]\nfriction_compensation = true\n"
                    "friction_velocity = \"measured\"\nfriction_smoothing = 0.004\n"
                    "[simulation]\ncontrol_rate = 1000\n[sensors]\nposition_resolution = 1e-6\n"
                    "velocity = \"difference\"\n"},
      {"inherit.toml", "[robot]\nB = 0.11\n[actuators]\nmax_force = inf\n"},
      {"uncertain.toml", "[uncertainty]\n\"plant.m4\" = {normal = [1.3, 0.1]}\n"},
      {"related.toml", "[uncertainty]\n\"plant.friction.coulomb\" = {uniform = [1, 4]}\n"
                       "\"plant.friction.breakaway\" = {relative_to = \"plant.friction.coulomb\", "
                       "uniform = [1.1, 1.5]}\n\"plant.m4\" = {normal = [0.8, 0.2]}\n"
                       "correlation = [[\"plant.m4\", \"plant.friction.coulomb\", 0.6]]\n"}};
  for (const auto& entry : fs::directory_iterator(fs::path(CPMSIM_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".toml") continue;
    texts.emplace_back(entry.path().filename().string(), read_scenario_text(entry.path()));
  }
  for (const auto& [name, text] : texts) {
    SCOPED_TRACE(name);
    const nlohmann::json j1 = scenario_to_json(parse_scenario(text, name));
    const std::string toml = scenario_to_toml(parse_scenario(text, name));
    nlohmann::json j2;
    ASSERT_NO_THROW(j2 = scenario_to_json(parse_scenario(toml, name))) << toml;
    EXPECT_EQ(j1, j2) << toml;
  }
  // Sections in the file's order, bare keys, the unlimited force as TOML's inf.
  const std::string t = scenario_to_toml(parse_scenario(texts[1].second, "inherit.toml"));
  EXPECT_EQ(t.rfind("[robot]\n", 0), 0u) << t;
  EXPECT_NE(t.find("\nmax_force = inf\n"), std::string::npos) << t;
  EXPECT_LT(t.find("[plant]"), t.find("[trajectory]"));
  EXPECT_LT(t.find("[plant.friction]"), t.find("[trajectory]"));
}

}  // namespace
}  // namespace cpmsim

namespace cpmsim {
namespace {

TEST(ScenarioParse, StrokesAndDesignMargin) {
  // Unset: unbounded, no design margin, and nothing of them in the echo.
  const Scenario none = parse_scenario("", "sc.toml");
  EXPECT_FALSE(has_stroke(none.robot));
  EXPECT_FALSE(none.robot.design_margin.has_value());
  EXPECT_FALSE(scenario_to_json(none)["robot"].contains("stroke"));
  EXPECT_FALSE(scenario_to_json(none)["robot"].contains("design_margin"));
  // One pair: every slider; three: x, y, z.
  const Scenario pair = parse_scenario("[robot]\nstroke = [0.0, 0.8]\ndesign_margin = 0.2\n", "sc.toml");
  ExpectVec(pair.robot.stroke_min, 0.0, 0.0, 0.0);
  ExpectVec(pair.robot.stroke_max, 0.8, 0.8, 0.8);
  EXPECT_EQ(pair.robot.design_margin, 0.2);
  const Scenario axes =
      parse_scenario("[robot]\nstroke = [[0.1, 0.7], [0.2, 0.75], [0.25, 0.35]]\n", "sc.toml");
  ExpectVec(axes.robot.stroke_min, 0.1, 0.2, 0.25);
  ExpectVec(axes.robot.stroke_max, 0.7, 0.75, 0.35);
  const nlohmann::json echo = scenario_to_json(axes)["robot"]["stroke"];
  EXPECT_EQ(echo, nlohmann::json::parse("[[0.1, 0.7], [0.2, 0.75], [0.25, 0.35]]"));
  // The TOML of the scenario reads back to it.
  for (const Scenario* sc : {&pair, &axes}) {
    const Scenario back = parse_scenario(scenario_to_toml(*sc), "back.toml");
    EXPECT_EQ(back.robot, sc->robot);
  }
  // [plant] has no stroke of its own: the built machine's is [robot]'s.
  EXPECT_TRUE(ThrowsInputErrorWith("[plant]\nstroke = [0, 1]\n", {"unknown key 'plant.stroke'"}));
}

// A stroke the circle stays within is accepted; one it leaves is refused at the first RK4 step
// time past the crossing, which the circle's formula gives: y = 0.425 + 0.175 sin(pi t / 2).
TEST(ScenarioParse, TrajectoryChecksKeepToTheStrokes) {
  EXPECT_NO_THROW(parse_scenario("[robot]\nstroke = [[0.25, 0.6], [0.25, 0.6], [0.3, 0.3001]]\n", "sc.toml"));
  for (double z_max : {0.299, 0.2999}) {
    SCOPED_TRACE(z_max);
    const std::string text = fmt::format("[robot]\nstroke = [[0.25, 0.6], [0.25, 0.6], [0.0, {}]]\n", z_max);
    EXPECT_TRUE(ThrowsInputErrorWith(text, {"q_d(t = 0 s)", "slider 3 (z) at 0.3 m",
                                            "robot.stroke[2]"}));
  }
  const double crossing = std::asin((0.5 - 0.425) / 0.175) * 2.0 / 3.14159265358979323846;
  try {
    parse_scenario("[robot]\nstroke = [[0.0, 1.0], [0.0, 0.5], [0.0, 1.0]]\n", "sc.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("slider 2 (y)"), std::string::npos) << m;
    const std::size_t at = m.find("q_d(t = ");
    ASSERT_NE(at, std::string::npos) << m;
    const double t = std::stod(m.substr(at + 8));
    EXPECT_GT(t, crossing);
    EXPECT_LE(t, crossing + 1e-4 + 1e-6);  // the first step after it (dt = 1e-4 s)
  }
}

}  // namespace
}  // namespace cpmsim
