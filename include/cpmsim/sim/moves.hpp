#pragma once
/// \file moves.hpp
/// Pick-and-place figures of a run whose path stops: the moves of a trajectory (from rest to
/// rest) and, from a finished trace, each move's error at its scheduled arrival, the time it
/// takes to settle into a band, its largest error while moving and while at rest, and the
/// cycle time. Also the period of a periodic path, for the per-period works of the sizing
/// figures (simulation.hpp). Computed after a run from its trace (they allocate; not for the
/// hot path). docs/sizing.md has the definitions.

#include <cstddef>
#include <optional>
#include <vector>

#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// The time after which a path repeats [s]: 2 pi / |omega| for a circle, Trajectory::period()
/// for a Fourier series, 0 for the others (not periodic).
double repeat_period(const Trajectory& trajectory);

/// One scheduled move, from rest to rest.
struct Move {
  double departure = 0.0;  ///< scheduled start [s]
  double arrival = 0.0;    ///< scheduled end, at rest at the target [s]
  /// End of the rest window after the arrival: the next move's departure (the window runs
  /// through any dwell between them), or +inf for the last move (the run's end) [s].
  double rest_end = 0.0;
};

/// The moves of a trajectory: waypoints give one a segment whose two points differ (a segment
/// between equal points is a dwell, not a move), retimed waypoints too (each segment from the
/// timing's last knot before it to its first after it); any other trajectory at rest at both ends
/// (|q_d'| and |q_d''| <= 1e-9 at t = 0 and at its duration) that is not periodic
/// (repeat_period 0) is one move from 0 to its duration, except a line from a point to itself;
/// circles and Fourier series have none.
std::vector<Move> trajectory_moves(const Trajectory& trajectory);

/// What a trace shows of one move. Times are those of the trace's samples; a figure is unset
/// when the trace does not reach what it needs (a run that stopped early).
struct MoveMetrics {
  Move move;
  std::optional<double> arrival_error;   ///< |e| at the first sample at or after the arrival [m]
  /// From the arrival to the first sample from which |e| <= band at every sample up to the end
  /// of the rest window (the run's last sample for the last move) [s]; unset: not settled
  /// (|e| > band at the window's last sample) or the trace ends before the window does.
  std::optional<double> settling_time;
  std::optional<double> max_error_moving;  ///< max |e| over departure <= t <= arrival [m]
  std::optional<double> max_error_at_rest;  ///< max |e| over arrival <= t <= rest end [m]
};

/// The pick-and-place figures of a run.
struct MoveReport {
  double band = 0.0;  ///< [m]
  std::vector<MoveMetrics> moves;
  /// From the first move's departure until the last move has settled (its arrival plus its
  /// settling time) [s]; unset without moves or when the last move has not settled.
  std::optional<double> cycle_time;
};

/// The moves of `trajectory` measured on `trace` with the band [m] (> 0; throws InputError,
/// key "simulation.settle_band", otherwise). A sample belongs to a window when its time is
/// within it to 1e-9 s.
MoveReport measure_moves(const Trace& trace, const Trajectory& trajectory, double band);

}  // namespace cpmsim
