// Kinematics against independent oracles: the paper's chain equations (eq. 1-9), its printed
// Gamma (eq. 30), central differences, and the values of docs/paper-notes.md.
#include "cpmsim/kinematics/kinematics.hpp"
#include "support/constants.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TEST(Kinematics, PaperNotesAnglesAtStartPoint) {
  const Model model;  // posture (+1, -1, -1)
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(model, {0.6, 0.425, 0.3}, kin), KinematicsStatus::ok);
  const PassiveAngles a = passive_angles(kin);
  // docs/paper-notes.md ("Postures"), rounded to 4 decimals.
  EXPECT_NEAR(a.theta1[0], 1.5605, 5e-5);
  EXPECT_NEAR(a.theta1[1], 0.3345, 5e-5);
  EXPECT_NEAR(a.theta1[2], 0.0505, 5e-5);
}

TEST(Kinematics, PostureIndexRoundTrip) {
  for (int k = 0; k < 8; ++k) EXPECT_EQ(posture_index(posture_from_index(k)), k);
  EXPECT_EQ(posture_from_index(0), (Posture{1, 1, 1}));
  EXPECT_EQ(posture_from_index(7), (Posture{-1, -1, -1}));
}

// The paper's eq. 1-2, 4-5, 7-8 with the solved angles give back the platform position, for all
// eight postures; the two postures of a limb mirror each other about the line A_i B_i.
TEST(Kinematics, SatisfiesThePapersChainEquations) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    const RobotParams& p = model.params();
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 50, 100 + k, 0.0)) {
      KinematicsData kin;
      ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
      const PassiveAngles a = passive_angles(kin);
      const double x = q.x(), y = q.y(), z = q.z();
      EXPECT_NEAR(y, p.L1 * std::cos(a.theta1[0]) + p.L2 * std::cos(a.theta2[0]) + p.L, 1e-12);
      EXPECT_NEAR(z, p.L1 * std::sin(a.theta1[0]) + p.L2 * std::sin(a.theta2[0]), 1e-12);
      EXPECT_NEAR(z, p.L1 * std::cos(a.theta1[1]) + p.L2 * std::cos(a.theta2[1]), 1e-12);
      EXPECT_NEAR(x, p.L1 * std::sin(a.theta1[1]) + p.L2 * std::sin(a.theta2[1]) + p.L, 1e-12);
      EXPECT_NEAR(x, p.L1 * std::cos(a.theta1[2]) + p.L2 * std::cos(a.theta2[2]), 1e-12);
      EXPECT_NEAR(y, p.D - p.L - p.L1 * std::sin(a.theta1[2]) - p.L2 * std::sin(a.theta2[2]),
                  1e-12);
    }
  }
}

TEST(Kinematics, PosturesAreMirrorImages) {
  const Model plus(RobotParams{});
  RobotParams rp;
  rp.posture = {-1, +1, +1};
  const Model minus(rp);
  for (const Eigen::Vector3d& q : test::random_reachable_points(plus, 30, 7, 0.05)) {
    KinematicsData a, b;
    ASSERT_EQ(inverse_kinematics(plus, q, a), KinematicsStatus::ok);
    ASSERT_EQ(inverse_kinematics(minus, q, b), KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i) {
      // th1 = atan2(v, u) +- acos(...): the mean of the two elbows is the direction of A_i B_i.
      const Eigen::Vector2d& uv = a.limb[i].uv;
      const double mid = std::atan2(uv.y(), uv.x());
      const double ta = passive_angles(a).theta1[i];
      const double tb = passive_angles(b).theta1[i];
      EXPECT_NEAR(wrap(ta - mid), -wrap(tb - mid), 1e-12);
      EXPECT_NEAR(a.limb[i].s12, -b.limb[i].s12, 1e-12);
    }
  }
}

TEST(Kinematics, InverseThenForwardRoundTrip) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 200 + k, 0.0)) {
      KinematicsData kin;
      ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
      const PassiveAngles a = passive_angles(kin);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d p = platform_from_limb(model, q, a.theta1[i], a.theta2[i], i);
        EXPECT_LT((p - q).norm(), 1e-12) << "posture " << k << " limb " << i;
      }
    }
  }
}

// Eq. 10 through the joints. The slider displacements d_i are read off the sliders A_i, which
// must lie on their guides: limb 1's on the X axis, limb 2's on the Y axis, limb 3's on the line
// x = 0, y = D parallel to Z. Forward kinematics of those d must then put the platform where
// every limb's chain from its slider, A_i + L1 e(th_i1) + L2 e(th_i2) in the limb's plane (eq. 1-2,
// 4-5, 7-8 as vectors, written out here from the angles alone), meets its platform joint B_i on
// the platform's edge: P - (0, L, 0), P - (L, 0, 0) and P + (0, L, 0).
TEST(Kinematics, ForwardKinematicsOfTheSliderPositionsClosesEveryLimb) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    const RobotParams& rp = model.params();
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 250 + k, 0.0)) {
      KinematicsData kin;
      ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
      const PassiveAngles a = passive_angles(kin);
      const JointPositions j = joint_positions(model, q, kin);
      const Eigen::Vector3d d(j.A(0, 0), j.A(1, 1), j.A(2, 2));
      const Eigen::Vector3d A1(d[0], 0.0, 0.0), A2(0.0, d[1], 0.0), A3(0.0, rp.D, d[2]);
      EXPECT_LT((j.A.col(0) - A1).norm(), 1e-15);
      EXPECT_LT((j.A.col(1) - A2).norm(), 1e-15);
      EXPECT_LT((j.A.col(2) - A3).norm(), 1e-15);
      const Eigen::Vector3d P = forward_kinematics(d);
      EXPECT_LT((P - q).norm(), 1e-15) << "posture " << k;
      // (u, v) of each limb: L1 (cos th_i1, sin th_i1) + L2 (cos th_i2, sin th_i2).
      Eigen::Vector3d u, v;
      for (int i = 0; i < 3; ++i) {
        u[i] = rp.L1 * std::cos(a.theta1[i]) + rp.L2 * std::cos(a.theta2[i]);
        v[i] = rp.L1 * std::sin(a.theta1[i]) + rp.L2 * std::sin(a.theta2[i]);
      }
      const Eigen::Vector3d B1 = A1 + Eigen::Vector3d(0.0, u[0], v[0]);
      const Eigen::Vector3d B2 = A2 + Eigen::Vector3d(v[1], 0.0, u[1]);
      const Eigen::Vector3d B3 = A3 + Eigen::Vector3d(u[2], -v[2], 0.0);
      EXPECT_LT((B1 - (P - Eigen::Vector3d(0.0, rp.L, 0.0))).norm(), 1e-12) << "posture " << k;
      EXPECT_LT((B2 - (P - Eigen::Vector3d(rp.L, 0.0, 0.0))).norm(), 1e-12) << "posture " << k;
      EXPECT_LT((B3 - (P + Eigen::Vector3d(0.0, rp.L, 0.0))).norm(), 1e-12) << "posture " << k;
      // The library's B_i are the same points.
      EXPECT_LT((j.B.col(0) - B1).norm(), 1e-12);
      EXPECT_LT((j.B.col(1) - B2).norm(), 1e-12);
      EXPECT_LT((j.B.col(2) - B3).norm(), 1e-12);
    }
  }
}

TEST(Kinematics, JointPositionsHaveLinkLengths) {
  const Model model;
  for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 3, 0.0)) {
    KinematicsData kin;
    ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
    const JointPositions j = joint_positions(model, q, kin);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((j.M.col(i) - j.A.col(i)).norm(), 0.5, 1e-12);
      EXPECT_NEAR((j.B.col(i) - j.M.col(i)).norm(), 0.373, 1e-12);
      // Each limb moves in the plane normal to its slider axis: A_i, M_i, B_i share that
      // coordinate, which is the slider's.
      EXPECT_NEAR(j.M(i, i), q[i], 1e-12);
      EXPECT_NEAR(j.B(i, i), q[i], 1e-12);
    }
    // B_i on the platform edge: P - (0, L, 0), P - (L, 0, 0), P + (0, L, 0).
    EXPECT_LT((j.B.col(0) - (q - Eigen::Vector3d(0, 0.105, 0))).norm(), 1e-12);
    EXPECT_LT((j.B.col(1) - (q - Eigen::Vector3d(0.105, 0, 0))).norm(), 1e-12);
    EXPECT_LT((j.B.col(2) - (q + Eigen::Vector3d(0, 0.105, 0))).norm(), 1e-12);
  }
}

// Gamma as printed in eq. 30, typed in from the paper.
Eigen::Matrix3d paper_gamma(const RobotParams& p, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& th1) {
  const double x = q.x(), y = q.y(), z = q.z(), L = p.L, L1 = p.L1, D = p.D;
  const double s1 = std::sin(th1[0]), c1 = std::cos(th1[0]);
  const double s2 = std::sin(th1[1]), c2 = std::cos(th1[1]);
  const double s3 = std::sin(th1[2]), c3 = std::cos(th1[2]);
  const double d1 = ((y - L) * s1 - z * c1) * L1;
  const double d2 = L1 * (z * s2 + (L - x) * c2);
  const double d3 = (x * s3 + c3 * (y - D + L)) * L1;
  Eigen::Matrix3d G;
  G << 0.0, (y - L1 * c1 - L) / d1, (z - L1 * s1) / d1,                 //
      (x - L1 * s2 - L) / d2, 0.0, (z - L1 * c2) / d2,                  //
      (x - L1 * c3) / d3, (y - D + L1 * s3 + L) / d3, 0.0;
  return -G;
}

TEST(Kinematics, GammaEqualsThePapersEquation30) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 300 + k, 0.02)) {
      KinematicsData kin;
      ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
      const Eigen::Matrix3d expected = paper_gamma(model.params(), q, passive_angles(kin).theta1);
      EXPECT_LT((kin.Gamma - expected).norm(), 1e-10 * (1.0 + expected.norm()));
    }
  }
}

// Gamma = d th_1 / d q: central differences of the closed-form inverse kinematics, step
// h = 1e-6 m; truncation O(h^2) and rounding O(eps / h) leave about 1e-9 of |Gamma|.
TEST(Kinematics, GammaEqualsCentralDifferencesAllPostures) {
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    const auto points = test::random_reachable_points(model, 60, 400 + k, 0.05);
    ASSERT_GE(points.size(), 30u);
    for (const Eigen::Vector3d& q : points) {
      KinematicsData kin, kp, km;
      ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
      Eigen::Matrix3d fd;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(j);
        ASSERT_EQ(inverse_kinematics(model, q + dq, kp), KinematicsStatus::ok);
        ASSERT_EQ(inverse_kinematics(model, q - dq, km), KinematicsStatus::ok);
        const Eigen::Vector3d tp = passive_angles(kp).theta1, tm = passive_angles(km).theta1;
        for (int i = 0; i < 3; ++i) fd(i, j) = wrap(tp[i] - tm[i]) / (2 * h);
      }
      EXPECT_LT((kin.Gamma - fd).norm(), 1e-6 * (1.0 + kin.Gamma.norm()))
          << "posture " << k << " q = " << q.transpose();
    }
  }
}

TEST(Kinematics, Link2RatesEqualCentralDifferences) {
  const double h = 1e-6;
  std::mt19937 rng(5);
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 500 + k, 0.05)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.5);
      KinematicsData kin, kp, km;
      inverse_kinematics(model, q, kin);
      inverse_kinematics(model, q + h * qd, kp);
      inverse_kinematics(model, q - h * qd, km);
      const Eigen::Vector3d tp = passive_angles(kp).theta2, tm = passive_angles(km).theta2;
      Eigen::Vector3d fd;
      for (int i = 0; i < 3; ++i) fd[i] = wrap(tp[i] - tm[i]) / (2 * h);
      const Eigen::Vector3d r = link2_rates(model, kin, qd);
      EXPECT_LT((r - fd).norm(), 1e-6 * (1.0 + r.norm()));
    }
  }
}

// dGamma/dt along q_dot: the analytic matrix and product against central differences of Gamma
// along q_dot.
TEST(Kinematics, GammaDotEqualsFiniteDifferenceAlongQd) {
  const double h = 1e-6;
  std::mt19937 rng(11);
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 600 + k, 0.05)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.5);
      KinematicsData kin, kp, km;
      inverse_kinematics(model, q, kin);
      inverse_kinematics(model, q + h * qd, kp);
      inverse_kinematics(model, q - h * qd, km);
      const Eigen::Matrix3d fd = (kp.Gamma - km.Gamma) / (2 * h);
      const Eigen::Matrix3d gd = gamma_dot(model, kin, qd);
      EXPECT_LT((gd - fd).norm(), 1e-6 * (1.0 + gd.norm()));
      const Eigen::Vector3d gdq = gamma_dot_times_qd(model, kin, qd);
      EXPECT_LT((gdq - fd * qd).norm(), 1e-6 * (1.0 + gdq.norm()));
      EXPECT_LT((gdq - gd * qd).norm(), 1e-12 * (1.0 + gdq.norm()));
    }
  }
}

TEST(Kinematics, ReachabilityBoundaries) {
  const Model model;
  const double L1 = 0.5, L2 = 0.373, L = 0.105;
  KinematicsData kin;
  // Limb 1 at full stretch and just past it: (u, v) = (y - L, z) with |(u, v)| = L1 + L2.
  const double reach = L1 + L2;
  const Eigen::Vector3d inside(0.6, L + 0.6 * (reach - 1e-9), 0.8 * (reach - 1e-9));
  EXPECT_EQ(inverse_kinematics(model, inside, kin), KinematicsStatus::ok);
  EXPECT_LT(singularity_measure(kin, 0), 1e-3);  // near the stretched singularity
  const Eigen::Vector3d outside(0.6, L + 0.6 * (reach + 1e-6), 0.8 * (reach + 1e-6));
  EXPECT_EQ(inverse_kinematics(model, outside, kin), KinematicsStatus::unreachable);
  EXPECT_FALSE(is_reachable(model, outside));
  // Folded: r < L1 - L2.
  const double fold = (L1 - L2) * 0.5;
  const Eigen::Vector3d folded(0.6, L + fold, 0.0);
  EXPECT_EQ(inverse_kinematics(model, folded, kin), KinematicsStatus::unreachable);
  EXPECT_EQ(kin.failed_limb, 0);
  const Eigen::Vector3d nan_q(std::nan(""), 0.4, 0.3);
  EXPECT_EQ(inverse_kinematics(model, nan_q, kin), KinematicsStatus::unreachable);
}

TEST(Kinematics, SingularityMeasureIsSineOfRelativeAngle) {
  const Model model;
  for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 9, 0.0)) {
    KinematicsData kin;
    inverse_kinematics(model, q, kin);
    const PassiveAngles a = passive_angles(kin);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(singularity_measure(kin, i), std::abs(std::sin(a.theta1[i] - a.theta2[i])),
                  1e-12);
    }
  }
  (void)kPi;
}

}  // namespace
}  // namespace cpmsim
