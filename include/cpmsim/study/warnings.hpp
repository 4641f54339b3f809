#pragma once
/// \file warnings.hpp
/// Warnings: inputs that are valid and runs that finish, yet whose answers should not be read
/// as a success (a run held at the force limit most of the time, a metric that covers no
/// sample, an omega typed in degrees per second). Each warning is one sentence naming the key
/// or the figure at fault; the CLI prints them on stderr ("cpmsim: warning: ...") and lists
/// them in its JSON outputs ("warnings").

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// A run whose samples are saturated (any actuator) in more than this fraction is "saturated
/// most of the time": its metrics describe the force limit rather than the control law.
inline constexpr double kSaturatedMostOfTheTime = 0.5;
/// Metrics over fewer samples than this are flagged: one sample more or less moves them.
inline constexpr std::size_t kFewestSamples = 10;
/// An |omega| above this [rad/s] (10 turns a second) is taken for degrees per second whatever
/// its value.
inline constexpr double kLargestPlausibleOmega = 20.0 * 3.14159265358979323846;

/// A velocity estimated by difference whose quantum (encoder resolution x control rate) exceeds
/// this fraction of the motion's peak speed is "coarse".
inline constexpr double kCoarseVelocityQuantum = 0.05;

/// Whether an angle [rad] or angular rate [rad/s] looks like a value typed in degrees: a
/// whole multiple of 15 from 15 up in magnitude (15, 30, 45, 60, 90, 180, 360, ...: the round
/// values people type in degrees). pi/2, pi, 2 pi and the whole numbers 1 to 14 are not.
bool looks_like_degrees(double value);

/// The trajectory's traps: a circle's omega that looks like degrees per second
/// (looks_like_degrees, or |omega| > kLargestPlausibleOmega) and a phase that looks like
/// degrees (looks_like_degrees).
std::vector<std::string> trajectory_warnings(const Trajectory& trajectory);

/// The run plan's traps: a settle_time after the last sample (max_position_error_after_settle
/// then covers no sample and reads 0) and metrics over fewer than kFewestSamples samples. The
/// options must be valid for the trajectory (plan_simulation).
std::vector<std::string> simulation_warnings(const SimulationOptions& options,
                                             const Trajectory& trajectory);

/// The gains' traps: an axis with kp = 0 (no position feedback) or kd = 0 (no damping: the
/// model has no friction, so the error never settles).
std::vector<std::string> controller_warnings(const ControllerParams& controller);

/// All of the above for a valid scenario, in that order.
std::vector<std::string> scenario_warnings(const Scenario& scenario);

/// The sensors' traps: a velocity by difference whose quantum, position_resolution x
/// control_rate, exceeds kCoarseVelocityQuantum of the trajectory's peak speed.
std::vector<std::string> sensor_warnings(const SimulationOptions& options,
                                         const Trajectory& trajectory);

/// A finished run's traps: saturated in more than kSaturatedMostOfTheTime of its samples; a
/// run stopped (any status but ok) before its first sample at t >= settle_time, so that
/// max_position_error_after_settle covers no sample. (A settle_time beyond a complete run is
/// simulation_warnings'.)
std::vector<std::string> run_warnings(const Metrics& metrics, const SimulationStatus& status,
                                      const SimulationOptions& options);
std::vector<std::string> run_warnings(const SimulationResult& result,
                                      const SimulationOptions& options);
std::vector<std::string> run_warnings(const BatchOutcome& outcome,
                                      const SimulationOptions& options);

/// The step-size guard's window: the probe runs the first this many seconds of the run.
inline constexpr double kStepProbeWindow = 1.0;
/// The guard warns when the estimated integration error exceeds this fraction of the error the
/// run is judged by,
inline constexpr double kStepErrorShare = 0.1;
/// and that error is taken as at least this [m]: a nanometre, below any position sensor, so that
/// an exact model's errors of 1e-14 m do not make rounding an "integration error".
inline constexpr double kStepErrorFloor = 1e-9;

/// Step doubling: the scenario's run over its first `window` seconds (its duration, if shorter)
/// at simulation.dt and at dt / 2, everything else the same; the largest distance between the
/// two platform positions at the samples both recorded [m]. It estimates the integration error
/// of the run at dt (for an error of order p in dt, it is 1 - 2^-p of it: 15/16 for RK4's own).
/// nullopt when a run does not complete its window (its status says why) or dt / 2 is refused.
/// `at_dt`: the scenario's own run at dt when the caller has it (its samples up to the window
/// are those of the shorter run, bit for bit), so that only the run at dt / 2 is made.
std::optional<double> step_doubling_error(const Scenario& scenario,
                                          double window = kStepProbeWindow,
                                          const Trace* at_dt = nullptr);

/// The guard of `simulate`: a warning when step_doubling_error exceeds kStepErrorShare of the
/// error the run is judged by, the error spec when there is one (`spec`), else the run's own
/// max_position_error_after_settle (the metrics then measure the integrator as much as the
/// controller), at least kStepErrorFloor. None when the estimate is below it or cannot be made,
/// and for the MuJoCo plant, whose timestep (dt) also sets the softness of its loop closure, so
/// that halving it changes the plant itself (3.4 um on the paper's run), not only the integration.
std::vector<std::string> step_size_warnings(const Scenario& scenario, std::optional<double> spec,
                                            const Metrics& metrics,
                                            const Trace* at_dt = nullptr);

}  // namespace cpmsim
