#pragma once
// The opening that the adaptive and sliding-mode laws share (Slotine & Li 1987): the sliding
// variable, the reference velocity and acceleration, and the regressor at them. Internal to the
// library; allocation-free, never throws.

#include <Eigen/Core>

#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim::detail {

/// With e = q_d - q: s = e' + Lambda e, q_r' = q_d' + Lambda e, q_r'' = q_d'' + Lambda e', and Y =
/// Y(q, q', q_r', q_r'') (slotine_li_regressor), so that Y theta = M q_r'' + G q_r' + K + the
/// friction at q'. Solves the kinematics at q into kin first; false (s and Y untouched) when q is
/// outside the model's workspace.
inline bool slotine_li_reference(const Model& model, const TrajectoryPoint& ref,
                                 const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                 const Eigen::Vector3d& lambda, KinematicsData& kin,
                                 Eigen::Vector3d& s, Regressor& Y) {
  if (inverse_kinematics(model, q, kin) != KinematicsStatus::ok) return false;
  const Eigen::Vector3d e = ref.q - q;
  const Eigen::Vector3d edot = ref.qd - qd;
  s = edot + lambda.cwiseProduct(e);
  const Eigen::Vector3d qr_d = ref.qd + lambda.cwiseProduct(e);
  const Eigen::Vector3d qr_dd = ref.qdd + lambda.cwiseProduct(edot);
  slotine_li_regressor(model, kin, qd, qr_d, qr_dd, Y);
  return true;
}

}  // namespace cpmsim::detail
