#pragma once
// Internal to the library: a vector's component along the in-plane normal of link 1 of a limb,
// shared by the dynamics (gravity's potential) and the identification regressor (its columns C
// and E), which must agree to the bit.

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"

namespace cpmsim::detail {

/// v . n_i1 with n_i1 = (-sin th_i1, cos th_i1) in limb i's plane mapped into the base frame
/// (limb_plane_to_base: (u, v) -> (y, z), (z, x), (x, -y) for limbs 0, 1, 2). For v = g it is
/// g . d(base position of M_i)/d th_i1 / L1, the only way the passive angles enter the potential.
inline double along_link1_normal(const Eigen::Vector3d& v, const LimbSolution& s, int limb) {
  const double nx = -s.e1.y();
  const double ny = s.e1.x();
  switch (limb) {
    case 0:  // (u, v) -> (y, z)
      return v.y() * nx + v.z() * ny;
    case 1:  // (u, v) -> (z, x)
      return v.z() * nx + v.x() * ny;
    default:  // (u, v) -> (x, -y)
      return v.x() * nx - v.y() * ny;
  }
}

}  // namespace cpmsim::detail
