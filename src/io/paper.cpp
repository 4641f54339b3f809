#include "cpmsim/io/paper.hpp"

namespace cpmsim {

const std::array<PaperTable3Row, 4>& paper_table3() {
  // Table 3 of the paper (Kp, Kd, position RSME [m], velocity RSME [m/s]) and the error bounds
  // of Section 5.4.
  static const std::array<PaperTable3Row, 4> rows{{
      {ControllerType::pd, 12691.0, 436.0, 0.0027, 0.0223, 3e-3},
      {ControllerType::pd_gravity, 8507.0, 436.0, 3.4804e-4, 0.021, 3e-4},
      {ControllerType::pd_feedforward, 7053.0, 436.0, 3.0256e-4, 0.0182, 1e-5},
      {ControllerType::computed_torque, 2550.25, 101.0, 2.3469e-4, 0.0161, std::nullopt},
  }};
  return rows;
}

const PaperTable3Row& paper_table3_row(ControllerType type) {
  for (const PaperTable3Row& r : paper_table3()) {
    if (r.type == type) return r;
  }
  return paper_table3().back();
}

Scenario paper_scenario(ControllerType type) {
  Scenario sc;
  sc.source = "<paper: Section 5>";
  sc.trajectory = CircleTrajectory{};
  const PaperTable3Row& row = paper_table3_row(type);
  sc.controller.type = type;
  sc.controller.kp = Eigen::Vector3d::Constant(row.kp);
  sc.controller.kd = Eigen::Vector3d::Constant(row.kd);
  sc.actuators.max_force = 120.0;
  return sc;
}

}  // namespace cpmsim
