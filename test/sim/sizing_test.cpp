// The actuators' sizing figures of compute_metrics (ActuatorSizing): hand-built traces whose
// peaks, RMS and works have closed forms, and a simulated run against a recomputation from its
// trace written here (loops over the samples, apart from the code under test).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/sim/chattering.hpp"
#include "cpmsim/sim/moves.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

// A trace of n + 1 samples at t_k = k T / n with the force F(t) and speed v(t) of the functions
// on every axis scaled by (1, 2, 3); the rest of the trace zero.
template <class Force, class Speed>
Trace hand_trace(double T, int n, Force F, Speed v) {
  Trace tr;
  for (int k = 0; k <= n; ++k) {
    const double t = T * k / n;
    const Eigen::Vector3d s(1.0, 2.0, 3.0);
    tr.t.push_back(t);
    tr.q.push_back(Eigen::Vector3d::Zero());
    tr.qd.push_back(v(t) * Eigen::Vector3d::Ones());
    tr.q_des.push_back(Eigen::Vector3d::Zero());
    tr.qd_des.push_back(Eigen::Vector3d::Zero());
    tr.e.push_back(Eigen::Vector3d::Zero());
    tr.edot.push_back(Eigen::Vector3d::Zero());
    tr.force.push_back(F(t) * s);
    tr.requested.push_back(2.0 * F(t) * s);
    tr.friction.push_back(Eigen::Vector3d::Zero());
    tr.angles.push_back(PassiveAngles{});
    tr.saturated.push_back({false, false, false});
  }
  return tr;
}

TEST(Sizing, ConstantForceAndSpeed) {
  // F = 10 s_i N, v = 0.5 m/s over 2 s: power 5 s_i W, work 10 s_i J, all of it positive.
  const Trace tr = hand_trace(2.0, 200, [](double) { return 10.0; }, [](double) { return 0.5; });
  const Metrics m = compute_metrics(tr, 0.0);
  for (int i = 0; i < 3; ++i) {
    const double s = i + 1.0;
    const ActuatorSizing& a = m.actuators[i];
    EXPECT_DOUBLE_EQ(a.peak_force, 10.0 * s);
    EXPECT_DOUBLE_EQ(a.rms_force, 10.0 * s);
    EXPECT_DOUBLE_EQ(a.peak_requested_force, 20.0 * s);
    EXPECT_DOUBLE_EQ(a.rms_requested_force, 20.0 * s);
    EXPECT_DOUBLE_EQ(a.peak_speed, 0.5);
    EXPECT_DOUBLE_EQ(a.peak_power, 5.0 * s);
    EXPECT_NEAR(a.net_work, 10.0 * s, 1e-12 * s);
    EXPECT_NEAR(a.positive_work, 10.0 * s, 1e-12 * s);
    EXPECT_EQ(a.net_work_per_period, 0.0);  // not periodic
  }
  EXPECT_EQ(m.periods, 0u);
  // Braking (F against v): all the work negative, none positive.
  const Trace brake = hand_trace(2.0, 200, [](double) { return -10.0; }, [](double) { return 0.5; });
  const Metrics b = compute_metrics(brake, 0.0);
  EXPECT_NEAR(b.actuators[0].net_work, -10.0, 1e-12);
  EXPECT_EQ(b.actuators[0].positive_work, 0.0);
  EXPECT_DOUBLE_EQ(b.actuators[0].peak_power, 5.0);
}

TEST(Sizing, SineForceAndSpeed) {
  // Over two periods T of w = 2 pi / T, n samples a period (n a multiple of 8 puts samples at
  // the peaks and zeros): F = A sin(w t), v = B cos(w t), p = A B sin(2 w t) / 2.
  const double A = 7.0, B = 0.3, T = 1.6, w = 2.0 * kPi / T;
  const int n = 800;
  const Trace tr = hand_trace(2.0 * T, 2 * n, [&](double t) { return A * std::sin(w * t); },
                              [&](double t) { return B * std::cos(w * t); });
  const Metrics m = compute_metrics(tr, 0.0, T);
  const ActuatorSizing& a = m.actuators[0];
  EXPECT_NEAR(a.peak_force, A, 1e-12 * A);
  EXPECT_NEAR(a.peak_speed, B, 1e-15);
  EXPECT_NEAR(a.peak_power, A * B / 2.0, 1e-12 * A * B);
  // sum_{k=0}^{2n} sin^2(2 pi k / n) = n exactly (both ends are zeros), over 2n + 1 samples.
  EXPECT_NEAR(a.rms_force, A * std::sqrt(n / (2.0 * n + 1.0)), 1e-12 * A);
  // Net work: the trapezoid of a trigonometric polynomial over whole periods is exact: 0.
  EXPECT_NEAR(a.net_work, 0.0, 1e-12 * A * B * T);
  // Positive work: A B / 2 over the positive half-waves of sin(2 w t), 1 / w each of the four:
  // 2 A B / w; the trapezoid of each half-wave errs by h^2 w^2 / 3 relative to leading order
  // (h = T / n: -(h^2 / 12) [f'] over it), allowed with 10% on top.
  const double h = T / n;
  const double trapezoid = 1.1 * h * h * w * w / 3.0;
  EXPECT_NEAR(a.positive_work, 2.0 * A * B / w, 2.0 * A * B / w * trapezoid);
  // Per period: two whole periods, the mean of each.
  EXPECT_EQ(m.periods, 2u);
  EXPECT_DOUBLE_EQ(m.period, T);
  EXPECT_NEAR(a.positive_work_per_period, A * B / w, A * B / w * trapezoid);
  EXPECT_NEAR(a.net_work_per_period, 0.0, 1e-12 * A * B * T);

  // F and v in phase: p = A B sin^2(w t), whose work over a period is A B T / 2 (exact by the
  // trapezoid), all positive.
  const Trace in_phase = hand_trace(2.0 * T, 2 * n, [&](double t) { return A * std::sin(w * t); },
                                    [&](double t) { return B * std::sin(w * t); });
  const Metrics p = compute_metrics(in_phase, 0.0, T);
  EXPECT_NEAR(p.actuators[1].net_work_per_period, 2.0 * A * B * T / 2.0, 1e-12 * A * B * T);
  EXPECT_NEAR(p.actuators[1].positive_work, 2.0 * A * B * T, 1e-12 * A * B * T);
}

TEST(Sizing, PartialPeriodsCountOnlyWholeOnes) {
  // 2.5 periods of T = 1: the per-period works are those of [0, 2] halved.
  const double T = 1.0;
  const Trace tr = hand_trace(2.5, 250, [](double) { return 4.0; }, [](double) { return 0.25; });
  const Metrics m = compute_metrics(tr, 0.0, T);
  EXPECT_EQ(m.periods, 2u);
  EXPECT_NEAR(m.actuators[0].net_work_per_period, 1.0, 1e-12);
  EXPECT_NEAR(m.actuators[0].net_work, 2.5, 1e-12);
  // Shorter than a period: none.
  const Trace short_tr = hand_trace(0.5, 50, [](double) { return 4.0; }, [](double) { return 0.25; });
  EXPECT_EQ(compute_metrics(short_tr, 0.0, T).periods, 0u);
}

TEST(Sizing, SimulatedRunAgreesWithItsTrace) {
  // The paper's circle (one period of 4 s) with the PD law of Table 3 and the 120 N limit.
  const Model model{RobotParams{}};
  ControllerParams pd;
  pd.type = ControllerType::pd;
  pd.kp = Eigen::Vector3d::Constant(40000.0);
  pd.kd = Eigen::Vector3d::Constant(2000.0);
  SimulationOptions opt;
  const CircleTrajectory circle;
  const SimulationResult r = simulate(model, circle, pd, opt);
  ASSERT_TRUE(r.status.ok());
  const Trace& tr = r.trace;
  const Metrics& m = r.metrics;
  EXPECT_NEAR(m.period, 4.0, 1e-12);
  EXPECT_EQ(m.periods, 1u);
  const auto close = [](double got, double want) {
    EXPECT_NEAR(got, want, 1e-9 * std::max(std::abs(want), 1e-300)) << got << " vs " << want;
  };
  double norm_sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    double pf = 0, sf = 0, pr = 0, sr = 0, pv = 0, pp = 0, W = 0, Wp = 0;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const double F = tr.force[k][i], R = tr.requested[k][i], v = tr.qd[k][i];
      pf = std::max(pf, std::abs(F));
      pr = std::max(pr, std::abs(R));
      pv = std::max(pv, std::abs(v));
      pp = std::max(pp, std::abs(F * v));
      sf += F * F;
      sr += R * R;
      if (k > 0) {
        const double F0 = tr.force[k - 1][i], v0 = tr.qd[k - 1][i];
        const double h = tr.t[k] - tr.t[k - 1];
        W += h * (F0 * v0 + F * v) / 2;
        Wp += h * (std::max(F0 * v0, 0.0) + std::max(F * v, 0.0)) / 2;
      }
    }
    const double n = static_cast<double>(tr.size());
    const ActuatorSizing& a = m.actuators[i];
    close(a.peak_force, pf);
    close(a.rms_force, std::sqrt(sf / n));
    close(a.peak_requested_force, pr);
    close(a.rms_requested_force, std::sqrt(sr / n));
    close(a.peak_speed, pv);
    close(a.peak_power, pp);
    close(a.net_work, W);
    close(a.positive_work, Wp);
    // The run is one period long: its per-period works are the run's.
    close(a.net_work_per_period, W);
    close(a.positive_work_per_period, Wp);
    norm_sum += sf / n;
    // The actuator's own peak never exceeds the max over actuators, one of them equals it.
    EXPECT_LE(a.peak_force, m.peak_force);
  }
  EXPECT_DOUBLE_EQ(std::max({m.actuators[0].peak_force, m.actuators[1].peak_force,
                             m.actuators[2].peak_force}),
                   m.peak_force);
  // The circle's x and y sliders move at r w = 0.175 pi / 2 m/s at most (plus the start-up).
  EXPECT_GT(m.actuators[0].peak_speed, 0.26);
  EXPECT_LT(m.actuators[2].peak_speed, 0.05);
  // The norm of compare (sqrt(mean |F|^2)) is the root of the sum of the squared RMS.
  double norm2 = 0.0;
  for (const Eigen::Vector3d& F : tr.force) norm2 += F.squaredNorm();
  close(std::sqrt(norm2 / static_cast<double>(tr.size())), std::sqrt(norm_sum));
}

// chattering: the total variation per second of the applied force after settle_time, summed
// over the actuators. On a hand-built force of steps +-1, +-2, +-3 N switching every sample it
// is (1 + 2 + 3) x 2 N per sample period; on a sampled run it equals chattering.hpp's, bit for bit.
TEST(Sizing, ChatteringIsTheForceTotalVariationPerSecondAfterSettle) {
  const int n = 100;
  const Trace tr = hand_trace(1.0, n, [n](double t) {
    return (static_cast<int>(std::lround(t * n)) % 2 == 0) ? 1.0 : -1.0; }, [](double) { return 0.0; });
  const Metrics m = compute_metrics(tr, 0.5);
  // 50 samples after t = 0.5 s, 50 switches of 2 s_i N over 0.5 s.
  EXPECT_NEAR(m.chattering, (2.0 + 4.0 + 6.0) * 50 / 0.5, 1e-9);
  EXPECT_EQ(compute_metrics(tr, 2.0).chattering, 0.0);  // no sample after settle_time
  SimulationOptions o;
  o.control_rate = 500.0;
  const SimulationResult r = simulate(Model(), CircleTrajectory{}, ControllerParams{}, o);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.metrics.chattering, chattering(r.trace, o.settle_time).sum());
  EXPECT_GT(r.metrics.chattering, 0.0);
}

TEST(Sizing, RepeatPeriod) {
  CircleTrajectory c;
  c.omega = -2.0;
  EXPECT_DOUBLE_EQ(repeat_period(c), kPi);
  EXPECT_EQ(repeat_period(LineTrajectory{}), 0.0);
  EXPECT_DOUBLE_EQ(repeat_period(FourierTrajectory{}), 5.0);
}

}  // namespace
}  // namespace cpmsim
