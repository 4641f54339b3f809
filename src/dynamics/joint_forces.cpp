#include "cpmsim/dynamics/joint_forces.hpp"

#include <cmath>
#include <limits>

namespace cpmsim {

namespace {

// A base-frame vector's components on limb i's plane axes (u, v): the transpose of
// limb_plane_to_base, (y, z), (z, x), (x, -y) for limbs 0, 1, 2.
inline Eigen::Vector2d to_plane(int limb, const Eigen::Vector3d& w) {
  switch (limb) {
    case 0:
      return {w.y(), w.z()};
    case 1:
      return {w.z(), w.x()};
    default:
      return {w.x(), -w.y()};
  }
}

// In-plane normal of a unit vector e of the plane: e turned by +90 degrees in (u, v).
inline Eigen::Vector2d perp(const Eigen::Vector2d& e) { return {-e.y(), e.x()}; }

}  // namespace

void joint_forces_from_kinematics(const Model& model, const KinematicsData& kin,
                                  const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                  const Eigen::Vector3d& slider_force, JointForces& out) {
  if (model.from_base_parameters()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.A.setConstant(nan);
    out.M.setConstant(nan);
    out.B.setConstant(nan);
    return;
  }
  const RobotParams& p = model.params();
  const double m1 = p.m1, m2 = p.m2, m3 = p.m3;
  const double L1 = p.L1, L2 = p.L2;
  const Eigen::Vector3d& g = model.gravity();
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = kin.limb[static_cast<std::size_t>(i)];
    // Limb i's plane: B_i - A_i = L1 e1 + L2 e2, moving with the platform's in-plane velocity w
    // and acceleration a (A_i moves along axis i only).
    const Eigen::Vector2d w = to_plane(i, qd);
    const Eigen::Vector2d a = to_plane(i, qdd);
    const Eigen::Vector2d g_plane = to_plane(i, g);
    const Eigen::Vector2d n1 = perp(s.e1);
    const Eigen::Vector2d n2 = perp(s.e2);
    // Link rates from L1 n1 th1' + L2 n2 th2' = w (e2 . n1 = -s12, e1 . n2 = s12), and the
    // angular accelerations from L1 (n1 th1'' - e1 th1'^2) + L2 (n2 th2'' - e2 th2'^2) = a.
    const double th1d = -s.e2.dot(w) * s.inv_s12 / L1;
    const double th2d = s.e1.dot(w) * s.inv_s12 / L2;
    const double th1d2 = th1d * th1d;
    const double th2d2 = th2d * th2d;
    const double th1dd = -(s.e2.dot(a) + L1 * s.c12 * th1d2 + L2 * th2d2) * s.inv_s12 / L1;
    // Accelerations in the plane: elbow M_i, link 1's centre (half of it), B_i (the platform's).
    const Eigen::Vector2d a_M = L1 * (th1dd * n1 - th1d2 * s.e1);
    // Link 2 about M_i (its mass at M_i has no lever; the pin transmits no moment about the
    // axis): (B - M) x (-F_B + m2/2 g - m2/2 a_B) = 0, i.e. F_B . n2 = m2/2 (g - a_B) . n2.
    const double fb_n2 = 0.5 * m2 * (g_plane - a).dot(n2);
    // Link 1 about A_i: -L1 F_M . n1 + m1 L1/2 g . n1 = (m1 L1^2 / 3) th1'', with
    // F_M = F_B - m2 g + m2/2 (a_M + a_B) from link 2's Newton equation.
    const double fm_n1 = 0.5 * m1 * g_plane.dot(n1) - (m1 * L1 / 3.0) * th1dd;
    const double fb_n1 = fm_n1 + m2 * g_plane.dot(n1) - 0.5 * m2 * (a_M + a).dot(n1);
    // F_B = alpha e2 + beta n2 with beta = F_B . n2 and F_B . n1 = -alpha s12 + beta c12.
    const double alpha = (fb_n2 * s.c12 - fb_n1) * s.inv_s12;
    const Eigen::Vector2d fb = alpha * s.e2 + fb_n2 * n2;
    // Newton's equation of link 2 (mass centre at the middle: m2/2 (a_M + a_B)) and of link 1
    // (centre at L1/2: a_M / 2; A_i has no in-plane acceleration).
    const Eigen::Vector2d fm = fb - m2 * g_plane + 0.5 * m2 * (a_M + a);
    const Eigen::Vector2d fa = fm - m1 * g_plane + 0.5 * m1 * a_M;
    // Axial: the whole limb moves along axis i with the slider at q_i''. Slider: its net force
    // minus the joint's plus its weight; then link 1 and link 2, each F_outer = F_inner + m (g - a).
    const double free_axial = g[i] - qdd[i];
    const double fa_axial = slider_force[i] + m3 * free_axial;
    const double fm_axial = fa_axial + m1 * free_axial;
    const double fb_axial = fm_axial + m2 * free_axial;
    out.A.col(i) = limb_plane_to_base(i, fa);
    out.M.col(i) = limb_plane_to_base(i, fm);
    out.B.col(i) = limb_plane_to_base(i, fb);
    out.A(i, i) = fa_axial;
    out.M(i, i) = fm_axial;
    out.B(i, i) = fb_axial;
  }
}

KinematicsStatus joint_forces(const Model& model, const Eigen::Vector3d& q,
                              const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                              const Eigen::Vector3d& slider_force, KinematicsData& kin,
                              JointForces& out) {
  const KinematicsStatus st = inverse_kinematics(model, q, kin);
  if (st != KinematicsStatus::ok) return st;
  joint_forces_from_kinematics(model, kin, qd, qdd, slider_force, out);
  return st;
}

void JointForcePeaks::add(double t, const JointForces& f) {
  const auto take = [t](JointForcePeak& p, const Eigen::Vector3d& v) {
    const double n = v.norm();
    if (n > p.peak) {
      p.peak = n;
      p.time = t;
    }
  };
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    take(A[k], f.A.col(i));
    take(M[k], f.M.col(i));
    take(B[k], f.B.col(i));
  }
}

}  // namespace cpmsim
