#include "cpmsim/identification/regressor.hpp"

#include <cmath>

#include "../kinematics/link_normal.hpp"

namespace cpmsim {

namespace {

inline double sign_of(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

inline Eigen::Vector3d gravity_direction(const Model& model) {
  const double n = model.gravity().norm();
  return n > 0.0 ? Eigen::Vector3d(model.gravity() / n) : Eigen::Vector3d::Zero();
}

// Columns C, E and the friction columns, shared by both regressors.
inline void fill_gravity_and_friction(const Model& model, const KinematicsData& kin,
                                      const Eigen::Vector3d& qd, Regressor& Y) {
  const Eigen::Vector3d g_hat = gravity_direction(model);
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) {
    w[i] = -detail::along_link1_normal(g_hat, kin.limb[static_cast<std::size_t>(i)], i);
  }
  Y.col(kParamC).noalias() = kin.Gamma.transpose() * w;
  Y.col(kParamE) = -g_hat;
  Y.middleCols<6>(kParamViscous).setZero();
  for (int i = 0; i < 3; ++i) {
    Y(i, kParamViscous + i) = qd[i];
    Y(i, kParamCoulomb + i) = sign_of(qd[i]);
  }
}

}  // namespace

const char* base_parameter_name(int j) {
  static const char* const names[kNumBaseParameters] = {
      "A",          "B",          "C",          "E",          "viscous_x",
      "viscous_y",  "viscous_z",  "coulomb_x",  "coulomb_y",  "coulomb_z"};
  return j >= 0 && j < kNumBaseParameters ? names[j] : "?";
}

BaseParameters base_parameters(const Model& model, const FrictionParams& friction) {
  BaseParameters theta;
  theta << model.A(), model.B(), model.C(), model.E(), friction.viscous, friction.coulomb;
  return theta;
}

BaseParameters base_parameters(const Model& model) {
  BaseParameters theta;
  theta << model.A(), model.B(), model.C(), model.E(), model.viscous(), model.coulomb();
  return theta;
}

void regressor(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& qd,
               const Eigen::Vector3d& qdd, Regressor& Y) {
  const Eigen::Matrix3d& G = kin.Gamma;
  // th1'' = Gamma q'' + dGamma/dt q', limb by limb on the limb-plane velocities.
  const Eigen::Vector3d gdqd(detail::limb_gamma_dot_qd(model, kin.limb[0], qd.y(), qd.z()),
                             detail::limb_gamma_dot_qd(model, kin.limb[1], qd.z(), qd.x()),
                             detail::limb_gamma_dot_qd(model, kin.limb[2], qd.x(), -qd.y()));
  const Eigen::Vector3d th1dd = G * qdd + gdqd;
  Y.col(kParamA) = 2.0 * qdd;
  Y.col(kParamB).noalias() = 2.0 * (G.transpose() * th1dd);
  fill_gravity_and_friction(model, kin, qd, Y);
}

void slotine_li_regressor(const Model& model, const KinematicsData& kin,
                          const Eigen::Vector3d& qd, const Eigen::Vector3d& qr_d,
                          const Eigen::Vector3d& qr_dd, Regressor& Y) {
  const Eigen::Matrix3d& G = kin.Gamma;
  const Eigen::Matrix3d Gd = gamma_dot(model, kin, qd);
  const Eigen::Vector3d v = G * qr_dd + Gd * qr_d;
  Y.col(kParamA) = 2.0 * qr_dd;
  Y.col(kParamB).noalias() = 2.0 * (G.transpose() * v);
  fill_gravity_and_friction(model, kin, qd, Y);
}

KinematicsStatus compute_regressor(const Model& model, const Eigen::Vector3d& q,
                                   const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                   KinematicsData& kin, Regressor& Y) {
  const KinematicsStatus st = inverse_kinematics(model, q, kin);
  if (st == KinematicsStatus::ok) regressor(model, kin, qd, qdd, Y);
  return st;
}

}  // namespace cpmsim
