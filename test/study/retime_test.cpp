// Time-optimal retiming: against the bang-bang time in closed form on a robot of constant
// inertia, the binding condition at every grid point, a speed limit, dwells, friction, the
// written trajectory's own derivatives (finite differences), its scenario round trip, and a
// closed-loop run of computed torque on the exact model.
#include "cpmsim/study/retime.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/moves.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

// A robot whose inertia is 2A I everywhere (B = C = 0 up to a negligible B, no Coriolis, gravity
// a constant E on z): F = 2A q'' - (0, 0, E).
Scenario constant_inertia_line(double A, double E, double max_force) {
  Scenario sc = paper_scenario();
  sc.robot.base = DynamicBaseParameters{A, 1e-15, 0.0, E};
  sc.actuators.max_force = max_force;
  LineTrajectory l;
  l.start = {0.6, 0.425, 0.3};
  l.end = {0.45, 0.5, 0.3};  // horizontal: |dx| = 0.15 m, |dy| = 0.075 m
  l.duration = 2.0;
  sc.trajectory = l;
  sc.simulation.duration.reset();
  validate_scenario(sc);
  return sc;
}

// max_j |F_j| of `model`'s inverse dynamics plus friction along `tr` at n + 1 even times.
double peak_force(const Scenario& sc, const Trajectory& tr, int n) {
  const Model model(force_robot_params(sc, ForceRobot::plant));
  DynamicsData d;
  double peak = 0.0;
  for (int k = 0; k <= n; ++k) {
    const TrajectoryPoint p = tr.at(tr.duration() * k / n);
    Eigen::Vector3d F;
    EXPECT_EQ(inverse_dynamics(model, p.q, p.qd, p.qdd, d, F), KinematicsStatus::ok);
    F += robot_friction(sc, ForceRobot::plant, p.qd);
    peak = std::max(peak, F.cwiseAbs().maxCoeff());
  }
  return peak;
}

TEST(Retime, ConstantInertiaLineIsTheBangBangTimeInClosedForm) {
  const double A = 0.75, E = 20.0, fmax = 100.0;
  const Scenario sc = constant_inertia_line(A, E, fmax);
  RetimeOptions o;
  o.margin = 0.1;
  o.grid = 200;
  const RetimeResult r = retime(sc, o);
  // x limits: |2A a dx / L| <= 90 N with dx the larger component: a_max = 90 L / (2A |dx|); the
  // z actuator holds E = 20 N < 90 N throughout. Accelerate half way, brake the other half:
  // T = 2 sqrt(L / a_max).
  const double L = std::hypot(0.15, 0.075);
  const double a_max = 90.0 * L / (2.0 * A * 0.15);
  const double T = 2.0 * std::sqrt(L / a_max);
  EXPECT_NEAR(r.optimal_duration, T, 0.005 * T);
  EXPECT_EQ(r.limiting_actuator, 0);
  EXPECT_GT(r.actuator_share[0], 0.95);
  EXPECT_FALSE(r.with_friction);
  // Every grid point but the switch and the end has actuator x at its limit, and no point
  // exceeds the limit.
  int envelope = 0;
  for (std::size_t i = 0; i < r.grid.size(); ++i) {
    const RetimeGridPoint& g = r.grid[i];
    EXPECT_LE(g.force.cwiseAbs().maxCoeff(), 90.0 * (1.0 + 1e-9)) << i;
    if (g.bound == RetimeBound::envelope) {
      ++envelope;
    } else if (i + 1 < r.grid.size()) {
      EXPECT_EQ(g.bound, RetimeBound::actuator_x) << i;
      EXPECT_NEAR(std::abs(g.force.x()), 90.0, 90.0 * 1e-6) << i;
    } else {
      EXPECT_EQ(g.bound, RetimeBound::rest);
    }
  }
  EXPECT_LE(envelope, 1);
  // The written trajectory: within the limit at 10x the grid (the result's check, and ours at
  // 20000 points), at rest at both ends, and not much longer than T*.
  EXPECT_LE(r.worst_force_ratio, 1.0 + 1e-12);
  EXPECT_LE(peak_force(sc, r.trajectory, 20000), 90.0 * (1.0 + 1e-6));
  EXPECT_GE(r.written_duration, r.optimal_duration * (1.0 - 1e-9));
  EXPECT_LT(r.written_duration, 1.1 * r.optimal_duration);
  EXPECT_TRUE(r.trajectory.at(0.0).qd.isZero(0.0));
  EXPECT_TRUE(r.trajectory.at(r.written_duration).qd.isZero(0.0));
  EXPECT_NEAR((r.trajectory.at(r.written_duration).q - Eigen::Vector3d(0.45, 0.5, 0.3)).norm(), 0.0,
              1e-15);
  // The uniform scaling of the quintic (peak acceleration 5.7735 L / T^2 for tau = 1/2 +- sqrt(3)/6):
  // T_u = sqrt(5.7735 L 2A |dx| / L / 90) = sqrt(10 sqrt(3)/3 x 2A |dx| / 90).
  const double Tu = std::sqrt(10.0 * std::sqrt(3.0) / 3.0 * 2.0 * A * 0.15 / 90.0);
  EXPECT_NEAR(r.uniform_duration, Tu, 1e-6 * Tu);
  EXPECT_GT(r.uniform_duration, r.optimal_duration);
}

TEST(Retime, WaypointCornersAreMovesOfTheirOwnInClosedForm) {
  // Two moves at right angles on the constant-inertia robot: each is its own bang-bang, whose
  // braking into the corner is along its own segment (not the next one's).
  Scenario sc = constant_inertia_line(0.75, 20.0, 100.0);
  const Eigen::Vector3d a(0.6, 0.425, 0.3), b(0.45, 0.425, 0.3), c(0.45, 0.6, 0.3);
  sc.trajectory = WaypointTrajectory({a, b, c}, {1.0, 1.0});
  validate_scenario(sc);
  const RetimeResult r = retime(sc, RetimeOptions{});
  // Each segment along one axis: a_max = 90 / (2A), T = 2 sqrt(L / a_max).
  const double a_max = 90.0 / (2.0 * 0.75);
  const double T = 2.0 * std::sqrt(0.15 / a_max) + 2.0 * std::sqrt(0.175 / a_max);
  EXPECT_NEAR(r.optimal_duration, T, 0.005 * T);
  // At the corner (the first move's end) the force is the braking of x alone.
  for (const RetimeGridPoint& g : r.grid) {
    if (g.bound == RetimeBound::rest && g.s == 1.0) {
      EXPECT_NEAR(g.force.x(), 90.0, 1e-6 * 90.0);  // braking a motion towards -x
      EXPECT_NEAR(g.force.y(), 0.0, 1e-9);
    }
  }
  EXPECT_LE(r.worst_force_ratio, 1.0 + 1e-12);
}

TEST(Retime, SpeedLimitBindsOnTheCruise) {
  // A heavy robot (A = 20 kg), so that the acceleration to the speed limit spans many cells.
  Scenario sc = constant_inertia_line(20.0, 20.0, 100.0);
  sc.actuators.max_speed = Eigen::Vector3d(0.2, 0.2, 0.2);  // the x slider moves 0.15 m
  const RetimeResult r = retime(sc, RetimeOptions{});
  // Accelerate to the speed where v_x = 0.2 m/s at a_max, cruise, brake: with v = 0.2 L / |dx|
  // the path speed, T = L / v + v / a_max.
  const double L = std::hypot(0.15, 0.075);
  const double a_max = 90.0 * L / (2.0 * 20.0 * 0.15);
  const double v = 0.2 * L / 0.15;
  const double T = L / v + v / a_max;
  EXPECT_NEAR(r.optimal_duration, T, 0.005 * T);
  // At the speed limit all but the acceleration and the braking, 2 v / a_max.
  EXPECT_NEAR(r.speed_share, (T - 2.0 * v / a_max) / T, 0.01);
  EXPECT_LE(r.worst_speed_ratio, 1.0 + 1e-12);
  int speed = 0;
  for (const RetimeGridPoint& g : r.grid) speed += g.bound == RetimeBound::speed ? 1 : 0;
  EXPECT_GT(speed, 100);
}

TEST(Retime, WrittenTrajectoryIsTwiceDifferentiableAndRoundTrips) {
  const Scenario sc = paper_scenario();
  const RetimeResult r = retime(sc, RetimeOptions{});
  const RetimedTrajectory& tr = r.trajectory;
  // Central differences of q and q' against q' and q''.
  const double h = 1e-6;
  for (int k = 1; k < 200; ++k) {
    const double t = tr.duration() * k / 200.0 + 1.234e-4;
    const TrajectoryPoint p = tr.at(t), a = tr.at(t - h), b = tr.at(t + h);
    EXPECT_LT(((b.q - a.q) / (2 * h) - p.qd).norm(), 1e-6 * (1.0 + p.qd.norm())) << t;
    EXPECT_LT(((b.qd - a.qd) / (2 * h) - p.qdd).norm(), 1e-4 * (1.0 + p.qdd.norm())) << t;
  }
  // Through a scenario file and back: the same values to the last bit.
  const Scenario out = with_trajectory(sc, tr);
  const Scenario back = parse_scenario(scenario_to_toml(out), "retimed.toml");
  ASSERT_STREQ(back.trajectory.type_name(), "retimed");
  for (int k = 0; k <= 1000; ++k) {
    const double t = tr.duration() * k / 1000.0;
    const TrajectoryPoint p = tr.at(t), q = back.trajectory.at(t);
    EXPECT_EQ(p.q, q.q);
    EXPECT_EQ(p.qd, q.qd);
    EXPECT_EQ(p.qdd, q.qdd);
  }
  EXPECT_EQ(back.trajectory.duration(), tr.duration());
}

TEST(Retime, PaperCircleRetimedAndRunByComputedTorqueOnTheExactModel) {
  const Scenario sc = paper_scenario(ControllerType::computed_torque);
  const RetimeResult r = retime(sc, RetimeOptions{});
  // The paper's circle starts at full speed: its uniform scaling keeps that, T* starts at rest.
  EXPECT_FALSE(r.original_at_rest);
  EXPECT_LE(r.worst_force_ratio, 1.0 + 1e-12);
  const Scenario run = with_trajectory(sc, r.trajectory);
  validate_scenario(run);
  const SimulationResult res = simulate(job_from_scenario(run));
  ASSERT_TRUE(res.status.ok()) << res.status.message();
  double worst = 0.0;
  for (const Eigen::Vector3d& e : res.trace.e) worst = std::max(worst, e.norm());
  EXPECT_LT(worst, 1e-6);
  // The law asks for what the path needs: within max_force (1 - margin) but for the tracking
  // correction, far smaller than the margin's share.
  EXPECT_LE(res.peak_requested_force, sc.actuators.max_force);
  EXPECT_LE(res.peak_requested_force, 108.0 * 1.001);
}

TEST(Retime, FrictionIsInTheLimitAndCostsTime) {
  Scenario sc = paper_scenario();
  const RetimeResult dry = retime(sc, RetimeOptions{});
  sc.plant.friction.viscous = Eigen::Vector3d(20.0, 20.0, 20.0);
  sc.plant.friction.coulomb = Eigen::Vector3d(5.0, 5.0, 5.0);
  sc.plant.friction.breakaway = Eigen::Vector3d(7.0, 7.0, 7.0);
  validate_scenario(sc);
  const RetimeResult wet = retime(sc, RetimeOptions{});
  EXPECT_TRUE(wet.with_friction);
  EXPECT_GT(wet.optimal_duration, dry.optimal_duration);
  EXPECT_LE(wet.worst_force_ratio, 1.0 + 1e-12);
  // Our own check: the plant's inverse dynamics with its friction along the written trajectory.
  EXPECT_LE(peak_force(sc, wet.trajectory, 20000), 108.0 * (1.0 + 1e-4));
}

TEST(Retime, WaypointsAreRetimedMoveByMoveAndDwellsKept) {
  Scenario sc = paper_scenario();
  sc.trajectory = WaypointTrajectory({{0.5, 0.35, 0.3}, {0.35, 0.5, 0.35}, {0.35, 0.5, 0.35},
                                      {0.5, 0.5, 0.3}},
                                     {0.5, 0.2, 0.5});
  validate_scenario(sc);
  const RetimeResult r = retime(sc, RetimeOptions{});
  const RetimedTrajectory& tr = r.trajectory;
  // The corners at rest, the dwell of 0.2 s at its point.
  double t_corner = -1.0;
  for (std::size_t k = 0; k < tr.timing().s.size(); ++k) {
    if (tr.timing().s[k] == 1.0) {
      t_corner = tr.timing().time[k];
      break;
    }
  }
  ASSERT_GT(t_corner, 0.0);
  for (double dt : {0.0, 0.05, 0.1, 0.2}) {
    const TrajectoryPoint p = tr.at(t_corner + dt);
    EXPECT_NEAR((p.q - Eigen::Vector3d(0.35, 0.5, 0.35)).norm(), 0.0, 1e-15) << dt;
    EXPECT_NEAR(p.qd.norm(), 0.0, 1e-15) << dt;
  }
  EXPECT_GT(tr.at(t_corner + 0.2 + 1e-3).qd.norm(), 0.0);
  EXPECT_LE(r.worst_force_ratio, 1.0 + 1e-12);
  // Its moves (sim/moves.hpp): the two segments that move, the first arriving at the corner,
  // the second leaving after the dwell and arriving at the end.
  const std::vector<Move> moves = trajectory_moves(r.trajectory);
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_EQ(moves[0].departure, 0.0);
  EXPECT_EQ(moves[0].arrival, t_corner);
  EXPECT_NEAR(moves[1].departure, t_corner + 0.2, 1e-12);  // the dwell kept exactly
  EXPECT_EQ(moves[1].arrival, tr.duration());
  EXPECT_NEAR(moves[0].rest_end, t_corner + 0.2, 1e-12);
}

TEST(Retime, BadInputIsRefused) {
  Scenario sc = paper_scenario();
  RetimeOptions o;
  o.margin = 1.0;
  EXPECT_THROW(retime(sc, o), InputError);
  o = {};
  o.grid = 5;
  EXPECT_THROW(retime(sc, o), InputError);
  sc.actuators.max_force = std::numeric_limits<double>::infinity();
  try {
    retime(sc, RetimeOptions{});
    ADD_FAILURE() << "no limit accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "actuators.max_force");
  }
  // Gravity alone beyond the limit: E of the paper's robot is about 47 N.
  sc = paper_scenario();
  sc.actuators.max_force = 40.0;
  try {
    retime(sc, RetimeOptions{});
    ADD_FAILURE() << "an infeasible path accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "actuators.max_force");
    EXPECT_NE(std::string(e.what()).find("not even slowly"), std::string::npos) << e.what();
  }
}

TEST(Retime, WrittenScenarioKeepsItsRestInWholeSamplePeriods) {
  // A line of 1/3 s in a run of 1 s: the rest after it, 2/3 s, is not whole sample periods; the
  // written scenario's run must still be (plan_simulation), and it validates.
  Scenario sc = paper_scenario();
  LineTrajectory l;
  l.duration = 1.0 / 3.0;
  sc.trajectory = l;
  sc.simulation.duration = 1.0;
  validate_scenario(sc);
  const RetimeResult r = retime(sc, RetimeOptions{});
  const Scenario out = with_trajectory(sc, r.trajectory);
  EXPECT_NO_THROW(validate_scenario(out));
  EXPECT_GE(*out.simulation.duration, r.written_duration + 2.0 / 3.0 - 1e-12);
  // [uncertainty] drawing a trajectory key: refused (the retimed trajectory has other keys).
  const Scenario drawn = parse_scenario(
      "[trajectory]\ntype = \"line\"\nstart = [0.6, 0.425, 0.3]\nend = [0.425, 0.6, 0.3]\n"
      "duration = 1.0\n[uncertainty]\n\"trajectory.duration\" = {uniform = [0.9, 1.1]}\n",
      "drawn.toml");
  try {
    (void)with_trajectory(drawn, r.trajectory);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "uncertainty");
  }
  // A default retimed trajectory holds a path: evaluating it is safe.
  const RetimedTrajectory empty;
  EXPECT_TRUE(empty.at(0.0).q.allFinite());
  EXPECT_EQ(empty.duration(), 0.0);
}

TEST(Retime, TimingIsValidated) {
  const LineTrajectory l;
  const auto timing = [] {
    RetimedTrajectory::Timing g;
    g.time = {0.0, 0.5, 1.0};
    g.s = {0.0, 0.5, 1.0};
    g.s_dot = {0.0, 1.5, 0.0};
    g.s_ddot = {0.0, 0.0, 0.0};
    return g;
  };
  EXPECT_NO_THROW(RetimedTrajectory(l, timing()));
  const auto key_of = [&](RetimedTrajectory::Timing g) {
    try {
      RetimedTrajectory r(l, std::move(g));
      return std::string("accepted");
    } catch (const InputError& e) {
      return e.key();
    }
  };
  auto g = timing();
  g.time[1] = 1.0;
  EXPECT_EQ(key_of(g), "trajectory.timing.time");
  g = timing();
  g.s[2] = 0.9;
  EXPECT_EQ(key_of(g), "trajectory.timing.s");
  g = timing();
  g.s_dot[2] = 0.1;
  EXPECT_EQ(key_of(g), "trajectory.timing.s_dot");
  g = timing();
  g.s_dot[1] = -1.0;
  EXPECT_EQ(key_of(g), "trajectory.timing.s_dot");
  g = timing();
  g.s_ddot.pop_back();
  EXPECT_EQ(key_of(g), "trajectory.timing.s_ddot");
  const RetimedTrajectory ok(l, timing());
  EXPECT_THROW(RetimedTrajectory(ok, timing()), InputError);
  // In a file: the error is located at the array.
  const std::string text =
      "[trajectory]\ntype = \"retimed\"\n[trajectory.path]\ntype = \"line\"\nstart = [0.6, "
      "0.425, 0.3]\nend = [0.425, 0.6, 0.3]\nduration = 1.0\n[trajectory.timing]\ntime = [0.0, "
      "1.0, 0.5]\ns = [0.0, 0.5, 1.0]\ns_dot = [0.0, 1.0, 0.0]\ns_ddot = [0.0, 0.0, 0.0]\n";
  try {
    parse_scenario(text, "bad.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "trajectory.timing.time");
    EXPECT_NE(std::string(e.what()).find("bad.toml:9"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cpmsim
