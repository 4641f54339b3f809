#include "cpmsim/kinematics.hpp"

#include <cmath>

namespace cpmsim {

namespace {

// Partial derivatives of the limb-plane coordinates with respect to q: u = du . q + u0,
// v = dv . q + v0 (PAPER-NOTES, "Coordinates and limbs").
struct LimbMap {
  Eigen::Vector3d du;
  Eigen::Vector3d dv;
};

inline LimbMap limb_map(int limb) {
  switch (limb) {
    case 0:
      return {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    case 1:
      return {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
    default:
      return {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  }
}

// Rate of the limb-plane coordinates (u_dot, v_dot) for platform velocity qd.
inline Eigen::Vector2d plane_rate(int limb, const Eigen::Vector3d& qd) {
  switch (limb) {
    case 0:
      return {qd.y(), qd.z()};
    case 1:
      return {qd.z(), qd.x()};
    default:
      return {qd.x(), -qd.y()};
  }
}

inline Eigen::Vector3d slider_position(const Model& model, const Eigen::Vector3d& q, int limb) {
  switch (limb) {
    case 0:
      return {q.x(), 0.0, 0.0};
    case 1:
      return {0.0, q.y(), 0.0};
    default:
      return {0.0, model.D(), q.z()};
  }
}

}  // namespace

Eigen::Vector3d limb_plane_to_base(int limb, const Eigen::Vector2d& w) {
  switch (limb) {
    case 0:
      return {0.0, w.x(), w.y()};
    case 1:
      return {w.y(), 0.0, w.x()};
    default:
      return {w.x(), -w.y(), 0.0};
  }
}

Eigen::Vector2d limb_plane_coordinates(const Model& model, const Eigen::Vector3d& q, int limb) {
  const double L = model.L();
  switch (limb) {
    case 0:
      return {q.y() - L, q.z()};
    case 1:
      return {q.z(), q.x() - L};
    default:
      return {q.x(), model.D() - L - q.y()};
  }
}

KinematicsStatus inverse_kinematics(const Model& model, const Eigen::Vector3d& q,
                                    KinematicsData& data) {
  const double L1 = model.L1();
  const double L2 = model.L2();
  const double L1sq_minus_L2sq = L1 * L1 - L2 * L2;
  data.status = KinematicsStatus::ok;
  data.failed_limb = -1;
  for (int i = 0; i < 3; ++i) {
    LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    s.uv = limb_plane_coordinates(model, q, i);
    const double r2 = s.uv.squaredNorm();
    const double r = std::sqrt(r2);
    // Distance from A_i, along A_i B_i, to the foot of the elbow M_i; h is the elbow's height
    // above that line. h^2 < 0 (or r = 0, or NaN) means limb i cannot reach q.
    const double a = (r2 + L1sq_minus_L2sq) / (2.0 * r);
    const double h2 = L1 * L1 - a * a;
    if (!(r > 0.0) || !(h2 >= 0.0) || !std::isfinite(a)) {
      data.status = KinematicsStatus::unreachable;
      data.failed_limb = i;
      data.Gamma.setZero();
      return data.status;
    }
    const double sigma = static_cast<double>(model.posture()[static_cast<std::size_t>(i)]);
    const double h = sigma * std::sqrt(h2);
    const Eigen::Vector2d n = s.uv / r;
    const Eigen::Vector2d t(-n.y(), n.x());
    s.e1 = (a * n + h * t) / L1;
    s.e2 = ((r - a) * n - h * t) / L2;
    s.s12 = h * r / (L1 * L2);
    s.c12 = s.e1.dot(s.e2);
    // Row i of Gamma: -(cos th_i2, sin th_i2) / (L1 sin(th_i1 - th_i2)) on (u, v).
    const LimbMap map = limb_map(i);
    const double k = -1.0 / (L1 * s.s12);
    data.Gamma.row(i) = (k * (s.e2.x() * map.du + s.e2.y() * map.dv)).transpose();
  }
  return data.status;
}

Eigen::Vector3d platform_from_limb(const Model& model, const Eigen::Vector3d& d, double theta1,
                                   double theta2, int limb) {
  const Eigen::Vector2d uv = model.L1() * Eigen::Vector2d(std::cos(theta1), std::sin(theta1)) +
                             model.L2() * Eigen::Vector2d(std::cos(theta2), std::sin(theta2));
  const double L = model.L();
  switch (limb) {
    case 0:
      return {d.x(), uv.x() + L, uv.y()};
    case 1:
      return {uv.y() + L, d.y(), uv.x()};
    default:
      return {uv.x(), model.D() - L - uv.y(), d.z()};
  }
}

PassiveAngles passive_angles(const KinematicsData& data) {
  PassiveAngles out;
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    out.theta1[i] = std::atan2(s.e1.y(), s.e1.x());
    out.theta2[i] = std::atan2(s.e2.y(), s.e2.x());
  }
  return out;
}

JointPositions joint_positions(const Model& model, const Eigen::Vector3d& q,
                               const KinematicsData& data) {
  JointPositions out;
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a = slider_position(model, q, i);
    out.A.col(i) = a;
    out.M.col(i) = a + limb_plane_to_base(i, model.L1() * s.e1);
    out.B.col(i) = a + limb_plane_to_base(i, s.uv);
  }
  return out;
}

Eigen::Vector3d link2_rates(const Model& model, const KinematicsData& data,
                            const Eigen::Vector3d& qd) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    out[i] = s.e1.dot(plane_rate(i, qd)) / (model.L2() * s.s12);
  }
  return out;
}

Eigen::Vector3d gamma_dot_times_qd(const Model& model, const KinematicsData& data,
                                   const Eigen::Vector3d& qd) {
  const double L1 = model.L1();
  const double L2 = model.L2();
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    const Eigen::Vector2d w = plane_rate(i, qd);
    const double inv_s = 1.0 / s.s12;
    const double th1d = -s.e2.dot(w) * inv_s / L1;
    const double th2d = s.e1.dot(w) * inv_s / L2;
    // Velocity part of th_i1_ddot, from the e2-component of the limb's acceleration.
    out[i] = -(L1 * s.c12 * th1d * th1d + L2 * th2d * th2d) * inv_s / L1;
  }
  return out;
}

Eigen::Matrix3d gamma_dot(const Model& model, const KinematicsData& data,
                          const Eigen::Vector3d& qd) {
  const double L1 = model.L1();
  const double L2 = model.L2();
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& s = data.limb[static_cast<std::size_t>(i)];
    const LimbMap map = limb_map(i);
    const Eigen::Vector2d w = plane_rate(i, qd);
    const double th1d = -s.e2.dot(w) / (L1 * s.s12);
    const double th2d = s.e1.dot(w) / (L2 * s.s12);
    const Eigen::Vector2d n2(-s.e2.y(), s.e2.x());
    const Eigen::Vector3d p_e2 = s.e2.x() * map.du + s.e2.y() * map.dv;
    const Eigen::Vector3d p_n2 = n2.x() * map.du + n2.y() * map.dv;
    // d/dt of -(e2 . d(u,v)/dq) / (L1 s12), with e2_dot = n2 th2d, s12_dot = c12 (th1d - th2d).
    out.row(i) = (-p_n2 * th2d / (L1 * s.s12) +
                  p_e2 * s.c12 * (th1d - th2d) / (L1 * s.s12 * s.s12))
                     .transpose();
  }
  return out;
}

bool is_reachable(const Model& model, const Eigen::Vector3d& q) {
  KinematicsData data;
  return inverse_kinematics(model, q, data) == KinematicsStatus::ok;
}

}  // namespace cpmsim
