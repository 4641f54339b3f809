#pragma once
/// \file scenario.hpp
/// Scenario files (TOML): robot, actuators, trajectory, controller and simulation settings.
/// Every key is optional with the paper's value as default; unknown keys, wrong types and
/// invalid values are rejected with an InputError naming file:line:col, the key, the value and
/// what was expected.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/io/uncertainty.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// Everything one run needs.
struct Scenario {
  RobotParams robot;
  Trajectory trajectory;
  ControllerParams controller;  ///< the law, designed on `robot` (the controller's model)
  ActuatorParams actuators;     ///< [actuators]: the force limit
  SimulationOptions simulation;
  /// [plant]: the robot simulated (type "model" or "mujoco", MuJoCo's link 2). It integrates
  /// `robot` (the controller's model) today; the CLI's --plant overrides it.
  PlantSpec plant;
  std::string source = "<defaults>";  ///< file the scenario came from
  /// [uncertainty]: distributions of keys for Monte Carlo studies (the other commands run the
  /// values the file writes).
  Uncertainty uncertainty;
  /// What overrides changed beyond their key (see apply_overrides in overrides.hpp's notes).
  std::vector<std::string> notes;
};

/// Reads and validates a scenario file (see parse_scenario), with the overrides applied.
/// Throws InputError.
Scenario load_scenario(const std::filesystem::path& path,
                       const std::vector<Override>& overrides = {});

/// The text of a scenario file. Throws InputError for a folder or an unreadable file.
std::string read_scenario_text(const std::filesystem::path& path);

/// Parses TOML text; `source` names it in messages. Validates every value, then the whole
/// scenario (validate_scenario). Throws InputError located at the key the text sets that is at
/// fault: a missing key at its table; a sample_rate whose period does not fit the run at
/// simulation.sample_rate; a trajectory that the robot's lengths cannot reach, at the length
/// (out of scale with D, e.g. mm for m) or lengths set.
Scenario parse_scenario(std::string_view text, const std::string& source);

/// parse_scenario with overrides: each sets its key in the parsed document, in order, before
/// the scenario is read, so that it is validated as the file's keys are; a message about an
/// overridden key names the override's origin ("--set robot.m4=-1: robot.m4 = -1: ...") in place
/// of file:line:col. An override of controller.type to another law drops the gains the file
/// writes for its own law (kp, kd, lambda) and the file's [controller] keys the new law does not
/// accept (Scenario::notes says so; overrides_toml.hpp's apply_overrides). Each [uncertainty] key is checked by
/// reading the scenario with it set to its distribution's centre, unless !check_uncertainty (a
/// study checks that once, then reads each run with its draws).
Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<Override>& overrides, bool check_uncertainty = true);

/// What parse_scenario checks beyond each key's own value and the scenario's consistency.
struct ScenarioChecks {
  /// Each [uncertainty] key read at its distribution's centre.
  bool uncertainty = true;
  /// The trajectory (and initial position) reachable and clear of singularities on the model
  /// and on the plant's robot (check_trajectory). A study whose runs differ only in keys that
  /// cannot change that (masses, friction, controller, ...) checks it once, on its base.
  bool reachability = true;
  /// The budget of that check (check_trajectory's max_checks).
  std::int64_t max_trajectory_checks = kMaxTrajectoryChecks;
};
Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<Override>& overrides, const ScenarioChecks& checks);

/// Whether a scenario key (dotted, as --set writes it) cannot change the reachability check
/// (check_trajectory): masses, gravity, friction, actuators, sensors, controller keys.
bool key_keeps_reachability(const std::string& key);

/// The reachability part of validate_scenario: check_trajectory on the model, and on the
/// plant's robot too when its lengths or elbows differ from the model's (masses, gravity and
/// friction do not move the workspace). Returns the points evaluated; throws InputError.
std::int64_t check_scenario_trajectory(const Scenario& scenario,
                                       std::int64_t max_checks = kMaxTrajectoryChecks);

/// Checks a scenario as a whole: model, controller, simulation options against the trajectory,
/// and the trajectory (and initial position) reachable and clear of singularities at every
/// sample time. Throws InputError naming the first failure (time and point for the trajectory).
void validate_scenario(const Scenario& scenario);
/// validate_scenario without check_trajectory when !check_reachability, else with at most
/// max_trajectory_checks points.
void validate_scenario(const Scenario& scenario, bool check_reachability,
                       std::int64_t max_trajectory_checks = kMaxTrajectoryChecks);

/// One paragraph on how the simulated robot differs from the controller's model: the [plant]
/// keys that differ from [robot], the friction, the actuators' lag and delay, the sensors;
/// empty when the plant is the model with exact sensing.
std::string describe_real_robot(const Scenario& scenario);

/// The scenario as understood, defaults filled in, in the layout of the TOML file.
nlohmann::json scenario_to_json(const Scenario& scenario);

/// The scenario as TOML text that parse_scenario reads back to the same scenario: the keys of
/// scenario_to_json (every default written out, numbers in the shortest form that reads back to
/// the same double), in the order [robot], [actuators], [plant] (with [plant.friction],
/// [plant.actuators]), [trajectory], [controller], [simulation], [sensors], [uncertainty]
/// (each key a sub-table). No comments.
std::string scenario_to_toml(const Scenario& scenario);

}  // namespace cpmsim
