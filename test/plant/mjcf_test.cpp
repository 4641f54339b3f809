// The exported model's tree coordinates against finite differences of the closed-form inverse
// kinematics and of the paper's chain (eq. 1-9), and the export's input checks. (That MuJoCo
// loads the model and agrees with our dynamics is mujoco_test.)
#include "cpmsim/plant/mjcf.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/trajectory/trajectory.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TreeState state_at(const Model& model, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                   const Eigen::Vector3d& qdd) {
  KinematicsData kin;
  TreeState s;
  EXPECT_EQ(tree_state(model, q, qd, qdd, kin, s), KinematicsStatus::ok);
  return s;
}

// The tree coordinates close every limb's chain: the paper's chain equations with the absolute
// angles th_i1 and th_i2 = th_i1 + relative angle give back q, and the platform joint undoes
// limb 1's turn.
TEST(Mjcf, TreeCoordinatesCloseTheChains) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 300 + k, 0.02)) {
      const TreeState s = state_at(model, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      const std::array<int, 3> first{0, 4, 7};
      for (int i = 0; i < 3; ++i) {
        const int j = first[static_cast<std::size_t>(i)];
        EXPECT_DOUBLE_EQ(s.qpos[j], q[i]);
        const double th1 = s.qpos[j + 1];
        const double th2 = th1 + s.qpos[j + 2];
        const Eigen::Vector3d p = platform_from_limb(model, q, th1, th2, i);
        EXPECT_LT((p - q).norm(), 1e-12) << "posture " << k << " limb " << i + 1;
      }
      EXPECT_NEAR(wrap(s.qpos[1] + s.qpos[2] + s.qpos[3]), 0.0, 1e-12);
    }
  }
}

// A = d(tree coordinates)/dq against central differences (h = 1e-6: truncation ~h^2 |q'''|,
// rounding ~1e-16/h, both below 1e-8 rad/m away from singularities).
TEST(Mjcf, JacobianMatchesFiniteDifferences) {
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 400 + k, 0.1)) {
      const TreeState s = state_at(model, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(c);
        const TreeState a = state_at(model, q + dq, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
        const TreeState b = state_at(model, q - dq, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
        for (int j = 0; j < kTreeJoints; ++j) {
          const double fd = wrap(a.qpos[j] - b.qpos[j]) / (2.0 * h);
          EXPECT_NEAR(s.A(j, c), fd, 1e-6 * std::max(1.0, std::abs(fd)))
              << "posture " << k << " joint " << tree_joint_names()[static_cast<std::size_t>(j)];
        }
      }
    }
  }
}

// Along a trajectory, qvel is the derivative of qpos and qacc that of qvel (central
// differences, h = 1e-4 s: error ~h^2 times the third derivative, below 1e-5 here).
TEST(Mjcf, VelocitiesAndAccelerationsAreTimeDerivatives) {
  const Trajectory traj(CircleTrajectory{});
  const double h = 1e-4;
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (double t = 0.05; t < 4.0; t += 0.37) {
      const TrajectoryPoint p = traj.at(t), a = traj.at(t + h), b = traj.at(t - h);
      KinematicsData kin;
      TreeState s, sa, sb;
      if (tree_state(model, p.q, p.qd, p.qdd, kin, s) != KinematicsStatus::ok) continue;
      ASSERT_EQ(tree_state(model, a.q, a.qd, a.qdd, kin, sa), KinematicsStatus::ok);
      ASSERT_EQ(tree_state(model, b.q, b.qd, b.qdd, kin, sb), KinematicsStatus::ok);
      for (int j = 0; j < kTreeJoints; ++j) {
        EXPECT_NEAR(s.qvel[j], wrap(sa.qpos[j] - sb.qpos[j]) / (2.0 * h), 1e-5);
        EXPECT_NEAR(s.qacc[j], (sa.qvel[j] - sb.qvel[j]) / (2.0 * h), 1e-5);
      }
    }
  }
}

TEST(Mjcf, ExportRejectsBadInput) {
  const Model model;
  const Eigen::Vector3d q0(0.6, 0.425, 0.3);
  EXPECT_THROW(export_mjcf(model, Eigen::Vector3d(5.0, 5.0, 5.0), {}), InputError);
  EXPECT_THROW(export_mjcf(model, Eigen::Vector3d::Constant(std::nan("")), {}), InputError);
  MjcfOptions o;
  o.solref = {0.0, 1.0};
  EXPECT_THROW(export_mjcf(model, q0, o), InputError);
  o = {};
  o.solimp[1] = 1.0;
  EXPECT_THROW(export_mjcf(model, q0, o), InputError);
  o = {};
  o.timestep = -1.0;
  EXPECT_THROW(export_mjcf(model, q0, o), InputError);
  o = {};
  o.axial_inertia_fraction = 3.0;
  EXPECT_THROW(export_mjcf(model, q0, o), InputError);
  EXPECT_EQ(link2_mass_from_name("rod"), Link2Mass::rod);
  EXPECT_EQ(link2_mass_from_name("lumped"), Link2Mass::lumped);
  EXPECT_FALSE(link2_mass_from_name("beam").has_value());
}

TEST(Mjcf, MotorLimitsFollowMaxForce) {
  const Model model;
  const Eigen::Vector3d q0(0.6, 0.425, 0.3);
  MjcfOptions o;
  o.max_force = 120.0;
  const std::string limited = export_mjcf(model, q0, o);
  EXPECT_NE(limited.find("ctrlrange=\"-120 120\""), std::string::npos);
  EXPECT_NE(limited.find("forcerange=\"-120 120\""), std::string::npos);
  o.max_force = std::numeric_limits<double>::infinity();
  const std::string unlimited = export_mjcf(model, q0, o);
  EXPECT_EQ(unlimited.find("ctrlrange"), std::string::npos);
  EXPECT_NE(unlimited.find("ctrllimited=\"false\""), std::string::npos);
}

}  // namespace
}  // namespace cpmsim
