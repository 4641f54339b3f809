#include "cpmsim/dynamics/dynamics.hpp"

#include <limits>

#include <Eigen/Eigenvalues>

#include "../kinematics/link_normal.hpp"

namespace cpmsim {

namespace {

// The six entries of Gamma that can be nonzero (kinematics.hpp): row i holds limb i's
// (g_u, g_v) = -(cos th_i2, sin th_i2) / (L1 s12) on its plane axes (u, v):
//   Gamma = [ 0     g0u   g0v ]
//           [ g1v   0     g1u ]
//           [ g2u  -g2v   0   ].
// Gamma^T w for a vector w of limb quantities, using only those entries.
inline Eigen::Vector3d gamma_transpose_times(const Eigen::Matrix3d& G, double w0, double w1,
                                             double w2) {
  return {G(1, 0) * w1 + G(2, 0) * w2, G(0, 1) * w0 + G(2, 1) * w2,
          G(0, 2) * w0 + G(1, 2) * w1};
}

}  // namespace

Eigen::Vector3d gravity_terms(const Model& model, const KinematicsData& kin) {
  const Eigen::Vector3d& g = model.gravity();
  // Masses moving with each slider's own coordinate, and with the platform: a constant.
  // Link 1 and the lumped mass at M_i rotate with th_i1: dV/dq = -moment (g . n1) Gamma_i^T.
  const double mm = -model.link_moment();
  return model.constant_gravity_force() +
         gamma_transpose_times(kin.Gamma, mm * detail::along_link1_normal(g, kin.limb[0], 0),
                               mm * detail::along_link1_normal(g, kin.limb[1], 1),
                               mm * detail::along_link1_normal(g, kin.limb[2], 2));
}

void dynamics_terms(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& qd,
                    DynamicsTerms& terms) {
  const Eigen::Matrix3d& G = kin.Gamma;
  const double twoA = 2.0 * model.A();
  const double twoB = 2.0 * model.B();
  // dGamma/dt q_dot (gamma_dot_times_qd), limb by limb on the limb-plane velocities.
  const double gd0 = detail::limb_gamma_dot_qd(model, kin.limb[0], qd.y(), qd.z());
  const double gd1 = detail::limb_gamma_dot_qd(model, kin.limb[1], qd.z(), qd.x());
  const double gd2 = detail::limb_gamma_dot_qd(model, kin.limb[2], qd.x(), -qd.y());
  // M = 2A I + 2B Gamma^T Gamma over the six nonzero entries of Gamma (see above).
  const double g0u = G(0, 1), g0v = G(0, 2), g1v = G(1, 0), g1u = G(1, 2), g2u = G(2, 0),
               g2v = -G(2, 1);
  Eigen::Matrix3d& M = terms.M;
  M(0, 0) = twoA + twoB * (g1v * g1v + g2u * g2u);
  M(1, 1) = twoA + twoB * (g0u * g0u + g2v * g2v);
  M(2, 2) = twoA + twoB * (g0v * g0v + g1u * g1u);
  M(0, 1) = M(1, 0) = -twoB * (g2u * g2v);
  M(0, 2) = M(2, 0) = twoB * (g1v * g1u);
  M(1, 2) = M(2, 1) = twoB * (g0u * g0v);
  terms.Gqd = gamma_transpose_times(G, twoB * gd0, twoB * gd1, twoB * gd2);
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
                                 Eigen::Vector3d& qdd) {
  // M is symmetric positive definite (M >= 2A I): solve M qdd = F - G q_dot - K with its
  // adjugate, one division. M's condition number stays below 1 + (B/A) |Gamma|^2, about 1e4 at
  // the default singularity margin, so the adjugate loses no more digits than a factorisation.
  const Eigen::Matrix3d& M = terms.M;
  const Eigen::Vector3d b = force - terms.Gqd - terms.K;
  const double c00 = M(1, 1) * M(2, 2) - M(1, 2) * M(1, 2);
  const double c01 = M(0, 2) * M(1, 2) - M(0, 1) * M(2, 2);
  const double c02 = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
  const double c11 = M(0, 0) * M(2, 2) - M(0, 2) * M(0, 2);
  const double c12 = M(0, 1) * M(0, 2) - M(0, 0) * M(1, 2);
  const double c22 = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  const double det = M(0, 0) * c00 + M(0, 1) * c01 + M(0, 2) * c02;
  // Sylvester's criterion: every leading minor positive (false also for NaN).
  if (!(M(0, 0) > 0.0) || !(c22 > 0.0) || !(det > 0.0)) return false;
  const double inv_det = 1.0 / det;
  qdd = {(c00 * b[0] + c01 * b[1] + c02 * b[2]) * inv_det,
         (c01 * b[0] + c11 * b[1] + c12 * b[2]) * inv_det,
         (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv_det};
  return true;
}

KinematicsStatus forward_dynamics(const Model& model, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& force,
                                  DynamicsData& data, Eigen::Vector3d& qdd) {
  const KinematicsStatus st = compute_dynamics(model, q, qd, data);
  if (st != KinematicsStatus::ok) return st;
  if (!forward_dynamics_from_terms(data.terms, force, qdd)) {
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
  if (p.base) {
    // No masses to sum body by body: T = q_dot^T M q_dot / 2 with M = 2A I + 2B Gamma^T Gamma.
    const Eigen::Vector3d th1d = kin.Gamma * qd;
    return model.A() * qd.squaredNorm() + model.B() * th1d.squaredNorm();
  }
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
  if (p.base) {
    // V = -E g_hat . q - C g_hat . sum_i (M_i - A_i) / L1, whose gradient is K (up to a
    // constant it is the masses' V below).
    const double g = model.gravity().norm();
    if (g == 0.0) return 0.0;
    const Eigen::Vector3d g_hat = model.gravity() / g;
    const Eigen::Vector3d links = (j.M - j.A).rowwise().sum() * model.inv_L1();
    return -model.E() * g_hat.dot(q) - model.C() * g_hat.dot(links);
  }
  // Mass-weighted sum of positions; V = -g . sum(m p).
  Eigen::Vector3d moment = p.m4 * q;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d a = j.A.col(i);
    const Eigen::Vector3d m = j.M.col(i);
    moment += p.m3 * a + p.m1 * 0.5 * (a + m) + 0.5 * p.m2 * m + 0.5 * p.m2 * j.B.col(i);
  }
  return -model.gravity().dot(moment);
}

double mass_condition(const Eigen::Matrix3d& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues()(0);
  return lo > 0.0 ? eig.eigenvalues()(2) / lo : std::numeric_limits<double>::infinity();
}

}  // namespace cpmsim
