#pragma once
/// \file controller.hpp
/// The four controllers of the paper's Section 4 (eq. 40-43), with e = q_d - q,
/// e_dot = q_d_dot - q_dot and diagonal gains, each actuator force saturated at +-max_force after
/// the control law (Section 5.3).

#include <array>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

enum class ControllerType {
  pd,               ///< eq. 40: F = Kp e + Kd e_dot
  pd_gravity,       ///< eq. 41: F = Kp e + Kd e_dot + K(q_d)
  pd_feedforward,   ///< eq. 42: F = M(q_d) q_d_ddot + G(q_d, q_d_dot) q_d_dot + K(q_d) + Kp e + Kd e_dot
  computed_torque,  ///< eq. 43: F = M(q) (q_d_ddot + Kd e_dot + Kp e) + G(q, q_dot) q_dot + K(q)
};

/// All four, in the paper's order.
inline constexpr std::array<ControllerType, 4> kAllControllers{
    ControllerType::pd, ControllerType::pd_gravity, ControllerType::pd_feedforward,
    ControllerType::computed_torque};

/// "pd", "pd_gravity", "pd_feedforward", "computed_torque".
const char* controller_name(ControllerType type);
/// Inverse of controller_name; std::nullopt for an unknown name.
std::optional<ControllerType> controller_from_name(std::string_view name);

/// Controller settings. Gains per axis (x, y, z); units N/m and N s/m for the PD family, 1/s^2
/// and 1/s for computed torque (its gains act on accelerations).
struct ControllerParams {
  ControllerType type = ControllerType::computed_torque;
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(2550.25);
  Eigen::Vector3d kd = Eigen::Vector3d::Constant(101.0);
  double max_force = 120.0;  ///< [N] per actuator; +inf disables saturation
};

/// Throws InputError for negative or non-finite gains or a non-positive max_force.
void validate(const ControllerParams& params);

/// Outcome of one controller evaluation.
enum class ControlStatus {
  ok,
  non_finite_input,    ///< q, q_dot or the reference had a NaN or inf: safe command (zero force)
  model_unreachable,   ///< the model could not be evaluated at q or q_d: safe command
  non_finite_output,   ///< the law produced a NaN or inf: safe command
};

/// One evaluation: the saturated force that is applied and what the law asked for.
struct ControlOutput {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();      ///< applied, |F_i| <= max_force [N]
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();  ///< before saturation [N]
  std::array<bool, 3> saturated{false, false, false};
  ControlStatus status = ControlStatus::ok;

  bool any_saturated() const { return saturated[0] || saturated[1] || saturated[2]; }
};

/// A controller with its own work data (allocated once). compute() never throws or allocates.
class alignas(64) Controller {
 public:
  /// Validates params (throws InputError). The model must outlive the controller.
  Controller(const Model& model, const ControllerParams& params);

  /// F for measured (q, q_dot) and reference ref. When the caller has already evaluated the
  /// dynamics of the same model at (q, q_dot), it may pass them as at_state (computed torque
  /// uses them instead of evaluating the model again).
  const ControlOutput& compute(const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                               const Eigen::Vector3d& qd,
                               const DynamicsTerms* at_state = nullptr);

  const ControllerParams& params() const { return params_; }
  const ControlOutput& last() const { return out_; }

 private:
  // Evaluates the model at the reference into ref_data_ (K only, or all terms with q_d_dot),
  // unless the last call was for the same reference. False if q_d is unreachable.
  bool reference_model(const TrajectoryPoint& ref, bool with_velocity);

  const Model* model_;
  ControllerParams params_;
  DynamicsData ref_data_;    // model at the reference (gravity / feedforward)
  Eigen::Vector3d ref_q_ = Eigen::Vector3d::Zero();   // the reference ref_data_ belongs to
  Eigen::Vector3d ref_qd_ = Eigen::Vector3d::Zero();
  bool ref_valid_ = false;
  DynamicsData state_data_;  // model at the measured state (computed torque)
  ControlOutput out_;
};

}  // namespace cpmsim
