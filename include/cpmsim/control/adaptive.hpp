#pragma once
/// \file adaptive.hpp
/// Adaptive computed torque of Slotine and Li ("On the adaptive control of robot manipulators",
/// IJRR 6(3), 1987; Slotine & Li, Applied Nonlinear Control, 1991, Section 9.2), `[controller]
/// type = "adaptive"`, on the regressor of identification/regressor.hpp:
///
///   e = q_d - q,   s = e' + Lambda e,   q_r' = q_d' + Lambda e,   q_r'' = q_d'' + Lambda e'
///   F = Y(q, q', q_r', q_r'') theta_hat + K_D s
///   theta_hat' = P Y^T s                          (then projected, below)
///
/// with theta = (A, B, C, E, f_v x3, F_C x3) and Y theta = M(q) q_r'' + G(q, q') q_r' + K(q)
/// + f_v q' + F_C sign(q'). Lambda, K_D and P are diagonal and positive.
///
/// Signs, in our convention (s > 0 where the robot lags behind the reference). s = q_r' - q',
/// so s' = q_r'' - q''. The plant obeys M q'' + G q' + K + F_f = F; subtracting Y theta (the
/// same terms on q_r) gives, with theta~ = theta_hat - theta,
///   M s' = -(G + K_D) s - Y theta~.
/// For V = 1/2 s^T M s + 1/2 theta~^T P^-1 theta~ (theta' = 0),
///   V' = 1/2 s^T (M' - 2G) s - s^T K_D s - s^T Y theta~ + theta~^T P^-1 theta_hat'.
/// M' - 2G is skew-symmetric for this model (M = 2A I + 2B Gamma^T Gamma, G = 2B Gamma^T
/// Gamma': M' - 2G = 2B (Gamma'^T Gamma - Gamma^T Gamma')), so the first term is zero, and the
/// update theta_hat' = +P Y^T s cancels the third: V' = -s^T K_D s <= 0. (Slotine and Li write
/// s = q' - q_r' and F = Y theta_hat - K_D s, theta_hat' = -P Y^T s: the same law.) s -> 0,
/// hence e -> 0 (e' + Lambda e = s is a stable first-order filter), for any initial estimate;
/// the estimates converge to the plant's only on a persistently exciting motion.
///
/// Projection (keeps the model physical, and the estimates bounded whatever disturbs them): each
/// estimate stays in a box [lower_j, upper_j]; at a bound, a derivative pointing out of the box
/// is set to zero, and a state set from outside (the loop's integration) is clamped into it.
/// With P diagonal this is the projection in the metric of P^-1, so V' <= -s^T K_D s still
/// holds. A, B and the friction must stay > 0 and >= 0: the bounds of A and B must be > 0
/// (M = 2A I + 2B Gamma^T Gamma is then positive definite), those of the friction >= 0. C and E
/// take any sign (a gravity of any direction); their default box is wide.
///
/// Dead zone (optional, `dead_zone` = delta [m/s], default 0 = none): theta_hat' is multiplied by
/// max(0, 1 - delta / |s|), zero while |s| <= delta and continuous in s, so that noise and the
/// unmodelled (the plant's friction is tanh, not sign; sampling) do not make the estimates
/// drift where the tracking is already within delta.
///
/// Defaults (a scenario that names only the type): Lambda = 25 1/s, K_D = 250 N s/m on every
/// axis (the equivalent PD has Kp = K_D Lambda = 6250 N/m, Kd = 250 N s/m; on the paper's circle
/// the force at t = 0, with e'(0) = 0.275 m/s, stays within the 120 N limit); theta_hat(0) = the
/// controller's model ([robot]: base_parameters(model), its friction viscous, coulomb included,
/// 0 unless [robot] sets them). With the scales
///   sigma = (A0, B0, link_moment g, 2 A0 g, 2 A0 (5 1/s) x3, 0.2 A0 g x3)
/// (A0, B0 the model's, g = |gravity| or 9.81 m/s^2 without gravity; for the paper's robot
/// about 1.89 kg, 0.122 kg m^2, 6.35 N m, 37.1 N, 18.9 N s/m and 3.7 N), the gain is
///   P_j = sigma_j^2 / epsilon_j,  epsilon = 1 J for A and B, 0.02 J for C, E and the friction:
/// in V a relative error of 1 on parameter j weighs epsilon_j / 2, as much as the kinetic term
/// 1/2 s^T M s at |s| of about 0.5 m/s (A, B) or 0.07 m/s (the others); smaller epsilon adapts
/// faster. A and B adapt 50 times slower: they are excited by q_r'', which during a start-up
/// transient is dominated by Lambda e' (6.9 m/s^2 at t = 0 on the paper's circle, 16 times the
/// circle's own acceleration), and with epsilon = 0.02 J A_hat ran from 1.9 to 5.5 kg in the
/// first 0.1 s there. The box: A, B in [0.1, 10] times the model's; C, E in [-10, 10] sigma;
/// friction in [0, 100 sigma].
///
/// Everything here is allocation- and exception-free after construction.

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// epsilon of the default gains P_j = sigma_j^2 / epsilon of C, E and the friction [J].
inline constexpr double kAdaptationEnergy = 0.02;
/// epsilon of the default gains of A and B [J].
inline constexpr double kInertiaAdaptationEnergy = 1.0;

/// The adaptive law's settings with every default filled in.
struct AdaptiveSettings {
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  ///< Lambda [1/s]
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();      ///< K_D [N s/m]
  BaseParameters gain = BaseParameters::Zero();      ///< P [unit_j^2 / J]
  BaseParameters initial = BaseParameters::Zero();   ///< theta_hat(0)
  BaseParameters lower = BaseParameters::Zero();     ///< projection box
  BaseParameters upper = BaseParameters::Zero();
  double dead_zone = 0.0;  ///< [m/s]
};

/// The scales sigma_j of the parameters of a model (see above) [units of theta].
BaseParameters adaptive_parameter_scales(const Model& model);

/// The settings of params (type adaptive) on the controller's model, defaults filled in. Throws
/// InputError naming the key (controller.lower_bounds[0], ...) when the box is not physical
/// (A, B bounds <= 0, friction bounds < 0, lower > upper) or the initial estimate lies outside.
AdaptiveSettings adaptive_settings(const Model& model, const ControllerParams& params);

/// The checks of params.lambda and params.adaptive that need no model (validate() calls it):
/// lambda > 0, gains >= 0, every value finite, dead_zone >= 0. Throws InputError.
void validate_adaptive(const ControllerParams& params);

/// "A_hat", "B_hat", "C_hat", "E_hat", "fv_x_hat", ..., "FC_z_hat" for j in [0, 10).
const char* estimate_name(int j);

/// The Slotine-Li law on the controller's model. Its internal state is theta_hat (10 entries),
/// integrated by the loop (ControlLaw).
class alignas(64) AdaptiveController final : public ControlLaw {
 public:
  /// Resolves and validates the settings (throws InputError).
  AdaptiveController(const Model& model, const ControllerParams& params);

  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* model_terms,
                        Eigen::Vector3d& requested) override;
  const Model* model() const override { return &model_; }
  void reset() override;

  int state_size() const override { return kNumBaseParameters; }
  const char* state_name(int i) const override { return estimate_name(i); }
  void get_state(LawState& x) const override { x.head<kNumBaseParameters>() = theta_; }
  /// Clamps into the box [lower, upper].
  void set_state(const LawState& x) override;
  void state_derivative(LawState& xdot) const override {
    xdot.head<kNumBaseParameters>() = theta_dot_;
  }

  /// theta_hat now.
  const BaseParameters& estimates() const { return theta_; }
  const AdaptiveSettings& settings() const { return settings_; }
  /// s = e' + Lambda e at the last compute() [m/s].
  const Eigen::Vector3d& sliding_variable() const { return s_; }

 private:
  Model model_;
  AdaptiveSettings settings_;
  BaseParameters theta_ = BaseParameters::Zero();
  BaseParameters theta_dot_ = BaseParameters::Zero();
  Eigen::Vector3d s_ = Eigen::Vector3d::Zero();
  KinematicsData kin_;
  Regressor Y_ = Regressor::Zero();
};

}  // namespace cpmsim
