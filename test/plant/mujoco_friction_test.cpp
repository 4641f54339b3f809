// The sliders' friction on the MuJoCo plant: viscous as joint damping, Coulomb as frictionloss.
// Oracles: MuJoCo's own model as it reads the exported file (which joint carries which axis's
// friction), our analytic plant with the same viscous friction (the other engine), the
// linearised coasting solution q_dot(t) = exp(-M^-1 B t) q_dot(0), the energy identity (kinetic
// energy lost = work of the friction force, gravity off, no actuator force), the definition of
// Coulomb friction while sliding (|F_f| = F_C), and the steady creep of MuJoCo's soft friction
// constraint, v = R F / B with R = (1 - dmin) / dmin * invweight0 and B = 2 / (dmax tau).
#include "cpmsim/plant/mujoco_plant.hpp"
#include "cpmsim/validation/mujoco_validation.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

const Eigen::Vector3d kViscous(10.0, 10.0, 12.0);  // the f_v [N s/m]
const Eigen::Vector3d kCoulomb(3.0, 3.0, 4.0);     // the F_C [N]

struct FrictionLoaded {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  ~FrictionLoaded() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

// mj_loadXML from a file, as a user of the exported model would.
void load(const std::string& xml, FrictionLoaded& out) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("cpmsim_friction_test_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  char error[1024] = {0};
  out.m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  std::filesystem::remove(path);
  ASSERT_NE(out.m, nullptr) << error;
  out.d = mj_makeData(out.m);
}

FrictionParams friction(const Eigen::Vector3d& coulomb, const Eigen::Vector3d& viscous) {
  FrictionParams f;
  f.coulomb = coulomb;
  f.breakaway = coulomb;
  f.viscous = viscous;
  return f;
}

RobotParams weightless() {
  RobotParams p;
  p.gravity.setZero();
  return p;
}

// Limb i's slider d_(i+1) moves along axis i and gets component i of the friction, with the
// frictionloss constraint's solref and solimp; the other joints get none, and a frictionless
// export writes no friction attribute at all.
TEST(MujocoFriction, EachAxisFrictionIsOnTheSliderThatMovesAlongIt) {
  const Model model;
  const Eigen::Vector3d q0(0.4, 0.4, 0.5);
  MjcfOptions o;
  o.slider_damping = {10.0, 11.0, 12.0};
  o.slider_frictionloss = {3.0, 3.5, 4.0};
  FrictionLoaded l;
  load(export_mjcf(model, q0, o), l);
  mj_forward(l.m, l.d);
  int with_friction = 0;
  for (int j = 0; j < l.m->njnt; ++j) {
    const int dof = l.m->jnt_dofadr[j];
    if (l.m->dof_damping[dof] > 0.0 || l.m->dof_frictionloss[dof] > 0.0) ++with_friction;
  }
  EXPECT_EQ(with_friction, 3);
  for (int i = 0; i < 3; ++i) {
    const std::string name = "d" + std::to_string(i + 1);
    const int j = mj_name2id(l.m, mjOBJ_JOINT, name.c_str());
    ASSERT_GE(j, 0);
    EXPECT_EQ(l.m->jnt_type[j], mjJNT_SLIDE);
    const Eigen::Map<const Eigen::Vector3d> axis(l.d->xaxis + 3 * j);
    EXPECT_LT((axis - Eigen::Vector3d::Unit(i)).norm(), 1e-12) << name;
    const int dof = l.m->jnt_dofadr[j];
    EXPECT_EQ(l.m->dof_damping[dof], o.slider_damping[i]);
    EXPECT_EQ(l.m->dof_frictionloss[dof], o.slider_frictionloss[i]);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(l.m->dof_solref[2 * dof + k], o.friction_solref[k]);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(l.m->dof_solimp[5 * dof + k], o.friction_solimp[k]);
  }
  const std::string plain = export_mjcf(model, q0, MjcfOptions{});
  EXPECT_EQ(plain.find("damping"), std::string::npos);
  EXPECT_EQ(plain.find("friction"), std::string::npos);
}

TEST(MujocoFriction, InvalidFrictionOptionsAreRejectedByName) {
  const Model model;
  const Eigen::Vector3d q0(0.4, 0.4, 0.5);
  const auto message = [&](const MjcfOptions& o) {
    try {
      (void)export_mjcf(model, q0, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  MjcfOptions o;
  o.slider_damping.y() = -1.0;
  EXPECT_NE(message(o).find("slider_damping[1] = -1"), std::string::npos) << message(o);
  o = MjcfOptions{};
  o.slider_frictionloss.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(o).find("slider_frictionloss[2] = nan"), std::string::npos) << message(o);
  o = MjcfOptions{};
  o.slider_frictionloss.x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(message(o).find("slider_frictionloss[0] = inf"), std::string::npos) << message(o);
  o = MjcfOptions{};
  o.friction_solref[0] = 0.0;
  EXPECT_NE(message(o).find("friction_solref = (0, 1)"), std::string::npos) << message(o);
  o = MjcfOptions{};
  o.friction_solimp[1] = 1.0;
  EXPECT_NE(message(o).find("friction_solimp = ("), std::string::npos) << message(o);
}

// make_plant gives the MuJoCo plant the spec's friction: the plant's friction() is b v at a
// state set by hand (no frictionloss: no constraint force).
TEST(MujocoFriction, MakePlantPassesTheViscousFrictionToMuJoCo) {
  const Scenario sc = paper_scenario();
  PlantSpec spec;
  spec.kind = PlantKind::mujoco;
  spec.friction = friction(Eigen::Vector3d::Zero(), kViscous);
  const Model model(sc.robot);
  const Eigen::Vector3d q0 = sc.trajectory.at(0.0).q;
  std::unique_ptr<Plant> plant = make_plant(spec, model, q0, sc.simulation.dt, sc.actuators);
  const Eigen::Vector3d v(0.05, -0.02, 0.03);
  ASSERT_TRUE(plant->reset(q0, v));
  ASSERT_TRUE(plant->observe(0.0));
  ASSERT_TRUE(plant->apply(0.0, Eigen::Vector3d::Zero()));
  EXPECT_LT((plant->friction() - kViscous.cwiseProduct(v)).cwiseAbs().maxCoeff(), 1e-12);
}

// Viscous friction only: MuJoCo's joint damping is ours, f_v v, so the closed-loop runs agree
// within the bound of the frictionless comparison (mujoco_test, ClosedLoopRunsAgree...): the
// positions within the loop-closure estimate r, the velocities within 2 r / tau, and so the
// friction forces within f_v 2 r / tau. And the damping matters: without it the runs differ by
// far more than r.
TEST(MujocoFriction, ViscousClosedLoopRunsAgreeWithOursWithinTheLoopClosureBound) {
  const FrictionParams viscous = friction(Eigen::Vector3d::Zero(), kViscous);
  for (ControllerType type : kAllControllers) {
    const Scenario sc = paper_scenario(type);
    const Model model(sc.robot);
    MjcfOptions o;
    o.timestep = sc.simulation.dt;
    const double r = predicted_loop_residual(model, sc.trajectory, 4.0, sc.simulation.dt, o);
    const double tau = o.solref[0];
    const ForwardComparison c = compare_forward(model, sc.trajectory, sc.controller,
                                                sc.simulation, sc.actuators, o, viscous);
    SCOPED_TRACE(controller_name(type));
    ASSERT_TRUE(c.ours.status.ok());
    ASSERT_TRUE(c.mujoco.result.status.ok()) << c.mujoco.result.status.message();
    ASSERT_EQ(c.ours.trace.size(), c.mujoco.result.trace.size());
    EXPECT_LE(c.mujoco.max_loop_residual, r);
    EXPECT_LE(c.max_position_difference, r);
    EXPECT_LE(c.max_velocity_difference, 2.0 * r / tau);
    EXPECT_LE(c.max_friction_difference, kViscous.maxCoeff() * 2.0 * r / tau);
    EXPECT_GT(c.peak_friction, 1.0);  // f_v |v| with |v| up to ~0.16 m/s on the circle
    const Metrics& ours = c.ours.metrics;
    const Metrics& mj = c.mujoco.result.metrics;
    EXPECT_LE(std::abs(ours.position_rsme - mj.position_rsme), r);
    EXPECT_LE(std::abs(ours.max_position_error_after_settle - mj.max_position_error_after_settle),
              r);
    std::printf("  %-16s viscous: max |dq| %.3e m (bound %.3e), max |dqd| %.3e m/s, max |dF_f| "
                "%.3e N, peak |F_f| %.3f N\n",
                controller_name(type), c.max_position_difference, r, c.max_velocity_difference,
                c.max_friction_difference, c.peak_friction);
    SimulationOptions matched = sc.simulation;
    matched.control_rate = 1.0 / matched.dt;
    const SimulationResult frictionless =
        simulate(model, sc.trajectory, sc.controller, matched, sc.actuators);
    double apart = 0.0;
    for (std::size_t k = 0; k < frictionless.trace.size(); ++k) {
      apart = std::max(apart, (frictionless.trace.q[k] - c.mujoco.result.trace.q[k]).norm());
    }
    EXPECT_GT(apart, 100.0 * r);
  }
}

// One step of a plant with a force held, the way the closed loop does it.
bool step(Plant& p, double t, double h, std::int64_t k, const Eigen::Vector3d& force) {
  return p.observe(t) && p.apply(t, force) && p.advance(k, h, nullptr);
}

// Coasting with viscous friction only, no gravity, no force, from a small velocity: the
// platform moves by ~0.1 mm, so M(q) stays M(q0) (to a relative 1e-4, measured below) and the
// velocity products (|v|^2) vanish: M q'' = -B q', whose solution is the sum of the modes of
// B x = lambda M x, q'(t) = sum_k exp(-lambda_k t) x_k x_k^T M q'(0) (x_k M-orthonormal).
TEST(MujocoFriction, ViscousCoastDecaysAsExpOfMinusMInverseBTimesT) {
  const Model model(weightless());
  const Eigen::Vector3d q0(0.4, 0.45, 0.5);
  const Eigen::Vector3d v0(1e-3, -2e-3, 1.5e-3);
  MjcfOptions o;
  o.slider_damping = kViscous;
  MujocoPlant plant(model, q0, o);
  ASSERT_TRUE(plant.reset(q0, v0));
  DynamicsData data;
  ASSERT_EQ(compute_dynamics(model, q0, Eigen::Vector3d::Zero(), data), KinematicsStatus::ok);
  const Eigen::Matrix3d M0 = data.terms.M;
  const Eigen::Matrix3d B = kViscous.asDiagonal();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> modes(B, M0);
  ASSERT_EQ(modes.info(), Eigen::Success);
  const Eigen::Matrix3d X = modes.eigenvectors();  // X^T M0 X = I
  const double h = 1e-4;
  double worst = 0.0;
  double m_change = 0.0;
  for (std::int64_t k = 0; k <= 5000; ++k) {
    const double t = static_cast<double>(k) * h;
    ASSERT_TRUE(plant.observe(t));
    const Eigen::Vector3d expected =
        X * (-modes.eigenvalues() * t).array().exp().matrix().asDiagonal() * X.transpose() * M0 *
        v0;
    worst = std::max(worst, (plant.velocity() - expected).norm());
    ASSERT_EQ(compute_dynamics(model, plant.position(), Eigen::Vector3d::Zero(), data),
              KinematicsStatus::ok);
    m_change = std::max(m_change, (data.terms.M - M0).norm() / M0.norm());
    ASSERT_TRUE(plant.apply(t, Eigen::Vector3d::Zero()));
    ASSERT_TRUE(plant.advance(k, h, nullptr));
  }
  // The decay is visible (0.5 s is about one slowest time constant m / b) ...
  EXPECT_LT(plant.velocity().norm(), 0.5 * v0.norm());
  // ... and follows the linear solution to the neglected change of M (a relative m_change of
  // the velocity), with a factor 2 of margin.
  std::printf("  coast: max |v - v_linear| = %.3e m/s = %.3e |v0|, relative change of M %.3e\n",
              worst, worst / v0.norm(), m_change);
  ASSERT_LT(m_change, 1e-3);
  EXPECT_LT(worst, 2.0 * m_change * v0.norm());
}

// The energy identity on MuJoCo's plant, gravity off and no force: the kinetic energy
// q_dot^T M(q) q_dot / 2 (our M, which MuJoCo's inverse dynamics equals) lost from 0.2 m/s
// equals the work of friction(), the integral of F_f . v (trapezoid at every step). With viscous
// friction; and with Coulomb, a sliding platform brought to rest by the frictionloss constraint.
TEST(MujocoFriction, KineticEnergyLostEqualsTheWorkOfTheFrictionForce) {
  const Model model(weightless());
  const Eigen::Vector3d q0(0.4, 0.45, 0.5);
  const Eigen::Vector3d v0(0.12, -0.1, 0.15);
  for (const bool coulomb : {false, true}) {
    MjcfOptions o;
    if (coulomb) {
      o.slider_frictionloss = kCoulomb;
    } else {
      o.slider_damping = kViscous;
    }
    MujocoPlant plant(model, q0, o);
    ASSERT_TRUE(plant.reset(q0, v0));
    DynamicsData data;
    const auto kinetic = [&]() {
      EXPECT_EQ(compute_dynamics(model, plant.position(), plant.velocity(), data),
                KinematicsStatus::ok);
      return 0.5 * plant.velocity().dot(data.terms.M * plant.velocity());
    };
    const double h = 1e-4;
    double work = 0.0;
    double power_before = 0.0;
    double T0 = 0.0;
    double T = 0.0;
    for (std::int64_t k = 0; k <= 3000; ++k) {
      const double t = static_cast<double>(k) * h;
      ASSERT_TRUE(plant.observe(t));
      ASSERT_TRUE(plant.apply(t, Eigen::Vector3d::Zero()));
      const double power = plant.friction().dot(plant.velocity());
      if (k == 0) {
        T0 = kinetic();
      } else {
        work += 0.5 * h * (power + power_before);
      }
      power_before = power;
      T = kinetic();
      ASSERT_TRUE(plant.advance(k, h, nullptr));
    }
    SCOPED_TRACE(coulomb ? "coulomb" : "viscous");
    EXPECT_LT(T, 0.5 * T0);  // most of the energy is gone
    std::printf("  energy (%s): T0 = %.6e J, lost %.6e J, work of F_f %.6e J, difference %.3e "
                "relative\n",
                coulomb ? "coulomb" : "viscous", T0, T0 - T, work, (T0 - T - work) / T0);
    // Trapezoid error h^2 / 12 * integral |P''| and MuJoCo's loop constraints (their damping
    // takes energy out, ~ the violation's, 1e-8 relative): 1e-4 of T0. With Coulomb the power
    // drops to 0 at each slider's stop: a kink within one step, an error <= h max|P| each.
    const double tol = coulomb ? 3.0 * h * kCoulomb.maxCoeff() * v0.cwiseAbs().maxCoeff() + 1e-4 * T0
                               : 1e-4 * T0;
    EXPECT_LT(std::abs(T0 - T - work), tol);
  }
}

// Coulomb only, no gravity, a constant force below F_C on slider 1 from rest: MuJoCo's
// frictionloss holds the slider, but its constraint is soft. While held, the row's force f
// balances the applied force F and MuJoCo's soft-constraint law J qacc = aref - R f with
// aref = -B v (a friction row has no position) gives, once the acceleration has died out, the
// creep v = R F / B, R = (1 - dmin) / dmin * invweight0 (solimp's dmin: a friction row sits at
// distance 0), B = 2 / (dmax tau) (tau at least 2 steps). Checked for the export's stiff
// setting and for MuJoCo's defaults. Our tanh model at the same force creeps at
// v_C atanh(F / F_C) (its static force equals F there): MuJoCo's stiff constraint holds the
// slider 1e4 times better.
TEST(MujocoFriction, CoulombHoldsASliderBelowItsFrictionlossWithTheSoftConstraintsCreep) {
  const Model model(weightless());
  const Eigen::Vector3d q0(0.4, 0.45, 0.5);
  const double F = 0.5 * kCoulomb.x();
  const Eigen::Vector3d force(F, 0.0, 0.0);
  const double h = 1e-4;
  struct Setting {
    const char* name;
    std::array<double, 2> solref;
    std::array<double, 5> solimp;
  };
  const MjcfOptions defaults;
  for (const Setting& s :
       {Setting{"export default", defaults.friction_solref, defaults.friction_solimp},
        Setting{"MuJoCo's default", {0.02, 1.0}, {0.9, 0.95, 0.001, 0.5, 2.0}}}) {
    MjcfOptions o;
    o.slider_frictionloss = kCoulomb;
    o.friction_solref = s.solref;
    o.friction_solimp = s.solimp;
    MujocoPlant plant(model, q0, o);
    FrictionLoaded l;
    load(plant.xml(), l);
    const int dof = l.m->jnt_dofadr[mj_name2id(l.m, mjOBJ_JOINT, "d1")];
    const double dmin = s.solimp[0];
    const double dmax = s.solimp[1];
    const double tau = std::max(s.solref[0], 2.0 * h);
    const double predicted =
        (1.0 - dmin) / dmin * l.m->dof_invweight0[dof] * F * dmax * tau / 2.0;
    ASSERT_TRUE(plant.reset(q0, Eigen::Vector3d::Zero()));
    Eigen::Vector3d held_by = Eigen::Vector3d::Zero();
    for (std::int64_t k = 0; k < 5000; ++k) {
      const double t = static_cast<double>(k) * h;
      ASSERT_TRUE(plant.observe(t));
      ASSERT_TRUE(plant.apply(t, force));
      if (k == 4999) held_by = plant.friction();
      ASSERT_TRUE(plant.advance(k, h, nullptr));
    }
    ASSERT_TRUE(plant.observe(0.5));
    const double creep = plant.velocity().x();
    const double moved = plant.position().x() - q0.x();
    std::printf("  hold at F = %.2f N < F_C = %.2f N (%s): creep %.3e m/s (predicted %.3e), "
                "moved %.3e m in 0.5 s, friction (%.6f, %.2e, %.2e) N\n",
                F, kCoulomb.x(), s.name, creep, predicted, moved, held_by.x(), held_by.y(),
                held_by.z());
    SCOPED_TRACE(s.name);
    // The steady creep is MuJoCo's law (R uses invweight0, MuJoCo's own estimate of the row's
    // inverse inertia, in both): 2% for M's change over the creep and the transient's tail.
    EXPECT_NEAR(creep, predicted, 0.02 * predicted);
    EXPECT_LT(std::abs(plant.velocity().y()) + std::abs(plant.velocity().z()), 0.02 * predicted);
    // The friction holding the slider is the force applied (the acceleration has died out).
    EXPECT_NEAR(held_by.x(), F, 1e-3 * F);
    EXPECT_LT(held_by.tail<2>().cwiseAbs().maxCoeff(), 1e-3 * F);
  }
  // Ours, the same force: the tanh model's creep v_C atanh(F / F_C), v_C = v_brk / 10.
  const FrictionParams f = friction(kCoulomb, Eigen::Vector3d::Zero());
  AnalyticPlant ours(model, f);
  ASSERT_TRUE(ours.reset(q0, Eigen::Vector3d::Zero()));
  for (std::int64_t k = 0; k < 5000; ++k) {
    ASSERT_TRUE(step(ours, static_cast<double>(k) * h, h, k, force));
  }
  const double v_tanh = 0.1 * f.breakaway_velocity.x() * std::atanh(F / kCoulomb.x());
  std::printf("  hold, our tanh model: creep %.3e m/s (v_C atanh(F/F_C) = %.3e)\n",
              ours.velocity().x(), v_tanh);
  EXPECT_NEAR(ours.velocity().x(), v_tanh, 1e-3 * v_tanh);
  MjcfOptions o;
  const double stiff_creep = (1.0 - o.friction_solimp[0]) / o.friction_solimp[0] * 1.0 * F *
                             o.friction_solimp[1] * std::max(o.friction_solref[0], 2.0 * h) / 2.0;
  EXPECT_LT(stiff_creep, 1e-4 * v_tanh);  // with invweight0 ~ 1/kg: MuJoCo sticks
}

// While a slider slides, MuJoCo's frictionloss force is exactly F_C against its motion (the
// friction row's force saturates at frictionloss): the paper's circle with PD on the MuJoCo
// plant with Coulomb friction, at every sample where a slider moves faster than 1 cm/s.
TEST(MujocoFriction, WhileSlidingTheFrictionlossForceIsCoulombsExactly) {
  const Scenario sc = paper_scenario(ControllerType::pd);
  const Model model(sc.robot);
  MjcfOptions o;
  o.slider_frictionloss = kCoulomb;
  SimulationOptions so = sc.simulation;
  so.duration = 1.0;
  const MujocoRun run = run_on_mujoco(model, sc.trajectory, sc.controller, so, sc.actuators, o);
  ASSERT_TRUE(run.result.status.ok()) << run.result.status.message();
  const Trace& tr = run.result.trace;
  int checked = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double v = tr.qd[k][i];
      if (std::abs(v) < 0.01) continue;
      ++checked;
      EXPECT_NEAR(tr.friction[k][i], std::copysign(kCoulomb[i], v), 1e-12 * kCoulomb[i])
          << "t = " << tr.t[k] << " slider " << i + 1;
    }
  }
  EXPECT_GT(checked, 1000);
}

// friction() runs mj_forward at the observed state; MuJoCo's warm start is kept, so a run
// observed at every step is bit for bit the run observed every 10 steps.
TEST(MujocoFriction, ObservingTheFrictionDoesNotChangeTheRun) {
  const Scenario sc = paper_scenario(ControllerType::computed_torque);
  const Model model(sc.robot);
  MjcfOptions o;
  o.slider_frictionloss = kCoulomb;
  o.slider_damping = kViscous;
  SimulationOptions every = sc.simulation;
  every.duration = 0.5;
  every.sample_rate = 1.0 / every.dt;
  SimulationOptions tenth = every;
  tenth.sample_rate = every.sample_rate / 10.0;
  const MujocoRun a = run_on_mujoco(model, sc.trajectory, sc.controller, every, sc.actuators, o);
  const MujocoRun b = run_on_mujoco(model, sc.trajectory, sc.controller, tenth, sc.actuators, o);
  ASSERT_TRUE(a.result.status.ok());
  ASSERT_TRUE(b.result.status.ok());
  ASSERT_EQ(a.result.trace.size(), 10 * (b.result.trace.size() - 1) + 1);
  for (std::size_t k = 0; k < b.result.trace.size(); ++k) {
    ASSERT_EQ(a.result.trace.q[10 * k], b.result.trace.q[k]) << "sample " << k;
    ASSERT_EQ(a.result.trace.friction[10 * k], b.result.trace.friction[k]) << "sample " << k;
  }
}

// The Coulomb difference that `cpmsim validate` reports: MuJoCo's frictionloss against our
// tanh (with the viscous part) on the paper's circle. Not a pass/fail comparison (the
// two models differ near v = 0); finite, and bounded by what two forces of at most
// F_C + f_v |v| can differ by.
TEST(MujocoFriction, CoulombDifferenceIsFiniteAndBounded) {
  const FrictionParams full = friction(kCoulomb, kViscous);
  for (ControllerType type : {ControllerType::pd, ControllerType::computed_torque}) {
    const Scenario sc = paper_scenario(type);
    const Model model(sc.robot);
    MjcfOptions o;
    o.timestep = sc.simulation.dt;
    const ForwardComparison c = compare_forward(model, sc.trajectory, sc.controller,
                                                sc.simulation, sc.actuators, o, full);
    ASSERT_TRUE(c.ours.status.ok());
    ASSERT_TRUE(c.mujoco.result.status.ok()) << c.mujoco.result.status.message();
    double vmax = 0.0;
    for (std::size_t k = 0; k < c.ours.trace.size(); ++k) {
      vmax = std::max({vmax, c.ours.trace.qd[k].cwiseAbs().maxCoeff(),
                       c.mujoco.result.trace.qd[k].cwiseAbs().maxCoeff()});
    }
    std::printf("  %-16s coulomb: max |dF_f| %.3e N, max |dq| %.3e m, max |dqd| %.3e m/s, "
                "RSME ours %.4e / MuJoCo %.4e m\n",
                controller_name(type), c.max_friction_difference, c.max_position_difference,
                c.max_velocity_difference, c.ours.metrics.position_rsme,
                c.mujoco.result.metrics.position_rsme);
    EXPECT_TRUE(std::isfinite(c.max_friction_difference));
    EXPECT_TRUE(std::isfinite(c.max_position_difference));
    EXPECT_LE(c.max_friction_difference,
              2.0 * kCoulomb.maxCoeff() + 2.0 * kViscous.maxCoeff() * vmax);
  }
}

}  // namespace
}  // namespace cpmsim
