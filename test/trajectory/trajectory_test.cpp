// Trajectories: values from their definitions (Section 5.1, quintic scaling), derivatives
// against central differences, boundary conditions of rest-to-rest motion.
#include "cpmsim/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

// Velocity and acceleration against central differences of position and velocity, h = 1e-6 s.
void expect_consistent_derivatives(const Trajectory& tr, double t0, double t1) {
  const double h = 1e-6;
  for (int k = 0; k <= 50; ++k) {
    const double t = t0 + (t1 - t0) * k / 50.0;
    const TrajectoryPoint p = tr.at(t), pp = tr.at(t + h), pm = tr.at(t - h);
    EXPECT_LT((p.qd - (pp.q - pm.q) / (2 * h)).norm(), 1e-7 * (1 + p.qd.norm())) << "t = " << t;
    EXPECT_LT((p.qdd - (pp.qd - pm.qd) / (2 * h)).norm(), 1e-6 * (1 + p.qdd.norm()))
        << "t = " << t;
  }
}

TEST(Trajectory, PaperCircle) {
  const Trajectory tr = CircleTrajectory{};
  EXPECT_STREQ(tr.type_name(), "circle");
  EXPECT_DOUBLE_EQ(tr.duration(), 4.0);
  const TrajectoryPoint p0 = tr.at(0.0);
  // Start point P1 and e_dot(0) = (0, 0.175 w, 0) of PAPER-NOTES.
  EXPECT_LT((p0.q - Eigen::Vector3d(0.6, 0.425, 0.3)).norm(), 1e-15);
  EXPECT_NEAR(p0.qd.y(), 0.175 * kPi / 2, 1e-15);
  EXPECT_NEAR(p0.qd.y(), 0.2749, 5e-5);
  // One full turn in 4 s at w = pi/2; a quarter turn at t = 1 s.
  EXPECT_LT((tr.at(4.0).q - p0.q).norm(), 1e-12);
  EXPECT_LT((tr.at(1.0).q - Eigen::Vector3d(0.425, 0.6, 0.3)).norm(), 1e-12);
  for (double t : {0.0, 0.3, 1.7, 3.9}) {
    const TrajectoryPoint p = tr.at(t);
    EXPECT_NEAR((p.q - Eigen::Vector3d(0.425, 0.425, 0.3)).norm(), 0.175, 1e-15);
    EXPECT_NEAR(p.qd.norm(), 0.175 * kPi / 2, 1e-15);
    EXPECT_NEAR(p.qdd.norm(), 0.175 * kPi * kPi / 4, 1e-14);
    EXPECT_EQ(p.q.z(), 0.3);
  }
  expect_consistent_derivatives(tr, 0.0, 4.0);
  CircleTrajectory shifted;
  shifted.phase = kPi / 2;
  EXPECT_LT((shifted.at(0.0).q - Eigen::Vector3d(0.425, 0.6, 0.3)).norm(), 1e-12);
}

// The simulators' mid-step reference on a circle is the circle's own value half a step earlier,
// to rounding: checked against CircleTrajectory::at at steps of the paper's 1 ms and a coarse
// 50 ms, on a circle with a phase, a centre off the origin and omega of either sign.
TEST(Trajectory, CircleHalfStepBackIsTheCircleHalfAStepEarlier) {
  CircleTrajectory circle;
  circle.center = {0.41, 0.44, 0.27};
  circle.radius = 0.12;
  circle.phase = 0.7;
  for (const double omega : {kPi / 2, -3.0}) {
    circle.omega = omega;
    for (const double h : {1e-3, 5e-2}) {
      const CircleHalfStepBack back(circle, h);
      for (const double t : {0.0, 0.4, 1.3, 3.95}) {
        const TrajectoryPoint mid = back(circle.at(t));
        const TrajectoryPoint want = circle.at(t - 0.5 * h);
        const double w2 = omega * omega;
        EXPECT_LT((mid.q - want.q).norm(), 1e-15) << "omega " << omega << ", h " << h << ", t " << t;
        EXPECT_LT((mid.qd - want.qd).norm(), 1e-15 * std::abs(omega));
        EXPECT_LT((mid.qdd - want.qdd).norm(), 1e-15 * w2);
        EXPECT_EQ(mid.q.z(), circle.center.z());
        EXPECT_EQ(mid.qd.z(), 0.0);
      }
    }
  }
  // No step, no turn: the point itself, bit for bit.
  const TrajectoryPoint p = circle.at(0.9);
  const TrajectoryPoint same = CircleHalfStepBack(circle, 0.0)(p);
  EXPECT_EQ(same.qd, p.qd);
  EXPECT_EQ(same.qdd, p.qdd);
}

TEST(Trajectory, QuinticBoundaryConditions) {
  const Eigen::Vector3d s0 = quintic_scaling(0.0), s1 = quintic_scaling(1.0);
  EXPECT_EQ(s0, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(s1, Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(quintic_scaling(0.5)[0], 0.5, 1e-15);
  EXPECT_NEAR(quintic_scaling(0.5)[1], 30.0 / 16.0, 1e-14);  // peak speed 15/8
  EXPECT_NEAR(quintic_scaling(1e-9)[2], 0.0, 1e-7);
  // s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5.
  for (double tau : {0.1, 0.25, 0.7, 0.9}) {
    EXPECT_NEAR(quintic_scaling(tau)[0],
                10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5), 1e-14);  // oracle's own rounding, ~15 eps
  }
}

TEST(Trajectory, LineRestToRestAndHold) {
  LineTrajectory l;
  l.start = {0.6, 0.425, 0.3};
  l.end = {0.45, 0.55, 0.35};
  l.duration = 1.5;
  const Trajectory tr = l;
  EXPECT_DOUBLE_EQ(tr.duration(), 1.5);
  const TrajectoryPoint a = tr.at(0.0), b = tr.at(1.5), c = tr.at(3.0), m = tr.at(0.75);
  EXPECT_LT((a.q - l.start).norm(), 1e-15);
  EXPECT_LT((b.q - l.end).norm(), 1e-15);
  EXPECT_LT((c.q - l.end).norm(), 1e-15);
  EXPECT_EQ(a.qd.norm() + b.qd.norm() + c.qd.norm() + c.qdd.norm(), 0.0);
  EXPECT_LT((m.q - 0.5 * (l.start + l.end)).norm(), 1e-15);
  // Straight: the velocity is parallel to end - start.
  EXPECT_LT(m.qd.cross(l.end - l.start).norm(), 1e-15);
  expect_consistent_derivatives(tr, 1e-3, 1.5 - 1e-3);
}

TEST(Trajectory, WaypointsPassThroughPointsAtRest) {
  const std::vector<Eigen::Vector3d> pts{
      {0.6, 0.425, 0.3}, {0.5, 0.5, 0.3}, {0.45, 0.4, 0.35}, {0.55, 0.45, 0.3}};
  const WaypointTrajectory w(pts, {1.0, 0.5, 2.0});
  const Trajectory tr = w;
  EXPECT_DOUBLE_EQ(tr.duration(), 3.5);
  const double times[] = {0.0, 1.0, 1.5, 3.5};
  for (int k = 0; k < 4; ++k) {
    const TrajectoryPoint p = tr.at(times[k]);
    EXPECT_LT((p.q - pts[k]).norm(), 1e-15) << k;
    EXPECT_LT(p.qd.norm(), 1e-15) << k;
  }
  EXPECT_LT((tr.at(10.0).q - pts.back()).norm(), 1e-15);
  // Position and velocity continuous across the joints.
  for (double tj : {1.0, 1.5}) {
    EXPECT_LT((tr.at(tj - 1e-9).q - tr.at(tj + 1e-9).q).norm(), 1e-9);
    EXPECT_LT((tr.at(tj - 1e-9).qd - tr.at(tj + 1e-9).qd).norm(), 1e-6);
  }
  expect_consistent_derivatives(tr, 0.01, 0.99);
  expect_consistent_derivatives(tr, 1.51, 3.49);
}

TEST(Trajectory, WaypointsRejectBadInput) {
  const std::vector<Eigen::Vector3d> two{{0.6, 0.4, 0.3}, {0.5, 0.4, 0.3}};
  EXPECT_THROW(WaypointTrajectory({{0.6, 0.4, 0.3}}, {}), InputError);
  EXPECT_THROW(WaypointTrajectory(two, {1.0, 2.0}), InputError);
  EXPECT_THROW(WaypointTrajectory(two, {0.0}), InputError);
  EXPECT_THROW(WaypointTrajectory(two, {-1.0}), InputError);
  EXPECT_THROW(WaypointTrajectory(two, {std::nan("")}), InputError);
}

// A spline's test points: a skew path in space with unequal durations.
const std::vector<Eigen::Vector3d> kSplinePoints{
    {0.6, 0.425, 0.3}, {0.5, 0.5, 0.3}, {0.45, 0.4, 0.35}, {0.55, 0.45, 0.3}, {0.5, 0.42, 0.32}};
const std::vector<double> kSplineDurations{1.0, 0.5, 2.0, 0.8};

double max_norm(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::max({1.0, a.norm(), b.norm()});
}

TEST(Trajectory, SplinePassesThroughPointsAtTheirTimesAndRestsAtTheEnds) {
  const Trajectory tr = SplineTrajectory(kSplinePoints, kSplineDurations);
  EXPECT_STREQ(tr.type_name(), "spline");
  EXPECT_DOUBLE_EQ(tr.duration(), 4.3);
  double t = 0.0;
  for (std::size_t k = 0; k < kSplinePoints.size(); ++k) {
    EXPECT_LT((tr.at(t).q - kSplinePoints[k]).norm(), 1e-14) << k;
    if (k < kSplineDurations.size()) t += kSplineDurations[k];
  }
  // At rest at both ends (and held outside the motion); moving at the interior points.
  for (double te : {0.0, 4.3, -1.0, 10.0}) {
    const TrajectoryPoint p = tr.at(te);
    EXPECT_LT(p.qd.norm(), 1e-12) << te;
    EXPECT_LT(p.qdd.norm(), 1e-12) << te;
  }
  EXPECT_LT((tr.at(-1.0).q - kSplinePoints.front()).norm(), 1e-15);
  EXPECT_LT((tr.at(10.0).q - kSplinePoints.back()).norm(), 1e-14);
  EXPECT_GT(tr.at(1.0).qd.norm(), 1e-3);
  EXPECT_GT(tr.at(1.5).qd.norm(), 1e-3);
}

TEST(Trajectory, SplineIsContinuousAtTheInteriorPoints) {
  const SplineTrajectory s(kSplinePoints, kSplineDurations);
  for (std::size_t k = 0; k + 1 < kSplineDurations.size(); ++k) {
    const double h = kSplineDurations[k];
    const TrajectoryPoint left = s.segment_at(k, h), right = s.segment_at(k + 1, 0.0);
    EXPECT_LT((left.q - right.q).norm(), 1e-12 * max_norm(left.q, right.q)) << k;
    EXPECT_LT((left.qd - right.qd).norm(), 1e-12 * max_norm(left.qd, right.qd)) << k;
    EXPECT_LT((left.qdd - right.qdd).norm(), 1e-12 * max_norm(left.qdd, right.qdd)) << k;
    // The jerk too (the quintic spline is C4): one-sided second-order differences of the
    // acceleration, step d = 1e-4 s, truncation O(d^2) ~ 1e-8 of the jerk's scale.
    const double d = 1e-4;
    const Eigen::Vector3d jerk_left =
        (3.0 * left.qdd - 4.0 * s.segment_at(k, h - d).qdd + s.segment_at(k, h - 2 * d).qdd) /
        (2 * d);
    const Eigen::Vector3d jerk_right = (-3.0 * right.qdd + 4.0 * s.segment_at(k + 1, d).qdd -
                                        s.segment_at(k + 1, 2 * d).qdd) /
                                       (2 * d);
    EXPECT_LT((jerk_left - jerk_right).norm(), 1e-5 * max_norm(jerk_left, jerk_right)) << k;
  }
}

TEST(Trajectory, SplineDerivativesAreThoseOfItsPosition) {
  const Trajectory tr = SplineTrajectory(kSplinePoints, kSplineDurations);
  // Across the interior points as well: the motion is smooth there.
  expect_consistent_derivatives(tr, 1e-3, 4.3 - 1e-3);
}

// Independent construction: the 6 n polynomial coefficients of all segments from one dense
// system (interpolation, continuity of derivatives 1 to 4 at the interior points, rest at the
// ends), solved per axis by full-pivoting LU.
TEST(Trajectory, SplineEqualsTheQuinticSplineOfTheDenseSystem) {
  const std::size_t n = kSplineDurations.size();
  const int N = static_cast<int>(6 * n);
  // Row of the d-th derivative of segment k at local time s, in the unknowns' layout.
  const auto deriv_row = [&](std::size_t k, int d, double s) {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(N);
    for (int i = d; i < 6; ++i) {
      double f = 1.0;
      for (int j = 0; j < d; ++j) f *= i - j;
      r(static_cast<int>(6 * k) + i) = f * std::pow(s, i - d);
    }
    return r;
  };
  Eigen::MatrixXd A(N, N);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(N, 3);
  int row = 0;
  for (std::size_t k = 0; k < n; ++k) {
    A.row(row) = deriv_row(k, 0, 0.0);
    b.row(row++) = kSplinePoints[k].transpose();
    A.row(row) = deriv_row(k, 0, kSplineDurations[k]);
    b.row(row++) = kSplinePoints[k + 1].transpose();
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    for (int d = 1; d <= 4; ++d) A.row(row++) = deriv_row(k, d, kSplineDurations[k]) - deriv_row(k + 1, d, 0.0);
  }
  for (int d = 1; d <= 2; ++d) {
    A.row(row++) = deriv_row(0, d, 0.0);
    A.row(row++) = deriv_row(n - 1, d, kSplineDurations[n - 1]);
  }
  ASSERT_EQ(row, N);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  ASSERT_TRUE(lu.isInvertible());
  const Eigen::MatrixXd c = lu.solve(b);
  const SplineTrajectory s(kSplinePoints, kSplineDurations);
  for (std::size_t k = 0; k < n; ++k) {
    for (int m = 0; m <= 10; ++m) {
      const double u = kSplineDurations[k] * m / 10.0;
      const TrajectoryPoint p = s.segment_at(k, u);
      const Eigen::Vector3d q = (deriv_row(k, 0, u) * c).transpose();
      const Eigen::Vector3d qd = (deriv_row(k, 1, u) * c).transpose();
      const Eigen::Vector3d qdd = (deriv_row(k, 2, u) * c).transpose();
      EXPECT_LT((p.q - q).norm(), 1e-12) << k << " " << u;
      EXPECT_LT((p.qd - qd).norm(), 1e-11 * (1 + qd.norm())) << k << " " << u;
      EXPECT_LT((p.qdd - qdd).norm(), 1e-10 * (1 + qdd.norm())) << k << " " << u;
    }
  }
}

TEST(Trajectory, SplineOfTwoPointsIsTheQuinticLine) {
  const Eigen::Vector3d a(0.6, 0.425, 0.3), b(0.45, 0.55, 0.35);
  const Trajectory spline = SplineTrajectory({a, b}, {1.5});
  const Trajectory line = LineTrajectory{a, b, 1.5};
  for (int k = 0; k <= 30; ++k) {
    const double t = 1.5 * k / 30.0;
    const TrajectoryPoint p = spline.at(t), l = line.at(t);
    EXPECT_LT((p.q - l.q).norm(), 1e-14) << t;
    EXPECT_LT((p.qd - l.qd).norm(), 1e-13) << t;
    EXPECT_LT((p.qdd - l.qdd).norm(), 1e-12) << t;
  }
}

TEST(Trajectory, SplineThroughCollinearPointsMovesAlongTheLine) {
  const Eigen::Vector3d start(0.55, 0.35, 0.3), step(-0.04, 0.03, 0.01);
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 6; ++k) pts.push_back(start + k * step);
  const Trajectory tr = SplineTrajectory(pts, std::vector<double>(5, 0.7));
  const Eigen::Vector3d u = step.normalized();
  for (int k = 0; k <= 100; ++k) {
    const double t = 3.5 * k / 100.0;
    const TrajectoryPoint p = tr.at(t);
    EXPECT_LT((p.q - start).cross(u).norm(), 1e-14) << t;
    EXPECT_LT(p.qd.cross(u).norm(), 1e-13) << t;
    EXPECT_LT(p.qdd.cross(u).norm(), 1e-12) << t;
  }
  // Symmetric in time about the middle: q(T/2) is halfway, q(T - t) mirrors q(t).
  EXPECT_LT((tr.at(1.75).q - 0.5 * (pts.front() + pts.back())).norm(), 1e-14);
  for (double t : {0.3, 1.0, 1.6}) {
    EXPECT_LT((tr.at(3.5 - t).q + tr.at(t).q - pts.front() - pts.back()).norm(), 1e-14) << t;
  }
}

// The point of the feature: through the same points at the same times, not stopping at each one
// needs less acceleration (so less force) than the waypoints' stop-and-go.
TEST(Trajectory, SplineNeedsLessPeakAccelerationThanStopAndGoWaypoints) {
  // The square of scenarios/waypoints.toml and scenarios/spline.toml, 1 s a side.
  const std::vector<Eigen::Vector3d> square{
      {0.5, 0.35, 0.3}, {0.5, 0.5, 0.3}, {0.35, 0.5, 0.3}, {0.35, 0.35, 0.3}, {0.5, 0.35, 0.3}};
  const std::vector<double> durations(4, 1.0);
  for (const auto& [pts, ds] : {std::pair{square, durations}, std::pair{kSplinePoints, kSplineDurations}}) {
    const Trajectory spline = SplineTrajectory(pts, ds);
    const Trajectory stops = WaypointTrajectory(pts, ds);
    double peak_spline = 0.0, peak_stops = 0.0;
    for (int k = 0; k <= 100000; ++k) {
      const double t = spline.duration() * k / 100000.0;
      peak_spline = std::max(peak_spline, spline.at(t).qdd.norm());
      peak_stops = std::max(peak_stops, stops.at(t).qdd.norm());
    }
    std::printf("peak |q''|: spline %.4f m/s^2, waypoints %.4f m/s^2\n", peak_spline, peak_stops);
    EXPECT_LT(peak_spline, peak_stops);
  }
}

TEST(Trajectory, SplineRejectsBadInput) {
  const std::vector<Eigen::Vector3d> two{{0.6, 0.4, 0.3}, {0.5, 0.4, 0.3}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto message = [](const std::vector<Eigen::Vector3d>& p, const std::vector<double>& d) {
    try {
      SplineTrajectory s(p, d);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{0.6, 0.4, 0.3}}, {}).find("trajectory.points: 1 point(s)"), std::string::npos);
  EXPECT_NE(message(two, {1.0, 2.0}).find("trajectory.durations: 2 value(s) for 1 segment(s)"),
            std::string::npos);
  EXPECT_NE(message(two, {0.0}).find("trajectory.durations[0] = 0"), std::string::npos);
  EXPECT_NE(message(two, {-1.0}).find("trajectory.durations[0] = -1"), std::string::npos);
  EXPECT_NE(message(two, {nan}).find("trajectory.durations[0]"), std::string::npos);
  EXPECT_NE(message(two, {inf}).find("trajectory.durations[0]"), std::string::npos);
  EXPECT_NE(message({{0.6, 0.4, 0.3}, {0.5, nan, 0.3}}, {1.0}).find("trajectory.points[1]"),
            std::string::npos);
  EXPECT_NE(message({{inf, 0.4, 0.3}, {0.5, 0.4, 0.3}}, {1.0}).find("trajectory.points[0]"),
            std::string::npos);
}

// A Fourier trajectory with N harmonics whose coefficients satisfy the start conditions:
// a_iN = -sum_{l<N} a_il, b_iN = -sum_{l<N} l b_il / N.
FourierTrajectory seeded_fourier(int harmonics, int periods, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  FourierTrajectory::Coefficients a(3, harmonics), b(3, harmonics);
  for (int i = 0; i < 3; ++i) {
    double sa = 0.0, sb = 0.0;
    for (int l = 0; l + 1 < harmonics; ++l) {
      a(i, l) = u(rng);
      b(i, l) = u(rng);
      sa += a(i, l);
      sb += (l + 1) * b(i, l);
    }
    a(i, harmonics - 1) = -sa;
    b(i, harmonics - 1) = -sb / harmonics;
  }
  return FourierTrajectory({0.47, 0.41, 0.35}, 0.25, periods, a, b);
}

TEST(Trajectory, FourierMatchesItsSeriesTermByTerm) {
  // The recurrence for sin, cos of l w t against std::sin / std::cos of each harmonic.
  const FourierTrajectory f = seeded_fourier(7, 2, 1);
  const double w = 2.0 * kPi * f.base_frequency();
  for (int k = 1; k < 200; ++k) {
    const double t = f.duration() * k / 200.0;
    Eigen::Vector3d q = f.center(), qd = Eigen::Vector3d::Zero(), qdd = Eigen::Vector3d::Zero();
    for (int l = 1; l <= f.harmonics(); ++l) {
      for (int i = 0; i < 3; ++i) {
        const double a = f.a()(i, l - 1), b = f.b()(i, l - 1);
        const double sn = std::sin(w * l * t), cs = std::cos(w * l * t);
        q[i] += a / (w * l) * sn - b / (w * l) * cs;
        qd[i] += a * cs + b * sn;
        qdd[i] += -a * w * l * sn + b * w * l * cs;
      }
    }
    const TrajectoryPoint p = f.at(t);
    EXPECT_LT((p.q - q).norm(), 1e-13) << t;
    EXPECT_LT((p.qd - qd).norm(), 1e-13) << t;
    EXPECT_LT((p.qdd - qdd).norm(), 1e-12) << t;
  }
}

TEST(Trajectory, FourierDerivativesMatchFiniteDifferences) {
  for (unsigned seed : {2u, 3u, 4u}) {
    const Trajectory tr = seeded_fourier(5, 2, seed);
    EXPECT_STREQ(tr.type_name(), "fourier");
    expect_consistent_derivatives(tr, 0.01, tr.duration() - 0.01);
  }
  const Trajectory def = FourierTrajectory{};
  expect_consistent_derivatives(def, 0.01, def.duration() - 0.01);
}

TEST(Trajectory, FourierIsPeriodicWithTheCenterAsMean) {
  const FourierTrajectory f = seeded_fourier(6, 3, 5);
  EXPECT_DOUBLE_EQ(f.duration(), 3.0 / 0.25);
  const double T = f.period();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const double t = T * (k + 0.3) / n;
    const TrajectoryPoint p = f.at(t), p1 = f.at(t + T), p2 = f.at(t + 2.0 * T);
    for (const TrajectoryPoint* o : {&p1, &p2}) {
      EXPECT_LT((o->q - p.q).norm(), 1e-12);
      EXPECT_LT((o->qd - p.qd).norm(), 1e-12);
      EXPECT_LT((o->qdd - p.qdd).norm(), 1e-11);
    }
    mean += p.q / n;
  }
  // The rectangle rule over a whole period integrates harmonics below n exactly.
  EXPECT_LT((mean - f.center()).norm(), 1e-13);
}

TEST(Trajectory, FourierStartsAndEndsAtRest) {
  const FourierTrajectory f = seeded_fourier(5, 2, 6);
  const double w = 2.0 * kPi * f.base_frequency();
  Eigen::Vector3d q0 = f.center();  // q(0) = q_0 - sum_l b_il / (w l)
  for (int l = 1; l <= f.harmonics(); ++l) q0 -= f.b().col(l - 1) / (w * l);
  for (double t : {-1.0, 0.0, f.duration(), f.duration() + 3.0}) {
    const TrajectoryPoint p = f.at(t);
    EXPECT_LT((p.q - q0).norm(), 1e-14) << t;
    EXPECT_EQ(p.qd, Eigen::Vector3d::Zero()) << t;
    EXPECT_EQ(p.qdd, Eigen::Vector3d::Zero()) << t;
  }
  // Continuous into the motion: q' = O(t^2) (q'' = 0 at 0), q'' = O(t) after the start and
  // before the end (jerk bounded by w^2 sum l^2 |a| + ...).
  double jerk = 0.0;
  for (int l = 1; l <= f.harmonics(); ++l) {
    jerk = std::max(jerk, (w * l) * (w * l) * (f.a().col(l - 1).cwiseAbs() + f.b().col(l - 1).cwiseAbs()).maxCoeff());
  }
  jerk *= f.harmonics();
  for (double h : {1e-3, 1e-4}) {
    for (double t : {h, f.duration() - h, f.period() + h}) {
      const TrajectoryPoint p = f.series_at(t);
      EXPECT_LT(p.qdd.norm(), 2.0 * jerk * h) << t;
      EXPECT_LT(p.qd.norm(), 2.0 * jerk * h * h) << t;
    }
  }
}

TEST(Trajectory, FourierRejectsBadInput) {
  FourierTrajectory::Coefficients a(3, 2), b(3, 2);
  a << 0.1, -0.1, 0.0, 0.0, 0.05, -0.05;
  b << 0.1, -0.05, 0.0, 0.0, 0.02, -0.01;
  const Eigen::Vector3d c(0.47, 0.41, 0.35);
  const auto message = [](const auto& make) {
    try {
      make();
    } catch (const InputError& e) {
      return e.key() + ": " + e.what();
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { FourierTrajectory(c, 0.2, 1, a, b); }), "no error");
  FourierTrajectory::Coefficients a_moving = a;
  a_moving(2, 1) = -0.04;  // z: sum a = 0.01 m/s, q'(0) != 0
  const std::string m1 = message([&] { FourierTrajectory(c, 0.2, 1, a_moving, b); });
  EXPECT_NE(m1.find("trajectory.a[2]"), std::string::npos) << m1;
  EXPECT_NE(m1.find("start at rest"), std::string::npos) << m1;
  FourierTrajectory::Coefficients b_accel = b;
  b_accel(0, 1) = -0.04;  // x: 1 * 0.1 + 2 * (-0.04) = 0.02
  const std::string m2 = message([&] { FourierTrajectory(c, 0.2, 1, a, b_accel); });
  EXPECT_NE(m2.find("trajectory.b[0]"), std::string::npos) << m2;
  EXPECT_NE(m2.find("zero acceleration"), std::string::npos) << m2;
  EXPECT_NE(message([&] { FourierTrajectory(c, 0.0, 1, a, b); }).find("trajectory.base_frequency = 0"),
            std::string::npos);
  EXPECT_NE(message([&] { FourierTrajectory(c, 0.2, 0, a, b); }).find("trajectory.periods = 0"),
            std::string::npos);
  EXPECT_NE(message([&] { FourierTrajectory(c, 0.2, 1, a, FourierTrajectory::Coefficients(3, 3)); })
                .find("trajectory.b: 3 harmonic(s)"),
            std::string::npos);
  FourierTrajectory::Coefficients a_nan = a;
  a_nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message([&] { FourierTrajectory(c, 0.2, 1, a_nan, b); }).find("trajectory.a[1][0]"),
            std::string::npos);
}

}  // namespace
}  // namespace cpmsim
