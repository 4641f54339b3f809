// The sliding-mode law. Oracles: the model's error force d computed here from the plant's own
// parameters (its regressor theta and its friction, recorded in the trace) to check the premise
// |d_i| <= rho_i; then the boundary-layer prediction: |s_i| <= phi_i once reached, and, since
// e' + Lambda e = s is a first-order filter, |e_i(t)| <= |e_i(t_r)| exp(-Lambda (t - t_r)) +
// phi_i / Lambda_i (1 - exp(-Lambda (t - t_r))) from then on; and the chattering with the layer
// against phi = 0 (sign(s)) at 1 kHz sampled control.
#include "cpmsim/control/sliding_mode.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/sim/chattering.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

RobotParams sliding_payload_robot() {
  RobotParams r;
  r.m4 = 1.3;
  return r;
}
FrictionParams sliding_payload_friction() {
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = f.coulomb;
  f.viscous = {10, 10, 12};
  return f;
}

ControllerParams sliding(const Eigen::Vector3d& rho, double phi) {
  ControllerParams p;
  p.type = ControllerType::sliding_mode;
  p.lambda = Eigen::Vector3d::Constant(25.0);
  p.kd = Eigen::Vector3d::Constant(100.0);
  p.sliding_mode.rho = rho;
  p.sliding_mode.eta = Eigen::Vector3d::Constant(2.0);
  p.sliding_mode.phi = Eigen::Vector3d::Constant(phi);
  return p;
}

SimulationResult run(const ControllerParams& p, double control_rate, double duration) {
  const Model model;
  AnalyticPlant plant(Model(sliding_payload_robot()), sliding_payload_friction());
  SlidingModeController law(model, p);
  SimulationOptions o;
  o.control_rate = control_rate;
  CircleTrajectory c;
  c.duration = duration;
  return simulate(plant, law, c, o, paper_scenario().actuators);
}

TEST(SlidingMode, WithTheModelErrorInsideItsBoundTheErrorStaysInTheBoundaryLayer) {
  const Eigen::Vector3d rho(10.0, 10.0, 25.0);
  const double phi = 0.01;
  const ControllerParams p = sliding(rho, phi);
  const SimulationResult r = run(p, 0.0, 4.0);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Trace& tr = r.trace;
  // The premise: d = Y(q, q', q_r', q_r'') (theta_plant - theta_model) + the plant's friction,
  // the force the model misses at each sample, stays within rho.
  const Model model;
  const Model plant_model(sliding_payload_robot());
  const BaseParameters dtheta =
      base_parameters(plant_model, FrictionParams{}) - base_parameters(model, FrictionParams{});
  const CircleTrajectory c = [] {
    CircleTrajectory x;
    x.duration = 4.0;
    return x;
  }();
  const Trajectory path = c;
  KinematicsData kin;
  Regressor Y;
  Eigen::Vector3d dmax = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const TrajectoryPoint ref = path.at(tr.t[k]);
    const Eigen::Vector3d qr_d = ref.qd + p.lambda.cwiseProduct(tr.e[k]);
    const Eigen::Vector3d qr_dd = ref.qdd + p.lambda.cwiseProduct(tr.edot[k]);
    ASSERT_EQ(inverse_kinematics(plant_model, tr.q[k], kin), KinematicsStatus::ok);
    slotine_li_regressor(plant_model, kin, tr.qd[k], qr_d, qr_dd, Y);
    const Eigen::Vector3d d = Y * dtheta + tr.friction[k];
    dmax = dmax.cwiseMax(d.cwiseAbs());
  }
  for (int i = 0; i < 3; ++i) ASSERT_LE(dmax[i], rho[i]) << "axis " << i;
  // Reaching: the first sample with every |s_i| <= phi; within 0.3 s (from |s(0)| = 0.275 m/s,
  // the robust term's margin decelerates s at eta / M, the damping K_D s much faster).
  std::size_t reach = tr.size();
  for (std::size_t k = 0; k < tr.size() && reach == tr.size(); ++k) {
    const Eigen::Vector3d s = tr.edot[k] + p.lambda.cwiseProduct(tr.e[k]);
    if (s.cwiseAbs().maxCoeff() <= phi) reach = k;
  }
  ASSERT_LT(reach, tr.size());
  EXPECT_LT(tr.t[reach], 0.3);
  // After reaching: |s_i| <= phi_i, and |e_i| within the filter's bound.
  for (std::size_t k = reach; k < tr.size(); ++k) {
    const Eigen::Vector3d s = tr.edot[k] + p.lambda.cwiseProduct(tr.e[k]);
    const double dt = tr.t[k] - tr.t[reach];
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::abs(s[i]), phi) << "t = " << tr.t[k] << ", axis " << i;
      const double decay = std::exp(-p.lambda[i] * dt);
      const double bound = std::abs(tr.e[reach][i]) * decay + phi / p.lambda[i] * (1.0 - decay);
      ASSERT_LE(std::abs(tr.e[k][i]), bound * (1.0 + 1e-9)) << "t = " << tr.t[k] << ", axis " << i;
    }
  }
  // Once the initial error has decayed: |e| <= phi / lambda.
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (tr.t[k] < 0.5) continue;
    EXPECT_LE(tr.e[k].cwiseAbs().maxCoeff(), phi / 25.0);
  }
}

TEST(SlidingMode, TheBoundaryLayerCutsTheChattering) {
  // Chattering (sim/chattering.hpp: total variation of the force per second) at 1 kHz sampled
  // control, after the first 0.5 s: with the layer at least 10 times lower than with phi = 0
  // (sign(s)), which switches the robust term's k = rho + eta at the control ticks.
  const Eigen::Vector3d rho(10.0, 10.0, 25.0);
  const SimulationResult layer = run(sliding(rho, 0.02), 1000.0, 4.0);
  const SimulationResult sign = run(sliding(rho, 0.0), 1000.0, 4.0);
  ASSERT_TRUE(layer.status.ok() && sign.status.ok());
  const Eigen::Vector3d cl = chattering(layer.trace, 0.5);
  const Eigen::Vector3d cs = chattering(sign.trace, 0.5);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(10.0 * cl[i], cs[i]) << "axis " << i << ": " << cl[i] << " vs " << cs[i] << " N/s";
  }
  // Both stay bounded near the reference (sign(s) tracks too, at the price of the force).
  EXPECT_LT(layer.metrics.max_position_error_after_settle, 0.02 / 25.0 * 1.5);
  EXPECT_LT(sign.metrics.max_position_error_after_settle, 0.02 / 25.0 * 1.5);
}

TEST(SlidingMode, ChatteringIsTheForcesTotalVariationPerSecond) {
  // A hand-made trace: F_x = sin(2 pi t) over one period has total variation 4 (per 1 s);
  // F_y alternates +-1 at every sample (10 samples: 9 jumps of 2 over 0.9 s); F_z constant.
  Trace tr;
  const int n = 1001;
  for (int k = 0; k < n; ++k) {
    const double t = k / 1000.0;
    tr.t.push_back(t);
    tr.force.emplace_back(std::sin(2.0 * M_PI * t), 0.0, 3.0);
  }
  const Eigen::Vector3d c = chattering(tr, 0.0);
  EXPECT_NEAR(c.x(), 4.0, 1e-4);
  EXPECT_EQ(c.z(), 0.0);
  Trace sw;
  for (int k = 0; k < 10; ++k) {
    sw.t.push_back(k * 0.1);
    sw.force.emplace_back(0.0, k % 2 == 0 ? 1.0 : -1.0, 0.0);
  }
  EXPECT_NEAR(chattering(sw, 0.0).y(), 18.0 / 0.9, 1e-12);
  EXPECT_NEAR(chattering(sw, 0.45).y(), 8.0 / 0.4, 1e-12);  // from t = 0.5 s: 4 jumps over 0.4 s
  EXPECT_EQ(chattering(sw, 0.95).y(), 0.0);                 // one sample: nothing to vary
}

// [robot]'s slider friction is the law's model of it: at any state the law with viscous f_v and
// Coulomb F_C in its model requests exactly f_v q' + F_C sign(q') more than the law without
// (the oracle: the friction law written out here).
TEST(SlidingMode, TheRobotsFrictionIsTheModelsFriction) {
  RobotParams with = RobotParams{};
  with.viscous = {10.0, 11.0, 12.0};
  with.coulomb = {3.0, 3.5, 4.0};
  const ControllerParams p = sliding(Eigen::Vector3d::Constant(5.0), 0.02);
  SlidingModeController bare(Model{}, p);
  SlidingModeController modelled(Model(with), p);
  CircleTrajectory c;
  for (double t : {0.3, 1.1, 2.7}) {
    const TrajectoryPoint ref = c.at(t);
    const Eigen::Vector3d q = ref.q + Eigen::Vector3d(1e-3, -2e-3, 5e-4);
    const Eigen::Vector3d qd = ref.qd + Eigen::Vector3d(0.01, -0.02, 0.015);
    Eigen::Vector3d f0, f1;
    ASSERT_EQ(bare.compute(t, ref, q, qd, nullptr, f0), ControlStatus::ok);
    ASSERT_EQ(modelled.compute(t, ref, q, qd, nullptr, f1), ControlStatus::ok);
    for (int i = 0; i < 3; ++i) {
      const double friction = with.viscous[i] * qd[i] + with.coulomb[i] * (qd[i] > 0 ? 1.0 : -1.0);
      EXPECT_NEAR(f1[i] - f0[i], friction, 1e-9) << "t = " << t << ", axis " << i;
    }
  }
}

TEST(SlidingMode, DefaultsAndBadValues) {
  const Model model;
  ControllerParams p;
  p.type = ControllerType::sliding_mode;
  const SlidingModeSettings s = sliding_mode_settings(model, p);
  EXPECT_DOUBLE_EQ(s.rho.x(), 0.5 * 2.0 * model.A() * 9.81);
  const auto throws_key = [&](ControllerParams q, const std::string& key) {
    try {
      SlidingModeController law(model, q);
      ADD_FAILURE() << "accepted, expected an error on " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  ControllerParams q = p;
  q.sliding_mode.phi[2] = -0.1;
  throws_key(q, "controller.phi[2]");
  q = p;
  q.sliding_mode.rho = Eigen::Vector3d(1.0, std::nan(""), 1.0);
  throws_key(q, "controller.rho[1]");
  q = p;
  q.lambda[0] = 0.0;
  throws_key(q, "controller.lambda[0]");
  q = p;
  q.kd[0] = -1.0;
  throws_key(q, "controller.kd[0]");
}

}  // namespace
}  // namespace cpmsim
