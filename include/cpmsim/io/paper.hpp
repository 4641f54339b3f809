#pragma once
/// \file paper.hpp
/// The paper's Table 3 as data (its gains, its RSMEs and the error bounds of Section 5.4) and its
/// Section 5 experiment as a scenario: what the scenario reader's defaults come from. The run of
/// the table is study/paper.hpp's.

#include <array>
#include <optional>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"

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

}  // namespace cpmsim
