#pragma once
/// \file joint_forces.hpp
/// Forces at the passive joints of the CPM (docs/joint-forces.md), by Newton-Euler body by body
/// on the same lumped-mass model as the Lagrangian dynamics (dynamics.hpp): slider m3 at A_i,
/// link 1 a uniform rod m1 from A_i to M_i, link 2 two points m2/2 at M_i and m2/2 at B_i (both
/// halves are link 2's), the platform a point m4 at P that only translates.
///
/// Sign convention: the force at a joint is the one the inner body (towards the base) exerts on
/// the outer one (towards the platform), in the base frame [N]:
///   A_i: slider i on link 1 of limb i,  M_i: link 1 on link 2,  B_i: link 2 on the platform.
/// So the platform's balance reads sum_i F_Bi + m4 g = m4 q''.
///
/// The three revolute joints of limb i have their axes along its slider (axis i): they
/// transmit no moment about that axis. Their moments about the two axes normal to it are
/// statically indeterminate in this rigid model (six of them hold the platform's three
/// rotations) and are not computed.

#include <array>

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// The force each passive joint transmits (column i: limb i + 1) [N], base frame, inner body on
/// outer body (see the file's comment).
struct JointForces {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();  ///< F_Ai: slider on link 1
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  ///< F_Mi: link 1 on link 2
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  ///< F_Bi: link 2 on the platform
};

/// Joint forces from kinematics already solved at q, for the state (q_dot, q_ddot) and the net
/// axial force on each slider other than gravity and joint A_i: the actuator's force minus the
/// slider's friction, slider_force = F - F_f [N]. In-plane components come from each limb's
/// planar two-link dynamics (moment balances of link 1 about A_i and of link 2 about M_i), axial
/// ones from the slider's force balance along its axis. The platform's balance then holds when
/// slider_force is the one the Lagrangian dynamics give for q_ddot (eq. 39).
/// All entries NaN for a model given by base parameters (the masses are unknown). Allocation-
/// free; never throws. The kinematics must be ok (non-singular limbs).
void joint_forces_from_kinematics(const Model& model, const KinematicsData& kin,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                  const Eigen::Vector3d& slider_force, JointForces& out);

/// Inverse kinematics at q into kin, then joint_forces_from_kinematics. Returns the kinematics
/// status; out is valid only when it is ok.
KinematicsStatus joint_forces(const Model& model, const Eigen::Vector3d& q,
                              const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                              const Eigen::Vector3d& slider_force, KinematicsData& kin,
                              JointForces& out);

/// Largest |F| of one joint over the samples of a run or trajectory, and its time.
struct JointForcePeak {
  double peak = 0.0;  ///< max over the samples of |F| [N]
  double time = 0.0;  ///< time of the first sample where it occurs [s]
};

/// The peaks of the nine joints: A_i, M_i, B_i of limb i + 1 at index i.
struct JointForcePeaks {
  std::array<JointForcePeak, 3> A{};
  std::array<JointForcePeak, 3> M{};
  std::array<JointForcePeak, 3> B{};
  /// Takes the sample at time t into the peaks (a NaN norm is ignored: peaks of finite samples).
  void add(double t, const JointForces& f);
};

}  // namespace cpmsim
