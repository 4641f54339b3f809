// The closed loop over a Plant and a ControlLaw with its own model: the general path (any plant,
// any law) gives the same bits as the fast path when plant and model agree; a user's own law
// plugs in; and when the controller's model differs from the plant (a heavier tool on the
// plant), the controllers no longer track exactly and settle where statics says they must.
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

// A law of the user's that forwards to the paper's controller, so that the loop takes its
// general path (a ControlLaw it does not know) with the same arithmetic.
class Forwarding final : public ControlLaw {
 public:
  Forwarding(const Model& model, const ControllerParams& p) : inner_(model, p) {}
  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* terms,
                        Eigen::Vector3d& requested) override {
    return inner_.compute(t, ref, q, qd, terms, requested);
  }
  const Model* model() const override { return inner_.model(); }
  void reset() override { inner_.reset(); }

 private:
  Controller inner_;
};

// The PD law written here from eq. 40, with no model at all.
class MyPd final : public ControlLaw {
 public:
  MyPd(double kp, double kd) : kp_(kp), kd_(kd) {}
  ControlStatus compute(double, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms*,
                        Eigen::Vector3d& requested) override {
    requested = kp_ * (ref.q - q) + kd_ * (ref.qd - qd);
    return ControlStatus::ok;
  }

 private:
  double kp_, kd_;
};

bool same_bits(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(Eigen::Vector3d)) == 0;
}

void expect_same_run(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_TRUE(same_bits(a.trace.q, b.trace.q));
  EXPECT_TRUE(same_bits(a.trace.qd, b.trace.qd));
  EXPECT_TRUE(same_bits(a.trace.force, b.trace.force));
  EXPECT_EQ(a.controller_evaluations, b.controller_evaluations);
  EXPECT_EQ(a.saturated_evaluations, b.saturated_evaluations);
  EXPECT_EQ(a.peak_requested_force, b.peak_requested_force);
  EXPECT_EQ(a.metrics.position_rsme, b.metrics.position_rsme);
}

TEST(ClosedLoop, GeneralPathEqualsTheFastPathBitForBit) {
  const Model model;
  for (ControllerType type : kAllControllers) {
    for (double rate : {0.0, 1000.0}) {
      const Scenario sc = paper_scenario(type);
      SimulationOptions o = sc.simulation;
      o.control_rate = rate;
      o.duration = 1.0;
      const SimulationResult fast = simulate(model, sc.trajectory, sc.controller, o);
      // The plant and a Controller given to the loop: the fast path again, built by hand.
      AnalyticPlant plant(model);
      Controller law(model, sc.controller);
      Simulator by_hand(plant, law, sc.trajectory, o);
      EXPECT_TRUE(by_hand.shares_plant_terms());
      expect_same_run(by_hand.run(), fast);
      // A law the loop does not know: virtual calls at every stage, same numbers.
      Forwarding fwd(model, sc.controller);
      AnalyticPlant plant2(model);
      Simulator general(plant2, fwd, sc.trajectory, o);
      expect_same_run(general.run(), fast);
    }
  }
}

TEST(ClosedLoop, AUserLawPlugsIn) {
  const Model model;
  const Scenario sc = paper_scenario(ControllerType::pd);
  AnalyticPlant plant(model);
  MyPd mine(12691.0, 436.0);
  const SimulationResult r = simulate(plant, mine, sc.trajectory, sc.simulation);
  const SimulationResult builtin = simulate(model, sc.trajectory, sc.controller, sc.simulation);
  ASSERT_TRUE(r.status.ok());
  // Same law, same plant: the same run to rounding (the built-in adds Kp e and Kd e_dot per
  // component, as here).
  ASSERT_EQ(r.trace.size(), builtin.trace.size());
  double dq = 0.0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    dq = std::max(dq, (r.trace.q[k] - builtin.trace.q[k]).norm());
  }
  EXPECT_LT(dq, 1e-12);
}

// The trace records what the law requested and what the actuators applied: equal where no
// actuator saturates, clipped to +-max_force where one does.
TEST(ClosedLoop, TraceRecordsRequestedAndAppliedForces) {
  const Model model;
  const Scenario sc = paper_scenario(ControllerType::computed_torque);  // saturates at t = 0
  const SimulationResult r = simulate(model, sc.trajectory, sc.controller, sc.simulation);
  ASSERT_EQ(r.trace.requested.size(), r.trace.size());
  int saturated = 0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double req = r.trace.requested[k][i], f = r.trace.force[k][i];
      if (r.trace.saturated[k][static_cast<std::size_t>(i)]) {
        ++saturated;
        EXPECT_GT(std::abs(req), 120.0);
        EXPECT_EQ(f, std::copysign(120.0, req));
      } else {
        EXPECT_EQ(f, req);
      }
    }
  }
  EXPECT_GT(saturated, 0);
}

// A plant whose tool is heavier than the controller's model says. The reference is a line that
// ends at rest at P; after it the platform settles where the forces balance.
struct HeavierTool {
  static constexpr double kExtra = 1.0;  // [kg] on the plant's tool
  RobotParams nominal;
  RobotParams heavy;
  LineTrajectory line;
  SimulationOptions o;
  HeavierTool() {
    heavy = nominal;
    heavy.m4 = nominal.m4 + kExtra;
    line.start = {0.6, 0.425, 0.3};
    line.end = {0.5, 0.45, 0.32};
    line.duration = 0.5;
    o.duration = 3.0;
  }
  SimulationResult run(const ControllerParams& c) const {
    AnalyticPlant plant{Model(heavy)};
    Controller law(Model(nominal), c);
    Simulator sim(plant, law, line, o);
    EXPECT_FALSE(sim.shares_plant_terms());
    return sim.run();
  }
};

// Computed torque on the nominal model: at rest, M_P qdd + K_P = F = M_C (Kp e) + K_C, so
// Kp e = M_C^-1 (K_P(q) - K_C(q)), and the extra mass only changes K by -(0, 0, dm g).
TEST(ClosedLoop, ComputedTorqueOnAWrongModelSettlesAtTheStaticOffset) {
  const HeavierTool h;
  ControllerParams ct;  // Kp = 2550.25 1/s^2, Kd = 101 1/s
  const SimulationResult r = h.run(ct);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Eigen::Vector3d q = r.trace.q.back();
  const Eigen::Vector3d e = r.trace.e.back();
  DynamicsData d;
  ASSERT_EQ(compute_dynamics(Model(h.nominal), q, Eigen::Vector3d::Zero(), d),
            KinematicsStatus::ok);
  const Eigen::Vector3d dK(0.0, 0.0, -HeavierTool::kExtra * 9.81);
  const Eigen::Vector3d expected = d.terms.M.inverse() * dK / 2550.25;
  EXPECT_LT((e - expected).norm(), 1e-6 * expected.norm()) << e.transpose() << " vs "
                                                           << expected.transpose();
  EXPECT_GT(expected.norm(), 1e-4);  // far from the exact tracking of a right model
  EXPECT_LT(r.trace.qd.back().norm(), 1e-9);
  // With the right model the same run tracks exactly.
  const SimulationResult exact = simulate(Model(h.heavy), h.line, ct, h.o);
  EXPECT_LT(exact.trace.e.back().norm(), 1e-12);
}

// PD + gravity on the nominal model: at rest, Kp e = K_P(q) - K_C(q_d).
TEST(ClosedLoop, PdGravityOnAWrongModelSettlesAtTheStaticOffset) {
  const HeavierTool h;
  ControllerParams pg = paper_scenario(ControllerType::pd_gravity).controller;
  const SimulationResult r = h.run(pg);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Eigen::Vector3d q = r.trace.q.back();
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(Model(h.heavy), q, kin), KinematicsStatus::ok);
  const Eigen::Vector3d K_plant = gravity_terms(Model(h.heavy), kin);
  ASSERT_EQ(inverse_kinematics(Model(h.nominal), h.line.end, kin), KinematicsStatus::ok);
  const Eigen::Vector3d K_model = gravity_terms(Model(h.nominal), kin);
  const Eigen::Vector3d expected = (K_plant - K_model) / pg.kp.x();
  EXPECT_LT((r.trace.e.back() - expected).norm(), 1e-6 * expected.norm());
  EXPECT_GT(std::abs(expected.z()), 5e-4);
}

}  // namespace
}  // namespace cpmsim
