#include "cpmsim/dynamics.hpp"

#include <limits>

namespace cpmsim {

namespace {

// Gravity along the in-plane normal of link 1, d e1 / d th_i1 = (-sin th_i1, cos th_i1), in the
// base frame: the only way the passive angles enter the potential.
inline double gravity_along_link1_normal(const Eigen::Vector3d& g, const LimbSolution& s,
                                         int limb) {
  return g.dot(limb_plane_to_base(limb, Eigen::Vector2d(-s.e1.y(), s.e1.x())));
}

}  // namespace

Eigen::Vector3d gravity_terms(const Model& model, const KinematicsData& kin) {
  const Eigen::Vector3d& g = model.gravity();
  // Masses moving with each slider's own coordinate, and with the platform.
  Eigen::Vector3d K = -model.axis_mass() * g - model.platform_mass() * g;
  // Link 1 and the lumped mass at M_i rotate with th_i1: dV/dq = -moment (g . n1) Gamma_i^T.
  for (int i = 0; i < 3; ++i) {
    const double gn = gravity_along_link1_normal(g, kin.limb[static_cast<std::size_t>(i)], i);
    K.noalias() -= (model.link_moment() * gn) * kin.Gamma.row(i).transpose();
  }
  return K;
}

void dynamics_terms(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& qd,
                    DynamicsTerms& terms) {
  const double twoB = 2.0 * model.B();
  terms.M.noalias() = twoB * kin.Gamma.transpose() * kin.Gamma;
  terms.M.diagonal().array() += 2.0 * model.A();
  const Eigen::Vector3d gdq = gamma_dot_times_qd(model, kin, qd);
  terms.Gqd.noalias() = twoB * kin.Gamma.transpose() * gdq;
  terms.K = gravity_terms(model, kin);
}

KinematicsStatus compute_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, DynamicsData& data) {
  const KinematicsStatus st = inverse_kinematics(model, q, data.kin);
  if (st != KinematicsStatus::ok) return st;
  dynamics_terms(model, data.kin, qd, data.terms);
  return st;
}

KinematicsStatus inverse_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                  DynamicsData& data, Eigen::Vector3d& force) {
  const KinematicsStatus st = compute_dynamics(model, q, qd, data);
  if (st != KinematicsStatus::ok) return st;
  force.noalias() = data.terms.M * qdd;
  force += data.terms.Gqd + data.terms.K;
  return st;
}

bool forward_dynamics_from_terms(const DynamicsTerms& terms, const Eigen::Vector3d& force,
                                 Eigen::LLT<Eigen::Matrix3d>& llt, Eigen::Vector3d& qdd) {
  llt.compute(terms.M);
  if (llt.info() != Eigen::Success) return false;
  qdd = llt.solve(force - terms.Gqd - terms.K);
  return true;
}

KinematicsStatus forward_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& force,
                                  DynamicsData& data, Eigen::Vector3d& qdd) {
  const KinematicsStatus st = compute_dynamics(model, q, qd, data);
  if (st != KinematicsStatus::ok) return st;
  if (!forward_dynamics_from_terms(data.terms, force, data.llt, qdd)) {
    qdd.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return st;
}

Eigen::Matrix3d coriolis_matrix(const Model& model, const KinematicsData& kin,
                                const Eigen::Vector3d& qd) {
  return 2.0 * model.B() * kin.Gamma.transpose() * gamma_dot(model, kin, qd);
}

double kinetic_energy(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& qd) {
  (void)q;
  const RobotParams& p = model.params();
  const Eigen::Vector3d th1d = kin.Gamma * qd;
  double T = 0.5 * (p.m4 + 1.5 * p.m2) * qd.squaredNorm();  // tool, halves of link 2 at B_i
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = kin.limb[static_cast<std::size_t>(i)];
    const double slider_speed = qd[i];  // A_i moves along axis i at q_dot_i
    const Eigen::Vector3d a_dot = slider_speed * Eigen::Vector3d::Unit(i);
    const Eigen::Vector2d n1(-s.e1.y(), s.e1.x());
    const Eigen::Vector3d rot = limb_plane_to_base(i, n1) * th1d[i];  // unit rate of M_i about A_i
    T += 0.5 * p.m3 * slider_speed * slider_speed;
    // Uniform rod: centre at L1/2, moment of inertia m1 L1^2 / 12 about it.
    const Eigen::Vector3d v_centre = a_dot + 0.5 * p.L1 * rot;
    T += 0.5 * p.m1 * v_centre.squaredNorm() + 0.5 * (p.m1 * p.L1 * p.L1 / 12.0) * th1d[i] * th1d[i];
    const Eigen::Vector3d v_elbow = a_dot + p.L1 * rot;
    T += 0.25 * p.m2 * v_elbow.squaredNorm();
  }
  return T;
}

double potential_energy(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& q) {
  const RobotParams& p = model.params();
  const JointPositions j = joint_positions(model, q, kin);
  // Mass-weighted sum of positions; V = -g . sum(m p).
  Eigen::Vector3d moment = p.m4 * q;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d a = j.A.col(i);
    const Eigen::Vector3d m = j.M.col(i);
    moment += p.m3 * a + p.m1 * 0.5 * (a + m) + 0.5 * p.m2 * m + 0.5 * p.m2 * j.B.col(i);
  }
  return -model.gravity().dot(moment);
}

}  // namespace cpmsim
