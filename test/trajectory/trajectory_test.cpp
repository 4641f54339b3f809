// Trajectories: values from their definitions (Section 5.1, quintic scaling), derivatives
// against central differences, boundary conditions of rest-to-rest motion.
#include "cpmsim/trajectory/trajectory.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cpmsim/error.hpp"

namespace cpmsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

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

}  // namespace
}  // namespace cpmsim
