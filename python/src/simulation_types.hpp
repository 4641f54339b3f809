#pragma once
/// \file simulation_types.hpp
/// The objects behind cpmsim.Scenario and cpmsim.SimulationResult.

#include <string>

#include <nlohmann/json.hpp>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim::python {

/// A scenario with its TOML text, so that keys can be changed and the text parsed again.
struct PyScenario {
  std::string text;
  std::string source;
  Scenario scenario;
};

/// Parses and validates the text (throws InputError).
PyScenario make_scenario(std::string text, std::string source);

/// One run, shared by the Python result and every numpy view of its trace.
struct Run {
  Scenario scenario;
  PlantSpec plant;
  SimulationResult result;
  nlohmann::json json;  ///< what the CLI writes for this run
};

}  // namespace cpmsim::python
