#pragma once
/// \file sliding_mode.hpp
/// Sliding mode, or robust computed torque (Slotine & Li, Applied Nonlinear Control, 1991,
/// Sections 7.1-7.2 and 9.1), `[controller] type = "sliding_mode"`: computed torque on the
/// nominal model (the controller's [robot]) along the reference velocity q_r, plus a robust term
/// for a stated bound on the model's error,
///
///   e = q_d - q,   s = e' + Lambda e,   q_r' = q_d' + Lambda e,   q_r'' = q_d'' + Lambda e'
///   F = M^(q) q_r'' + G^(q, q') q_r' + K^(q) + K_D s + k sat(s / phi),   k = rho + eta
///
/// per axis (sat(x) = x clamped to [-1, 1]; phi = 0: sign(s), the pure sliding mode). The
/// model's part is Y(q, q', q_r', q_r'') theta_model (identification/regressor.hpp), which holds
/// the model's slider friction F_f^ = f_v q' + F_C sign(q') at the measured velocity: [robot]'s
/// viscous and coulomb (0 unless the scenario gives them), as the adaptive law starts from.
///
/// The bound: with d = (M - M^) q_r'' + (G - G^) q_r' + (K - K^) + F_f - F_f^ (the plant's
/// friction less the model's),
/// the force the model misses, the closed loop is M s' = -(G + K_D) s - k sat(s / phi) + d. With
/// |d_i| <= rho_i, outside the boundary layer (|s_i| > phi_i) the robust term overcomes d_i by
/// eta_i, so that V = 1/2 s^T M s (M' - 2G skew-symmetric) decreases by at least
/// sum eta_i |s_i| there, and s reaches the layer in finite time. Inside it the law is linear,
/// s = (K_D + k / phi)^-1 (d - M s' - G s) per axis, so |s_i| stays below phi_i as long as
/// |d_i + (M s' + G s)_i| <= rho_i + eta_i: the boundary-layer prediction |s_i| <= phi_i, hence
/// (e' + Lambda e = s, a first-order filter of unit gain 1 / Lambda) |e_i| <= phi_i / Lambda_i
/// once the initial error has decayed. The layer trades this precision for a smooth force: with
/// phi -> 0 a sampled controller switches k on and off at every tick (chattering,
/// sim/chattering.hpp).
///
/// Defaults (a scenario that names only the type): Lambda = 25 1/s, K_D = 100 N s/m,
/// rho = E0 / 2 (half the model's weight 2 A0 |g|: 18.6 N on the paper's robot; g = 9.81 m/s^2
/// for a model without gravity), eta = 1 N, phi = 0.02 m/s (|e| <= 0.8 mm guaranteed; inside the
/// layer the law acts as a PD of Kd = K_D + k / phi, 1080 N s/m, and Kp = Lambda Kd).
/// Allocation- and exception-free after construction.

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// The sliding-mode law's settings with every default filled in.
struct SlidingModeSettings {
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  ///< Lambda [1/s]
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();      ///< K_D [N s/m]
  Eigen::Vector3d rho = Eigen::Vector3d::Zero();     ///< bound on the model's error [N]
  Eigen::Vector3d eta = Eigen::Vector3d::Zero();     ///< reaching margin [N]
  Eigen::Vector3d phi = Eigen::Vector3d::Zero();     ///< boundary layer [m/s]
};

/// The settings of params (type sliding_mode) on the controller's model, defaults filled in.
SlidingModeSettings sliding_mode_settings(const Model& model, const ControllerParams& params);

/// The checks validate() makes: lambda > 0, rho, eta, phi >= 0, all finite. Throws InputError
/// naming the key (controller.phi[2], ...).
void validate_sliding_mode(const ControllerParams& params);

class alignas(64) SlidingModeController final : public ControlLaw {
 public:
  /// Validates params (throws InputError).
  SlidingModeController(const Model& model, const ControllerParams& params);

  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* model_terms,
                        Eigen::Vector3d& requested) override;
  const Model* model() const override { return &model_; }

  const SlidingModeSettings& settings() const { return settings_; }
  /// s = e' + Lambda e at the last compute() [m/s].
  const Eigen::Vector3d& sliding_variable() const { return s_; }

 private:
  Model model_;
  SlidingModeSettings settings_;
  BaseParameters theta_ = BaseParameters::Zero();  // the model's, with its friction
  Eigen::Vector3d k_ = Eigen::Vector3d::Zero();    // rho + eta
  Eigen::Vector3d s_ = Eigen::Vector3d::Zero();
  KinematicsData kin_;
  Regressor Y_ = Regressor::Zero();
};

}  // namespace cpmsim
