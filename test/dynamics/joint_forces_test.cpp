// Forces at the passive joints against independent oracles: Newton-Euler body by body, with
// the actuator forces from the Lagrangian dynamics (eq. 39, whose code shares nothing with the
// joint forces' recursion) and with the bodies' accelerations by finite differences of the
// joint positions (inverse kinematics at nearby platform positions, another path than the
// analytic link accelerations of joint_forces.cpp). Sign convention: the inner body on the
// outer one (A_i: slider on link 1, M_i: link 1 on link 2, B_i: link 2 on the platform).
#include "cpmsim/dynamics/joint_forces.hpp"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/trace_joint_forces.hpp"
#include "cpmsim/study/batch.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace joint_forces_test {

// The balances' tolerance of the issue: 1e-9 of the largest term of each balance.
constexpr double kBalanceTol = 1e-9;

// A random robot: masses and lengths around Table 1-2's, gravity in any direction.
RobotParams random_robot(std::mt19937& rng, int posture_index) {
  std::uniform_real_distribution<double> f(0.5, 2.0);
  RobotParams p;
  p.m1 *= f(rng);
  p.m2 *= f(rng);
  p.m3 *= f(rng);
  p.m4 *= f(rng);
  p.gravity = test::random_vector(rng, 10.0);
  p.posture = posture_from_index(posture_index);
  return p;
}

// |residual| / (largest |term|), the terms being the vectors summed into the residual.
double relative(const Eigen::Vector3d& residual, std::initializer_list<Eigen::Vector3d> terms) {
  double scale = 0.0;
  for (const Eigen::Vector3d& t : terms) scale = std::max(scale, t.norm());
  return residual.norm() / scale;
}

// Platform: sum_i F_Bi + m4 g = m4 q''. Returns the relative residual.
double platform_residual(const Model& model, const JointForces& f, const Eigen::Vector3d& qdd) {
  const double m4 = model.params().m4;
  const Eigen::Vector3d sum = f.B.rowwise().sum();
  const Eigen::Vector3d weight = m4 * model.gravity();
  const Eigen::Vector3d inertia = m4 * qdd;
  return relative(sum + weight - inertia,
                  {f.B.col(0), f.B.col(1), f.B.col(2), weight, inertia});
}

// Limb i along its slider axis, the three bodies of the limb together (they all move with the
// slider along axis i): F_i - F_Bi . e_i + (m3 + m1 + m2) (g_i - q_i'') = 0.
double limb_axial_residual(const Model& model, const JointForces& f, const Eigen::Vector3d& qdd,
                           const Eigen::Vector3d& slider_force, int i) {
  const RobotParams& p = model.params();
  const double m = p.m1 + p.m2 + p.m3;
  const double r = slider_force[i] - f.B(i, i) + m * (model.gravity()[i] - qdd[i]);
  const double scale = std::max({std::abs(slider_force[i]), std::abs(f.B(i, i)),
                                 std::abs(m * model.gravity()[i]), std::abs(m * qdd[i])});
  return std::abs(r) / scale;
}

// The slider alone along its axis: F_i - F_Ai . e_i + m3 (g_i - q_i'') = 0.
double slider_axial_residual(const Model& model, const JointForces& f, const Eigen::Vector3d& qdd,
                             const Eigen::Vector3d& slider_force, int i) {
  const double m3 = model.params().m3;
  const double r = slider_force[i] - f.A(i, i) + m3 * (model.gravity()[i] - qdd[i]);
  const double scale = std::max({std::abs(slider_force[i]), std::abs(f.A(i, i)),
                                 std::abs(m3 * model.gravity()[i]), std::abs(m3 * qdd[i])});
  return std::abs(r) / scale;
}

TEST(JointForces, PlatformAndAxialBalancesAtRandomStates) {
  std::mt19937 rng(26);
  int checked = 0;
  for (int k = 0; k < 8; ++k) {
    const Model model(random_robot(rng, k));
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 260 + k, 0.05)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
      const Eigen::Vector3d qdd = test::random_vector(rng, 5.0);
      DynamicsData d;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, d, F), KinematicsStatus::ok);
      KinematicsData kin;
      JointForces f;
      ASSERT_EQ(joint_forces(model, q, qd, qdd, F, kin, f), KinematicsStatus::ok);
      EXPECT_LT(platform_residual(model, f, qdd), kBalanceTol) << "posture " << k << " q " << q.transpose();
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT(slider_axial_residual(model, f, qdd, F, i), kBalanceTol);
        EXPECT_LT(limb_axial_residual(model, f, qdd, F, i), kBalanceTol);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 250);
}

// Forward dynamics the other way round: a random force gives q'', and the joint forces for that
// force balance the platform (the path of trace_joint_forces).
TEST(JointForces, PlatformBalanceWithForwardDynamics) {
  std::mt19937 rng(27);
  for (int k = 0; k < 8; ++k) {
    const Model model(random_robot(rng, k));
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 270 + k, 0.05)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
      const Eigen::Vector3d F = test::random_vector(rng, 120.0);
      DynamicsData d;
      Eigen::Vector3d qdd;
      ASSERT_EQ(forward_dynamics(model, q, qd, F, d, qdd), KinematicsStatus::ok);
      JointForces f;
      joint_forces_from_kinematics(model, d.kin, qd, qdd, F, f);
      EXPECT_LT(platform_residual(model, f, qdd), kBalanceTol);
      for (int i = 0; i < 3; ++i) EXPECT_LT(limb_axial_residual(model, f, qdd, F, i), kBalanceTol);
    }
  }
}

// Positions of the bodies along q(t) = q + qd t + qdd t^2 / 2, and their accelerations at t = 0
// by the fourth-order central difference (-p(2h) + 16 p(h) - 30 p(0) + 16 p(-h) - p(-2h)) /
// (12 h^2): truncation O(h^4), rounding about 64 eps |p| / (12 h^2).
struct FiniteDifferenceBodies {
  JointPositions p;   // at t = 0
  JointPositions a;   // second derivatives
  Eigen::Matrix3d alpha1 = Eigen::Matrix3d::Zero();  // column i: e1 x e1'' = link 1's angular acceleration vector
};

FiniteDifferenceBodies finite_difference_bodies(const Model& model, const Eigen::Vector3d& q,
                                                const Eigen::Vector3d& qd,
                                                const Eigen::Vector3d& qdd, double h) {
  const double c[5] = {-1.0, 16.0, -30.0, 16.0, -1.0};
  FiniteDifferenceBodies out;
  Eigen::Matrix3d e1[5];
  for (int s = 0; s < 5; ++s) {
    const double t = (s - 2) * h;
    const Eigen::Vector3d qt = q + qd * t + 0.5 * qdd * t * t;
    KinematicsData kin;
    EXPECT_EQ(inverse_kinematics(model, qt, kin), KinematicsStatus::ok);
    const JointPositions j = joint_positions(model, qt, kin);
    const double w = c[s] / (12.0 * h * h);
    out.a.A += w * j.A;
    out.a.M += w * j.M;
    out.a.B += w * j.B;
    e1[s] = (j.M - j.A) / model.L1();
    if (s == 2) out.p = j;
  }
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e1dd = Eigen::Vector3d::Zero();
    for (int s = 0; s < 5; ++s) e1dd += c[s] / (12.0 * h * h) * e1[s].col(i);
    out.alpha1.col(i) = e1[2].col(i).cross(e1dd);
  }
  return out;
}

// Each body's own Newton equation and each link's moment balance about its pin's axis (the
// revolute joints transmit no moment about it), with the finite-difference accelerations.
TEST(JointForces, NewtonEulerOfEveryLinkWithFiniteDifferenceAccelerations) {
  std::mt19937 rng(28);
  // Limbs at least 0.3 from a singularity (|sin(th_i1 - th_i2)| >= 0.3): the links' angular
  // rates grow as 1 / sin(th_i1 - th_i2) and the differences' truncation with its powers (at
  // 0.1 the sixth derivative makes it 1e-3 of the forces).
  // The difference's error, measured on these states: 1.2e-7 of the forces at h = 1e-3 s,
  // 7.4e-9 at 5e-4 (16 times less: the truncation, O(h^4)), 9.4e-10 at 3e-4, then rounding
  // (about 64 eps |p| / (12 h^2)) takes over: 1.3e-9 at 2e-4, 5e-9 at 1e-4. At h = 3e-4 a
  // tolerance of 1e-7 of the largest term leaves a margin of 100, and a wrong mass, lever or
  // inertia (a term of O(0.1-10) N) fails by orders of magnitude.
  const double h = 3e-4;
  const double tol = 1e-7;
  for (int k = 0; k < 8; ++k) {
    const Model model(random_robot(rng, k));
    const RobotParams& p = model.params();
    const Eigen::Vector3d& g = model.gravity();
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 15, 280 + k, 0.3)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.5);
      const Eigen::Vector3d qdd = test::random_vector(rng, 3.0);
      DynamicsData d;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, d, F), KinematicsStatus::ok);
      JointForces f;
      joint_forces_from_kinematics(model, d.kin, qd, qdd, F, f);
      const FiniteDifferenceBodies fd = finite_difference_bodies(model, q, qd, qdd, h);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d A = fd.p.A.col(i), M = fd.p.M.col(i), B = fd.p.B.col(i);
        const Eigen::Vector3d aA = fd.a.A.col(i), aM = fd.a.M.col(i), aB = fd.a.B.col(i);
        const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i);
        const Eigen::Vector3d FA = f.A.col(i), FM = f.M.col(i), FB = f.B.col(i);
        // The slider along its axis (the rail takes the rest): F_i e_i - F_A + m3 g = m3 a_A.
        EXPECT_NEAR((F[i] * axis - FA + p.m3 * g - p.m3 * aA).dot(axis), 0.0,
                    tol * std::max({std::abs(F[i]), FA.norm(), p.m3 * g.norm()}));
        // Link 1, a uniform rod from A to M: F_A - F_M + m1 g = m1 (a_A + a_M) / 2.
        const Eigen::Vector3d aC1 = 0.5 * (aA + aM);
        EXPECT_LT(relative(FA - FM + p.m1 * g - p.m1 * aC1, {FA, FM, p.m1 * g, p.m1 * aC1}), tol)
            << "link 1 of limb " << i + 1 << ", posture " << k << ", q " << q.transpose();
        // Link 2, m2/2 at M and m2/2 at B: F_M - F_B + m2 g = m2/2 (a_M + a_B).
        const Eigen::Vector3d m2a = 0.5 * p.m2 * (aM + aB);
        EXPECT_LT(relative(FM - FB + p.m2 * g - m2a, {FM, FB, p.m2 * g, m2a}), tol)
            << "link 2 of limb " << i + 1;
        // Link 1 about A along the axis: (M - A) x (-F_M) + (C - A) x m1 g
        //   = (C - A) x m1 a_C + (m1 L1^2 / 12) alpha.
        const Eigen::Vector3d C = 0.5 * (A + M);
        const Eigen::Vector3d tau1 = (M - A).cross(-FM) + (C - A).cross(p.m1 * g);
        const Eigen::Vector3d dh1 =
            (C - A).cross(p.m1 * aC1) + (p.m1 * p.L1 * p.L1 / 12.0) * fd.alpha1.col(i);
        EXPECT_NEAR((tau1 - dh1).dot(axis), 0.0,
                    tol * p.L1 * std::max({FM.norm(), p.m1 * g.norm(), p.m1 * aC1.norm()}))
            << "moment of link 1 of limb " << i + 1;
        // Link 2 about M along the axis: (B - M) x (-F_B + m2/2 g) = (B - M) x m2/2 a_B.
        const Eigen::Vector3d tau2 = (B - M).cross(-FB + 0.5 * p.m2 * g);
        const Eigen::Vector3d dh2 = (B - M).cross(0.5 * p.m2 * aB);
        EXPECT_NEAR((tau2 - dh2).dot(axis), 0.0,
                    tol * p.L2 * std::max({FB.norm(), p.m2 * g.norm(), p.m2 * aB.norm()}))
            << "moment of link 2 of limb " << i + 1;
      }
      // The platform's acceleration by the difference of B_1 (it only translates) is q''.
      EXPECT_LT((fd.a.B.col(0) - qdd).norm(), 1e-6 * qdd.norm());
    }
  }
}

// A case by hand: at rest with gravity along x, limb 1's arm (in the y-z plane) has no in-plane
// load, no in-plane weight and no motion, so its three pins carry nothing in that plane; along x
// its joints carry the weight beyond them: F_A1 . x = F_1 + m3 g, F_M1 . x = F_A1 . x + m1 g,
// F_B1 . x = F_M1 . x + m2 g.
TEST(JointForces, StaticLoadWithGravityAlongASlider) {
  RobotParams p;
  p.gravity = {9.81, 0.0, 0.0};
  const Model model(p);
  const Eigen::Vector3d q(0.5, 0.45, 0.35);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  DynamicsData d;
  Eigen::Vector3d F;
  ASSERT_EQ(inverse_dynamics(model, q, zero, zero, d, F), KinematicsStatus::ok);
  JointForces f;
  joint_forces_from_kinematics(model, d.kin, zero, zero, F, f);
  const double g = 9.81;
  const double scale = (p.m1 + 2.0 * p.m2 + p.m3 + p.m4) * g;
  for (const Eigen::Matrix3d* m : {&f.A, &f.M, &f.B}) {
    EXPECT_NEAR(m->col(0).y(), 0.0, 1e-12 * scale);
    EXPECT_NEAR(m->col(0).z(), 0.0, 1e-12 * scale);
  }
  EXPECT_NEAR(f.A(0, 0), F.x() + p.m3 * g, 1e-12 * scale);
  EXPECT_NEAR(f.M(0, 0), F.x() + (p.m3 + p.m1) * g, 1e-12 * scale);
  EXPECT_NEAR(f.B(0, 0), F.x() + (p.m3 + p.m1 + p.m2) * g, 1e-12 * scale);
  // Limbs 2 and 3 have gravity in their planes: their links load their pins in-plane.
  EXPECT_GT(f.A.col(1).norm(), 0.1);
  EXPECT_GT(f.A.col(2).norm(), 0.1);
}

TEST(JointForces, BaseParameterModelGivesNaNAndTheTraceRefuses) {
  RobotParams p;
  p.base = base_parameters_of(p);
  const Model model(p);
  KinematicsData kin;
  JointForces f;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  ASSERT_EQ(joint_forces(model, Eigen::Vector3d(0.5, 0.45, 0.35), zero, zero, zero, kin, f),
            KinematicsStatus::ok);
  EXPECT_TRUE(f.A.array().isNaN().all() && f.M.array().isNaN().all() && f.B.array().isNaN().all());
  Trace trace;
  try {
    trace_joint_forces(model, trace);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base parameters"), std::string::npos) << e.what();
  }
}

TEST(JointForces, UnreachablePointIsAStatus) {
  const Model model;
  KinematicsData kin;
  JointForces f;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_EQ(joint_forces(model, Eigen::Vector3d(5.0, 5.0, 5.0), zero, zero, zero, kin, f),
            KinematicsStatus::unreachable);
}

// Along a run: every sample of the trace, with q'' from the plant's forward dynamics at the
// applied force less the friction, balances the platform and the limbs' axes.
void check_run(const std::string& file) {
  const Scenario sc = load_scenario(std::string(CPMSIM_SOURCE_DIR) + "/scenarios/" + file, {});
  const BatchJob job = job_from_scenario(sc);
  const SimulationResult res = simulate(job);
  ASSERT_TRUE(res.status.ok()) << file << ": " << res.status.message();
  const Model plant_model(job.plant.robot_for(sc.robot));
  const TraceJointForces jf = trace_joint_forces(plant_model, res.trace);
  ASSERT_EQ(jf.samples.size(), res.trace.size());
  DynamicsData d;
  double worst = 0.0;
  JointForcePeaks peaks;
  for (std::size_t k = 0; k < res.trace.size(); ++k) {
    const Eigen::Vector3d slider = res.trace.force[k] - res.trace.friction[k];
    Eigen::Vector3d qdd;
    ASSERT_EQ(forward_dynamics(plant_model, res.trace.q[k], res.trace.qd[k], slider, d, qdd),
              KinematicsStatus::ok);
    const JointForces& f = jf.samples[k];
    worst = std::max(worst, platform_residual(plant_model, f, qdd));
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, limb_axial_residual(plant_model, f, qdd, slider, i));
      worst = std::max(worst, slider_axial_residual(plant_model, f, qdd, slider, i));
    }
    peaks.add(res.trace.t[k], f);
  }
  EXPECT_LT(worst, kBalanceTol) << file;
  // The peaks are the samples' maxima, at their times.
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(jf.peaks.B[i].peak, peaks.B[i].peak);
    EXPECT_EQ(jf.peaks.B[i].time, peaks.B[i].time);
    EXPECT_GT(jf.peaks.A[i].peak, 0.0);
  }
}

TEST(JointForces, BalancesAlongThePapersRun) { check_run("paper_circle.toml"); }

// A plant whose robot differs from the controller's model, with slider friction.
TEST(JointForces, BalancesAlongARunWithFrictionAndAPayload) {
  check_run("robot_payload_friction.toml");
}

}  // namespace joint_forces_test
}  // namespace cpmsim
