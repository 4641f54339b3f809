#pragma once
/// \file stability.hpp
/// The frozen-time stability analysis (analysis/stability.hpp) of a scenario's run: the plant's
/// robot ([plant] over [robot]) with its sliders' viscous friction, the controller's law on its
/// model ([robot]), the trajectory, the run's timing, sensing and the plant's actuators.

#include <string>
#include <vector>

#include "cpmsim/analysis/stability.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

/// What the analysis of the scenario's run linearises.
StabilityProblem stability_problem(const Scenario& scenario);

/// analyze_stability of the scenario's run. Throws InputError.
inline StabilityReport analyze_stability(const Scenario& scenario,
                                         const StabilityOptions& options = {}) {
  return analyze_stability(stability_problem(scenario), options);
}

/// What the analysis of this scenario leaves out, and a small margin: the MuJoCo plant's rod
/// link 2 (the lumped model is linearised), the plant's Coulomb and Stribeck friction, encoder
/// quantisation and noise, a gain margin below kLowGainMargin on a stable loop.
std::vector<std::string> stability_warnings(const Scenario& scenario, const StabilityReport& report);

/// A stable loop whose gains cannot grow by this factor is flagged (stability_warnings).
inline constexpr double kLowGainMargin = 1.5;

}  // namespace cpmsim
