#pragma once
/// \file controller.hpp
/// Control laws: the interface of the closed loop (ControlLaw) and the four controllers of the
/// paper's Section 4 (eq. 40-43), with e = q_d - q, e_dot = q_d_dot - q_dot and diagonal gains.
/// The force limit of Section 5.3 is applied by the loop's actuator stage, after the law.
/// Beyond the paper: adaptive computed torque (Slotine-Li, control/adaptive.hpp) and sliding
/// mode (control/sliding_mode.hpp), built by the same factory, make_control_law.

#include <array>
#include <memory>
#include <string>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/identification/regressor.hpp"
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
  adaptive,         ///< Slotine-Li: F = Y(q, q', q_r', q_r'') theta_hat + K_D s (adaptive.hpp)
  sliding_mode,     ///< computed torque on q_r plus K_D s + k sat(s / phi) (sliding_mode.hpp)
};

/// The paper's four (kAllControllers); the studies that tune Kp and Kd take only these.
bool is_paper_controller(ControllerType type);

/// All four of the paper, in its order (Table 3 and the tuning iterate these).
inline constexpr std::array<ControllerType, 4> kAllControllers{
    ControllerType::pd, ControllerType::pd_gravity, ControllerType::pd_feedforward,
    ControllerType::computed_torque};

/// "pd", "pd_gravity", "pd_feedforward", "computed_torque", "adaptive", "sliding_mode", "anfis_pd".
const char* controller_name(ControllerType type);
/// Inverse of controller_name; std::nullopt for an unknown name.
std::optional<ControllerType> controller_from_name(std::string_view name);

/// The keys a scenario's [controller] table may hold for this law (the scenario reader rejects
/// any other): the paper's four and anfis_pd type, kp, kd, friction_compensation,
/// friction_velocity, friction_smoothing, anfis_model; adaptive type, lambda, kd, gain,
/// initial_estimates, lower_bounds, upper_bounds, dead_zone; sliding_mode type, lambda, kd, rho,
/// eta, phi. An override of controller.type drops the document's keys the new law does not
/// accept (io/overrides.hpp).
const std::vector<std::string_view>& controller_keys(ControllerType type);
/// Whether `key` (of [controller]) is one of a law's gains, kp, kd or lambda: values tuned for
/// one law, which an override of controller.type does not carry over to another.
bool is_controller_gain_key(std::string_view key);

/// The slider velocity at which friction compensation evaluates the model's friction.
enum class FrictionVelocity {
  desired,   ///< q_d': a feedforward, smooth and free of sensor noise (the default)
  measured,  ///< q' as the law receives it: cancels the plant's friction exactly if the model is right
};

/// "desired" or "measured".
const char* friction_velocity_name(FrictionVelocity v);
/// Inverse of friction_velocity_name; std::nullopt for an unknown name.
std::optional<FrictionVelocity> friction_velocity_from_name(std::string_view name);

/// Settings of the adaptive law beyond lambda and kd (control/adaptive.hpp, where the defaults of
/// the unset ones are defined: they follow from the controller's model). Vectors over theta =
/// (A, B, C, E, f_v x3, F_C x3), identification/regressor.hpp.
struct AdaptiveParams {
  std::optional<BaseParameters> gain;     ///< P, the adaptation gain's diagonal (0: not adapted)
  std::optional<BaseParameters> initial;  ///< theta_hat(0); default: the model's theta
  std::optional<BaseParameters> lower;    ///< projection box, lower bounds
  std::optional<BaseParameters> upper;    ///< projection box, upper bounds
  double dead_zone = 0.0;                 ///< no adaptation while |s| <= this [m/s]
};

/// Settings of the sliding-mode law beyond lambda and kd (control/sliding_mode.hpp).
struct SlidingModeParams {
  /// Bound on the model's error force per axis, rho [N] (default: half the model's weight E).
  std::optional<Eigen::Vector3d> rho;
  Eigen::Vector3d eta = Eigen::Vector3d::Constant(1.0);   ///< reaching margin [N]
  Eigen::Vector3d phi = Eigen::Vector3d::Constant(0.02);  ///< boundary layer [m/s]; 0: sign(s)
};

/// Controller settings. Gains per axis (x, y, z); units N/m and N s/m for the PD family, 1/s^2
/// and 1/s for computed torque (its gains act on accelerations). For adaptive and sliding_mode,
/// kd is K_D [N s/m] on s = e_dot + lambda e, lambda [1/s], and kp is not read by the law: the
/// scenario reader sets it to lambda kd, the law's equivalent position gain [N/m] (F holds
/// K_D e_dot + K_D lambda e), for reports and warnings. The actuators' force limit is the
/// plant's (ActuatorParams, plant/actuators.hpp): the loop saturates what a law requests.
///
/// Friction compensation (friction_compensation = true) adds the model's slider friction
/// (RobotParams::viscous, coulomb) to any of the four laws:
///   F += f_v v + F_C tanh(v / v_eps),   v = q_d' (desired) or q' (measured), per slider,
/// with v_eps = friction_smoothing: the tanh is a smooth sign, so the force passes from -F_C to
/// +F_C over about 2 v_eps around a reversal instead of jumping (no chattering on a noisy
/// measured velocity). The default 1e-3 m/s is the plant's own smoothing v_C = v_brk / 10 at its
/// default v_brk = 0.01 m/s (dynamics/friction.hpp): with measured velocity, equal friction and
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
  Eigen::Vector3d lambda = Eigen::Vector3d::Constant(25.0);  ///< adaptive, sliding_mode [1/s]
  AdaptiveParams adaptive;
  SlidingModeParams sliding_mode;
};

/// Throws InputError for negative or non-finite gains, a friction_smoothing that is not a
/// finite number > 0, for anfis_pd without networks (key controller.anfis_model), and, for
/// adaptive and sliding_mode, their own settings (those that need the model are checked when
/// the law is built).
void validate(const ControllerParams& params);

/// Outcome of one controller evaluation.
enum class ControlStatus {
  ok,
  non_finite_input,    ///< q, q_dot or the reference had a NaN or inf: safe command (zero force)
  model_unreachable,   ///< the model could not be evaluated at q or q_d: safe command
  non_finite_output,   ///< the law produced a NaN or inf: safe command
};

/// Largest internal state of a law that the loop integrates (ControlLaw::state_size()).
inline constexpr int kMaxLawState = 16;
/// A law's internal state; only its first state_size() entries are used.
using LawState = Eigen::Matrix<double, kMaxLawState, 1>;

/// A control law of the closed loop (sim/simulation.hpp): the force it requests for the measured
/// state and the reference, before the actuators' saturation. Derive from it to plug your own
/// law into the loop (examples/02_custom_control_law.cpp). compute() is called at every control
/// evaluation of the run: it must not throw or allocate; a status other than ok stops the run
/// with the loop's safe command (no force).
///
/// A law with an internal state x (the adaptive law's estimates) declares its size (at most
/// kMaxLawState) and lets the loop integrate it: x is part of the state of the closed loop.
/// compute() evaluates x' at its inputs and the current x (state_derivative() returns it), and
/// never changes x itself; the loop sets x (set_state) before each evaluation that needs another
/// value. Continuous control on the analytic plant: x advances with the plant's RK4 (each stage's
/// x from the previous stage's x', weights 1/6, 1/3, 1/3, 1/6). Otherwise (sampled control, a
/// command held over the step, another plant): x advances by forward Euler over each hold,
/// x(t_k+1) = x(t_k) + (t_k+1 - t_k) x'(t_k), applied at the next evaluation. A law without a
/// state (size 0, the default) costs the loop nothing.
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

  /// Called by the loop when a run starts: forget any state of a previous run (an internal
  /// state goes back to its initial value).
  virtual void reset() {}

  /// Number of entries of the internal state, 0 to kMaxLawState (constant over a law's life).
  virtual int state_size() const { return 0; }
  /// Name of entry i (a string of static storage, a column of the trace), e.g. "A_hat".
  virtual const char* state_name(int /*i*/) const { return ""; }
  /// The internal state now, into x (first state_size() entries).
  virtual void get_state(LawState& /*x*/) const {}
  /// Sets the internal state (the law may project it onto its admissible set).
  virtual void set_state(const LawState& /*x*/) {}
  /// x' at the last compute() [units of x per second].
  virtual void state_derivative(LawState& /*xdot*/) const {}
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
