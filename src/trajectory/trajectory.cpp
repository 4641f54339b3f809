#include "cpmsim/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>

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

TrajectoryPoint Trajectory::at(double t) const {
  return std::visit([t](const auto& tr) { return tr.at(t); }, v_);
}

double Trajectory::duration() const {
  struct Visitor {
    double operator()(const CircleTrajectory& c) const { return c.duration; }
    double operator()(const LineTrajectory& l) const { return l.duration; }
    double operator()(const WaypointTrajectory& w) const { return w.duration(); }
  };
  return std::visit(Visitor{}, v_);
}

const char* Trajectory::type_name() const {
  struct Visitor {
    const char* operator()(const CircleTrajectory&) const { return "circle"; }
    const char* operator()(const LineTrajectory&) const { return "line"; }
    const char* operator()(const WaypointTrajectory&) const { return "waypoints"; }
  };
  return std::visit(Visitor{}, v_);
}

}  // namespace cpmsim
