#pragma once
/// \file trajectory.hpp
/// Desired platform motions q_d(t), q_d_dot(t), q_d_ddot(t): the paper's circle (Section 5.1), a
/// rest-to-rest straight line with quintic time scaling, waypoints joined by such lines, a
/// smooth spline through points, and a periodic finite Fourier series for identification.
/// Evaluation is allocation-free and never throws.

#include <array>
#include <cstddef>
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

/// Any of the trajectories above.
class Trajectory {
 public:
  using Variant = std::variant<CircleTrajectory, LineTrajectory, WaypointTrajectory,
                               SplineTrajectory, FourierTrajectory>;

  Trajectory() : v_(CircleTrajectory{}) {}
  Trajectory(CircleTrajectory c) : v_(std::move(c)) {}    // NOLINT(google-explicit-constructor)
  Trajectory(LineTrajectory l) : v_(std::move(l)) {}      // NOLINT(google-explicit-constructor)
  Trajectory(WaypointTrajectory w) : v_(std::move(w)) {}  // NOLINT(google-explicit-constructor)
  Trajectory(SplineTrajectory s) : v_(std::move(s)) {}    // NOLINT(google-explicit-constructor)
  Trajectory(FourierTrajectory f) : v_(std::move(f)) {}   // NOLINT(google-explicit-constructor)

  TrajectoryPoint at(double t) const;
  /// Length of the motion [s].
  double duration() const;
  /// "circle", "line", "waypoints", "spline" or "fourier".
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

/// Quintic rest-to-rest time scaling: s, ds/dtau, d2s/dtau2 at tau in [0, 1] (clamped outside).
Eigen::Vector3d quintic_scaling(double tau);

}  // namespace cpmsim
