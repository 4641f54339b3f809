#pragma once
/// \file trajectory.hpp
/// Desired platform motions q_d(t), q_d_dot(t), q_d_ddot(t): the paper's circle (Section 5.1), a
/// rest-to-rest straight line with quintic time scaling, waypoints joined by such lines, a
/// smooth spline through points, and a periodic finite Fourier series for identification.
/// Evaluation is allocation-free and never throws.

#include <array>
#include <cstddef>
#include <memory>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace cpmsim {

/// Desired position [m], velocity [m/s] and acceleration [m/s^2] at one time.
struct TrajectoryPoint {
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd = Eigen::Vector3d::Zero();
  Eigen::Vector3d qdd = Eigen::Vector3d::Zero();
};

/// Circle in the plane z = center.z: x = cx + r cos(w t + phase), y = cy + r sin(w t + phase).
struct CircleTrajectory {
  Eigen::Vector3d center{0.425, 0.425, 0.3};  ///< [m]
  double radius = 0.175;                      ///< [m]
  double omega = 1.5707963267948966;          ///< [rad/s]
  double phase = 0.0;                         ///< [rad]
  double duration = 4.0;                      ///< [s]

  TrajectoryPoint at(double t) const;
};

/// A circle's reference half a step earlier: q_d(t - h/2) from q_d(t), turned back by omega h / 2
/// about the centre in the circle's plane, with no second sine and cosine. It equals
/// CircleTrajectory::at(t - h/2) to a few ulp, not bit for bit. The simulators (sim/simulation.hpp
/// and sim/lanes.hpp) take RK4's mid-step references from it, so both round alike.
class CircleHalfStepBack {
 public:
  CircleHalfStepBack() = default;
  /// For steps of h [s] on `circle`.
  CircleHalfStepBack(const CircleTrajectory& circle, double h);
  /// q_d, q_d' and q_d'' at t - h/2, given them at t. Defined here so that the loops inline it
  /// (once a step on their hot path).
  TrajectoryPoint operator()(const TrajectoryPoint& end) const noexcept {
    // The rotation by -omega h / 2 of the in-plane components; z is the plane's, unchanged.
    const auto back = [this](double x, double y) {
      return Eigen::Vector2d(x * cos_ + y * sin_, y * cos_ - x * sin_);
    };
    const Eigen::Vector3d& c = center_;
    TrajectoryPoint mid;
    const Eigen::Vector2d p = back(end.q.x() - c.x(), end.q.y() - c.y());
    mid.q = {c.x() + p.x(), c.y() + p.y(), end.q.z()};
    const Eigen::Vector2d v = back(end.qd.x(), end.qd.y());
    mid.qd = {v.x(), v.y(), end.qd.z()};
    const Eigen::Vector2d a = back(end.qdd.x(), end.qdd.y());
    mid.qdd = {a.x(), a.y(), end.qdd.z()};
    return mid;
  }

 private:
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  double cos_ = 1.0;  // cos(omega h / 2)
  double sin_ = 0.0;  // sin(omega h / 2)
};

/// Rest-to-rest straight line, s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 with tau = t / duration;
/// holds the end point for t > duration (and the start for t < 0).
struct LineTrajectory {
  Eigen::Vector3d start{0.6, 0.425, 0.3};  ///< [m]
  Eigen::Vector3d end{0.425, 0.6, 0.3};    ///< [m]
  double duration = 1.0;                   ///< [s]

  TrajectoryPoint at(double t) const;
};

/// Waypoints joined by rest-to-rest quintic lines; segment k lasts durations[k] [s].
class WaypointTrajectory {
 public:
  WaypointTrajectory() = default;
  /// Throws InputError unless there are >= 2 points and one positive duration per segment.
  WaypointTrajectory(std::vector<Eigen::Vector3d> points, std::vector<double> durations);

  TrajectoryPoint at(double t) const;
  double duration() const { return ends_.empty() ? 0.0 : ends_.back(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::vector<double>& durations() const { return durations_; }

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> durations_;
  std::vector<double> ends_;  // cumulative end time of each segment
};

/// Piecewise quintic through points, at rest at both ends (zero velocity and acceleration at the
/// first and last point) and C4 inside (position to snap continuous at the interior points): the
/// quintic spline, which minimizes the integral of the squared jerk among the motions through the
/// points at their times with those end conditions. Each segment is the quintic Hermite
/// polynomial of the position, velocity and acceleration at its two ends; the interior
/// velocities and accelerations solve the jerk and snap continuity conditions, one banded
/// (2x2 block-tridiagonal) system shared by the three axes, solved once at construction.
/// Segment k lasts durations[k] [s]; holds the end points outside [0, duration()].
class SplineTrajectory {
 public:
  SplineTrajectory() = default;
  /// Throws InputError unless there are >= 2 finite points and one finite duration > 0 per
  /// segment.
  SplineTrajectory(std::vector<Eigen::Vector3d> points, std::vector<double> durations);

  TrajectoryPoint at(double t) const;
  /// Segment k (0 <= k < durations().size()) at its local time s [s] (s = 0 at its start), not
  /// clamped: the one-sided limits at the interior points.
  TrajectoryPoint segment_at(std::size_t k, double s) const;
  double duration() const { return ends_.empty() ? 0.0 : ends_.back(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::vector<double>& durations() const { return durations_; }

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> durations_;
  std::vector<double> ends_;                             // cumulative end time of each segment
  std::vector<std::array<Eigen::Vector3d, 6>> coeffs_;  // q(s) = sum_i coeffs_[k][i] s^i
};

/// Periodic excitation for identification (Swevers et al. 1997): per axis i a mean q_i0 and N
/// harmonics of the base frequency f_f, with omega_f = 2 pi f_f,
///   q_i(t) = q_i0 + sum_{l=1..N} a_il / (omega_f l) sin(omega_f l t) - b_il / (omega_f l) cos(omega_f l t),
///   q_i'(t) = sum_l a_il cos(omega_f l t) + b_il sin(omega_f l t),
///   q_i''(t) = omega_f sum_l l (b_il cos(omega_f l t) - a_il sin(omega_f l t)).
/// It starts and ends at rest: the coefficients must satisfy sum_l a_il = 0 (q'(0) = 0) and
/// sum_l l b_il = 0 (q''(0) = 0), so the motion starts at q(0) = q_0 - sum_l b_il / (omega_f l)
/// with zero velocity and acceleration and returns there, at rest, after each period. It lasts
/// `periods` whole periods, duration = periods / f_f, and holds q(0) at rest outside
/// [0, duration]. Coefficients a, b are [m/s] (velocity amplitudes).
class FourierTrajectory {
 public:
  using Coefficients = Eigen::Matrix<double, 3, Eigen::Dynamic>;  ///< row i: axis, column l-1

  /// The default: 2 harmonics at 0.2 Hz around (0.47, 0.41, 0.35) m, one period (5 s).
  FourierTrajectory();
  /// Throws InputError (key trajectory.<name>) unless center is finite, base_frequency > 0 and
  /// finite, periods >= 1, a and b have the same 1 to kMaxHarmonics columns of finite values, and
  /// the start conditions hold (to 1e-9 of sum |a|, sum l |b|).
  FourierTrajectory(const Eigen::Vector3d& center, double base_frequency, int periods,
                    Coefficients a, Coefficients b);

  TrajectoryPoint at(double t) const;
  double duration() const { return static_cast<double>(periods_) / base_frequency_; }
  double period() const { return 1.0 / base_frequency_; }
  const Eigen::Vector3d& center() const { return center_; }
  double base_frequency() const { return base_frequency_; }  ///< f_f [Hz]
  int periods() const { return periods_; }
  int harmonics() const { return static_cast<int>(a_.cols()); }
  const Coefficients& a() const { return a_; }  ///< sine coefficients [m/s]
  const Coefficients& b() const { return b_; }  ///< cosine coefficients [m/s]
  /// The series at any t, not held outside [0, duration] (periodic).
  TrajectoryPoint series_at(double t) const;

  /// Bounds the cost of a validation, which evaluates up to 200001 points (check_trajectory).
  static constexpr int kMaxHarmonics = 20;
  static constexpr int kMaxPeriods = 1000000;

 private:
  Eigen::Vector3d center_;
  double base_frequency_ = 0.2;
  int periods_ = 1;
  Coefficients a_;
  Coefficients b_;
};

class Trajectory;

/// A point of a trajectory's geometric path q(s) and its derivatives in the path parameter s.
struct PathPoint {
  Eigen::Vector3d q = Eigen::Vector3d::Zero();     ///< [m]
  Eigen::Vector3d q_s = Eigen::Vector3d::Zero();   ///< dq/ds [m per unit of s]
  Eigen::Vector3d q_ss = Eigen::Vector3d::Zero();  ///< d2q/ds2
};

/// A geometric path run with a timing of its own, s(t): what `cpmsim retime` writes. The path
/// is one of the other trajectories, whose geometry alone is used (path_point): q_d(t) =
/// q(s(t)), q_d' = q_s s', q_d'' = q_ss s'^2 + q_s s''. The timing is given at knots (t_k, s_k,
/// s'_k, s''_k), and between two knots s(t) is the quintic that takes those values at both
/// (quintic Hermite), so s(t) and the motion are twice continuously differentiable. It starts at
/// s = 0 and ends at s = path_end(path), at rest at both ends; it holds the ends outside [0,
/// duration()].
class RetimedTrajectory {
 public:
  /// The knots of s(t), four arrays of the same length.
  struct Timing {
    std::vector<double> time;    ///< [s], from 0, strictly increasing
    std::vector<double> s;       ///< path parameter, from 0 to path_end(path), non-decreasing
    std::vector<double> s_dot;   ///< ds/dt >= 0 [1/s], 0 at both ends
    std::vector<double> s_ddot;  ///< d2s/dt2 [1/s^2]
  };

  /// A trajectory with no timing (it holds a default path at rest at its start).
  RetimedTrajectory();
  /// Throws InputError (key trajectory.timing.<array>, the message naming the element, or
  /// trajectory.path) unless the path is
  /// not itself retimed and the timing has at least 2 knots of finite values satisfying the
  /// conditions above (s and s' at the ends to 1e-12 of path_end, s' >= 0).
  RetimedTrajectory(const Trajectory& path, Timing timing);

  TrajectoryPoint at(double t) const;
  double duration() const { return timing_.time.empty() ? 0.0 : timing_.time.back(); }
  const Trajectory& path() const;
  const Timing& timing() const { return timing_; }
  /// s, s', s'' at time t (the ends held outside [0, duration()]).
  Eigen::Vector3d scaling_at(double t) const;

 private:
  std::shared_ptr<const Trajectory> path_;
  Timing timing_;
  std::vector<std::array<double, 6>> coeffs_;  // s(tau) = sum coeffs_[k][i] tau^i in cell k
};

/// Any of the trajectories above.
class Trajectory {
 public:
  using Variant = std::variant<CircleTrajectory, LineTrajectory, WaypointTrajectory,
                               SplineTrajectory, FourierTrajectory, RetimedTrajectory>;

  Trajectory() : v_(CircleTrajectory{}) {}
  Trajectory(CircleTrajectory c) : v_(std::move(c)) {}    // NOLINT(google-explicit-constructor)
  Trajectory(LineTrajectory l) : v_(std::move(l)) {}      // NOLINT(google-explicit-constructor)
  Trajectory(WaypointTrajectory w) : v_(std::move(w)) {}  // NOLINT(google-explicit-constructor)
  Trajectory(SplineTrajectory s) : v_(std::move(s)) {}    // NOLINT(google-explicit-constructor)
  Trajectory(FourierTrajectory f) : v_(std::move(f)) {}   // NOLINT(google-explicit-constructor)
  Trajectory(RetimedTrajectory r) : v_(std::move(r)) {}   // NOLINT(google-explicit-constructor)

  TrajectoryPoint at(double t) const;
  /// Length of the motion [s].
  double duration() const;
  /// "circle", "line", "waypoints", "spline", "fourier" or "retimed".
  const char* type_name() const;
  /// The time after which q_d, q_d' and q_d'' repeat exactly, 1 / f_f for a Fourier series
  /// (over the whole of [0, duration]); 0 for the others.
  double period() const;
  /// Cost of one evaluation in evaluations of a circle, which bounds the points that a
  /// validation evaluates (check_trajectory): ceil(N / 5) for a Fourier series of N harmonics
  /// (20 harmonics cost about 3 times a circle's point in a Release build), 1 for the others.
  int evaluation_weight() const;
  const Variant& variant() const { return v_; }

 private:
  Variant v_;
};

/// The geometric path of a trajectory (of a retimed one: its path's), as a function of a path
/// parameter s in [0, path_end(trajectory)]:
/// - line: the segment start + s (end - start), s in [0, 1];
/// - waypoints: segment k for s in [k, k + 1], p_k + (s - k)(p_{k+1} - p_k) (a segment between
///   two equal points is a dwell: the path stays at the point); the path has corners at the
///   integers, where any timing must be at rest;
/// - circle, spline, fourier: the curve at its own time, s in [0, duration] (q(s) = at(s)).
/// Clamped to the ends outside [0, path_end]. Allocation-free, never throws.
PathPoint path_point(const Trajectory& trajectory, double s);
/// The end of the path parameter: 1 for a line, the number of segments for waypoints, the
/// duration for the others.
double path_end(const Trajectory& trajectory);

/// Quintic rest-to-rest time scaling: s, ds/dtau, d2s/dtau2 at tau in [0, 1] (clamped outside).
Eigen::Vector3d quintic_scaling(double tau);

}  // namespace cpmsim
