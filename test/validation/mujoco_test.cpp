// MuJoCo (an engine no one here wrote) as the oracle of our model: the exported MJCF loads and
// has the paper's geometry, its inverse dynamics equals eq. 39 for the lumped link 2 and differs
// from it by exactly link 2's extra inertia for the rod, and closed-loop runs on the MuJoCo plant
// agree with ours within the estimate of MuJoCo's soft loop closure (predicted_loop_residual).
#include "cpmsim/plant/mujoco_plant.hpp"
#include "cpmsim/validation/mujoco_validation.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <unistd.h>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/study/paper.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

struct Loaded {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::string error;
  ~Loaded() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

// mj_loadXML from a file, as a user of the exported model would.
void load_file(const std::string& xml, Loaded& out) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("cpmsim_mujoco_test_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  char error[1024] = {0};
  out.m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  out.error = error;
  std::filesystem::remove(path);
  if (out.m) out.d = mj_makeData(out.m);
}

Eigen::Vector3d body_point(const Loaded& l, const char* body, const Eigen::Vector3d& local) {
  const int id = mj_name2id(l.m, mjOBJ_BODY, body);
  EXPECT_GE(id, 0) << body;
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(l.d->xmat + 9 * id);
  return R * local + Eigen::Map<const Eigen::Vector3d>(l.d->xpos + 3 * id);
}

RobotParams unusual_robot() {
  RobotParams p;
  p.L = 0.08;
  p.L1 = 0.45;
  p.L2 = 0.41;
  p.D = 0.95;
  p.m1 = 1.3;
  p.m2 = 0.9;
  p.m3 = 0.35;
  p.m4 = 0.5;
  p.gravity = {1.5, -2.0, 9.0};
  return p;
}

// At qpos0 MuJoCo's own kinematics puts every joint where the paper's chain equations do, the
// loops are closed and the masses add up: for the 8 postures, the paper's robot and another.
TEST(Mujoco, ExportLoadsWithThePapersGeometry) {
  for (const RobotParams& base : {RobotParams{}, unusual_robot()}) {
    for (int k = 0; k < 8; ++k) {
      const Model model = test::model_with_posture(k, base);
      for (const Eigen::Vector3d& q0 : test::random_reachable_points(model, 3, 700 + k, 0.05)) {
        for (Link2Mass l2 : {Link2Mass::lumped, Link2Mass::rod}) {
          MjcfOptions o;
          o.link2 = l2;
          Loaded l;
          load_file(export_mjcf(model, q0, o), l);
          ASSERT_NE(l.m, nullptr) << l.error;
          EXPECT_EQ(l.error, "");
          EXPECT_EQ(l.m->nq, 10);
          EXPECT_EQ(l.m->nv, 10);
          EXPECT_EQ(l.m->nu, 3);
          EXPECT_EQ(l.m->neq, 4);
          EXPECT_EQ(l.m->opt.integrator, mjINT_RK4);
          const RobotParams& p = model.params();
          EXPECT_NEAR(mj_getTotalmass(l.m), 3.0 * (p.m1 + p.m2 + p.m3) + p.m4, 1e-12);
          for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(l.m->opt.gravity[c], p.gravity[c]);
          mj_resetData(l.m, l.d);
          mj_forward(l.m, l.d);
          KinematicsData kin;
          ASSERT_EQ(inverse_kinematics(model, q0, kin), KinematicsStatus::ok);
          const JointPositions jp = joint_positions(model, q0, kin);
          for (int i = 0; i < 3; ++i) {
            const std::string n = std::to_string(i + 1);
            EXPECT_LT((body_point(l, ("slider" + n).c_str(), Eigen::Vector3d::Zero()) -
                       jp.A.col(i)).norm(), 1e-12);
            EXPECT_LT((body_point(l, ("link2_" + n).c_str(), Eigen::Vector3d::Zero()) -
                       jp.M.col(i)).norm(), 1e-12);
            EXPECT_LT((body_point(l, ("link2_" + n).c_str(), Eigen::Vector3d(p.L2, 0, 0)) -
                       jp.B.col(i)).norm(), 1e-12);
          }
          const int site = mj_name2id(l.m, mjOBJ_SITE, "P");
          EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(l.d->site_xpos + 3 * site) - q0).norm(),
                    1e-12);
          ASSERT_EQ(l.d->ne, 12);  // two connects (3 rows each) for each of limbs 2 and 3
          for (int r = 0; r < l.d->ne; ++r) EXPECT_LT(std::abs(l.d->efc_pos[r]), 1e-12);
        }
      }
    }
  }
}

// The done-criterion: along the paper's circle (every 1e-4 s, 40001 times) MuJoCo's inverse
// dynamics of the lumped model equals eq. 39 to 1e-6 relative. Both are exact for the same
// masses, so only rounding separates them: O(100) operations on forces of ~40 N, amplified by
// 1 / |sin(th_i1 - th_i2)| (< 10 here), give ~1e-12 N; 1e-9 N is asserted.
TEST(Mujoco, InverseDynamicsLumpedEqualsOursOnThePapersCircle) {
  const Scenario sc = paper_scenario();
  const Model model(sc.robot);
  const InverseDynamicsComparison c =
      compare_inverse_dynamics(model, sc.trajectory, 4.0, 1e-4, Link2Mass::lumped);
  EXPECT_EQ(c.samples, 40001u);
  EXPECT_GT(c.peak_force, 39.0);  // F_z carries the weight, ~40 N
  EXPECT_LT(c.max_abs_difference, 1e-9);
  EXPECT_LT(c.max_relative_difference, 1e-6);
  // The motion handed to MuJoCo closes the loops in MuJoCo's own kinematics ...
  EXPECT_LT(c.max_position_closure, 1e-12);
  EXPECT_LT(c.max_velocity_closure, 1e-12);
  // ... and its accelerations are the derivative of its velocities (central differences,
  // h = 1e-4 s: error ~h^2 |d^3 qvel / dt^3| < 1e-6).
  EXPECT_LT(c.max_acceleration_consistency, 1e-6);
}

// Away from the circle: random states of every posture, a robot with other dimensions and
// masses, and gravity not along z (K is then the gradient of the general potential).
TEST(Mujoco, InverseDynamicsLumpedEqualsOursAtRandomStates) {
  std::mt19937 rng(5);
  for (const RobotParams& base : {RobotParams{}, unusual_robot()}) {
    for (int k = 0; k < 8; ++k) {
      const Model model = test::model_with_posture(k, base);
      const auto points = test::random_reachable_points(model, 40, 900 + k, 0.05);
      ASSERT_GE(points.size(), 20u);
      MjcfOptions o;
      o.max_force = std::numeric_limits<double>::infinity();
      MujocoPlant plant(model, points.front(), o);
      DynamicsData data;
      for (const Eigen::Vector3d& q : points) {
        const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
        const Eigen::Vector3d qdd = test::random_vector(rng, 10.0);
        Eigen::Vector3d ours, theirs;
        ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, data, ours), KinematicsStatus::ok);
        ASSERT_EQ(plant.inverse_dynamics(q, qd, qdd, theirs), KinematicsStatus::ok);
        // Near the margin 1/|sin| reaches 20 and velocities enter squared: 1e-9 relative.
        EXPECT_LT((theirs - ours).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, ours.norm()))
            << "posture " << k << " q " << q.transpose();
      }
    }
  }
}

// The rod differs from the two point masses only in link 2's inertia about its centre,
// dI = m2 L2^2 / 12 - m2 L2^2 / 4 (same mass, same centre): by Euler-Lagrange the forces differ
// by dI sum_i th_i2_ddot grad(th_i2). MuJoCo's rod model must show exactly that.
TEST(Mujoco, RodDiffersByLink2InertiaExactly) {
  const Scenario sc = paper_scenario();
  for (const RobotParams& base : {sc.robot, unusual_robot()}) {
    const Model model(base);
    const RobotParams& p = model.params();
    const double dI = p.m2 * p.L2 * p.L2 * (1.0 / 12.0 - 1.0 / 4.0);
    MjcfOptions o;
    o.link2 = Link2Mass::rod;
    MujocoPlant plant(model, sc.trajectory.at(0.0).q, o);
    DynamicsData data;
    KinematicsData kin;
    TreeState s;
    double largest = 0.0;
    for (double t = 0.0; t <= 4.0; t += 0.01) {
      const TrajectoryPoint r = sc.trajectory.at(t);
      Eigen::Vector3d ours, rod;
      ASSERT_EQ(inverse_dynamics(model, r.q, r.qd, r.qdd, data, ours), KinematicsStatus::ok);
      ASSERT_EQ(plant.inverse_dynamics(r.q, r.qd, r.qdd, rod), KinematicsStatus::ok);
      ASSERT_EQ(tree_state(model, r.q, r.qd, r.qdd, kin, s), KinematicsStatus::ok);
      Eigen::Vector3d expected = Eigen::Vector3d::Zero();
      for (int j : {0, 4, 7}) {
        const Eigen::Vector3d grad = (s.A.row(j + 1) + s.A.row(j + 2)).transpose();
        expected += dI * (s.qacc[j + 1] + s.qacc[j + 2]) * grad;
      }
      EXPECT_LT((rod - ours - expected).cwiseAbs().maxCoeff(), 1e-9) << "t = " << t;
      largest = std::max(largest, (rod - ours).cwiseAbs().maxCoeff());
    }
    EXPECT_GT(largest, 1e-2);  // the comparison can see the difference it explains
  }
}

// The inertia of the links about their own axes (which MuJoCo wants positive, and the paper's
// thin rods and point masses do not have) never enters: every body turns about its limb's axis.
TEST(Mujoco, AxialInertiaOfTheLinksNeverEnters) {
  const Scenario sc = paper_scenario();
  const Model model(sc.robot);
  MjcfOptions thin, thick;
  thick.axial_inertia_fraction = 1.0;
  MujocoPlant a(model, sc.trajectory.at(0.0).q, thin);
  MujocoPlant b(model, sc.trajectory.at(0.0).q, thick);
  std::mt19937 rng(8);
  for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 1000, 0.05)) {
    const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
    const Eigen::Vector3d qdd = test::random_vector(rng, 10.0);
    Eigen::Vector3d fa, fb;
    ASSERT_EQ(a.inverse_dynamics(q, qd, qdd, fa), KinematicsStatus::ok);
    ASSERT_EQ(b.inverse_dynamics(q, qd, qdd, fb), KinematicsStatus::ok);
    EXPECT_LT((fa - fb).cwiseAbs().maxCoeff(), 1e-11);
  }
}

// Closed-loop runs: the controllers on MuJoCo's closed chain against ours with the same
// zero-order hold. MuJoCo's loops are soft: the violation r settles near J_dot qvel tau^2
// (predicted_loop_residual, an a priori bound from MuJoCo's constraint model, 2.0e-8 m here).
// That violation displaces limbs 2 and 3 against the platform by r, and the stable error
// dynamics of the controllers keep the response of the same order, so the platform positions,
// the RSMEs and max|e| of the two engines must agree within r, and the velocities within the
// rate of the constraint mode, 2 r / tau. Integration (RK4 on both sides at 1e-4 s) adds
// ~1e-12 m.
TEST(Mujoco, ClosedLoopRunsAgreeWithinTheLoopClosureBound) {
  for (ControllerType type : kAllControllers) {
    const Scenario sc = paper_scenario(type);
    const Model model(sc.robot);
    MjcfOptions o;
    o.timestep = sc.simulation.dt;
    const double r = predicted_loop_residual(model, sc.trajectory, 4.0, sc.simulation.dt, o);
    ASSERT_GT(r, 1e-9);
    ASSERT_LT(r, 1e-7);
    const double tau = o.solref[0];
    const ForwardComparison c =
        compare_forward(model, sc.trajectory, sc.controller, sc.simulation, sc.actuators, o);
    const Metrics& ours = c.ours.metrics;
    const Metrics& mj = c.mujoco.result.metrics;
    SCOPED_TRACE(controller_name(type));
    ASSERT_TRUE(c.ours.status.ok());
    ASSERT_TRUE(c.mujoco.result.status.ok()) << c.mujoco.result.status.message();
    ASSERT_EQ(c.ours.trace.size(), c.mujoco.result.trace.size());
    EXPECT_LE(c.mujoco.max_loop_residual, r);
    EXPECT_LE(c.max_position_difference, r);
    EXPECT_LE(c.max_velocity_difference, 2.0 * r / tau);
    EXPECT_LE(std::abs(ours.position_rsme - mj.position_rsme), r);
    EXPECT_LE(std::abs(ours.max_position_error_after_settle - mj.max_position_error_after_settle),
              r);
    EXPECT_LE(std::abs(ours.velocity_rsme - mj.velocity_rsme), 2.0 * r / tau);
    EXPECT_EQ(c.ours.controller_evaluations, c.mujoco.result.controller_evaluations);
  }
}

// What limits the agreement is the loop's time constant: halving tau (with the step, since
// MuJoCo raises tau to 2 steps) divides the violation by 4.
TEST(Mujoco, LoopResidualScalesWithTheTimeConstantSquared) {
  const Scenario sc = paper_scenario(ControllerType::computed_torque);
  const Model model(sc.robot);
  double residual[2];
  for (int k = 0; k < 2; ++k) {
    SimulationOptions so = sc.simulation;
    so.duration = 1.0;
    so.dt = k == 0 ? 1e-4 : 5e-5;
    MjcfOptions o;
    o.solref[0] = 2.0 * so.dt;
    residual[k] = run_on_mujoco(model, sc.trajectory, sc.controller, so, sc.actuators, o).max_loop_residual;
  }
  // tau^2 law: 4; the two runs differ otherwise only by O(dt^4) integration error.
  EXPECT_NEAR(residual[0] / residual[1], 4.0, 0.4);
}

// The forward comparison can tell plants apart: the rod plant, whose forces differ from ours by
// up to 0.3%, lands far outside the bound the lumped plant meets.
TEST(Mujoco, RodPlantIsOutsideTheBound) {
  for (ControllerType type : {ControllerType::pd, ControllerType::computed_torque}) {
    const Scenario sc = paper_scenario(type);
    const Model model(sc.robot);
    MjcfOptions o;
    o.link2 = Link2Mass::rod;
    const double r = predicted_loop_residual(model, sc.trajectory, 4.0, sc.simulation.dt, o);
    const ForwardComparison c =
        compare_forward(model, sc.trajectory, sc.controller, sc.simulation, sc.actuators, o);
    ASSERT_TRUE(c.mujoco.result.status.ok());
    EXPECT_GT(c.max_position_difference, 100.0 * r) << controller_name(type);
  }
}

// With no force the platform falls along +z (the paper's gravity) until a limb straightens:
// both engines stop on the same limb, at the same time within a few steps.
TEST(Mujoco, FallingRobotStopsAtTheSameSingularity) {
  Scenario sc = paper_scenario(ControllerType::pd);
  sc.controller.kp.setZero();
  sc.controller.kd.setZero();
  sc.simulation.control_rate = 1.0 / sc.simulation.dt;
  sc.simulation.singularity_margin = 0.05;
  const Model model(sc.robot);
  const SimulationResult ours = simulate(model, sc.trajectory, sc.controller, sc.simulation);
  const MujocoRun mj = run_on_mujoco(model, sc.trajectory, sc.controller, sc.simulation, sc.actuators, {});
  ASSERT_EQ(ours.status.code, SimulationStatusCode::singular);
  ASSERT_EQ(mj.result.status.code, SimulationStatusCode::singular);
  EXPECT_EQ(ours.status.limb, mj.result.status.limb);
  EXPECT_NEAR(ours.status.time, mj.result.status.time, 5e-4);
  EXPECT_FALSE(mj.result.trace.complete);
}

}  // namespace
}  // namespace cpmsim
