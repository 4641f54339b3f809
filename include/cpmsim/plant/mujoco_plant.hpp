#pragma once
/// \file mujoco_check.hpp
/// The CPM in MuJoCo (a second, independent multibody engine), built from export_mjcf: inverse
/// dynamics of the open tree projected onto the sliders, closed-chain simulation driven by our
/// controllers, and the comparisons of `cpmsim validate`. Part of the library only when it is
/// built with MuJoCo (CMake option CPMSIM_WITH_MUJOCO; the target then defines
/// CPMSIM_WITH_MUJOCO=1).

#if !defined(CPMSIM_WITH_MUJOCO)
#error "cpmsim was built without MuJoCo (CPMSIM_WITH_MUJOCO=OFF): mujoco_check.hpp is not available"
#endif

#include <memory>
#include <string>

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// MuJoCo's version string, e.g. "2.2.2".
std::string mujoco_version();

/// A compiled MuJoCo model of the CPM and its data: the closed chain (simulation) and a copy with
/// the constraint solver disabled, the open tree (inverse dynamics). The model must outlive it.
/// Not copyable; one thread at a time.
class MujocoPlant {
 public:
  /// Compiles export_mjcf(model, q0, options). Throws InputError with MuJoCo's message if
  /// MuJoCo refuses the model.
  MujocoPlant(const Model& model, const Eigen::Vector3d& q0, const MjcfOptions& options);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  const std::string& xml() const;
  const MjcfOptions& options() const;

  /// Inverse dynamics on the open tree: the tree state of (q, q_dot, q_ddot) (tree_state) set in
  /// MuJoCo, mj_inverse with constraints disabled, and the slider forces equivalent by virtual
  /// work, F = A^T qfrc_inverse [N]. Returns the kinematics status (F valid only when ok).
  KinematicsStatus inverse_dynamics(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                    const Eigen::Vector3d& qdd, Eigen::Vector3d& force);

  /// Loop closure of the open-tree state of the last inverse_dynamics call, as MuJoCo's own
  /// kinematics sees it: the largest distance between the two sides of a connect point, and
  /// between MuJoCo's platform centre (limb 1's chain) and q [m]; and the largest relative
  /// velocity of the two sides of a connect point [m/s].
  double open_tree_position_closure() const;
  double open_tree_velocity_closure() const;

  /// Closed chain: back to qpos0 (the inverse kinematics of q0) at rest, t = 0.
  void reset();
  /// Closed chain: sets the state to the tree state of (q, q_dot) (from our kinematics).
  KinematicsStatus set_state(const Eigen::Vector3d& q, const Eigen::Vector3d& qd);
  /// Closed chain: MuJoCo's kinematics at the current state; fills the platform centre P (site
  /// "P" on limb 1's chain) [m] and its velocity [m/s].
  void sense(Eigen::Vector3d& q, Eigen::Vector3d& qd);
  /// After sense(): the largest separation of the connect points [m] (the loop-closure residual).
  double loop_residual() const;
  /// After sense(): the largest |d_i - P_i| over limbs 2 and 3, slider against platform [m].
  double slider_mismatch() const;
  /// After sense(): th_i1 = qpos(th_i1), th_i2 = th_i1 + qpos(th_i2r), in (-pi, pi] [rad].
  PassiveAngles angles() const;
  /// One MuJoCo step (mj_step) with the motors commanded to force [N] (MuJoCo clamps to
  /// ctrlrange). False if MuJoCo warned (bad qacc, qpos or qvel; it then resets its data).
  bool step(const Eigen::Vector3d& force);
  /// Simulation time [s].
  double time() const;
  /// Constraint-solver iterations of the last step.
  int solver_iterations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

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
  int actuator_of_max = 0;               ///< 0-based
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

/// A closed-loop run on the MuJoCo plant.
struct MujocoRun {
  SimulationResult result;         ///< trace, metrics and status, as the Simulator's
  double max_loop_residual = 0.0;  ///< largest loop_residual over the steps [m]
  double max_slider_mismatch = 0.0;  ///< largest slider_mismatch over the steps [m]
  double mean_solver_iterations = 0.0;
  double seconds = 0.0;            ///< wall time of the run [s]
};

/// Our closed-loop run beside MuJoCo's for the same controller and options. Ours uses the
/// same zero-order hold as MuJoCo's (control_rate = 1/dt unless options set one), so that the
/// two differ by their plants and integration only.
struct ForwardComparison {
  SimulationResult ours;
  MujocoRun mujoco;
  double max_position_difference = 0.0;  ///< max over samples |q_mujoco - q_ours| [m]
  double max_velocity_difference = 0.0;  ///< max over samples |q_dot_mujoco - q_dot_ours| [m/s]
  double seconds_ours = 0.0;             ///< wall time of our run [s]
};

ForwardComparison compare_forward(const Model& model, const Trajectory& trajectory,
                                  const ControllerParams& controller,
                                  const SimulationOptions& options, const MjcfOptions& mjcf);

/// A priori size of MuJoCo's loop-closure violation along a trajectory followed exactly. MuJoCo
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

/// Runs controller on the MuJoCo model of model (its MJCF with mjcf's link 2, solref, solimp and
/// integrator; timestep = options.dt, motor limits = controller.max_force). Each step the
/// controller reads MuJoCo's platform position and velocity and commands the motors, held over
/// the step (MuJoCo's controls are constant within a step): a zero-order hold at 1/dt, or at
/// options.control_rate if set. Trace, metrics and safety stops (non-finite state or a MuJoCo
/// warning, a limb within singularity_margin, the controller's model failing) as the
/// Simulator's. Throws InputError for invalid options (plan_simulation) or a refused model.
MujocoRun simulate_mujoco(const Model& model, const Trajectory& trajectory,
                          const ControllerParams& controller, const SimulationOptions& options,
                          const MjcfOptions& mjcf);

}  // namespace cpmsim
