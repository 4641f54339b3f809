#include "cpmsim/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

Eigen::Vector3d quintic_scaling(double tau) {
  if (tau <= 0.0) return {0.0, 0.0, 0.0};
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  const double t2 = tau * tau;
  const double t3 = t2 * tau;
  const double s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  const double ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2);  // 30 tau^2 (1 - tau)^2
  const double dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2);
  return {s, ds, dds};
}

namespace {

TrajectoryPoint segment_at(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double duration,
                           double t) {
  const Eigen::Vector3d s = quintic_scaling(t / duration);
  const Eigen::Vector3d delta = b - a;
  TrajectoryPoint p;
  p.q = a + s[0] * delta;
  p.qd = (s[1] / duration) * delta;
  p.qdd = (s[2] / (duration * duration)) * delta;
  return p;
}

}  // namespace

TrajectoryPoint CircleTrajectory::at(double t) const {
  const double angle = omega * t + phase;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  TrajectoryPoint p;
  p.q = center + Eigen::Vector3d(radius * c, radius * s, 0.0);
  p.qd = Eigen::Vector3d(-radius * omega * s, radius * omega * c, 0.0);
  p.qdd = Eigen::Vector3d(-radius * omega * omega * c, -radius * omega * omega * s, 0.0);
  return p;
}

CircleHalfStepBack::CircleHalfStepBack(const CircleTrajectory& circle, double h)
    : center_(circle.center), cos_(std::cos(0.5 * circle.omega * h)),
      sin_(std::sin(0.5 * circle.omega * h)) {}

TrajectoryPoint LineTrajectory::at(double t) const { return segment_at(start, end, duration, t); }

WaypointTrajectory::WaypointTrajectory(std::vector<Eigen::Vector3d> points,
                                       std::vector<double> durations)
    : points_(std::move(points)), durations_(std::move(durations)) {
  if (points_.size() < 2) {
    throw InputError(fmt::format("trajectory.points: {} point(s): a waypoint trajectory needs at "
                                 "least 2",
                                 points_.size()));
  }
  if (durations_.size() != points_.size() - 1) {
    throw InputError(fmt::format("trajectory.durations: {} value(s) for {} segment(s): expected one "
                                 "duration per segment",
                                 durations_.size(), points_.size() - 1));
  }
  double end = 0.0;
  for (std::size_t k = 0; k < durations_.size(); ++k) {
    if (!std::isfinite(durations_[k]) || !(durations_[k] > 0.0)) {
      throw InputError(fmt::format("trajectory.durations[{}] = {}: must be a finite number > 0 [s]",
                                   k, durations_[k]));
    }
    end += durations_[k];
    ends_.push_back(end);
  }
}

TrajectoryPoint WaypointTrajectory::at(double t) const {
  if (ends_.empty()) return {};
  const auto it = std::lower_bound(ends_.begin(), ends_.end(), t);
  const std::size_t k =
      it == ends_.end() ? ends_.size() - 1 : static_cast<std::size_t>(it - ends_.begin());
  const double t0 = ends_[k] - durations_[k];
  return segment_at(points_[k], points_[k + 1], durations_[k], t - t0);
}

namespace {

// The map from the ends' (q0, v0, a0, q1, v1, a1) to the coefficients c0..c5 of the quintic
// q(s) = sum c_i s^i on [0, h] that takes those values at s = 0 and s = h (quintic Hermite).
Eigen::Matrix<double, 6, 6> hermite_map(double h) {
  const double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  c(0, 0) = 1.0;
  c(1, 1) = 1.0;
  c(2, 2) = 0.5;
  // c3 = (20 (q1 - q0) - (8 v1 + 12 v0) h - (3 a0 - a1) h^2) / (2 h^3)
  c.row(3) << -20.0, -12.0 * h, -3.0 * h2, 20.0, -8.0 * h, h2;
  c.row(3) /= 2.0 * h3;
  // c4 = (30 (q0 - q1) + (14 v1 + 16 v0) h + (3 a0 - 2 a1) h^2) / (2 h^4)
  c.row(4) << 30.0, 16.0 * h, 3.0 * h2, -30.0, 14.0 * h, -2.0 * h2;
  c.row(4) /= 2.0 * h4;
  // c5 = (12 (q1 - q0) - 6 (v1 + v0) h - (a0 - a1) h^2) / (2 h^5)
  c.row(5) << -12.0, -6.0 * h, -h2, 12.0, -6.0 * h, h2;
  c.row(5) /= 2.0 * h5;
  return c;
}

void check_points_and_durations(const std::vector<Eigen::Vector3d>& points,
                                const std::vector<double>& durations, const char* what) {
  if (points.size() < 2) {
    throw InputError(fmt::format("trajectory.points: {} point(s): a {} trajectory needs at least 2",
                                 points.size(), what));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw InputError(fmt::format("trajectory.points[{}] = [{}, {}, {}]: must be finite [m]", i,
                                   points[i].x(), points[i].y(), points[i].z()));
    }
  }
  if (durations.size() != points.size() - 1) {
    throw InputError(fmt::format("trajectory.durations: {} value(s) for {} segment(s): expected one "
                                 "duration per segment",
                                 durations.size(), points.size() - 1));
  }
  for (std::size_t k = 0; k < durations.size(); ++k) {
    if (!std::isfinite(durations[k]) || !(durations[k] > 0.0)) {
      throw InputError(fmt::format("trajectory.durations[{}] = {}: must be a finite number > 0 [s]",
                                   k, durations[k]));
    }
  }
}

}  // namespace

SplineTrajectory::SplineTrajectory(std::vector<Eigen::Vector3d> points,
                                   std::vector<double> durations)
    : points_(std::move(points)), durations_(std::move(durations)) {
  check_points_and_durations(points_, durations_, "spline");
  const std::size_t n = durations_.size();  // segments; knots 0..n, interior knots 1..n-1
  double end = 0.0;
  for (double d : durations_) {
    end += d;
    ends_.push_back(end);
  }
  // Jerk and snap at both ends of each segment as linear forms of its Hermite data:
  // rows jerk(0), snap(0), jerk(h), snap(h).
  std::vector<Eigen::Matrix<double, 4, 6>> forms(n);
  std::vector<Eigen::Matrix<double, 6, 6>> maps(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double h = durations_[k];
    maps[k] = hermite_map(h);
    const Eigen::Matrix<double, 6, 6>& c = maps[k];
    forms[k].row(0) = 6.0 * c.row(3);
    forms[k].row(1) = 24.0 * c.row(4);
    forms[k].row(2) = 6.0 * c.row(3) + 24.0 * h * c.row(4) + 60.0 * h * h * c.row(5);
    forms[k].row(3) = 24.0 * c.row(4) + 120.0 * h * c.row(5);
  }
  // Unknowns: (v_j, a_j) of the interior knots j = 1..n-1 at 2 (j - 1), 2 (j - 1) + 1; the end
  // knots rest (v = a = 0). At knot j, jerk and snap of segment j - 1 at its end equal those of
  // segment j at its start. Per axis the right-hand side differs, the matrix does not.
  std::vector<Eigen::Vector3d> v(n + 1, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> a(n + 1, Eigen::Vector3d::Zero());
  if (n >= 2) {
    const Eigen::Index m = static_cast<Eigen::Index>(2 * (n - 1));
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(m) * 6);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, 3);
    for (std::size_t j = 1; j < n; ++j) {
      for (int e = 0; e < 2; ++e) {  // e = 0: jerk, e = 1: snap
        const Eigen::Index row = static_cast<Eigen::Index>(2 * (j - 1)) + e;
        // The term of knot i's data (column base: 0 for the segment's start, 3 for its end).
        const auto add = [&](std::size_t i, const Eigen::Matrix<double, 1, 6>& form, int base,
                             double sign) {
          rhs.row(row) -= sign * form(base) * points_[i].transpose();
          if (i == 0 || i == n) return;  // at rest: v = a = 0
          const Eigen::Index col = static_cast<Eigen::Index>(2 * (i - 1));
          entries.emplace_back(row, col, sign * form(base + 1));
          entries.emplace_back(row, col + 1, sign * form(base + 2));
        };
        const Eigen::Matrix<double, 1, 6> left = forms[j - 1].row(2 + e);
        const Eigen::Matrix<double, 1, 6> right = forms[j].row(e);
        add(j - 1, left, 0, 1.0);
        add(j, left, 3, 1.0);
        add(j, right, 0, -1.0);
        add(j + 1, right, 3, -1.0);
      }
    }
    Eigen::SparseMatrix<double> A(m, m);
    A.setFromTriplets(entries.begin(), entries.end());  // sums the duplicates at knot j
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(A);
    if (lu.info() != Eigen::Success) {
      throw InputError("trajectory.durations: the spline's system is singular for these durations");
    }
    const Eigen::MatrixXd x = lu.solve(rhs);
    if (lu.info() != Eigen::Success || !x.allFinite()) {
      throw InputError("trajectory.durations: the spline's system has no finite solution for these "
                       "durations");
    }
    for (std::size_t j = 1; j < n; ++j) {
      v[j] = x.row(static_cast<Eigen::Index>(2 * (j - 1))).transpose();
      a[j] = x.row(static_cast<Eigen::Index>(2 * (j - 1)) + 1).transpose();
    }
  }
  coeffs_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Matrix<double, 6, 1> data;
      data << points_[k][axis], v[k][axis], a[k][axis], points_[k + 1][axis], v[k + 1][axis],
          a[k + 1][axis];
      const Eigen::Matrix<double, 6, 1> c = maps[k] * data;
      for (int i = 0; i < 6; ++i) coeffs_[k][static_cast<std::size_t>(i)][axis] = c[i];
    }
  }
}

TrajectoryPoint SplineTrajectory::segment_at(std::size_t k, double s) const {
  const std::array<Eigen::Vector3d, 6>& c = coeffs_[k];
  TrajectoryPoint p;
  p.q = c[5];
  p.qd = 5.0 * c[5];
  p.qdd = 20.0 * c[5];
  for (int i = 4; i >= 0; --i) {  // Horner on q, q', q''
    const std::size_t u = static_cast<std::size_t>(i);
    p.q = p.q * s + c[u];
    if (i >= 1) p.qd = p.qd * s + static_cast<double>(i) * c[u];
    if (i >= 2) p.qdd = p.qdd * s + static_cast<double>(i * (i - 1)) * c[u];
  }
  return p;
}

TrajectoryPoint SplineTrajectory::at(double t) const {
  if (ends_.empty()) return {};
  const auto it = std::lower_bound(ends_.begin(), ends_.end(), t);
  const std::size_t k =
      it == ends_.end() ? ends_.size() - 1 : static_cast<std::size_t>(it - ends_.begin());
  const double t0 = ends_[k] - durations_[k];
  // Outside [0, duration()] hold the end point at rest.
  const double s = std::clamp(t - t0, 0.0, durations_[k]);
  return segment_at(k, s);
}

namespace {

constexpr double kTwoPi = 6.283185307179586;

FourierTrajectory::Coefficients coefficients(std::initializer_list<std::initializer_list<double>> rows) {
  FourierTrajectory::Coefficients c(3, static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index l = 0;
    for (double v : row) c(i, l++) = v;
    ++i;
  }
  return c;
}

}  // namespace

FourierTrajectory::FourierTrajectory()
    : FourierTrajectory(Eigen::Vector3d(0.47, 0.41, 0.35), 0.2, 1,
                        coefficients({{0.08, -0.08}, {0.07, -0.07}, {0.05, -0.05}}),
                        coefficients({{0.06, -0.03}, {-0.08, 0.04}, {0.05, -0.025}})) {}

FourierTrajectory::FourierTrajectory(const Eigen::Vector3d& center, double base_frequency,
                                     int periods, Coefficients a, Coefficients b)
    : center_(center), base_frequency_(base_frequency), periods_(periods), a_(std::move(a)),
      b_(std::move(b)) {
  if (!center_.allFinite()) {
    throw InputError(fmt::format("trajectory.center = [{}, {}, {}]: must be finite [m]",
                                 center_.x(), center_.y(), center_.z()),
                     "trajectory.center");
  }
  if (!std::isfinite(base_frequency_) || !(base_frequency_ > 0.0)) {
    throw InputError(fmt::format("trajectory.base_frequency = {}: must be a finite number > 0 [Hz]",
                                 base_frequency_),
                     "trajectory.base_frequency");
  }
  if (periods_ < 1 || periods_ > kMaxPeriods) {
    throw InputError(fmt::format("trajectory.periods = {}: must be a whole number in [1, {}]",
                                 periods_, kMaxPeriods),
                     "trajectory.periods");
  }
  const Eigen::Index n = a_.cols();
  if (n < 1 || n > kMaxHarmonics) {
    throw InputError(fmt::format("trajectory.a: {} harmonic(s) per axis: expected 1 to {}", n,
                                 kMaxHarmonics),
                     "trajectory.a");
  }
  if (b_.cols() != n) {
    throw InputError(fmt::format("trajectory.b: {} harmonic(s) per axis where trajectory.a has {}: "
                                 "a and b need one coefficient per harmonic each",
                                 b_.cols(), n),
                     "trajectory.b");
  }
  for (const auto& [c, name] : {std::pair<const Coefficients*, const char*>{&a_, "a"}, {&b_, "b"}}) {
    for (int i = 0; i < 3; ++i) {
      for (Eigen::Index l = 0; l < n; ++l) {
        if (!std::isfinite((*c)(i, l))) {
          throw InputError(fmt::format("trajectory.{}[{}][{}] = {}: must be finite [m/s]", name, i,
                                       l, (*c)(i, l)),
                           fmt::format("trajectory.{}", name));
        }
      }
    }
  }
  // At rest at t = 0: q'(0) = sum_l a_il, q''(0) = omega_f sum_l l b_il.
  for (int i = 0; i < 3; ++i) {
    double sa = 0.0, sa_abs = 0.0, sb = 0.0, sb_abs = 0.0;
    for (Eigen::Index l = 0; l < n; ++l) {
      const double k = static_cast<double>(l + 1);
      sa += a_(i, l);
      sa_abs += std::abs(a_(i, l));
      sb += k * b_(i, l);
      sb_abs += k * std::abs(b_(i, l));
    }
    if (std::abs(sa) > 1e-9 * sa_abs) {
      throw InputError(
          fmt::format("trajectory.a[{}]: the sine coefficients of axis {} sum to {} m/s: the "
                      "motion would not start at rest (q'(0) = sum_l a_il); they must sum to 0",
                      i, "xyz"[i], sa),
          "trajectory.a");
    }
    if (std::abs(sb) > 1e-9 * sb_abs) {
      throw InputError(
          fmt::format("trajectory.b[{}]: sum_l l b_il of axis {} is {} m/s: the motion would not "
                      "start with zero acceleration (q''(0) = omega_f sum_l l b_il); it must be 0",
                      i, "xyz"[i], sb),
          "trajectory.b");
    }
  }
}

TrajectoryPoint FourierTrajectory::series_at(double t) const {
  const double w = kTwoPi * base_frequency_;
  t = std::fmod(t, 1.0 / base_frequency_);  // periodic; keeps the phase accurate for long runs
  // sin and cos of l w t by the angle-addition recurrence from those of w t.
  const double s1 = std::sin(w * t);
  const double c1 = std::cos(w * t);
  double s = s1, c = c1;
  // Sums in plain arrays over the column-major coefficients (3 per harmonic): the same
  // operations in the same order as by element, without the per-element checks of a build
  // with assertions (validation evaluates up to 40000 points of 20 harmonics).
  double q[3] = {center_.x(), center_.y(), center_.z()};
  double qd[3] = {0.0, 0.0, 0.0};
  double qdd[3] = {0.0, 0.0, 0.0};
  const double* pa = a_.data();
  const double* pb = b_.data();
  const Eigen::Index n = a_.cols();
  for (Eigen::Index l = 0; l < n; ++l, pa += 3, pb += 3) {
    const double k = static_cast<double>(l + 1);
    const double wl = w * k;
    for (int i = 0; i < 3; ++i) {
      const double a = pa[i], b = pb[i];
      q[i] += (a * s - b * c) / wl;
      qd[i] += a * c + b * s;
      qdd[i] += wl * (b * c - a * s);
    }
    const double s_next = s * c1 + c * s1;
    c = c * c1 - s * s1;
    s = s_next;
  }
  TrajectoryPoint p;
  p.q = Eigen::Vector3d(q[0], q[1], q[2]);
  p.qd = Eigen::Vector3d(qd[0], qd[1], qd[2]);
  p.qdd = Eigen::Vector3d(qdd[0], qdd[1], qdd[2]);
  return p;
}

TrajectoryPoint FourierTrajectory::at(double t) const {
  if (t <= 0.0 || t >= duration()) {
    TrajectoryPoint p = series_at(0.0);  // q(0) = q(duration), at rest
    p.qd.setZero();
    p.qdd.setZero();
    return p;
  }
  return series_at(t);
}

PathPoint path_point(const Trajectory& trajectory, double s) {
  const Trajectory::Variant& v = trajectory.variant();
  if (const auto* r = std::get_if<RetimedTrajectory>(&v)) return path_point(r->path(), s);
  PathPoint p;
  if (const auto* l = std::get_if<LineTrajectory>(&v)) {
    const double c = std::clamp(s, 0.0, 1.0);
    p.q = l->start + c * (l->end - l->start);
    if (s >= 0.0 && s <= 1.0) p.q_s = l->end - l->start;
    return p;
  }
  if (const auto* w = std::get_if<WaypointTrajectory>(&v)) {
    const auto& pts = w->points();
    const double n = static_cast<double>(pts.size() - 1);
    if (!(s > 0.0)) {
      p.q = pts.front();
      if (s == 0.0) p.q_s = pts[1] - pts[0];
      return p;
    }
    if (s >= n) {
      p.q = pts.back();
      if (s == n) p.q_s = pts[pts.size() - 1] - pts[pts.size() - 2];
      return p;
    }
    const auto k = static_cast<std::size_t>(s);
    const Eigen::Vector3d d = pts[k + 1] - pts[k];
    p.q = pts[k] + (s - static_cast<double>(k)) * d;
    p.q_s = d;
    return p;
  }
  const double end = trajectory.duration();
  const TrajectoryPoint tp = trajectory.at(std::clamp(s, 0.0, end));
  p.q = tp.q;
  if (s >= 0.0 && s <= end) {
    p.q_s = tp.qd;
    p.q_ss = tp.qdd;
  }
  return p;
}

double path_end(const Trajectory& trajectory) {
  const Trajectory::Variant& v = trajectory.variant();
  if (const auto* r = std::get_if<RetimedTrajectory>(&v)) return path_end(r->path());
  if (std::holds_alternative<LineTrajectory>(v)) return 1.0;
  if (const auto* w = std::get_if<WaypointTrajectory>(&v)) {
    return static_cast<double>(w->points().size() - 1);
  }
  return trajectory.duration();
}

RetimedTrajectory::RetimedTrajectory(const Trajectory& path, Timing timing)
    : path_(std::make_shared<const Trajectory>(path)), timing_(std::move(timing)) {
  if (std::holds_alternative<RetimedTrajectory>(path.variant())) {
    throw InputError("trajectory.path: a retimed trajectory's path cannot itself be retimed",
                     "trajectory.path");
  }
  const Timing& g = timing_;
  const std::size_t n = g.time.size();
  const auto fail = [](const std::string& key, const std::string& what) {
    throw InputError(fmt::format("trajectory.timing.{}: {}", key, what),
                     "trajectory.timing." + key.substr(0, key.find('[')));
  };
  if (n < 2) fail("time", fmt::format("{} knot(s): a timing needs at least 2", n));
  for (const auto& [name, arr] : {std::pair<const char*, const std::vector<double>*>{"s", &g.s},
                                  {"s_dot", &g.s_dot},
                                  {"s_ddot", &g.s_ddot}}) {
    if (arr->size() != n) {
      fail(name, fmt::format("{} value(s) for {} times: expected one per knot", arr->size(), n));
    }
  }
  const double end = path_end(path);
  const double tol = 1e-12 * std::max(1.0, end);
  for (std::size_t k = 0; k < n; ++k) {
    const auto at = [k](const char* name) { return fmt::format("{}[{}]", name, k); };
    if (!std::isfinite(g.time[k])) fail(at("time"), fmt::format("{} must be finite [s]", g.time[k]));
    if (!std::isfinite(g.s[k])) fail(at("s"), fmt::format("{} must be finite", g.s[k]));
    if (!std::isfinite(g.s_dot[k]) || g.s_dot[k] < 0.0) {
      fail(at("s_dot"), fmt::format("{} must be finite and >= 0 [1/s]", g.s_dot[k]));
    }
    if (!std::isfinite(g.s_ddot[k])) {
      fail(at("s_ddot"), fmt::format("{} must be finite [1/s^2]", g.s_ddot[k]));
    }
    if (k == 0) continue;
    if (!(g.time[k] > g.time[k - 1])) {
      fail(at("time"), fmt::format("{} s after {} s: the times must increase strictly", g.time[k],
                                   g.time[k - 1]));
    }
    if (g.s[k] < g.s[k - 1]) {
      fail(at("s"), fmt::format("{} after {}: s must not decrease", g.s[k], g.s[k - 1]));
    }
  }
  if (g.time[0] != 0.0) fail("time[0]", fmt::format("{} s: the timing starts at 0", g.time[0]));
  if (std::abs(g.s[0]) > tol) fail("s[0]", fmt::format("{}: the path starts at s = 0", g.s[0]));
  if (std::abs(g.s[n - 1] - end) > tol) {
    fail(fmt::format("s[{}]", n - 1),
         fmt::format("{}: the path ends at s = {} (its path_end)", g.s[n - 1], end));
  }
  if (g.s_dot[0] != 0.0 || g.s_dot[n - 1] != 0.0) {
    fail(g.s_dot[0] != 0.0 ? "s_dot[0]" : fmt::format("s_dot[{}]", n - 1),
         "the timing is at rest at both ends: s_dot must be 0 there");
  }
  timing_.s.front() = 0.0;
  timing_.s.back() = end;
  coeffs_.resize(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double h = g.time[k + 1] - g.time[k];
    Eigen::Matrix<double, 6, 1> ends;
    ends << g.s[k], g.s_dot[k], g.s_ddot[k], g.s[k + 1], g.s_dot[k + 1], g.s_ddot[k + 1];
    const Eigen::Matrix<double, 6, 1> c = hermite_map(h) * ends;
    for (int i = 0; i < 6; ++i) coeffs_[k][static_cast<std::size_t>(i)] = c[i];
  }
}

RetimedTrajectory::RetimedTrajectory() : path_(std::make_shared<const Trajectory>()) {}

const Trajectory& RetimedTrajectory::path() const { return *path_; }

Eigen::Vector3d RetimedTrajectory::scaling_at(double t) const {
  const std::vector<double>& time = timing_.time;
  if (coeffs_.empty()) return Eigen::Vector3d::Zero();
  if (!(t > 0.0)) return {timing_.s.front(), 0.0, 0.0};
  if (t >= time.back()) return {timing_.s.back(), 0.0, 0.0};
  const auto it = std::upper_bound(time.begin(), time.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - time.begin()) - 1;
  const double tau = t - time[k];
  const std::array<double, 6>& c = coeffs_[k];
  const double s = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
  const double sd =
      c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
  const double sdd = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
  return {s, sd, sdd};
}

TrajectoryPoint RetimedTrajectory::at(double t) const {
  const Eigen::Vector3d sc = scaling_at(t);
  const PathPoint p = path_point(*path_, sc[0]);
  TrajectoryPoint tp;
  tp.q = p.q;
  tp.qd = p.q_s * sc[1];
  tp.qdd = p.q_ss * (sc[1] * sc[1]) + p.q_s * sc[2];
  return tp;
}

TrajectoryPoint Trajectory::at(double t) const {
  return std::visit([t](const auto& tr) { return tr.at(t); }, v_);
}

double Trajectory::duration() const {
  struct Visitor {
    double operator()(const CircleTrajectory& c) const { return c.duration; }
    double operator()(const LineTrajectory& l) const { return l.duration; }
    double operator()(const WaypointTrajectory& w) const { return w.duration(); }
    double operator()(const SplineTrajectory& s) const { return s.duration(); }
    double operator()(const FourierTrajectory& f) const { return f.duration(); }
    double operator()(const RetimedTrajectory& r) const { return r.duration(); }
  };
  return std::visit(Visitor{}, v_);
}

double Trajectory::period() const {
  const auto* f = std::get_if<FourierTrajectory>(&v_);
  return f != nullptr ? f->period() : 0.0;
}

int Trajectory::evaluation_weight() const {
  if (const auto* r = std::get_if<RetimedTrajectory>(&v_)) {
    return r->path().evaluation_weight() + 1;
  }
  const auto* f = std::get_if<FourierTrajectory>(&v_);
  return f != nullptr ? (f->harmonics() + 4) / 5 : 1;
}

const char* Trajectory::type_name() const {
  struct Visitor {
    const char* operator()(const CircleTrajectory&) const { return "circle"; }
    const char* operator()(const LineTrajectory&) const { return "line"; }
    const char* operator()(const WaypointTrajectory&) const { return "waypoints"; }
    const char* operator()(const SplineTrajectory&) const { return "spline"; }
    const char* operator()(const FourierTrajectory&) const { return "fourier"; }
    const char* operator()(const RetimedTrajectory&) const { return "retimed"; }
  };
  return std::visit(Visitor{}, v_);
}

}  // namespace cpmsim
