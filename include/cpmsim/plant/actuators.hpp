#pragma once
/// \file actuators.hpp
/// The actuators between a control law and the plant: each slider's force limited to
/// +-max_force (the paper's 120 N, Section 5.3). The closed loop applies this stage after every
/// control evaluation and records both the requested and the applied force.

#include <array>

#include <Eigen/Core>

namespace cpmsim {

struct ActuatorParams {
  double max_force = 120.0;  ///< [N] per actuator; +inf disables saturation
};

/// Throws InputError (key actuators.max_force) unless max_force > 0 (inf allowed).
void validate(const ActuatorParams& params);

/// One evaluation of the actuator stage.
struct ActuatorOutput {
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();  ///< what the law asked for [N]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();      ///< applied, |F_i| <= max_force [N]
  std::array<bool, 3> saturated{false, false, false};

  bool any_saturated() const { return saturated[0] || saturated[1] || saturated[2]; }
};

/// Applies the limit to out.requested, filling out.force and out.saturated. Never throws.
inline void saturate(const ActuatorParams& params, ActuatorOutput& out) {
  const double fmax = params.max_force;
  for (int i = 0; i < 3; ++i) {
    const double f = out.requested[i];
    const bool sat = f > fmax || f < -fmax;
    out.saturated[static_cast<std::size_t>(i)] = sat;
    out.force[i] = sat ? (f > 0.0 ? fmax : -fmax) : f;
  }
}

}  // namespace cpmsim
