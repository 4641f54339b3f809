#include "cpmsim/study/warnings.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/numeric.hpp"

namespace cpmsim {

namespace {


// "x", "x, z", "x, y, z": the axes where a gain is exactly 0.
std::string zero_axes(const Eigen::Vector3d& gain) {
  std::string axes;
  for (int i = 0; i < 3; ++i) {
    if (gain[i] != 0.0) continue;
    if (!axes.empty()) axes += ", ";
    axes += "xyz"[i];
  }
  return axes;
}

}  // namespace

bool looks_like_degrees(double value) {
  const double a = std::abs(value);
  if (!std::isfinite(a) || a < 15.0) return false;
  const double n = std::round(a / 15.0);
  return std::abs(a - 15.0 * n) <= 1e-9 * a;
}

std::vector<std::string> trajectory_warnings(const Trajectory& trajectory) {
  std::vector<std::string> w;
  const auto* c = std::get_if<CircleTrajectory>(&trajectory.variant());
  if (c == nullptr) return w;
  if (looks_like_degrees(c->omega) || std::abs(c->omega) > kLargestPlausibleOmega) {
    w.push_back(fmt::format(
        "trajectory.omega = {} rad/s looks like degrees per second: it is {:.3g} turns a second "
        "({:.3g} m/s on the circle); {} deg/s would be {:.6g} rad/s",
        c->omega, std::abs(c->omega) / (2.0 * kPi), std::abs(c->omega) * c->radius, c->omega,
        c->omega * kPi / 180.0));
  }
  if (looks_like_degrees(c->phase)) {
    w.push_back(fmt::format(
        "trajectory.phase = {} rad looks like degrees: {} deg would be {:.6g} rad", c->phase,
        c->phase, c->phase * kPi / 180.0));
  }
  return w;
}

std::vector<std::string> simulation_warnings(const SimulationOptions& options,
                                             const Trajectory& trajectory) {
  std::vector<std::string> w;
  const SimulationPlan plan = plan_simulation(options, trajectory.duration());
  // The last sample's time as the loop computes it, and compute_metrics' test for the window.
  const double last = static_cast<double>(plan.total_steps) * options.dt;
  if (last < options.settle_time - 1e-12) {
    w.push_back(fmt::format(
        "simulation.settle_time = {} s is after the run's last sample (t = {} s): "
        "max_position_error_after_settle covers no sample and reads 0, and an error spec on it "
        "is met by any gain",
        options.settle_time, last));
  }
  if (plan.samples < kFewestSamples) {
    w.push_back(fmt::format(
        "the metrics cover only {} planned samples (sample_rate = {} Hz over {} s; fewer than "
        "{}): one sample more or less moves them; raise simulation.sample_rate",
        plan.samples, options.sample_rate, plan.duration, kFewestSamples));
  }
  // A run shorter than its path: the metrics are those of its beginning (the stop is no event).
  const double path = trajectory.duration();
  if (options.duration && plan.duration < path * (1.0 - 1e-12)) {
    w.push_back(fmt::format(
        "simulation.duration = {} s ends the run before the {} trajectory does (at {} s): the "
        "metrics cover its first {:.3g}% only",
        plan.duration, trajectory.type_name(), path, 100.0 * plan.duration / path));
  }
  return w;
}

std::vector<std::string> controller_warnings(const ControllerParams& controller) {
  std::vector<std::string> w;
  const std::string kp = zero_axes(controller.kp);
  if (!kp.empty()) {
    w.push_back(fmt::format(
        "controller.kp = 0 on {}: no position feedback there, so the position error is never "
        "corrected",
        kp));
  }
  const std::string kd = zero_axes(controller.kd);
  if (!kd.empty()) {
    w.push_back(fmt::format(
        "controller.kd = 0 on {}: nothing damps the error there (but the plant's friction, if "
        "any), so it may not settle",
        kd));
  }
  return w;
}

std::vector<std::string> sensor_warnings(const SimulationOptions& options,
                                         const Trajectory& trajectory) {
  std::vector<std::string> w;
  const SensorParams& s = options.sensors;
  if (s.velocity != VelocitySensing::difference || !(s.position_resolution > 0.0) ||
      !(options.control_rate > 0.0)) {
    return w;
  }
  // The motion's peak speed, from 1001 evenly spaced samples of the reference.
  const double T = trajectory.duration();
  double peak = 0.0;
  for (int k = 0; k <= 1000; ++k) peak = std::max(peak, trajectory.at(T * k / 1000.0).qd.norm());
  const double quantum = s.position_resolution * options.control_rate;
  if (peak > 0.0 && quantum > kCoarseVelocityQuantum * peak) {
    w.push_back(fmt::format(
        "sensors: velocity by difference of {} m counts at {} Hz moves in steps of {:.3g} m/s, "
        "{:.0f}% of the motion's peak speed {:.3g} m/s; {}a finer sensors.position_resolution "
        "makes it usable",
        s.position_resolution, options.control_rate, quantum, 100.0 * quantum / peak, peak,
        s.velocity_cutoff > 0.0 ? "" : "sensors.velocity_cutoff or "));
  }
  return w;
}

std::vector<std::string> scenario_warnings(const Scenario& scenario) {
  std::vector<std::string> w = trajectory_warnings(scenario.trajectory);
  for (std::string& s : sensor_warnings(scenario.simulation, scenario.trajectory)) {
    w.push_back(std::move(s));
  }
  for (std::string& s : simulation_warnings(scenario.simulation, scenario.trajectory)) {
    w.push_back(std::move(s));
  }
  for (std::string& s : controller_warnings(scenario.controller)) w.push_back(std::move(s));
  return w;
}

std::vector<std::string> run_warnings(const Metrics& metrics, const SimulationStatus& status,
                                      const SimulationOptions& options) {
  std::vector<std::string> w;
  if (metrics.samples > 0 && metrics.saturated_fraction > kSaturatedMostOfTheTime) {
    w.push_back(fmt::format(
        "an actuator is at its force limit in {:.1f}% of the samples (more than {:.0f}%): the "
        "metrics describe the limit more than the controller; lower the gains or slow the path "
        "down (cpmsim feasibility)",
        100.0 * metrics.saturated_fraction, 100.0 * kSaturatedMostOfTheTime));
  }
  if (!status.ok() && metrics.samples_after_settle == 0) {
    w.push_back(fmt::format(
        "the run stopped ({}) at t = {} s, before its first sample at t >= settle_time = {} s: "
        "max_position_error_after_settle covers no sample and reads 0",
        status_name(status.code), status.time, options.settle_time));
  }
  return w;
}

std::vector<std::string> run_warnings(const SimulationResult& result,
                                      const SimulationOptions& options) {
  return run_warnings(result.metrics, result.status, options);
}

std::vector<std::string> run_warnings(const BatchOutcome& outcome,
                                      const SimulationOptions& options) {
  if (!outcome.ran) return {};
  return run_warnings(outcome.metrics, outcome.status, options);
}

namespace {

// The probe's length: the window, or the run's duration if shorter [s].
double probe_length(const Scenario& scenario, double window) {
  return std::min(scenario.simulation.duration.value_or(scenario.trajectory.duration()), window);
}

}  // namespace

std::optional<double> step_doubling_error(const Scenario& scenario, double window,
                                          const Trace* at_dt) {
  Scenario probe = scenario;
  probe.simulation.duration = probe_length(scenario, window);
  Scenario half = probe;
  half.simulation.dt = 0.5 * probe.simulation.dt;
  SimulationResult a, b;
  try {
    if (at_dt == nullptr) {
      a = simulate(job_from_scenario(probe));
      if (!a.status.ok()) return std::nullopt;
    }
    b = simulate(job_from_scenario(half));
  } catch (const InputError&) {
    return std::nullopt;  // a plan the half step does not fit (it always does for RK4's plan)
  }
  if (!b.status.ok()) return std::nullopt;
  const Trace& coarse = at_dt != nullptr ? *at_dt : a.trace;
  const std::size_t n = std::min(coarse.size(), b.trace.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, (coarse.q[k] - b.trace.q[k]).norm());
  return worst;
}

std::vector<std::string> step_size_warnings(const Scenario& scenario, std::optional<double> spec,
                                            const Metrics& metrics, const Trace* at_dt) {
  std::vector<std::string> w;
  // MuJoCo's timestep also sets how soft its loop closure is: halving it changes the plant, so
  // the difference is not the integrator's alone.
  if (scenario.plant.kind != PlantKind::analytic) return w;
  const double judged =
      std::max(spec ? *spec : metrics.max_position_error_after_settle, kStepErrorFloor);
  const std::optional<double> error = step_doubling_error(scenario, kStepProbeWindow, at_dt);
  if (!error || *error <= kStepErrorShare * judged) return w;
  const double window = probe_length(scenario, kStepProbeWindow);
  w.push_back(fmt::format(
      "simulation.dt = {} s integrates the loop with an error of about {:.3g} m (step doubling "
      "over the first {} s: the run at dt / 2 differs by that much), more than {:.0f}% of {} "
      "{:.3g} m: the metrics measure the integrator too; lower simulation.dt",
      scenario.simulation.dt, *error, window, 100.0 * kStepErrorShare,
      spec ? "the error spec" : "the run's max error after settle_time", judged));
  return w;
}

}  // namespace cpmsim
