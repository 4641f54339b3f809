#pragma once
/// \file kinematics.hpp
/// Kinematics of the 3-PRRR CPM (paper eq. 1-10). Each limb i moves in the plane normal to its
/// slider as a planar two-link arm from A_i to B_i; in limb-plane coordinates (u, v):
///   (u, v) = L1 (cos th_i1, sin th_i1) + L2 (cos th_i2, sin th_i2),
/// limb 1: (u, v) = (y - L, z); limb 2: (z, x - L); limb 3: (x, D - L - y).
/// The closed form used here needs, per limb, one square root and two divisions and no
/// trigonometry (not even the reach r = |A_i B_i| itself); angles are produced only on request
/// (passive_angles).
/// Limbs are numbered 1-3 as in the paper (and in the CLI's messages and JSON); a `limb`
/// argument or field of the library is the 0-based index, limb number - 1.

#include <array>

#include <string>

#include <Eigen/Core>

#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// Outcome of an inverse-kinematics evaluation.
enum class KinematicsStatus {
  ok,           ///< every limb reaches its point
  unreachable,  ///< |L1 - L2| <= r <= L1 + L2 fails for some limb (or a non-finite input)
};

/// Per-limb solution: unit vectors of both links in the limb plane and their relative angle.
struct LimbSolution {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< limb-plane coordinates of B_i from A_i [m]
  Eigen::Vector2d e1 = Eigen::Vector2d::UnitX();  ///< (cos th_i1, sin th_i1)
  Eigen::Vector2d e2 = Eigen::Vector2d::UnitX();  ///< (cos th_i2, sin th_i2)
  double s12 = 0.0;  ///< sin(th_i1 - th_i2); 0 at a singularity (links aligned)
  double c12 = 1.0;  ///< cos(th_i1 - th_i2)
  double inv_s12 = 0.0;  ///< 1 / sin(th_i1 - th_i2) (inf at a singularity)
};

/// Work data of inverse kinematics at one platform position q.
struct alignas(64) KinematicsData {
  std::array<LimbSolution, 3> limb;
  /// Gamma = d th_1 / d q (eq. 30): row i maps q_dot to th_dot_i1 [rad/m]. Limb i's row does not
  /// depend on q_i (its slider's own axis), so Gamma(0,0) = Gamma(1,1) = Gamma(2,2) = 0.
  Eigen::Matrix3d Gamma = Eigen::Matrix3d::Zero();
  KinematicsStatus status = KinematicsStatus::unreachable;
  /// 0-based index of the first limb that failed, -1 if none; the paper's limb number (used in
  /// messages and JSON) is index + 1.
  int failed_limb = -1;
};

/// Passive joint angles th_i1, th_i2 of the three limbs [rad], in (-pi, pi].
struct PassiveAngles {
  Eigen::Vector3d theta1 = Eigen::Vector3d::Zero();  ///< th_11, th_21, th_31
  Eigen::Vector3d theta2 = Eigen::Vector3d::Zero();  ///< th_12, th_22, th_32
};

/// Positions of the joints of every limb in the base frame [m]: slider A_i, elbow M_i, platform
/// joint B_i (column i of each matrix is limb i+1).
struct JointPositions {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
};

/// Limb-plane coordinates (u, v) of B_i relative to A_i for limb i (0-based) [m].
Eigen::Vector2d limb_plane_coordinates(const Model& model, const Eigen::Vector3d& q, int limb);

/// Maps a vector (p, r) of limb i's plane (u, v axes) into the base frame.
Eigen::Vector3d limb_plane_to_base(int limb, const Eigen::Vector2d& w);

/// Inverse kinematics at q: both link directions of every limb for the model's posture, and
/// Gamma. Never throws or allocates; the status says whether every limb reaches q.
KinematicsStatus inverse_kinematics(const Model& model, const Eigen::Vector3d& q,
                                    KinematicsData& data);

/// Forward kinematics of the actuated joints (eq. 10): the identity, q = (d1, d2, d3).
inline Eigen::Vector3d forward_kinematics(const Eigen::Vector3d& d) { return d; }

/// Platform centre P computed along limb i's chain from its slider displacement d (= q) and its
/// passive angles: A_i + L1 e(th_i1) + L2 e(th_i2), minus the platform offset of B_i [m].
/// Only the two in-plane coordinates come from the chain; the third is the slider's (eq. 1-9).
Eigen::Vector3d platform_from_limb(const Model& model, const Eigen::Vector3d& d, double theta1,
                                   double theta2, int limb);

/// The passive angles (atan2 of the link directions) from a solved KinematicsData.
PassiveAngles passive_angles(const KinematicsData& data);

/// Joint positions A_i, M_i, B_i in the base frame for the solved data at q.
JointPositions joint_positions(const Model& model, const Eigen::Vector3d& q,
                               const KinematicsData& data);

/// Singularity measure of limb i (0-based index; the paper's limb i + 1): |sin(th_i1 - th_i2)|,
/// 1 with the links at right angles and 0 with them aligned (where Gamma is unbounded).
inline double singularity_measure(const KinematicsData& data, int limb) {
  const double s = data.limb[static_cast<std::size_t>(limb)].s12;
  return s < 0.0 ? -s : s;
}

/// dGamma/dt q_dot: the velocity part of th_ddot = Gamma q_ddot + dGamma/dt q_dot [rad/s^2],
/// analytic, for solved data at q. Never throws or allocates.
Eigen::Vector3d gamma_dot_times_qd(const Model& model, const KinematicsData& data,
                                   const Eigen::Vector3d& qd);

namespace detail {
/// Limb i's entry of dGamma/dt q_dot for its limb-plane velocity (w_u, w_v) (plane_rate): the
/// velocity part of th_i1_ddot [rad/s^2]. From the e2-component of the limb's acceleration:
/// -(L1 c12 th1d^2 + L2 th2d^2) / (L1 s12), th1d = -(e2 . w) / (L1 s12), th2d = (e1 . w) / (L2 s12).
inline double limb_gamma_dot_qd(const Model& model, const LimbSolution& s, double wu, double wv) {
  const double ka = s.inv_s12 * model.inv_L1();
  const double th1d = -(s.e2.x() * wu + s.e2.y() * wv) * ka;
  const double th2d = (s.e1.x() * wu + s.e1.y() * wv) * (s.inv_s12 * model.inv_L2());
  return -(model.L1() * s.c12 * th1d * th1d + model.L2() * th2d * th2d) * ka;
}
}  // namespace detail

/// The full matrix dGamma/dt along q_dot (analytic) [rad/(m s)].
Eigen::Matrix3d gamma_dot(const Model& model, const KinematicsData& data,
                          const Eigen::Vector3d& qd);

/// Passive link-2 rates th_dot_i2 for solved data at q [rad/s].
Eigen::Vector3d link2_rates(const Model& model, const KinematicsData& data,
                            const Eigen::Vector3d& qd);

/// True when every limb reaches q in the model's posture.
bool is_reachable(const Model& model, const Eigen::Vector3d& q);

/// Why q is outside the workspace for `limb` (0-based, as KinematicsData::failed_limb; the
/// message names the paper's limb i = limb + 1):
/// "(x, y, z) m is outside the workspace: limb i would need a reach of r m, outside
/// [|L1 - L2|, L1 + L2] = [a, b] m". For messages (allocates; not for the hot path).
std::string workspace_exit_message(const Model& model, const Eigen::Vector3d& q, int limb);

}  // namespace cpmsim
