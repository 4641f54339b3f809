#include "cpmsim/kinematics/kinematics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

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

namespace {

// The model's constants the inverse kinematics needs, read once into locals (stores into the
// output could otherwise alias them and force reloads).
struct IkConstants {
  double L1, inv_L1, inv_L2, L1sq, c, inv_L1L2, L1L2, minus_L2;
  explicit IkConstants(const Model& m)
      : L1(m.L1()),
        inv_L1(m.inv_L1()),
        inv_L2(m.inv_L2()),
        L1sq(m.L1_squared()),
        c(m.L1sq_minus_L2sq()),
        inv_L1L2(m.inv_L1() * m.inv_L2()),
        L1L2(m.L1() * m.L2()),
        minus_L2(-m.L2()) {}
};

// One limb at limb-plane coordinates (u, v): fills s and limb i's row of Gamma on (u, v),
// (g_u, g_v). False if the limb cannot reach (u, v).
inline bool solve_limb(const IkConstants& k, double u, double v, double sigma, LimbSolution& s,
                       double& gu, double& gv) {
  // With r = |(u, v)|, a = (r^2 + L1^2 - L2^2) / (2 r) is the distance from A_i, along A_i B_i,
  // to the foot of the elbow M_i and h its height above that line (h^2 = L1^2 - a^2). Only
  // the products p = a r and hr = h r are needed: (hr)^2 = L1^2 r^2 - p^2, without sqrt(r^2).
  // (hr)^2 < 0 (or r = 0, or NaN) means the limb cannot reach (u, v).
  const double r2 = u * u + v * v;
  const double p = 0.5 * (r2 + k.c);
  const double hr2 = k.L1sq * r2 - p * p;
  if (!(r2 > 0.0) || !(hr2 >= 0.0) || !(hr2 < std::numeric_limits<double>::infinity())) {
    return false;
  }
  const double root = std::sqrt(hr2);
  const double hr = sigma * root;
  // Two divisions, both off the other's path: 1 / r^2 runs beside the square root (one division
  // of their product would wait for both: slower, measured).
  const double inv_r2 = 1.0 / r2;
  const double inv_hr = sigma / root;  // +-inf on the workspace boundary (a singular limb)
  // e1 = (a n + h t) / L1 with n = (u, v) / r, t = (-n_y, n_x): (p (u, v) + hr (-v, u)) / (L1 r^2).
  const double k1 = k.inv_L1 * inv_r2;
  const double e1x = (p * u - hr * v) * k1;
  const double e1y = (p * v + hr * u) * k1;
  const double e2x = (u - k.L1 * e1x) * k.inv_L2;
  const double e2y = (v - k.L1 * e1y) * k.inv_L2;
  s.uv = {u, v};
  s.e1 = {e1x, e1y};
  s.e2 = {e2x, e2y};
  s.s12 = hr * k.inv_L1L2;  // sin(th1 - th2) = h r / (L1 L2)
  s.inv_s12 = k.L1L2 * inv_hr;
  s.c12 = e1x * e2x + e1y * e2y;
  // Gamma's row: -(cos th_i2, sin th_i2) / (L1 sin(th_i1 - th_i2)), and 1 / (L1 s12) = L2 / hr.
  const double g = k.minus_L2 * inv_hr;
  gu = g * e2x;
  gv = g * e2y;
  return true;
}

}  // namespace

KinematicsStatus inverse_kinematics(const Model& model, const Eigen::Vector3d& q,
                                    KinematicsData& data) {
  const IkConstants k(model);
  const double L = model.L();
  // Limb-plane coordinates (limb_plane_coordinates): limb 1 (y - L, z), limb 2 (z, x - L),
  // limb 3 (x, D - L - y).
  const double x = q.x(), y = q.y(), z = q.z();
  double g[3][2];
  int failed = -1;
  if (!solve_limb(k, y - L, z, model.sigma(0), data.limb[0], g[0][0], g[0][1])) {
    failed = 0;
  } else if (!solve_limb(k, z, x - L, model.sigma(1), data.limb[1], g[1][0], g[1][1])) {
    failed = 1;
  } else if (!solve_limb(k, x, (model.D() - L) - y, model.sigma(2), data.limb[2], g[2][0],
                         g[2][1])) {
    failed = 2;
  }
  Eigen::Matrix3d& G = data.Gamma;
  if (failed >= 0) {
    data.status = KinematicsStatus::unreachable;
    data.failed_limb = failed;
    G.setZero();
    return data.status;
  }
  // Row i of Gamma on (u, v) = (y, z) for limb 1, (z, x) for limb 2, (x, -y) for limb 3; each
  // row is zero in its slider's own column.
  G << 0.0, g[0][0], g[0][1],  //
      g[1][1], 0.0, g[1][0],   //
      g[2][0], -g[2][1], 0.0;
  data.status = KinematicsStatus::ok;
  data.failed_limb = -1;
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
  // Limb-plane velocities (plane_rate): (y, z), (z, x), (x, -y).
  return {detail::limb_gamma_dot_qd(model, data.limb[0], qd.y(), qd.z()),
          detail::limb_gamma_dot_qd(model, data.limb[1], qd.z(), qd.x()),
          detail::limb_gamma_dot_qd(model, data.limb[2], qd.x(), -qd.y())};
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

std::string workspace_exit_message(const Model& model, const Eigen::Vector3d& q, int limb) {
  return fmt::format(
      "({:.6g}, {:.6g}, {:.6g}) m is outside the workspace: limb {} would need a reach of {:.6g} "
      "m, outside [|L1 - L2|, L1 + L2] = [{:.6g}, {:.6g}] m",
      q.x(), q.y(), q.z(), limb + 1, limb_plane_coordinates(model, q, limb).norm(),
      std::abs(model.L1() - model.L2()), model.L1() + model.L2());
}

}  // namespace cpmsim
