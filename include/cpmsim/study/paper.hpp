#pragma once
/// \file paper.hpp
/// The paper's experiment (Section 5) and its Table 3: the circle at the default robot, the four
/// controllers with the paper's gains, and the published RSMEs for comparison.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// One row of the paper's Table 3.
struct PaperTable3Row {
  ControllerType type;
  double kp;             ///< proportional gain (N/m, or 1/s^2 for computed torque)
  double kd;             ///< derivative gain (N s/m, or 1/s)
  double position_rsme;  ///< [m]
  double velocity_rsme;  ///< [m/s]
  /// Position-error bound for t >= 0.3 s that the paper's Kp was chosen to meet (Section 5.4);
  /// none stated for computed torque.
  std::optional<double> error_spec;
};

/// Table 3 as printed, in the paper's order.
const std::array<PaperTable3Row, 4>& paper_table3();
const PaperTable3Row& paper_table3_row(ControllerType type);

/// The Section 5 scenario with the given controller and its Table 3 gains.
Scenario paper_scenario(ControllerType type = ControllerType::computed_torque);

/// Our run of one Table 3 row.
struct Table3Result {
  PaperTable3Row paper;
  SimulationResult result;
};

/// Runs the four controllers of Table 3 on the paper's scenario with the given options and plant,
/// on `threads` threads (0: one per hardware thread); the results do not depend on the count.
std::vector<Table3Result> run_table3(const SimulationOptions& options = {}, unsigned threads = 0,
                                     const PlantSpec& plant = {});

/// Samples before this time [s] are the velocity error's transient in table3_conclusions.
inline constexpr double kTable3Transient = 0.1;

/// What the rows say against the paper's Table 3, one sentence each, derived from their
/// numbers: the order of the position RSMEs against the paper's order (worst to best), the
/// range of the position ratios, whether the velocity RSMEs are all lower, all higher or mixed
/// against the paper's and the range of their ratios, and (rows with a trace) the share of
/// sum |e_dot|^2 in the samples before kTable3Transient. Rows whose run did not complete are
/// named and left out of the comparison.
std::vector<std::string> table3_conclusions(const std::vector<Table3Result>& rows);

}  // namespace cpmsim
