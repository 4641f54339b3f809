// The frozen-time stability analysis against closed forms (Jury's criterion for a sampled PD on
// one mass, with and without a delay; RK4's real-axis limit), against hand-built maps of a
// fractional delay, across its two delay methods, and against the nonlinear simulation itself.
#include "cpmsim/analysis/stability.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "cpmsim/study/batch.hpp"

namespace cpmsim {
namespace {

constexpr double kMass = 10.0;  // [kg]
constexpr double kT = 1e-3;     // [s]

LinearLoop one_mass(double kp, double kd) {
  LinearLoop l;
  l.M_inv = Eigen::Matrix3d::Identity() / kMass;
  l.L_q = -kp * Eigen::Matrix3d::Identity();
  l.L_v = -kd * Eigen::Matrix3d::Identity();
  return l;
}

LawJacobian pd_jacobian(double kp, double kd) {
  return [=](double k, Eigen::Matrix3d& L_q, Eigen::Matrix3d& L_v) {
    L_q = -k * kp * Eigen::Matrix3d::Identity();
    L_v = -k * kd * Eigen::Matrix3d::Identity();
  };
}

LoopTiming sampled(double period, double delay = 0.0) {
  LoopTiming t;
  t.kind = LoopTimingKind::sampled;
  t.dt = period / 10.0;
  t.period = period;
  t.delay = delay;
  return t;
}

// Jury's conditions for z^2 + a1 z + a0 and z^3 + a2 z^2 + a1 z + a0 (all roots inside the unit
// circle).
bool jury2(double a1, double a0) {
  return std::abs(a0) < 1.0 && 1.0 + a1 + a0 > 0.0 && 1.0 - a1 + a0 > 0.0;
}
bool jury3(double a2, double a1, double a0) {
  const double p1 = 1.0 + a2 + a1 + a0;
  const double pm1 = -1.0 + a2 - a1 + a0;  // P(-1)
  return p1 > 0.0 && -pm1 > 0.0 && std::abs(a0) < 1.0 &&
         std::abs(a0 * a0 - 1.0) > std::abs(a0 * a2 - a1);
}

// Sampled PD on a mass m with a zero-order hold: q_k+1 = q + T v + T^2/(2m) u, v_k+1 = v + T/m u,
// u = -k (Kp q + Kd v): z^2 + (a + b - 2) z + (1 + a - b), a = k Kp T^2 / (2m), b = k Kd T / m.
bool pd_stable(double k, double kp, double kd) {
  const double a = k * kp * kT * kT / (2.0 * kMass);
  const double b = k * kd * kT / kMass;
  return jury2(a + b - 2.0, 1.0 + a - b);
}
// ... with the command applied one period late: z (z - 1)^2 + a (z + 1) + b (z - 1).
bool pd_delay_stable(double k, double kp, double kd) {
  const double a = k * kp * kT * kT / (2.0 * kMass);
  const double b = k * kd * kT / kMass;
  return jury3(-2.0, 1.0 + a + b, a - b);
}

template <class F>
double bisect_margin(F stable) {
  double lo = 1.0, hi = 1.0;
  while (stable(hi)) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

TEST(LoopStability, SampledPdOnOneMassMatchesJury) {
  const double kp = 1e5, kd = 500.0;
  const LoopTiming t = sampled(kT);
  const LoopStability s = analyze_loop(one_mass(kp, kd), t);
  ASSERT_TRUE(s.stable);
  // The closed-loop roots of the quadratic, by the formula.
  const double a = kp * kT * kT / (2.0 * kMass), b = kd * kT / kMass;
  const std::complex<double> a1 = a + b - 2.0, a0 = 1.0 + a - b;
  const std::complex<double> disc = std::sqrt(a1 * a1 - 4.0 * a0);
  const double rho = std::max(std::abs((-a1 + disc) / 2.0), std::abs((-a1 - disc) / 2.0));
  EXPECT_NEAR(s.spectral_radius, rho, 1e-9);
  // Jury: k (Kd T/m - Kp T^2/(2m)) < 2 and k Kd T / m < 2, here min(44.4, 40) = 40.
  const double expected = bisect_margin([&](double k) { return pd_stable(k, kp, kd); });
  EXPECT_NEAR(expected, 40.0, 1e-9);
  StabilityOptions o;
  const LoopMargins m = loop_margins(one_mass(0, 0), pd_jacobian(kp, kd), t, o);
  ASSERT_TRUE(m.gain_margin.has_value());
  EXPECT_LE(*m.gain_margin, expected);
  EXPECT_GE(*m.gain_margin, expected * (1.0 - 1.01e-3));
  // Unstable gains: Kp T / 2 > Kd (a0 > 1); the margin is the factor below 1 at which ... none:
  // the condition does not depend on k, so no factor helps.
  const LoopMargins bad = loop_margins(one_mass(0, 0), pd_jacobian(1e6, 400.0), t, o);
  EXPECT_FALSE(analyze_loop(one_mass(1e6, 400.0), t).stable);
  EXPECT_EQ(*bad.gain_margin, 0.0);
}

TEST(LoopStability, SampledPdWithOnePeriodOfDelayMatchesJury) {
  const double kp = 2e4, kd = 400.0;
  const LoopTiming t = sampled(kT, kT);
  const double expected = bisect_margin([&](double k) { return pd_delay_stable(k, kp, kd); });
  ASSERT_GT(expected, 1.5);
  StabilityOptions o;
  const LoopMargins m = loop_margins(one_mass(0, 0), pd_jacobian(kp, kd), t, o);
  ASSERT_TRUE(m.gain_margin.has_value());
  EXPECT_LE(*m.gain_margin, expected);
  EXPECT_GE(*m.gain_margin, expected * (1.0 - 1.01e-3));
  // At the closed form's margin x0.999 stable, x1.001 not.
  EXPECT_TRUE(analyze_loop(one_mass(0.999 * expected * kp, 0.999 * expected * kd), t).stable);
  EXPECT_FALSE(analyze_loop(one_mass(1.001 * expected * kp, 1.001 * expected * kd), t).stable);
  // The delay margin without the delay: the largest delay at which Jury's cubic still holds is
  // one period or more (the cubic is stable at these gains).
  const LoopMargins free = loop_margins(one_mass(0, 0), pd_jacobian(kp, kd), sampled(kT), o);
  EXPECT_TRUE(pd_delay_stable(1.0, kp, kd));
  EXPECT_GE(free.delay_margin, kT);
}

// A delay of a fraction f of the period on one mass, the map built by hand: over [0, f) the
// previous command, over [f, T) this one; state (q, v, c_prev).
double fractional_delay_radius(double kp, double kd, double f, double T) {
  // u_prev = e_2 (the stored command), u_now = -kp q - kd v at the tick.
  const Eigen::RowVector3d now(-kp, -kd, 0.0);
  const Eigen::RowVector3d prev(0.0, 0.0, 1.0);
  // x(f) = S(f) x + g(f) prev x;  x(T) = S(T - f) x(f) + g(T - f) now x (now evaluated at the tick).
  const auto S = [](double h) {
    Eigen::Matrix2d s;
    s << 1.0, h, 0.0, 1.0;
    return s;
  };
  const auto g = [](double h) { return Eigen::Vector2d(h * h / (2.0 * kMass), h / kMass); };
  Eigen::Matrix<double, 2, 3> xf;
  xf.leftCols<2>() = S(f);
  xf.col(2).setZero();
  xf += g(f) * prev;
  Eigen::Matrix<double, 2, 3> xT = S(T - f) * xf + g(T - f) * now;
  Eigen::Matrix3d A;
  A.topRows<2>() = xT;
  A.row(2) = now;
  return Eigen::EigenSolver<Eigen::Matrix3d>(A).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(LoopStability, FractionalDelayMatchesAHandBuiltMap) {
  // Different gains per axis, so that the 9 x 9 map has no repeated eigenvalues, and a period
  // of 0.1 s, so that the map's entries are of one scale (its eigenvalues then to rounding).
  const double T = 0.1;
  const Eigen::Vector3d kp(3.0, 1.5, 4.0), kd(4.5, 3.0, 5.2);
  LinearLoop l = one_mass(0.0, 0.0);
  l.L_q = -kp.asDiagonal().toDenseMatrix();
  l.L_v = -kd.asDiagonal().toDenseMatrix();
  for (double frac : {0.25, 0.5, 0.8}) {
    const LoopStability s = analyze_loop(l, sampled(T, frac * T));
    double expected = 0.0;
    for (int i = 0; i < 3; ++i) {
      expected = std::max(expected, fractional_delay_radius(kp[i], kd[i], frac * T, T));
    }
    EXPECT_NEAR(s.spectral_radius, expected, 1e-12) << frac;
    EXPECT_EQ(s.states, 6 + 3);
  }
}

TEST(LoopStability, Rk4RealAxisLimit) {
  // Pure damping c plus a small stiffness: s^2 + k c s + k kp = 0. RK4 at dt is stable on the
  // real axis down to z = -2.785293563405282; the fast root meets it at L = 2.7853 / dt, where
  // L^2 - k c L + k kp = 0: k = L^2 / (c L - kp).
  const double c = 500.0, kp = 100.0, dt = 1e-4;
  const double L = 2.785293563405282 / dt;
  const double expected = L * L / (c * L - kp);
  EXPECT_LT(rk4_amplification({-2.7852, 0.0}), 1.0);
  EXPECT_GT(rk4_amplification({-2.7854, 0.0}), 1.0);
  LoopTiming t;
  t.kind = LoopTimingKind::continuous;
  t.dt = dt;
  t.period = dt;
  LinearLoop plant;  // unit mass
  StabilityOptions o;
  const LoopMargins m = loop_margins(plant, pd_jacobian(kp, c), t, o);
  ASSERT_TRUE(m.gain_margin.has_value());
  EXPECT_LE(*m.gain_margin, expected);
  EXPECT_GE(*m.gain_margin, expected * (1.0 - 1.01e-3));
  LinearLoop own = plant;
  pd_jacobian(kp, c)(1.0, own.L_q, own.L_v);
  const LoopStability s = analyze_loop(own, t);
  EXPECT_TRUE(s.stable);
  EXPECT_LT(s.max_real_part, 0.0);
}

// The held loop's delay margin comes from the return ratio's crossing; the exact maps at whole
// steps must agree: stable at the margin, unstable one step later.
TEST(LoopStability, HeldDelayMarginAgreesWithTheExactMaps) {
  StabilityProblem p;
  p.plant_robot = RobotParams{};
  p.model = p.plant_robot;
  p.trajectory = Trajectory(CircleTrajectory{});
  p.options.dt = 1e-3;  // a coarse step keeps the exact maps small
  p.options.sample_rate = 1000;
  for (ControllerType type : {ControllerType::computed_torque, ControllerType::pd_feedforward}) {
    p.controller = ControllerParams{};
    p.controller.type = type;
    if (type == ControllerType::pd_feedforward) {
      p.controller.kp = Eigen::Vector3d::Constant(40000.0);
      p.controller.kd = Eigen::Vector3d::Constant(600.0);
    }
    for (double tau : {0.0, 2e-3}) {
      p.actuators.time_constant = tau;
      p.actuators.delay = 1e-3;
      const LoopTiming timing = loop_timing(p.options, p.actuators);
      ASSERT_EQ(timing.kind, LoopTimingKind::held);
      const double t = 1.3;
      const LinearLoop plant = linearize_plant(p, t);
      const LawJacobian jac = [&](double k, Eigen::Matrix3d& L_q, Eigen::Matrix3d& L_v) {
        linearize_law(p, t, k, L_q, L_v);
      };
      StabilityOptions o;
      const LoopMargins m = loop_margins(plant, jac, timing, o);
      LinearLoop own = plant;
      jac(1.0, own.L_q, own.L_v);
      ASSERT_TRUE(std::isfinite(m.delay_margin));
      const long steps = std::lround((m.delay_margin + p.actuators.delay) / p.options.dt);
      ASSERT_LT(steps, kMaxDelayCommands);
      LoopTiming at = timing;
      at.delay = static_cast<double>(steps) * p.options.dt;
      EXPECT_TRUE(analyze_loop(own, at).stable) << controller_name(type) << " tau " << tau;
      at.delay = static_cast<double>(steps + 1) * p.options.dt;
      EXPECT_FALSE(analyze_loop(own, at).stable) << controller_name(type) << " tau " << tau;
    }
  }
}

// The linearisation: computed torque on the exact model makes e'' + Kd e' + Kp e = 0 on every
// axis, whatever the point: the plant's and the law's derivatives cancel but for the gains.
TEST(Linearization, ComputedTorqueOnTheExactModelDecouples) {
  StabilityProblem p;
  p.trajectory = Trajectory(CircleTrajectory{});
  p.controller.type = ControllerType::computed_torque;
  for (double t : {0.0, 0.7, 2.9}) {
    LinearLoop l = linearize_plant(p, t);
    linearize_law(p, t, 1.0, l.L_q, l.L_v);
    const Eigen::Matrix3d stiffness = l.A_q + l.M_inv * l.L_q;
    const Eigen::Matrix3d damping = l.A_v + l.M_inv * l.L_v;
    EXPECT_LT((stiffness + 2550.25 * Eigen::Matrix3d::Identity()).norm(), 1e-5 * 2550.25) << t;
    EXPECT_LT((damping + 101.0 * Eigen::Matrix3d::Identity()).norm(), 1e-6 * 101.0) << t;
  }
}

// Computed torque critically damped on its exact model is e'' + 101 e' + 2550.25 e = 0 on every
// axis: -50.5 six times, a defective eigenvalue on which Eigen's real Schur iteration can stall.
// On this robot (a 0.051 kg tool, m3 = 0.176 kg) it does at t = 2/9 s of the circle; the verdict
// must still be stable, with the eigenvalues' real parts at -50.5 (to the sqrt(rounding) that a
// defective eigenvalue's perturbation is, 1e-3 here).
TEST(LoopStability, RepeatedDefectiveEigenvalueIsStable) {
  StabilityProblem p;
  p.trajectory = Trajectory(CircleTrajectory{});
  p.controller.type = ControllerType::computed_torque;
  p.model.m4 = 0.05107704239663691;
  p.model.m3 = 0.17641901033799068;
  p.plant_robot = p.model;
  const double t = 0.2222222222222222;
  LinearLoop l = linearize_plant(p, t);
  linearize_law(p, t, 1.0, l.L_q, l.L_v);
  // Eigen itself does not converge on this matrix (the case this test keeps).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.block<3, 3>(0, 3).setIdentity();
  A.block<3, 3>(3, 0) = l.A_q + l.M_inv * l.L_q;
  A.block<3, 3>(3, 3) = l.A_v + l.M_inv * l.L_v;
  const Eigen::EigenSolver<Eigen::MatrixXd> plain(A, false);
  EXPECT_NE(plain.info(), Eigen::Success);
  LoopTiming timing;
  timing.kind = LoopTimingKind::continuous;
  timing.dt = 1e-4;
  const LoopStability s = analyze_loop(l, timing);
  EXPECT_TRUE(s.stable);
  EXPECT_NEAR(s.max_real_part, -50.5, 1e-3);
}

// The simulation oracle: a robot holding a point from an offset start, with the analysis's
// gain margin x0.9 (the error decays) and x1.1 (it grows, or the run stops).
struct Case {
  const char* name;
  ControllerType type;
  double kp, kd;
  double control_rate;
  double lag, delay;
  VelocitySensing velocity;
  double cutoff;
};

double final_error_ratio(const StabilityProblem& p, double k, bool* stopped) {
  BatchJob job;
  job.robot = p.model;
  job.trajectory = p.trajectory;
  job.controller = scale_gains(p.controller, k);
  job.options = p.options;
  job.actuators = p.actuators;
  job.plant.robot = p.plant_robot;
  const SimulationResult r = simulate(job);
  *stopped = !r.status.ok();
  const Trace& tr = r.trace;
  double late = 0.0;
  for (std::size_t i = tr.size() * 9 / 10; i < tr.size(); ++i) late = std::max(late, tr.e[i].norm());
  return late / tr.e.front().norm();
}

TEST(StabilitySimulation, GainMarginSeparatesDecayFromGrowth) {
  const Case cases[] = {
      {"sampled 1 kHz, lag 2 ms, difference velocity low-passed at 200 Hz",
       ControllerType::pd_gravity, 20000.0, 300.0, 1000.0, 2e-3, 0.0, VelocitySensing::difference,
       200.0},
      {"continuous law held at dt, delay 1 ms", ControllerType::computed_torque, 2550.25, 101.0,
       0.0, 0.0, 1e-3, VelocitySensing::exact, 0.0},
      {"sampled 500 Hz, delay 1.5 ms (3/4 of a period), difference velocity",
       ControllerType::pd_feedforward, 8000.0, 150.0, 500.0, 0.0, 1.5e-3,
       VelocitySensing::difference, 0.0},
  };
  for (const Case& c : cases) {
    StabilityProblem p;
    const Eigen::Vector3d hold(0.5, 0.45, 0.32);
    p.trajectory = Trajectory(LineTrajectory{hold, hold, 0.1});
    p.model = RobotParams{};
    p.plant_robot = p.model;
    p.plant_robot.m4 += 0.5;  // the real robot carries a tool
    p.controller.type = c.type;
    p.controller.kp = Eigen::Vector3d::Constant(c.kp);
    p.controller.kd = Eigen::Vector3d::Constant(c.kd);
    p.options.duration = 3.0;
    p.options.control_rate = c.control_rate;
    p.options.initial_position = hold + Eigen::Vector3d(1e-3, -1e-3, 1e-3);
    p.options.sensors.velocity = c.velocity;
    p.options.sensors.velocity_cutoff = c.cutoff;
    p.actuators.max_force = std::numeric_limits<double>::infinity();
    p.actuators.time_constant = c.lag;
    p.actuators.delay = c.delay;
    StabilityOptions o;
    o.points = 3;
    const StabilityReport rep = analyze_stability(p, o);
    ASSERT_TRUE(rep.stable) << c.name;
    ASSERT_TRUE(rep.gain_margin.has_value()) << c.name;
    const double g = *rep.gain_margin;
    EXPECT_GT(g, 1.0) << c.name;
    bool stopped = false;
    const double low = final_error_ratio(p, 0.9 * g, &stopped);
    EXPECT_FALSE(stopped) << c.name;
    EXPECT_LT(low, 0.5) << c.name << " x0.9 of " << g;
    const double high = final_error_ratio(p, 1.1 * g, &stopped);
    EXPECT_TRUE(stopped || high > 2.0) << c.name << " x1.1 of " << g << ": " << high;
  }
}

}  // namespace
}  // namespace cpmsim
