#pragma once
/// \file retime.hpp
/// The fastest timing of a scenario's geometric path under the actuators' limits: time-optimal
/// path parameterisation (TOPP) by reachability analysis on a grid (Pham & Pham 2018, "A New
/// Approach to Time-Optimal Path Parameterization Based on Reachability Analysis").
///
/// Along a path q(s) (trajectory.hpp's path_point) with x = s'^2 and u = s'', the CPM's actuator
/// forces are, since its active coordinates are the Cartesian ones,
///   F(s) = M(q) q_s u + (M(q) q_ss + G(q, q_s) q_s) x + K(q) + F_f(q_s sqrt(x)),
/// affine in (u, x) but for the sliders' friction F_f. At every grid point s_i the limits |F_j|
/// <= max_force (1 - margin) and |q_s,j| sqrt(x) <= max_speed_j bound (u, x) to a polygon, and
/// x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i (u constant over a cell). A backward pass from rest at
/// the end gives each point's controllable interval of x (those from which the end is reached at
/// rest), a forward pass from rest at the start takes the largest u that stays in them. The
/// friction, which depends on the speed, is frozen at the previous solution's speed and the
/// solution repeated until it no longer changes (a fixed point). The knots (t_i, s_i, s'_i,
/// s''_i) then give a twice differentiable s(t) (RetimedTrajectory's quintic Hermite), which is
/// checked at 10 times the grid with the robot's own inverse dynamics and friction, and slowed
/// down uniformly when the check finds a force above the limit.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/feasibility.hpp"

namespace cpmsim {

struct RetimeOptions {
  /// Headroom kept on the actuators: every |F_j| <= max_force (1 - margin). In [0, 1).
  double margin = 0.1;
  /// Grid cells along the path (over all its moves), >= 10.
  int grid = 200;
  /// The robot whose forces are limited: the plant (the real robot, with its friction) or the
  /// controller's model.
  ForceRobot robot = ForceRobot::plant;
};

/// What bounds the timing at a grid point.
enum class RetimeBound {
  actuator_x,  ///< actuator 1 at its limit
  actuator_y,  ///< actuator 2 at its limit
  actuator_z,  ///< actuator 3 at its limit
  speed,       ///< a slider at its max_speed
  envelope,    ///< none at this point: the largest speed from which the rest of the path is
               ///< still feasible (the switch from accelerating to braking falls in this cell)
  rest,        ///< the end of a move, at rest
};
/// "x", "y", "z", "speed", "envelope" or "rest".
const char* retime_bound_name(RetimeBound bound);

/// One grid point of the solution.
struct RetimeGridPoint {
  double s = 0.0;      ///< path parameter (path_point)
  double t = 0.0;      ///< time at which the time-optimal timing reaches it [s]
  double s_dot = 0.0;  ///< ds/dt [1/s]
  double s_ddot = 0.0;  ///< d2s/dt2 over the cell that starts here [1/s^2]
  /// The actuator forces the limit was applied to for the cell that starts here [N]: per axis
  /// the larger of those at this point and at the cell's other end under the cell's one
  /// acceleration (the cell holds the limit at both), each with the friction at its worst case
  /// over the speeds about the point.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  RetimeBound bound = RetimeBound::envelope;
};

struct RetimeResult {
  /// Duration of the time-optimal (bang-bang) timing on the grid, dwells included [s].
  double optimal_duration = 0.0;
  /// Duration of the trajectory written: the smooth s(t) through the grid's knots, slowed down
  /// by slowdown when its check at 10x the grid found a force above the limit [s].
  double written_duration = 0.0;
  /// The scenario's own timing, scaled uniformly to the fastest speed within the same limits
  /// (analyse_feasibility's speed factor, and max_speed) [s].
  double uniform_duration = 0.0;
  double original_duration = 0.0;  ///< the scenario's trajectory as given [s]
  /// Whether the scenario's own timing starts and ends at rest (the paper's circle does not: it
  /// starts at full speed, so that its uniform scaling can be shorter than a rest-to-rest T*).
  bool original_at_rest = true;
  double slowdown = 1.0;           ///< written / smooth timing's duration, >= 1
  /// Rounds that lowered limits where the smooth timing overshot them (0: none needed).
  int tightening_rounds = 0;
  double limit = 0.0;              ///< max_force (1 - margin) [N]
  Eigen::Vector3d max_speed = Eigen::Vector3d::Zero();  ///< [m/s], +inf where unlimited
  double margin = 0.0;
  ForceRobot robot = ForceRobot::plant;
  bool with_friction = false;
  /// Friction fixed-point iterations and the last change of the friction [N].
  int iterations = 0;
  double friction_change = 0.0;
  /// 0-based index of the actuator that binds for the largest share of optimal_duration, -1 if
  /// none binds (speed limited throughout); the paper's number in JSON is index + 1.
  int limiting_actuator = -1;
  /// Share of optimal_duration spent with each actuator at its limit, and at the speed limit.
  Eigen::Vector3d actuator_share = Eigen::Vector3d::Zero();
  double speed_share = 0.0;
  /// The check of the written trajectory at 10 points a cell: max_j |F_j| / limit and max_j
  /// |v_j| / max_speed_j (0 without a speed limit), and where the force ratio peaks [s].
  double worst_force_ratio = 0.0;
  double worst_speed_ratio = 0.0;
  double worst_force_time = 0.0;
  std::size_t checked_points = 0;
  std::vector<RetimeGridPoint> grid;  ///< every move's points in order (dwells between)
  RetimedTrajectory trajectory;       ///< the written trajectory
};

/// The time-optimal timing of `scenario`'s path (a retimed scenario's own path), at rest at both
/// ends, under `options`. The scenario must be valid (validate_scenario). Throws InputError when
/// the limit is infinite and no max_speed bounds the motion (nothing limits the speed), when the
/// margin or the grid is out of range, or when the path cannot be run at all within the limit
/// (e.g. gravity alone exceeds it somewhere, key actuators.max_force). Waypoints are retimed move
/// by move (their corners are at rest); a segment between two equal points is a dwell and keeps
/// its duration.
RetimeResult retime(const Scenario& scenario, const RetimeOptions& options);

/// The scenario with its trajectory replaced by `trajectory`, and [simulation] duration, when
/// set, by the trajectory's and the rest the scenario had after its own (rounded up to whole
/// sample periods). Throws InputError (key uncertainty) when [uncertainty] draws a trajectory
/// key, which the replaced trajectory no longer has.
Scenario with_trajectory(const Scenario& scenario, const Trajectory& trajectory);

}  // namespace cpmsim
