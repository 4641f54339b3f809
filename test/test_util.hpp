#pragma once
// Shared helpers of the tests: seeded random reachable points, well away from singularities.

#include <random>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim::test {

/// Up to n seeded random points of the box [0, 0.9]^3 that every limb reaches in the model's
/// posture with |sin(th_i1 - th_i2)| >= min_measure.
inline std::vector<Eigen::Vector3d> random_reachable_points(const Model& model, int n,
                                                            unsigned seed,
                                                            double min_measure = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 0.9);
  std::vector<Eigen::Vector3d> out;
  KinematicsData kin;
  for (int tries = 0; tries < 200 * n && static_cast<int>(out.size()) < n; ++tries) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    if (inverse_kinematics(model, q, kin) != KinematicsStatus::ok) continue;
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = ok && singularity_measure(kin, i) >= min_measure;
    if (ok) out.push_back(q);
  }
  return out;
}

inline Eigen::Vector3d random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

inline Model model_with_posture(int index, RobotParams p = {}) {
  p.posture = posture_from_index(index);
  return Model(p);
}

}  // namespace cpmsim::test
