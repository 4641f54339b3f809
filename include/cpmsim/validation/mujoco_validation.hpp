#pragma once
/// \file mujoco_validation.hpp
/// cpmsim against MuJoCo (`cpmsim validate`): our inverse dynamics (eq. 39) against MuJoCo's on
/// the open tree, our closed-loop runs beside MuJoCo's for the same controllers, how the
/// agreement depends on MuJoCo's constraint settings, step and integrator, and the pass/fail
/// thresholds. Needs a build with MuJoCo (CPMSIM_WITH_MUJOCO).

#if !defined(CPMSIM_WITH_MUJOCO)
#error "cpmsim was built without MuJoCo (CPMSIM_WITH_MUJOCO=OFF): mujoco_validation.hpp is not available"
#endif

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/plant/mujoco_plant.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/progress.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// Our inverse dynamics (eq. 39) against MuJoCo's (MujocoPlant::inverse_dynamics) at every time
/// k dt, 0 <= k dt <= duration, of a trajectory.
struct InverseDynamicsComparison {
  Link2Mass link2 = Link2Mass::lumped;
  std::size_t samples = 0;
  double peak_force = 0.0;               ///< max |F_i| of ours [N]
  double max_abs_difference = 0.0;       ///< max |F_mujoco,i - F_ours,i| [N]
  double max_relative_difference = 0.0;  ///< max_abs_difference / peak_force
  /// max over samples of |F_mujoco - F_ours|_inf / max(|F_ours|_inf, 1 N)
  double max_pointwise_relative = 0.0;
  double time_of_max = 0.0;              ///< [s]
  int actuator_of_max = 0;               ///< 0-based index; the paper's number (JSON) is + 1
  Eigen::Vector3d max_abs_per_actuator = Eigen::Vector3d::Zero();  ///< [N]
  Eigen::Vector3d peak_per_actuator = Eigen::Vector3d::Zero();     ///< max |F_i| of ours [N]
  double max_position_closure = 0.0;     ///< open_tree_position_closure over samples [m]
  double max_velocity_closure = 0.0;     ///< open_tree_velocity_closure over samples [m/s]
  /// Largest |qacc - central difference of qvel over +-h| over samples, h = 1e-4 s (the
  /// accelerations we give MuJoCo checked against the velocities) [rad/s^2 or m/s^2]
  double max_acceleration_consistency = 0.0;
  double seconds_ours = 0.0;    ///< wall time of our inverse dynamics over all samples [s]
  double seconds_mujoco = 0.0;  ///< wall time of MuJoCo's (tree state, mj_inverse, A^T) [s]
};

/// Compares the inverse dynamics along trajectory at the times k dt up to duration.
/// Throws InputError if the trajectory leaves the workspace or MuJoCo refuses the model.
InverseDynamicsComparison compare_inverse_dynamics(const Model& model,
                                                   const Trajectory& trajectory, double duration,
                                                   double dt, Link2Mass link2);

/// A closed-loop run on the MuJoCo plant (the closed loop of sim/simulation.hpp).
struct MujocoRun {
  SimulationResult result;         ///< trace, metrics and status
  double max_loop_residual = 0.0;  ///< largest loop_residual over the steps [m]
  double max_slider_mismatch = 0.0;  ///< largest slider_mismatch over the steps [m]
  double mean_solver_iterations = 0.0;
  double seconds = 0.0;            ///< wall time of the run [s]
};

/// The controller (designed on `model`) driving MuJoCo's model of `model` (its MJCF with mjcf's
/// link 2, solref, solimp and integrator; timestep = options.dt, motor limits =
/// actuators.max_force), through the closed loop. Throws InputError for invalid options or a
/// refused model.
MujocoRun run_on_mujoco(const Model& model, const Trajectory& trajectory,
                        const ControllerParams& controller, const SimulationOptions& options,
                        const ActuatorParams& actuators, const MjcfOptions& mjcf);

/// Our closed-loop run beside MuJoCo's for the same controller and options. Ours uses the
/// same zero-order hold as MuJoCo's (control_rate = 1/dt unless options set one), so that the
/// two differ by their plants and integration only. Both plants have the sliders' `friction`:
/// ours the static model of dynamics/friction.hpp, MuJoCo's set_slider_friction (joint damping
/// and frictionloss, replacing mjcf's); a Stribeck peak or LuGre throws InputError.
struct ForwardComparison {
  SimulationResult ours;
  MujocoRun mujoco;
  double max_position_difference = 0.0;  ///< max over samples |q_mujoco - q_ours| [m]
  double max_velocity_difference = 0.0;  ///< max over samples |q_dot_mujoco - q_dot_ours| [m/s]
  /// max over samples and sliders |F_f,mujoco - F_f,ours| (Plant::friction, in the traces) [N]
  double max_friction_difference = 0.0;
  double peak_friction = 0.0;            ///< max over samples and sliders |F_f,ours| [N]
  double seconds_ours = 0.0;             ///< wall time of our run [s]
};

ForwardComparison compare_forward(const Model& model, const Trajectory& trajectory,
                                  const ControllerParams& controller,
                                  const SimulationOptions& options,
                                  const ActuatorParams& actuators, const MjcfOptions& mjcf,
                                  const FrictionParams& friction = {});

/// An estimate (a heuristic, not a bound) of MuJoCo's loop-closure violation along a trajectory followed exactly. MuJoCo
/// drives a constraint's acceleration J qacc towards aref = -b r_dot - k d r with
/// k = 1 / (dmax tau zeta)^2 and impedance d (near dmax), and its constraint acceleration leaves
/// out the velocity product J_dot qvel; with d near 1 the violation r then follows
/// -J_dot qvel / (k d) (critically damped for zeta = 1, so without overshoot). J_dot qvel of a
/// connect point is the difference of the centripetal accelerations of its two sides, at most
/// (L1 th_11_dot^2 + L2 th_12_dot^2) + max over limbs 2, 3 of (L1 th_i1_dot^2 + L2 th_i2_dot^2).
/// Returns that bound's largest value over the times k dt up to duration, divided by k d, with
/// tau raised to 2 timesteps as MuJoCo does [m].
double predicted_loop_residual(const Model& model, const Trajectory& trajectory, double duration,
                               double dt, const MjcfOptions& mjcf);

/// Thresholds of `cpmsim validate`: the judged (the plant's link 2; for the paper's lumped link
/// 2 the two are the same model, so to rounding) inverse dynamics must agree within
/// kInverseDynamicsAbsTol N or kInverseDynamicsRelTol relative, and a judged closed-loop run's
/// max |dq| and loop residual within the loop residual estimate (predicted_loop_residual).
inline constexpr double kInverseDynamicsAbsTol = 1e-6;
inline constexpr double kInverseDynamicsRelTol = 1e-6;

/// One controller of the forward comparison: ours, MuJoCo lumped, MuJoCo rod, all three with
/// the viscous part of the scenario's slider friction (the part MuJoCo's joint damping models
/// exactly), and, when the scenario has Coulomb friction, ours beside MuJoCo lumped with the
/// whole friction (a report: frictionloss is not our tanh).
struct ForwardValidationRow {
  std::string controller;
  ControllerParams params;
  ForwardComparison lumped;        ///< ours beside MuJoCo lumped
  MujocoRun rod;                   ///< MuJoCo rod
  double max_position_difference_rod = 0.0;  ///< max over samples |q_rod - q_ours| [m]
  bool complete = false;           ///< all three runs completed
  std::optional<ForwardComparison> coulomb;  ///< with Coulomb friction (not judged)
};

/// One row of the sensitivity sweep: the scenario's controller under other MuJoCo settings.
struct SensitivityRow {
  std::string label;
  std::array<double, 2> solref{};
  std::array<double, 5> solimp{};
  double dt = 0.0;
  MjcfIntegrator integrator = MjcfIntegrator::rk4;
  ForwardComparison comparison;
  double predicted_loop_residual = 0.0;  ///< [m]
};

/// Everything `cpmsim validate` computes and decides. Both engines model the scenario's plant:
/// its own robot where [plant] has one (PlantSpec::robot_for), and the agreement is judged on
/// the MuJoCo rows of the plant's link 2 (`judged`). cpmsim's model is the paper's lumped link 2
/// only, so a plant with a rod link 2 is one it does not reproduce: a disagreement, with the
/// size of it in the rod rows.
struct ValidationReport {
  double duration = 0.0;  ///< [s]
  double dt = 0.0;        ///< [s]
  Link2Mass judged = Link2Mass::lumped;  ///< the plant's link 2, on which agree() is judged
  std::array<InverseDynamicsComparison, 2> inverse_dynamics;  ///< lumped, rod
  MjcfOptions forward_mjcf;  ///< the settings of the forward runs (lumped)
  double predicted_loop_residual = 0.0;  ///< estimate for the forward runs [m]
  std::vector<ForwardValidationRow> forward;
  std::vector<SensitivityRow> sensitivity;
  /// The scenario's slider friction ([plant.friction]); the forward runs and the sensitivity
  /// sweep have its viscous part, the rows' `coulomb` runs all of it.
  FrictionParams friction;
  bool inverse_dynamics_agree = false;  ///< the judged row within the thresholds
  bool forward_agree = false;  ///< every complete judged run within the estimate
  bool all_complete = false;   ///< every forward run completed
  bool agree() const { return inverse_dynamics_agree && forward_agree; }
};

/// Which controllers the forward comparison runs.
enum class ValidationControllers {
  all,       ///< the four of Table 3 with the paper's gains (the scenario's max_force)
  scenario,  ///< the scenario's controller
};

/// The viscous part of a friction (coulomb and breakaway zero).
FrictionParams viscous_part(const FrictionParams& friction);

/// Runs the whole validation of the scenario (a valid one). Throws InputError if MuJoCo refuses
/// the model, the trajectory leaves the workspace, or the scenario's friction is one MuJoCo
/// cannot represent (key plant.friction.model or plant.friction.breakaway[i]). `progress`, if
/// given, is set to the comparisons' count and advanced after each, with its label.
ValidationReport validate_against_mujoco(const Scenario& scenario,
                                         ValidationControllers controllers,
                                         Progress* progress = nullptr);

/// `cpmsim validate --json` (schema cpmsim-validate/2) for the report of the scenario, without
/// the provenance stamp: the scenario, MuJoCo's version, the inverse-dynamics rows, the forward
/// runs, the friction's mapping (with [plant.friction]), the sensitivity sweep and the verdict.
nlohmann::json validation_document(const Scenario& scenario, const ValidationReport& report);

}  // namespace cpmsim
