#pragma once
/// \file scenario.hpp
/// Scenario files (TOML): robot, actuators, trajectory, controller and simulation settings.
/// Every key is optional with the paper's value as default; unknown keys, wrong types and
/// invalid values are rejected with an InputError naming file:line:col, the key, the value and
/// what was expected.

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"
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
};

/// Reads and validates a scenario file (see parse_scenario). Throws InputError.
Scenario load_scenario(const std::filesystem::path& path);

/// Parses TOML text; `source` names it in messages. Validates every value, then the whole
/// scenario (validate_scenario). Throws InputError located at the key the text sets that is at
/// fault: a missing key at its table; a sample_rate whose period does not fit the run at
/// simulation.sample_rate; a trajectory that the robot's lengths cannot reach, at the length
/// (out of scale with D, e.g. mm for m) or lengths set.
Scenario parse_scenario(std::string_view text, const std::string& source);

/// Checks a scenario as a whole: model, controller, simulation options against the trajectory,
/// and the trajectory (and initial position) reachable and clear of singularities at every
/// sample time. Throws InputError naming the first failure (time and point for the trajectory).
void validate_scenario(const Scenario& scenario);

/// The scenario as understood, defaults filled in, in the layout of the TOML file.
nlohmann::json scenario_to_json(const Scenario& scenario);

}  // namespace cpmsim
