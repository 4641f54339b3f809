#pragma once
/// \file stability.hpp
/// The frozen-time stability analysis (analysis/stability.hpp) of a scenario's run: the plant's
/// robot ([plant] over [robot]) with its sliders' viscous friction, the controller's law on its
/// model ([robot]), the trajectory, the run's timing, sensing and the plant's actuators.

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

}  // namespace cpmsim
