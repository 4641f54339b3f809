// MuJoCo (an engine no one here wrote) as the oracle of our model: the exported MJCF loads and
// has the paper's geometry, its inverse dynamics equals eq. 39 for the lumped link 2 and differs
// from it by exactly link 2's extra inertia for the rod, and closed-loop runs on the MuJoCo plant
// agree with ours within the estimate of MuJoCo's soft loop closure (predicted_loop_residual).
// An error inside MuJoCo (mju_error) ends the call or the run that met it, with MuJoCo's message,
// and the process and the other runs of a batch go on.
#include "cpmsim/plant/mujoco_plant.hpp"
#include "cpmsim/validation/mujoco_validation.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/study/batch.hpp"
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

// ---- Errors inside MuJoCo ----

std::string text(const MujocoErrorText& t) { return std::string(t.data()); }

// The guard itself: mju_error inside returns false with MuJoCo's message (through mju_error_i's
// formatting too), and the next guarded call on the same thread works as before.
TEST(MujocoErrors, GuardedCallTurnsMjuErrorIntoAResult) {
  MujocoErrorText message{};
  EXPECT_FALSE(mujoco_guarded([] { mju_error("cpmsim test: a deliberate error"); }, message));
  EXPECT_EQ(text(message), "MuJoCo error: cpmsim test: a deliberate error");
  EXPECT_FALSE(mujoco_guarded([] { mju_error_i("cpmsim test: error number %d", 17); }, message));
  EXPECT_EQ(text(message), "MuJoCo error: cpmsim test: error number 17");
  int calls = 0;
  MujocoErrorText untouched{};
  EXPECT_TRUE(mujoco_guarded([&] { ++calls; }, untouched));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(untouched[0], '\0');
  // A message longer than the buffer is cut, still terminated.
  const std::string longer(2 * kPlantDetailSize, 'x');
  EXPECT_FALSE(mujoco_guarded([&] { mju_error(longer.c_str()); }, message));
  EXPECT_EQ(text(message).size(), kPlantDetailSize - 1);
}

// A real error from deep inside the engine: spheres that fall onto a plane, in a model whose stack
// (nstack, in mjtNum) is enough at rest (the compiler runs the model at qpos0) but not once the
// contacts come: a few steps later, mj_step runs out of it, in the collision and constraint code
// ("Stack overflow" from mj_stackAlloc). The exception unwinds MuJoCo's C frames to the guard,
// and after mj_resetData the same data steps again.
TEST(MujocoErrors, StackOverflowInsideMjStepEndsTheCallNotTheProcess) {
  std::string xml = "<mujoco><size nstack=\"300\"/><worldbody>"
                    "<geom type=\"plane\" size=\"5 5 0.1\"/>";
  for (int i = 0; i < 4; ++i) {
    xml += "<body pos=\"" + std::to_string(0.3 * i) +
           " 0 0.102\"><freejoint/><geom size=\"0.1\"/></body>";
  }
  xml += "</worldbody></mujoco>";
  Loaded l;
  load_file(xml, l);
  ASSERT_NE(l.m, nullptr) << l.error;
  ASSERT_NE(l.d, nullptr);
  ASSERT_EQ(l.d->ncon, 0);  // at rest above the plane
  MujocoErrorText message{};
  int steps = 0;
  while (steps < 1000 && mujoco_guarded([&] { mj_step(l.m, l.d); }, message)) ++steps;
  EXPECT_LT(steps, 1000) << "no error";
  EXPECT_GT(steps, 0);
  EXPECT_EQ(text(message), "MuJoCo error: Stack overflow");
  EXPECT_GT(l.d->ncon, 0);     // the spheres touch the plane
  EXPECT_GT(l.d->pstack, 0);   // the step's stack left as MuJoCo left it
  mj_resetData(l.m, l.d);
  EXPECT_EQ(l.d->pstack, 0);
  EXPECT_TRUE(mujoco_guarded([&] { mj_step(l.m, l.d); }, message));  // at rest again
  EXPECT_EQ(l.d->pstack, 0);
}

// The handler is global, the message is per thread: two threads raising errors at once each get
// their own.
TEST(MujocoErrors, MessagesArePerThread) {
  std::atomic<int> wrong{0};
  const auto work = [&](int id) {
    for (int i = 0; i < 2000; ++i) {
      MujocoErrorText message{};
      const bool ok = mujoco_guarded([&] { mju_error_i("cpmsim test: thread %d", id); }, message);
      if (ok || text(message) != "MuJoCo error: cpmsim test: thread " + std::to_string(id)) ++wrong;
    }
  };
  std::thread a(work, 1), b(work, 2);
  a.join();
  b.join();
  EXPECT_EQ(wrong.load(), 0);
}

// Outside a guarded call (a program's own MuJoCo calls) an error still ends the process, as
// MuJoCo's default does, with the message on stderr (and without waiting for Enter).
TEST(MujocoErrorsDeathTest, UnguardedErrorEndsTheProcessWithTheMessage) {
  MujocoErrorText message{};
  ASSERT_TRUE(mujoco_guarded([] {}, message));  // the handler is installed
  EXPECT_EXIT(mju_error("cpmsim test: unguarded"), ::testing::ExitedWithCode(1),
              "MuJoCo error: cpmsim test: unguarded");
}

// A run on the MuJoCo plant that meets an error inside mj_step. The error is raised by a control
// callback (mjcb_control, which MuJoCo calls inside mj_step at every stage of its integrator), as
// a user's callback or plugin would, for the runs whose motors are limited to 119 N, from
// t = 0.050025 s on: in the step from t = 0.05 s (RK4 stages at t, t + h/2, t + h/2, t + h; the
// step before ends at 0.05 s).
void erring_control(const mjModel* m, mjData* d) {
  if (m->nu > 0 && m->actuator_ctrlrange[1] == 119.0 && d->time >= 0.050025) {
    mju_error("cpmsim test: the control callback failed");
  }
}

struct ControlCallback {
  explicit ControlCallback(mjfGeneric f) { mjcb_control = f; }
  ~ControlCallback() { mjcb_control = nullptr; }
};

BatchJob mujoco_job(ControllerType type, double max_force) {
  BatchJob j = job_from_scenario(paper_scenario(type));
  j.plant.kind = PlantKind::mujoco;
  j.actuators.max_force = max_force;
  j.options.duration = 0.2;
  return j;
}

TEST(MujocoErrors, AnErrorInsideMuJoCoEndsThatRunAndTheBatchGoesOn) {
  const std::vector<BatchJob> good{mujoco_job(ControllerType::pd, 120.0),
                                   mujoco_job(ControllerType::computed_torque, 120.0)};
  const std::vector<BatchJob> with_bad{good[0], mujoco_job(ControllerType::pd_gravity, 119.0),
                                       good[1]};
  BatchOptions two;
  two.threads = 2;
  std::vector<BatchOutcome> alone, mixed;
  {
    const ControlCallback callback(erring_control);
    alone = run_batch(good, two, true);
    mixed = run_batch(with_bad, two, true);
  }
  ASSERT_EQ(mixed.size(), 3u);
  // The bad run: stopped at the first step from t = 0.05 s, with MuJoCo's message.
  const SimulationStatus& s = mixed[1].status;
  EXPECT_TRUE(mixed[1].ran);
  EXPECT_EQ(s.code, SimulationStatusCode::non_finite);
  EXPECT_NEAR(s.time, 0.0501, 1e-9);
  EXPECT_STREQ(s.detail.data(), "MuJoCo error: cpmsim test: the control callback failed");
  EXPECT_NE(s.message().find("the plant failed at t = 0.0501 s"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("MuJoCo error: cpmsim test: the control callback failed"),
            std::string::npos)
      << s.message();
  EXPECT_FALSE(mixed[1].trace.complete);
  EXPECT_EQ(mixed[1].trace.size(), 51u);  // samples at 0, 1, ..., 50 ms
  // The others ran to the end, bit for bit as without the bad run beside them.
  for (std::size_t k = 0; k < 2; ++k) {
    const BatchOutcome& a = alone[k];
    const BatchOutcome& b = mixed[k == 0 ? 0 : 2];
    ASSERT_TRUE(b.status.ok()) << b.status.message();
    EXPECT_EQ(a.status.detail[0], '\0');
    EXPECT_EQ(a.metrics.position_rsme, b.metrics.position_rsme);
    EXPECT_EQ(a.metrics.velocity_rsme, b.metrics.velocity_rsme);
    ASSERT_EQ(a.trace.size(), b.trace.size());
    EXPECT_EQ(a.trace.q.back(), b.trace.q.back());
    EXPECT_EQ(a.trace.force.back(), b.trace.force.back());
  }
  // The plant that failed is usable again: the same job without the callback runs to the end.
  const std::vector<BatchOutcome> again = run_batch({with_bad[1]}, two);
  EXPECT_TRUE(again.front().status.ok()) << again.front().status.message();
}

// The plant by hand: step() fails with MuJoCo's message in last_error(), reset to a state clears
// it, and the plant steps again.
TEST(MujocoErrors, PlantStepReportsTheErrorAndRecovers) {
  const Scenario sc = paper_scenario(ControllerType::pd);
  const Model model(sc.robot);
  MjcfOptions o;
  o.max_force = 119.0;
  const Eigen::Vector3d q0 = sc.trajectory.at(0.0).q;
  MujocoPlant plant(model, q0, o);
  ASSERT_TRUE(plant.reset(q0, Eigen::Vector3d::Zero()));
  EXPECT_STREQ(plant.last_error(), "");
  {
    const ControlCallback callback(erring_control);
    bool failed = false;
    for (int k = 0; k < 1000 && !failed; ++k) failed = !plant.step(Eigen::Vector3d::Zero());
    EXPECT_TRUE(failed);
    EXPECT_STREQ(plant.last_error(), "MuJoCo error: cpmsim test: the control callback failed");
  }
  ASSERT_TRUE(plant.reset(q0, Eigen::Vector3d::Zero()));
  EXPECT_STREQ(plant.last_error(), "");
  EXPECT_TRUE(plant.step(Eigen::Vector3d::Zero()));
  EXPECT_TRUE(plant.observe(1e-4));
}

}  // namespace
}  // namespace cpmsim
