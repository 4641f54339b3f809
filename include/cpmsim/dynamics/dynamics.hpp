#pragma once
/// \file dynamics.hpp
/// Lagrangian dynamics of the CPM (paper eq. 11-39):
///   F = M(q) q_ddot + G(q, q_dot) q_dot + K(q),
///   M = 2A I + 2B Gamma^T Gamma,  G = 2B Gamma^T dGamma/dt,
///   K = -(0, 0, E) + C Gamma^T (-cos th_11, sin th_21, 0)  (gravity along +z, as in the paper).
/// For any other gravity vector K is the gradient of the same lumped-mass potential.
/// Every function here is allocation-free; the status-returning ones never throw.

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// The terms of eq. 39 at one state.
struct DynamicsTerms {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();  ///< inertia matrix M(q) [kg]
  Eigen::Vector3d Gqd = Eigen::Vector3d::Zero();     ///< G(q, q_dot) q_dot [N]
  Eigen::Vector3d K = Eigen::Vector3d::Zero();       ///< gravity vector K(q) [N]
};

/// Work data of one dynamics evaluation: kinematics and terms.
struct alignas(64) DynamicsData {
  KinematicsData kin;
  DynamicsTerms terms;
};

/// Computes M, G q_dot and K from kinematics already solved at q. Never throws or allocates.
void dynamics_terms(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& qd,
                    DynamicsTerms& terms);

/// Gravity vector K(q) alone from kinematics solved at q [N].
Eigen::Vector3d gravity_terms(const Model& model, const KinematicsData& kin);

/// Inverse kinematics at q, then the dynamics terms. Returns the kinematics status; the terms
/// are valid only when it is ok.
KinematicsStatus compute_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, DynamicsData& data);

/// Inverse dynamics: the actuator forces F(q, q_dot, q_ddot) of eq. 39 [N].
KinematicsStatus inverse_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                  DynamicsData& data, Eigen::Vector3d& force);

/// Forward dynamics from terms already computed: q_ddot = M^-1 (F - G q_dot - K) [m/s^2].
/// Solved in closed form (adjugate of the symmetric 3x3 M, one division). Returns false, qdd
/// untouched, if M is not positive definite (which a valid model cannot produce) or not finite.
bool forward_dynamics_from_terms(const DynamicsTerms& terms, const Eigen::Vector3d& force,
                                 Eigen::Vector3d& qdd);

/// Forward dynamics q_ddot(q, q_dot, F) [m/s^2].
KinematicsStatus forward_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& force,
                                  DynamicsData& data, Eigen::Vector3d& qdd);

/// 2-norm condition number lambda_max / lambda_min of a symmetric positive definite M (eq. 39's
/// inertia matrix); inf when lambda_min <= 0. Never throws or allocates.
double mass_condition(const Eigen::Matrix3d& M);

/// The Coriolis/centripetal matrix G(q, q_dot) = 2B Gamma^T dGamma/dt (eq. 39) [kg/s].
Eigen::Matrix3d coriolis_matrix(const Model& model, const KinematicsData& kin,
                                const Eigen::Vector3d& qd);

/// Kinetic energy [J], summed body by body (sliders, links 1 as rods about A_i, lumped masses
/// at M_i and B_i, tool); equals q_dot^T M q_dot / 2.
double kinetic_energy(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& qd);

/// Potential energy of gravity [J], V = -sum m g . p over the lumped masses (eq. 13-19 for
/// gravity along +z), with the base frame's origin as reference.
double potential_energy(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& q);

}  // namespace cpmsim
