#include "cpmsim/sim/moves.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

constexpr double kTimeTolerance = 1e-9;  // [s], a sample's membership of a window
constexpr double kRestTolerance = 1e-9;  // |q_d'| [m/s] and |q_d''| [m/s^2] at rest

bool at_rest(const TrajectoryPoint& p) {
  return p.qd.norm() <= kRestTolerance && p.qdd.norm() <= kRestTolerance;
}

}  // namespace

double repeat_period(const Trajectory& trajectory) {
  if (const auto* c = std::get_if<CircleTrajectory>(&trajectory.variant())) {
    return c->omega != 0.0 && std::isfinite(c->omega) ? 2.0 * M_PI / std::abs(c->omega) : 0.0;
  }
  return trajectory.period();
}

std::vector<Move> trajectory_moves(const Trajectory& trajectory) {
  std::vector<Move> moves;
  if (const auto* w = std::get_if<WaypointTrajectory>(&trajectory.variant())) {
    double t = 0.0;
    for (std::size_t k = 0; k < w->durations().size(); ++k) {
      const double end = t + w->durations()[k];
      if (w->points()[k] != w->points()[k + 1]) moves.push_back({t, end, 0.0});
      t = end;
    }
  } else if (const auto* r = std::get_if<RetimedTrajectory>(&trajectory.variant());
             r != nullptr && std::holds_alternative<WaypointTrajectory>(r->path().variant())) {
    // Retimed waypoints: segment k is path parameter [k, k + 1]; it departs at the last knot at
    // s <= k and arrives at the first at s >= k + 1 (the timing rests at the corners).
    const auto& w = std::get<WaypointTrajectory>(r->path().variant());
    const RetimedTrajectory::Timing& g = r->timing();
    for (std::size_t k = 0; k + 1 < w.points().size(); ++k) {
      if (w.points()[k] == w.points()[k + 1]) continue;
      const double s0 = static_cast<double>(k), s1 = s0 + 1.0;
      double dep = 0.0, arr = r->duration();
      for (std::size_t i = 0; i < g.s.size(); ++i) {
        if (g.s[i] <= s0) dep = g.time[i];
      }
      for (std::size_t i = g.s.size(); i-- > 0;) {
        if (g.s[i] >= s1) arr = g.time[i];
      }
      moves.push_back({dep, arr, 0.0});
    }
  } else if (const auto* l = std::get_if<LineTrajectory>(&trajectory.variant())) {
    if (l->start != l->end) moves.push_back({0.0, l->duration, 0.0});
  } else if (repeat_period(trajectory) == 0.0) {
    const double T = trajectory.duration();
    if (T > 0.0 && at_rest(trajectory.at(0.0)) && at_rest(trajectory.at(T))) {
      moves.push_back({0.0, T, 0.0});
    }
  }
  for (std::size_t k = 0; k < moves.size(); ++k) {
    moves[k].rest_end = k + 1 < moves.size() ? moves[k + 1].departure
                                             : std::numeric_limits<double>::infinity();
  }
  return moves;
}

MoveReport measure_moves(const Trace& trace, const Trajectory& trajectory, double band) {
  if (!std::isfinite(band) || !(band > 0.0)) {
    throw InputError(fmt::format("simulation.settle_band = {}: must be a finite number > 0 [m]",
                                 band),
                     "simulation.settle_band");
  }
  MoveReport report;
  report.band = band;
  const std::size_t n = trace.size();
  const double last = n > 0 ? trace.t.back() : -std::numeric_limits<double>::infinity();
  // The first sample with t >= time (to the tolerance), n if none.
  const auto first_at = [&](double time) {
    std::size_t k = 0;
    while (k < n && trace.t[k] < time - kTimeTolerance) ++k;
    return k;
  };
  const auto error = [&](std::size_t k) { return trace.e[k].norm(); };
  for (const Move& mv : trajectory_moves(trajectory)) {
    MoveMetrics mm;
    mm.move = mv;
    const std::size_t a = first_at(mv.arrival);
    // The samples of the move: departure <= t <= arrival, when the trace reaches the arrival.
    if (a < n && trace.t[a] <= mv.arrival + kTimeTolerance) {
      mm.arrival_error = error(a);
      double moving = 0.0;
      for (std::size_t k = first_at(mv.departure); k <= a; ++k) moving = std::max(moving, error(k));
      mm.max_error_moving = moving;
      // The rest window: arrival <= t <= rest_end, the run's end for the last move. Measured
      // only when the trace covers it (a complete run, or a window that ends before the stop).
      const bool last_move = std::isinf(mv.rest_end);
      const bool covered = last_move ? trace.complete : last >= mv.rest_end - kTimeTolerance;
      if (covered) {
        std::size_t end = a;  // the window's last sample
        while (end + 1 < n && (last_move || trace.t[end + 1] <= mv.rest_end + kTimeTolerance)) {
          ++end;
        }
        double rest = 0.0;
        std::size_t outside = n;  // the last sample of the window with |e| > band
        for (std::size_t k = a; k <= end; ++k) {
          rest = std::max(rest, error(k));
          if (error(k) > band) outside = k;
        }
        mm.max_error_at_rest = rest;
        if (outside == n) {
          mm.settling_time = 0.0;
        } else if (outside < end) {
          mm.settling_time = std::max(0.0, trace.t[outside + 1] - mv.arrival);
        }
      }
    }
    report.moves.push_back(mm);
  }
  if (!report.moves.empty() && report.moves.back().settling_time) {
    const MoveMetrics& lastm = report.moves.back();
    report.cycle_time =
        lastm.move.arrival + *lastm.settling_time - report.moves.front().move.departure;
  }
  return report;
}

}  // namespace cpmsim
