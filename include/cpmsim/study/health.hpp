#pragma once
/// \file health.hpp
/// Whether a run's numbers mean what they say. A run is **healthy** when none of these holds:
/// - `stopped`: it did not reach its end (a safety status);
/// - `saturation`: more than kHealthSaturatedShare of its samples after settle_time have an
///   actuator at max_force (the metrics then describe the force limit, not the law);
/// - `limit_cycle`: the applied force jumps, on average over consecutive samples after
///   settle_time, by more than kHealthForceStepShare of max_force (of the run's peak force when
///   max_force is unlimited) on some actuator: the loop oscillates sample to sample (encoder
///   noise through a difference velocity moves it by a fraction of a newton);
/// - `estimates_at_bound`: the adaptive law ends with an estimate on its projection box (held
///   there, not learnt): on an upper bound, or on a lower bound other than 0 (a friction
///   estimate at 0 is physical: an axis that does not move cannot learn it);
/// - `unstable`: the frozen-time linear analysis (analysis/stability.hpp, kHealthPoints
///   points) finds the loop unstable with its own gains;
/// - `low_margin`: ... or unstable with every gain times kHealthGainMargin.
/// A run meets a spec only when it is healthy: the studies (montecarlo, sweep, compare, tune)
/// count healthy runs meeting the spec and report the others apart.

#include <string>
#include <vector>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

inline constexpr double kHealthSaturatedShare = 0.01;
inline constexpr double kHealthForceStepShare = 0.05;
inline constexpr double kHealthGainMargin = 1.5;
inline constexpr int kHealthPoints = 10;

struct Health {
  std::vector<std::string> violations;  ///< the names above, in that order
  std::vector<std::string> details;     ///< one sentence a violation, with its figures
  bool healthy() const { return violations.empty(); }
  /// The violations joined by "+" ("saturation+limit_cycle"), "healthy" when none.
  std::string label() const;
};

/// The stability part of the verdict (unstable, low_margin) for the scenario's loop: the first
/// violation found, or empty. Throws InputError as analyze_stability.
std::vector<std::string> stability_violations(const Scenario& scenario, std::string* detail);

/// The verdict on a run of `scenario`: its status and metrics, the law's final state (the
/// adaptive law's estimates: the trace's last sample; empty for other laws) and, when
/// `stability` is given, its stability_violations. Never throws.
Health assess_health(const Scenario& scenario, const SimulationStatus& status,
                     const Metrics& metrics, const std::vector<double>& final_state,
                     const std::vector<std::string>* stability = nullptr,
                     const std::string* stability_detail = nullptr);
/// The same for a whole result (the final state from its trace), the stability analysed here.
Health assess_health(const Scenario& scenario, const SimulationResult& result);

}  // namespace cpmsim
