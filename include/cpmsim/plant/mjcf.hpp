#pragma once
/// \file mjcf.hpp
/// MJCF (MuJoCo XML) model of the 3-PRRR CPM, and the coordinates of its open kinematic tree.
///
/// The tree: each limb i is world -> slider_i (slide joint d_i along axis i, a motor limited to
/// +-max_force) -> link1_i (hinge th_i1 about the limb-plane normal) -> link2_i (hinge, relative
/// angle th_i2 - th_i1). The platform hangs on limb 1: link2_1 -> platform (hinge at B_1, angle
/// -th_12, so that it does not turn); limbs 2 and 3 are closed onto it by two `connect`
/// equalities each, at B_i and at B_i + L n_i on the axis of their last revolute joint. All joint
/// values are absolute (`ref` attributes): at qpos0 the model is at the inverse-kinematics
/// solution of the given position, d = q and th the passive angles in the model's posture.
///
/// Masses: sliders m3, links 1 uniform rods m1 (m1 L1^2 / 12 about the centre), platform (tool)
/// m4 at P. Link 2 is, with Link2Mass::lumped, the paper's two point masses m2/2 at M_i and B_i
/// (one body: m2 at the middle, m2 L2^2 / 4 about it) and with Link2Mass::rod a uniform rod
/// (m2 L2^2 / 12). Every body turns only about its limb's axis (the platform not at all, in the
/// closed chain), so the inertia components about the other two axes never enter the motion;
/// MuJoCo wants them positive, so the links get a small fraction (axial_inertia_fraction, 1e-6)
/// of the transverse value about their own axis (a thin rod, two points), and the sliders and the platform the inertia of a cube of side
/// 0.05 m and of a square plate of side 2L (they do not rotate in the paper's model).

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/dynamics/friction.hpp"

namespace cpmsim {

/// How link 2's mass is distributed.
enum class Link2Mass {
  lumped,  ///< the paper's: m2/2 at M_i and m2/2 at B_i
  rod,     ///< a uniform rod
};

/// "lumped" or "rod".
const char* link2_mass_name(Link2Mass link2);
/// Inverse of link2_mass_name; std::nullopt for an unknown name.
std::optional<Link2Mass> link2_mass_from_name(std::string_view name);

/// MuJoCo's integrators as written in MJCF.
enum class MjcfIntegrator { euler, rk4, implicit };

/// Settings of the exported model besides the robot.
struct MjcfOptions {
  Link2Mass link2 = Link2Mass::lumped;
  double timestep = 1e-4;                    ///< [s]
  MjcfIntegrator integrator = MjcfIntegrator::rk4;
  double max_force = 120.0;                  ///< motor limit [N]; +inf: unlimited
  /// solref of the loop-closing equalities: time constant [s] and damping ratio. MuJoCo raises a
  /// time constant below 2 timesteps to 2 timesteps.
  std::array<double, 2> solref{2e-4, 1.0};
  /// solimp of the loop-closing equalities: dmin, dmax, width [m], midpoint, power.
  std::array<double, 5> solimp{0.9999, 0.9999, 0.001, 0.5, 2.0};
  /// Inertia of each link about its own axis as a fraction of its transverse inertia, in
  /// (0, 2] (triangle inequality). It never enters the motion (see the file comment).
  double axial_inertia_fraction = 1e-6;
  /// Friction of the sliders (x, y, z: slider d_i of limb i moves along axis i), on the slide
  /// joints d1..d3 (written only where non-zero): joint `damping`, a viscous force b v
  /// [N s/m], and `frictionloss`, MuJoCo's dry friction: a constraint force of at most this
  /// magnitude [N] that opposes the slider's velocity (docs/mujoco-validation.md, "Friction").
  Eigen::Vector3d slider_damping = Eigen::Vector3d::Zero();
  Eigen::Vector3d slider_frictionloss = Eigen::Vector3d::Zero();
  /// solreffriction and solimpfriction of the frictionloss constraints (as solref and solimp).
  /// The defaults are the loops': as stiff as the step allows, so that a slider held by less
  /// than its frictionloss creeps at v = (1 - dmin) / dmin * invweight0 * F * dmax * tau / 2
  /// (about 1e-8 m/s here; MuJoCo's own defaults (0.02, 1), (0.9, 0.95, ...) give ~1e-3 m/s).
  std::array<double, 2> friction_solref{2e-4, 1.0};
  std::array<double, 5> friction_solimp{0.9999, 0.9999, 0.001, 0.5, 2.0};
};

/// The plant's slider friction in MuJoCo: viscous as joint damping, Coulomb as frictionloss
/// (a Stribeck peak and LuGre have no MuJoCo counterpart; validate(PlantSpec) rejects them).
inline void set_slider_friction(const FrictionParams& friction, MjcfOptions& options) {
  options.slider_damping = friction.viscous;
  options.slider_frictionloss = friction.coulomb;
}

/// Throws InputError naming the field unless timestep > 0, max_force > 0, solref[0] > 0,
/// solref[1] > 0, 0 < dmin, dmax < 1, width > 0, 0 < midpoint < 1, power >= 1,
/// 0 < axial_inertia_fraction <= 2, the slider damping and frictionloss are finite and >= 0, and
/// friction_solref and friction_solimp meet the conditions of solref and solimp.
void validate(const MjcfOptions& options);

/// The MJCF text of the CPM at platform position q0 (qpos0 = the inverse kinematics of q0 in the
/// model's posture). Throws InputError if q0 is unreachable or singular, or the options invalid.
std::string export_mjcf(const Model& model, const Eigen::Vector3d& q0, const MjcfOptions& options);

/// Number of joints (and of degrees of freedom) of the open tree.
inline constexpr int kTreeJoints = 10;

/// Joint names of the exported model, in the order of TreeState's vectors: d1, th11, th12r,
/// th13r, d2, th21, th22r, d3, th31, th32r ("r": angle relative to the parent link).
const std::array<const char*, kTreeJoints>& tree_joint_names();
/// Body names: slider1..3, link1_1..3, link2_1..3, platform.
inline constexpr const char* kPlatformBody = "platform";
/// Motor names, one per slider: F1, F2, F3.
const std::array<const char*, 3>& motor_names();

using TreeVector = Eigen::Matrix<double, kTreeJoints, 1>;
using TreeJacobian = Eigen::Matrix<double, kTreeJoints, 3>;

/// Joint positions, velocities and accelerations of the open tree for a platform motion
/// (q, q_dot, q_ddot), and A = d(tree coordinates)/dq, so that qvel = A q_dot and the slider
/// forces equivalent by virtual work to generalised forces tau on the tree are A^T tau.
struct TreeState {
  TreeVector qpos = TreeVector::Zero();  ///< [m, rad]
  TreeVector qvel = TreeVector::Zero();  ///< [m/s, rad/s]
  TreeVector qacc = TreeVector::Zero();  ///< [m/s^2, rad/s^2]
  TreeJacobian A = TreeJacobian::Zero();  ///< [1, rad/m]
};

/// The tree state from the closed-form kinematics (analytic accelerations, no differencing).
/// Never throws or allocates; returns the kinematics status (the state is valid only when ok).
KinematicsStatus tree_state(const Model& model, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                            KinematicsData& kin, TreeState& state);

}  // namespace cpmsim
