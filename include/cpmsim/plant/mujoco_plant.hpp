#pragma once
/// \file mujoco_plant.hpp
/// The CPM in MuJoCo (a second, independent multibody engine), built from export_mjcf: a Plant
/// of the closed loop (the closed chain, stepped by mj_step with the actuator force held over
/// each step), and inverse dynamics of the open tree projected onto the sliders. The comparisons
/// of `cpmsim validate` are in validation/mujoco_validation.hpp. Part of the library only when it
/// is built with MuJoCo (CMake option CPMSIM_WITH_MUJOCO; the target then defines
/// CPMSIM_WITH_MUJOCO=1).

#if !defined(CPMSIM_WITH_MUJOCO)
#error "cpmsim was built without MuJoCo (CPMSIM_WITH_MUJOCO=OFF): mujoco_plant.hpp is not available"
#endif

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/plant.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// MuJoCo's version string, e.g. "2.2.2".
std::string mujoco_version();

/// MuJoCo's message of an error that ended a guarded call, NUL-terminated (truncated to fit).
using MujocoErrorText = std::array<char, kPlantDetailSize>;

/// Calls f(context) so that an error inside MuJoCo ends the call, not the process. MuJoCo
/// reports errors through mju_error, whose default handler prints the message, waits for Enter
/// and exits; cpmsim installs its own (mju_user_error; the one installed before it is kept for
/// MuJoCo calls made outside a guarded call), which inside a guarded call on the calling thread
/// copies the message into thread-local storage and unwinds MuJoCo's frames with a C++
/// exception (MuJoCo's code after mju_error assumes that it does not return). Returns true if f
/// returned; false, with "MuJoCo error: <MuJoCo's message>" in `message`, if MuJoCo raised an
/// error inside. Allocates only when MuJoCo errs. After false, the mjData that f used is left as
/// MuJoCo left it (its stack half used): reset it (mj_resetData) before using it again.
bool mujoco_guarded_call(void (*f)(void*), void* context, MujocoErrorText& message) noexcept;

/// mujoco_guarded_call for a callable (a lambda): false, with MuJoCo's message, if MuJoCo raised
/// an error inside f().
template <class F>
bool mujoco_guarded(F&& f, MujocoErrorText& message) noexcept {
  using Fn = std::remove_reference_t<F>;
  return mujoco_guarded_call([](void* c) { (*static_cast<Fn*>(c))(); },
                             const_cast<void*>(static_cast<const void*>(&f)), message);
}

/// What a MuJoCo plant saw over a run (since its last reset to a state).
struct MujocoRunStats {
  double max_loop_residual = 0.0;    ///< largest loop_residual over the observations [m]
  double max_slider_mismatch = 0.0;  ///< largest slider_mismatch over the observations [m]
  double solver_iterations = 0.0;    ///< constraint-solver iterations, summed over the steps
  std::int64_t steps = 0;            ///< mj_step calls that succeeded
  double mean_solver_iterations() const {
    return steps > 0 ? solver_iterations / static_cast<double>(steps) : 0.0;
  }
};

/// A compiled MuJoCo model of the CPM and its data: the closed chain (simulation) and a copy with
/// the constraint solver disabled, the open tree (inverse dynamics). Keeps its own copy of the
/// model. Not copyable; one thread at a time.
///
/// As a Plant: observe() reads MuJoCo's platform position and velocity (site P on limb 1's chain)
/// and the passive angles, and stops at a non-finite state or a singular limb; advance() is one
/// mj_step with the motors commanded to the applied force (held over the step: MuJoCo's controls
/// are constant within a step), stopping if MuJoCo warns (bad qacc, qpos, qvel) or the state is
/// not finite. The step is MjcfOptions::timestep, which must be the loop's dt. The sliders'
/// friction (MjcfOptions::slider_damping, slider_frictionloss) is MuJoCo's: damping in the
/// passive force, integrated explicitly by RK4 (implicitly by MuJoCo's Euler and implicit
/// integrators), and frictionloss as a constraint solved with the loop closures. An error inside
/// MuJoCo (mju_error) ends the run, not the process: observe() and advance() stop with a
/// non_finite event whose detail is MuJoCo's message (see mujoco_guarded_call).
class MujocoPlant final : public Plant {
 public:
  /// Compiles export_mjcf(model, q0, options). Throws InputError with MuJoCo's message if
  /// MuJoCo refuses the model or raises an error while building it.
  MujocoPlant(const Model& model, const Eigen::Vector3d& q0, const MjcfOptions& options);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  const std::string& xml() const;
  const MjcfOptions& options() const;

  // Plant
  bool evaluates_stages() const override { return false; }
  /// Back to qpos0, then the tree state of (q0, q0_dot) from our kinematics; clears the run
  /// statistics. False if (q0, q0_dot) is outside the workspace.
  bool reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) override;
  bool observe(double t) override;
  const Eigen::Vector3d& position() const override;
  const Eigen::Vector3d& velocity() const override;
  PassiveAngles angles() const override;
  /// The sliders' friction at the observed state with the applied force [N], opposing their
  /// motion: the joint damping b v (v the slider's own velocity) plus the frictionloss
  /// constraint force of the slider's dof (efc_force of its mjCNSTR_FRICTION_DOF row, sign
  /// reversed), which depends on the applied force (a slider held below its frictionloss
  /// carries exactly the force that holds it). With frictionloss it runs mj_forward at the
  /// observed state, keeping MuJoCo's warm start (qacc_warmstart), so that the step that
  /// follows, and the run, are bit for bit the same whether friction() is called or not. Call
  /// it after apply(). Zero without slider friction; NaN if MuJoCo raised an error (the next
  /// advance() then stops with its message).
  Eigen::Vector3d friction() const override;
  bool apply(double t, const Eigen::Vector3d& force) override;
  bool advance(std::int64_t k, double h, StageForce* stages) override;
  const MujocoRunStats& run_stats() const;

  /// Inverse dynamics on the open tree: the tree state of (q, q_dot, q_ddot) (tree_state) set in
  /// MuJoCo, mj_inverse with constraints disabled, and the slider forces equivalent by virtual
  /// work, F = A^T qfrc_inverse [N], of the rigid bodies (without the sliders' damping and
  /// frictionloss). Returns the kinematics status (F valid only when ok).
  /// Throws InputError with MuJoCo's message if MuJoCo raises an error (not a loop call).
  KinematicsStatus inverse_dynamics(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                    const Eigen::Vector3d& qdd, Eigen::Vector3d& force);

  /// Loop closure of the open-tree state of the last inverse_dynamics call, as MuJoCo's own
  /// kinematics sees it: the largest distance between the two sides of a connect point, and
  /// between MuJoCo's platform centre (limb 1's chain) and q [m]; and the largest relative
  /// velocity of the two sides of a connect point [m/s]. The velocity throws InputError with
  /// MuJoCo's message if MuJoCo raises an error.
  double open_tree_position_closure() const;
  double open_tree_velocity_closure() const;

  /// Closed chain: back to qpos0 (the inverse kinematics of q0) at rest, t = 0. False if MuJoCo
  /// raised an error (last_error()).
  bool reset();
  /// Closed chain: sets the state to the tree state of (q, q_dot) (from our kinematics).
  KinematicsStatus set_state(const Eigen::Vector3d& q, const Eigen::Vector3d& qd);
  /// Closed chain: MuJoCo's kinematics at the current state; fills the platform centre P (site
  /// "P" on limb 1's chain) [m] and its velocity [m/s]. False, q and qd NaN, if MuJoCo raised an
  /// error (last_error()).
  bool sense(Eigen::Vector3d& q, Eigen::Vector3d& qd);
  /// After sense(): the largest separation of the connect points [m] (the loop-closure residual).
  double loop_residual() const;
  /// After sense(): the largest |d_i - P_i| over limbs 2 and 3, slider against platform [m].
  double slider_mismatch() const;
  /// After sense(): th_i1 = qpos(th_i1), th_i2 = th_i1 + qpos(th_i2r), in (-pi, pi] [rad].
  PassiveAngles sensed_angles() const;
  /// One MuJoCo step (mj_step) with the motors commanded to force [N] (MuJoCo clamps to
  /// ctrlrange). False if MuJoCo warned (bad qacc, qpos or qvel; it then resets its data) or
  /// raised an error (last_error(); the data are reset then too).
  bool step(const Eigen::Vector3d& force);
  /// "MuJoCo error: <message>" of the last call that MuJoCo ended with an error, or empty (none
  /// since the plant was built or reset to a state).
  const char* last_error() const;
  /// Simulation time [s].
  double time() const;
  /// Constraint-solver iterations of the last step.
  int solver_iterations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cpmsim
