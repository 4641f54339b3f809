#pragma once
/// \file controller.hpp
/// Control laws: the interface of the closed loop (ControlLaw) and the four controllers of the
/// paper's Section 4 (eq. 40-43), with e = q_d - q, e_dot = q_d_dot - q_dot and diagonal gains.
/// The force limit of Section 5.3 is applied by the loop's actuator stage, after the law.

#include <array>
#include <memory>
#include <string>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

struct AnfisFeedforward;  // control/anfis.hpp

enum class ControllerType {
  pd,               ///< eq. 40: F = Kp e + Kd e_dot
  pd_gravity,       ///< eq. 41: F = Kp e + Kd e_dot + K(q_d)
  pd_feedforward,   ///< eq. 42: F = M(q_d) q_d_ddot + G(q_d, q_d_dot) q_d_dot + K(q_d) + Kp e + Kd e_dot
  computed_torque,  ///< eq. 43: F = M(q) (q_d_ddot + Kd e_dot + Kp e) + G(q, q_dot) q_dot + K(q)
  anfis_pd,         ///< F = ANFIS_i(q_d, q_d', q_d'') + Kp e + Kd e_dot (control/anfis.hpp)
};

/// All four, in the paper's order.
inline constexpr std::array<ControllerType, 4> kAllControllers{
    ControllerType::pd, ControllerType::pd_gravity, ControllerType::pd_feedforward,
    ControllerType::computed_torque};

/// "pd", "pd_gravity", "pd_feedforward", "computed_torque", "anfis_pd".
const char* controller_name(ControllerType type);
/// Inverse of controller_name; std::nullopt for an unknown name.
std::optional<ControllerType> controller_from_name(std::string_view name);

/// The slider velocity at which friction compensation evaluates the model's friction.
enum class FrictionVelocity {
  desired,   ///< q_d': a feedforward, smooth and free of sensor noise (the default)
  measured,  ///< q' as the law receives it: cancels the plant's friction exactly if the model is right
};

/// "desired" or "measured".
const char* friction_velocity_name(FrictionVelocity v);
/// Inverse of friction_velocity_name; std::nullopt for an unknown name.
std::optional<FrictionVelocity> friction_velocity_from_name(std::string_view name);

/// Controller settings. Gains per axis (x, y, z); units N/m and N s/m for the PD family, 1/s^2
/// and 1/s for computed torque (its gains act on accelerations). The actuators' force limit is
/// the plant's (ActuatorParams, plant/actuators.hpp): the loop saturates what a law requests.
///
/// Friction compensation (friction_compensation = true) adds the model's slider friction
/// (RobotParams::viscous, coulomb) to any of the four laws:
///   F += f_v v + F_C tanh(v / v_eps),   v = q_d' (desired) or q' (measured), per slider,
/// with v_eps = friction_smoothing: the tanh is a smooth sign, so the force passes from -F_C to
/// +F_C over about 2 v_eps around a reversal instead of jumping (no chattering on a noisy
/// measured velocity). The default 1e-3 m/s is the plant's own smoothing v_C = v_brk / 10 at its
/// default v_brk = 0.01 m/s (plant/friction.hpp): with measured velocity, equal friction and
/// equal smoothing, the compensation cancels the plant's Stribeck-free friction exactly.
struct ControllerParams {
  ControllerType type = ControllerType::computed_torque;
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(2550.25);
  Eigen::Vector3d kd = Eigen::Vector3d::Constant(101.0);
  bool friction_compensation = false;  ///< add the model's friction (above)
  FrictionVelocity friction_velocity = FrictionVelocity::desired;
  double friction_smoothing = 1e-3;  ///< v_eps of tanh(v / v_eps) [m/s], > 0
  /// anfis_pd only: the model file (cpmsim train-anfis; a scenario's relative path is resolved
  /// against the scenario's directory) and the networks read from it.
  std::string anfis_model;
  std::shared_ptr<const AnfisFeedforward> anfis;
};

/// Throws InputError for negative or non-finite gains, a friction_smoothing that is not a
/// finite number > 0, and for anfis_pd without networks (key controller.anfis_model).
void validate(const ControllerParams& params);

/// Outcome of one controller evaluation.
enum class ControlStatus {
  ok,
  non_finite_input,    ///< q, q_dot or the reference had a NaN or inf: safe command (zero force)
  model_unreachable,   ///< the model could not be evaluated at q or q_d: safe command
  non_finite_output,   ///< the law produced a NaN or inf: safe command
};

/// A control law of the closed loop (sim/simulation.hpp): the force it requests for the measured
/// state and the reference, before the actuators' saturation. Derive from it to plug your own
/// law into the loop (examples/02_custom_control_law.cpp). compute() is called at every control
/// evaluation of the run: it must not throw or allocate; a status other than ok stops the run
/// with the loop's safe command (no force).
class ControlLaw {
 public:
  virtual ~ControlLaw() = default;

  /// The force requested at time t [s] for the measured position q [m] and velocity qd [m/s]
  /// and the reference ref, into `requested` [N]. model_terms: the terms M, G q_dot, K of this
  /// law's model() at (q, q_dot) when the loop has them already (the plant integrates the same
  /// model), else nullptr.
  virtual ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                                const Eigen::Vector3d& qd, const DynamicsTerms* model_terms,
                                Eigen::Vector3d& requested) = 0;

  /// The model the law was designed on, or nullptr (a law that uses none). When it equals the
  /// plant's model, the loop passes the plant's terms as model_terms.
  virtual const Model* model() const { return nullptr; }

  /// Called by the loop when a run starts: forget any state of a previous run.
  virtual void reset() {}
};

/// The four laws of the paper (eq. 40-43) on the controller's own model, the nominal robot,
/// which may differ from the plant's. Work data allocated once; compute() never throws or
/// allocates.
class alignas(64) Controller final : public ControlLaw {
 public:
  /// Validates params (throws InputError). The controller keeps its own copy of the model.
  Controller(const Model& model, const ControllerParams& params);

  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* model_terms,
                        Eigen::Vector3d& requested) override;
  const Model* model() const override { return &model_; }
  void reset() override { ref_valid_ = false; }

  const ControllerParams& params() const { return params_; }

 private:
  // Evaluates the model at the reference into ref_data_ (K only, or all terms with q_d_dot),
  // unless the last call was for the same reference. False if q_d is unreachable.
  bool reference_model(const TrajectoryPoint& ref, bool with_velocity);

  // Adds the model's friction at the chosen velocity to `requested` (friction_compensation).
  void add_friction(const TrajectoryPoint& ref, const Eigen::Vector3d& qd,
                    Eigen::Vector3d& requested) const;

  Model model_;
  ControllerParams params_;
  DynamicsData ref_data_;    // model at the reference (gravity / feedforward)
  Eigen::Vector3d ref_q_ = Eigen::Vector3d::Zero();   // the reference ref_data_ belongs to
  Eigen::Vector3d ref_qd_ = Eigen::Vector3d::Zero();
  bool ref_valid_ = false;
  DynamicsData state_data_;  // model at the measured state (computed torque)
};

/// The control law that params.type names, designed on `model` (the controller's model): the
/// paper's four are a Controller, anfis_pd an AnfisPdLaw. Validates params (throws InputError naming the key). Every
/// place that runs a scenario's controller builds it here.
std::unique_ptr<ControlLaw> make_control_law(const Model& model, const ControllerParams& params);

}  // namespace cpmsim
