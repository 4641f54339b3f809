#pragma once
/// \file paper.hpp
/// The paper's experiment (Section 5) and its Table 3: the circle at the default robot, the four
/// controllers with the paper's gains, and the published RSMEs for comparison.

#include <array>
#include <optional>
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

}  // namespace cpmsim
