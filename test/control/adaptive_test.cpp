// The adaptive (Slotine-Li) law. Oracles: the skew-symmetry of M' - 2G with M' by central
// differences along a motion (the property its stability proof needs); the Lyapunov function
// V = 1/2 s^T M s + 1/2 theta~^T P^-1 theta~ evaluated here from the trace with the plant's own
// M (an independent check of the update's signs: V must fall, at the rate -s^T K_D s); the
// plant's own parameters (base_parameters of the plant's robot and friction) for convergence;
// and computed torque, the paper's best law, on the same plants.
#include "cpmsim/control/adaptive.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

ControllerParams adaptive_params() {
  ControllerParams p;
  p.type = ControllerType::adaptive;
  p.lambda = Eigen::Vector3d::Constant(25.0);
  p.kd = Eigen::Vector3d::Constant(250.0);
  return p;
}

// The plant of the issue: a 1.3 kg tool (m4 = 1.3 kg instead of 0.3) and slider friction.
RobotParams payload_robot() {
  RobotParams r;
  r.m4 = 1.3;
  return r;
}
FrictionParams payload_friction() {
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = f.coulomb;  // no Stribeck bump
  f.viscous = {10, 10, 12};
  return f;
}

CircleTrajectory circle(double duration) {
  CircleTrajectory c;
  c.duration = duration;
  return c;
}

// max |e| over the samples with t >= from.
double max_error_from(const Trace& tr, double from) {
  double m = 0.0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (tr.t[k] >= from - 1e-12) m = std::max(m, tr.e[k].norm());
  }
  return m;
}

SimulationResult run(const RobotParams& plant_robot, const FrictionParams& friction,
                     const ControllerParams& controller, const Trajectory& trajectory,
                     double control_rate, const ActuatorParams& actuators = {}) {
  const Model model;  // the controller's model: the paper's robot
  AnalyticPlant plant(Model(plant_robot), friction);
  std::unique_ptr<ControlLaw> law = make_control_law(model, controller);
  SimulationOptions o;
  o.control_rate = control_rate;
  return simulate(plant, *law, trajectory, o, actuators);
}

BaseParameters final_estimates(const Trace& tr) {
  BaseParameters th;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    th[j] = tr.state_at(tr.size() - 1, static_cast<std::size_t>(j));
  }
  return th;
}

TEST(Adaptive, InertiaDerivativeMinusTwiceGIsSkewSymmetric) {
  // Along the paper's circle and along random motions: M' by central differences of M(q(t))
  // (step 1e-5 s, error O(dt^2) relative), G = 2B Gamma^T Gamma' the matrix whose product with
  // q' is the dynamics' G q'. Then M' = G + G^T, and x^T (M' - 2G) x = 0 for random x.
  const Model model;
  const CircleTrajectory c = circle(4.0);
  const Trajectory path = c;
  std::mt19937 rng(14);
  DynamicsData data;
  int checked = 0;
  const auto check = [&](const auto& q_of_t, double t) {
    const double dt = 1e-5;
    ASSERT_EQ(compute_dynamics(model, q_of_t(t + dt), Eigen::Vector3d::Zero(), data),
              KinematicsStatus::ok);
    const Eigen::Matrix3d Mp = data.terms.M;
    ASSERT_EQ(compute_dynamics(model, q_of_t(t - dt), Eigen::Vector3d::Zero(), data),
              KinematicsStatus::ok);
    const Eigen::Matrix3d Mm = data.terms.M;
    const Eigen::Vector3d q = q_of_t(t);
    const Eigen::Vector3d qd = (q_of_t(t + dt) - q_of_t(t - dt)) / (2.0 * dt);
    ASSERT_EQ(compute_dynamics(model, q, qd, data), KinematicsStatus::ok);
    const Eigen::Matrix3d Mdot = (Mp - Mm) / (2.0 * dt);
    const Eigen::Matrix3d G =
        2.0 * model.B() * data.kin.Gamma.transpose() * gamma_dot(model, data.kin, qd);
    const double scale = Mdot.norm() + 1e-12;
    EXPECT_LT((G * qd - data.terms.Gqd).norm(), 1e-9 * (data.terms.Gqd.norm() + 1e-9));
    EXPECT_LT((Mdot - (G + G.transpose())).norm(), 1e-6 * scale) << "t = " << t;
    for (int r = 0; r < 5; ++r) {
      const Eigen::Vector3d x = test::random_vector(rng, 1.0);
      EXPECT_LT(std::abs(x.dot((Mdot - 2.0 * G) * x)), 1e-6 * scale * x.squaredNorm());
    }
    ++checked;
  };
  for (double t = 0.0; t < 4.0; t += 0.05) {
    check([&](double s) { return path.at(s).q; }, t + 0.01);
  }
  // Straight motions through random points in random directions.
  for (const Eigen::Vector3d& p : test::random_reachable_points(model, 40, 7, 0.2)) {
    const Eigen::Vector3d v = test::random_vector(rng, 0.3);
    check([&](double s) { return Eigen::Vector3d(p + v * s); }, 0.0);
  }
  EXPECT_GE(checked, 110);
}

TEST(Adaptive, LyapunovFunctionFallsAtTheRateOfTheDamping) {
  // The plant is the controller's model without friction, so the regressor model is exact;
  // the estimates of A, B, C, E start 30% low, the friction is not adapted (gain 0, estimate 0:
  // exact), nothing saturates. Then V' = -s^T K_D s: V never rises (beyond the integration's
  // rounding, 1e-9 V(0) a sample), and V(t) - V(0) equals -int s^T K_D s dt (trapezoid on the
  // 1 kHz samples) within 1% of V(0) - V(t).
  const Model model;
  ControllerParams p = adaptive_params();
  const BaseParameters theta = base_parameters(model, FrictionParams{});
  BaseParameters initial = theta;
  initial.head<4>() *= 0.7;
  p.adaptive.initial = initial;
  const AdaptiveSettings settings = adaptive_settings(model, p);
  BaseParameters gain = settings.gain;
  gain.tail<6>().setZero();
  p.adaptive.gain = gain;
  ActuatorParams unlimited;
  unlimited.max_force = std::numeric_limits<double>::infinity();
  const SimulationResult r = run(RobotParams{}, FrictionParams{}, p, circle(4.0), 0.0, unlimited);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Trace& tr = r.trace;
  DynamicsData data;
  std::vector<double> V(tr.size()), damping(tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    ASSERT_EQ(compute_dynamics(model, tr.q[k], tr.qd[k], data), KinematicsStatus::ok);
    const Eigen::Vector3d s = tr.edot[k] + p.lambda.cwiseProduct(tr.e[k]);
    double v = 0.5 * s.dot(data.terms.M * s);
    for (int j = 0; j < 4; ++j) {
      const double d = tr.state_at(k, static_cast<std::size_t>(j)) - theta[j];
      v += 0.5 * d * d / gain[j];
    }
    V[k] = v;
    damping[k] = s.dot(p.kd.cwiseProduct(s));
  }
  double integral = 0.0;
  int rises = 0;
  for (std::size_t k = 1; k < tr.size(); ++k) {
    if (V[k] > V[k - 1] + 1e-9 * V[0]) ++rises;
    integral += 0.5 * (damping[k] + damping[k - 1]) * (tr.t[k] - tr.t[k - 1]);
    // The decrease so far equals the damping's integral.
    if (k % 100 == 0 || k + 1 == tr.size()) {
      EXPECT_NEAR(V[0] - V[k], integral, 0.01 * (V[0] - V[k]) + 1e-12) << "t = " << tr.t[k];
    }
  }
  EXPECT_EQ(rises, 0);
  EXPECT_LT(V.back(), 0.5 * V[0]);
}

TEST(Adaptive, OnThePapersPlantWithTheExactModelItTracksLikeComputedTorque) {
  // Bounds: the adaptive law's position RSME within a factor 2 of computed torque's (Table 3's
  // gains), and both below 1e-5 m (the tightest spec of Section 5.4) over the last second. The
  // start-up transient (e'(0) = 0.275 m/s) moves the estimates off the exact model, which the
  // motion then corrects: the adaptive law settles more slowly than computed torque.
  const Scenario ct = paper_scenario(ControllerType::computed_torque);
  for (double rate : {0.0, 1000.0}) {
    const SimulationResult a = run(RobotParams{}, FrictionParams{}, adaptive_params(),
                                   circle(4.0), rate, ct.actuators);
    const SimulationResult c = run(RobotParams{}, FrictionParams{}, ct.controller, circle(4.0),
                                   rate, ct.actuators);
    ASSERT_TRUE(a.status.ok() && c.status.ok());
    EXPECT_LT(max_error_from(a.trace, 3.0), 1e-5) << rate;
    EXPECT_LT(max_error_from(c.trace, 3.0), 1e-5) << rate;
    EXPECT_LT(a.metrics.position_rsme, 2.0 * c.metrics.position_rsme) << rate;
    EXPECT_GT(a.metrics.position_rsme, 0.5 * c.metrics.position_rsme) << rate;
  }
}

TEST(Adaptive, WithAToolAndFrictionItsErrorIsFiveTimesSmallerThanComputedTorques) {
  // The bound: over the last second of a 10 s circle, max |e| at least 5 times smaller
  // than computed torque's (Table 3's gains) on the nominal model, continuous and sampled 1 kHz.
  const Scenario ct = paper_scenario(ControllerType::computed_torque);
  for (double rate : {0.0, 1000.0}) {
    const SimulationResult a = run(payload_robot(), payload_friction(), adaptive_params(),
                                   circle(10.0), rate, ct.actuators);
    const SimulationResult c = run(payload_robot(), payload_friction(), ct.controller,
                                   circle(10.0), rate, ct.actuators);
    ASSERT_TRUE(a.status.ok() && c.status.ok());
    const double ea = max_error_from(a.trace, 9.0);
    const double ec = max_error_from(c.trace, 9.0);
    EXPECT_LT(5.0 * ea, ec) << "rate " << rate << ": adaptive " << ea << " m, computed torque "
                            << ec << " m";
    // The estimate of E moved toward the plant's (E rises with the tool by 1.3 kg g).
    const BaseParameters plant_theta = base_parameters(Model(payload_robot()), payload_friction());
    const BaseParameters model_theta = base_parameters(Model(), FrictionParams{});
    const BaseParameters est = final_estimates(a.trace);
    EXPECT_LT(std::abs(est[kParamE] - plant_theta[kParamE]),
              0.5 * std::abs(model_theta[kParamE] - plant_theta[kParamE]));
  }
}

// A spline through seeded random points of the workspace, 0.35 s a segment: accelerations of
// several m/s^2 in every direction and everywhere, velocity reversals on every axis.
SplineTrajectory exciting_spline(const Model& model, int points, unsigned seed) {
  std::vector<Eigen::Vector3d> pts;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.09, 0.09);
  const Eigen::Vector3d centre(0.5, 0.45, 0.35);
  KinematicsData kin;
  pts.push_back(centre);
  while (static_cast<int>(pts.size()) < points) {
    const Eigen::Vector3d p = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (inverse_kinematics(model, p, kin) != KinematicsStatus::ok) continue;
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = ok && singularity_measure(kin, i) > 0.15;
    if (ok) pts.push_back(p);
  }
  pts.push_back(centre);
  return SplineTrajectory(pts, std::vector<double>(pts.size() - 1, 0.35));
}

TEST(Adaptive, OnAPersistentlyExcitingMotionTheEstimatesOfAAndEConverge) {
  // The bound: A and E within 5% of the plant's (the tool's plant with friction), at
  // the end of a 60 s exciting spline, sampled 1 kHz control.
  const Model model;
  const SplineTrajectory spline = exciting_spline(model, 172, 2026);
  ASSERT_NEAR(spline.duration(), 60.2, 1e-9);
  const SimulationResult a = run(payload_robot(), payload_friction(), adaptive_params(), spline,
                                 1000.0, paper_scenario().actuators);
  ASSERT_TRUE(a.status.ok()) << a.status.message();
  const BaseParameters plant_theta = base_parameters(Model(payload_robot()), payload_friction());
  const BaseParameters est = final_estimates(a.trace);
  for (int j : {static_cast<int>(kParamA), static_cast<int>(kParamE)}) {
    EXPECT_NEAR(est[j] / plant_theta[j], 1.0, 0.05)
        << base_parameter_name(j) << ": " << est[j] << " vs the plant's " << plant_theta[j];
  }
}

TEST(Adaptive, ProjectionKeepsTheEstimatesInTheirBox) {
  // A box that excludes the plant's E: the estimate stops at the bound and stays there.
  const Model model;
  ControllerParams p = adaptive_params();
  const AdaptiveSettings defaults = adaptive_settings(model, p);
  BaseParameters upper = defaults.upper;
  const double E0 = base_parameters(model, FrictionParams{})[kParamE];
  upper[kParamE] = E0 + 2.0;  // the plant's is E0 + 12.75 N
  p.adaptive.upper = upper;
  const SimulationResult r = run(payload_robot(), payload_friction(), p, circle(4.0), 1000.0,
                                 paper_scenario().actuators);
  ASSERT_TRUE(r.status.ok());
  double max_e = -1e300;
  double min_fc = 1e300;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    max_e = std::max(max_e, r.trace.state_at(k, kParamE));
    for (int j = kParamViscous; j < kNumBaseParameters; ++j) {
      min_fc = std::min(min_fc, r.trace.state_at(k, static_cast<std::size_t>(j)));
    }
  }
  EXPECT_EQ(max_e, E0 + 2.0);
  EXPECT_GE(min_fc, 0.0);
}

TEST(Adaptive, DeadZoneScalesTheUpdateByOneMinusItsWidthOverS) {
  // At one state, the law with dead zone delta against the same law without: theta_hat' is
  // zero while |s| <= delta and (1 - delta / |s|) times the other's beyond; the force is the
  // same (the dead zone acts on the adaptation only).
  const Model model;
  const Trajectory path = circle(4.0);
  const TrajectoryPoint ref = path.at(1.0);
  const double delta = 0.01;
  ControllerParams p = adaptive_params();
  AdaptiveController plain(model, p);
  p.adaptive.dead_zone = delta;
  AdaptiveController zoned(model, p);
  for (double offset : {1e-5, 1e-4, 3e-4, 1e-3, 4e-3}) {
    const Eigen::Vector3d q = ref.q + Eigen::Vector3d(offset, -offset, 0.5 * offset);
    const Eigen::Vector3d qd = ref.qd;
    Eigen::Vector3d f1, f2;
    ASSERT_EQ(plain.compute(1.0, ref, q, qd, nullptr, f1), ControlStatus::ok);
    ASSERT_EQ(zoned.compute(1.0, ref, q, qd, nullptr, f2), ControlStatus::ok);
    EXPECT_EQ(f1, f2);
    LawState d1, d2;
    plain.state_derivative(d1);
    zoned.state_derivative(d2);
    const double n = zoned.sliding_variable().norm();
    const double w = n > delta ? 1.0 - delta / n : 0.0;
    for (int j = 0; j < kNumBaseParameters; ++j) {
      EXPECT_NEAR(d2[j], w * d1[j], 1e-12 * std::abs(d1[j])) << offset << " " << j;
    }
    if (n <= delta) {
      EXPECT_TRUE(d2.head<kNumBaseParameters>().isZero()) << offset;
    }
  }
}

TEST(Adaptive, SettingsDefaultsAndBadValues) {
  const Model model;
  const AdaptiveSettings s = adaptive_settings(model, adaptive_params());
  const BaseParameters theta = base_parameters(model, FrictionParams{});
  EXPECT_EQ(s.initial, theta);
  const BaseParameters sigma = adaptive_parameter_scales(model);
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double energy = j < 2 ? kInertiaAdaptationEnergy : kAdaptationEnergy;
    EXPECT_DOUBLE_EQ(s.gain[j], sigma[j] * sigma[j] / energy);
    EXPECT_LE(s.lower[j], s.initial[j]);
    EXPECT_GE(s.upper[j], s.initial[j]);
  }
  EXPECT_GT(s.lower[kParamA], 0.0);
  EXPECT_GT(s.lower[kParamB], 0.0);
  // A model that believes in friction ([robot] viscous, coulomb) starts the estimates there.
  RobotParams believed;
  believed.viscous = {10.0, 10.0, 12.0};
  believed.coulomb = {3.0, 3.0, 4.0};
  const AdaptiveSettings f = adaptive_settings(Model(believed), adaptive_params());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.initial[kParamViscous + i], believed.viscous[i]);
    EXPECT_EQ(f.initial[kParamCoulomb + i], believed.coulomb[i]);
    EXPECT_LE(f.initial[kParamCoulomb + i], f.upper[kParamCoulomb + i]);
  }
  EXPECT_EQ(f.initial.head<4>(), theta.head<4>());
  const auto throws_key = [&](ControllerParams p, const std::string& key) {
    try {
      AdaptiveController law(model, p);
      ADD_FAILURE() << "accepted, expected an error on " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  ControllerParams p = adaptive_params();
  p.lambda[1] = 0.0;
  throws_key(p, "controller.lambda[1]");
  p = adaptive_params();
  p.adaptive.dead_zone = -1.0;
  throws_key(p, "controller.dead_zone");
  p = adaptive_params();
  BaseParameters g = s.gain;
  g[3] = -1.0;
  p.adaptive.gain = g;
  throws_key(p, "controller.gain[3]");
  p = adaptive_params();
  BaseParameters lo = s.lower;
  lo[kParamB] = 0.0;
  p.adaptive.lower = lo;
  throws_key(p, "controller.lower_bounds[1]");
  lo = s.lower;
  lo[kParamCoulomb] = -1.0;
  p.adaptive.lower = lo;
  throws_key(p, "controller.lower_bounds[7]");
  p = adaptive_params();
  BaseParameters init = theta;
  init[kParamA] = 100.0;
  p.adaptive.initial = init;
  throws_key(p, "controller.initial_estimates[0]");
  p = adaptive_params();
  BaseParameters up = s.upper;
  up[kParamC] = s.lower[kParamC] - 1.0;
  p.adaptive.upper = up;
  throws_key(p, "controller.upper_bounds[2]");
}

}  // namespace
}  // namespace cpmsim
