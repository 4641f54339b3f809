#pragma once
/// \file compare.hpp
/// A benchmark of the control laws on one scenario's plant (`cpmsim compare`, issue 14): every
/// law of kComparedControllers, each without and with friction compensation, on the scenario as
/// written and, with runs > 0, on the robots its [uncertainty] draws (the same draws for every
/// law: run k is the same robot for all of them). Built on the studies of study.hpp: each
/// compared law is the scenario with `controller.type` and `controller.friction_compensation`
/// set as by --set, so a law takes the scenario's gains when it is the scenario's own law and
/// its defaults (Table 3's for the paper's four) otherwise. Results are stored by job, so that
/// every output is the same bytes whatever the number of threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {

/// The laws `cpmsim compare` runs (and `--controllers all` means), in this order. A new law
/// (a ControllerType that make_control_law builds and the scenario reader knows by name) joins
/// the benchmark by being added here.
inline constexpr std::array<ControllerType, 4> kComparedControllers{
    ControllerType::pd, ControllerType::pd_gravity, ControllerType::pd_feedforward,
    ControllerType::computed_torque};

/// Chattering of the applied force: its total variation per second after settling,
///   sum_i sum_k |F_i(t_k+1) - F_i(t_k)| / (t_last - t_first)
/// over the samples with t >= settle_time, summed over the three actuators [N/s]. A constant
/// force scores 0 and a smooth a sin(w t) 2 a w / pi per actuator (the paper's circle needs
/// about 4 N at pi/2 rad/s on x and y: 8 N/s in all), while a force that flips by 2 F_C at every
/// sample of a 1 kHz loop scores 2000 F_C per actuator. 0 with fewer than two samples after
/// settle_time.
double force_chattering(const Trace& trace, double settle_time);

/// RMS of the applied force's magnitude, sqrt(mean_k |F(t_k)|^2) over every sample [N].
double force_rms(const Trace& trace);

/// One compared law: a controller type (by name) with or without friction compensation.
struct CompareEntry {
  std::string type;                    ///< controller.type, e.g. "computed_torque"
  bool friction_compensation = false;  ///< controller.friction_compensation
  /// "computed_torque" or "computed_torque+fc".
  std::string label() const { return friction_compensation ? type + "+fc" : type; }
};

/// The laws of `--controllers`: "all" (kComparedControllers) or names separated by commas, each
/// a law of kComparedControllers, once. Throws InputError naming the unknown or repeated name.
std::vector<std::string> parse_compare_controllers(const std::string& list);

/// What compare runs. Entry e is job e of `nominal` (the scenario as written, one job per entry)
/// and jobs e x runs + k of `montecarlo` (run k of [uncertainty]'s draws).
struct ComparePlan {
  std::vector<CompareEntry> entries;  ///< each type without, then with friction compensation
  StudyPlan nominal;
  StudyPlan montecarlo;  ///< runs = 0: none
};

/// Checks and returns the plan: the base scenario (text and its source name, with the fixed
/// overrides) read with every entry's keys. Throws InputError (an unknown law, runs > 0 without
/// [uncertainty], a key the scenario rejects).
ComparePlan plan_compare(std::string text, std::string source, std::vector<Override> overrides,
                         const std::vector<std::string>& types, std::size_t runs,
                         std::uint64_t seed);

/// One run of a compared law.
struct CompareRun {
  StudyOutcome outcome;   ///< status, message, the metrics of simulate
  double rms_force = 0.0;   ///< force_rms [N]
  double chattering = 0.0;  ///< force_chattering [N/s]
};

struct CompareResult {
  std::vector<CompareRun> nominal;     ///< by entry
  std::vector<CompareRun> montecarlo;  ///< by montecarlo job
  /// The nominal runs whole (traces), by entry, when run_compare was asked to keep them.
  std::vector<SimulationResult> nominal_results;
  std::size_t ran = 0;  ///< jobs that ran (fewer after a cancellation)
};

/// Runs every job of both plans (parallel_for: threads, cancel, the overall progress bar, one
/// job a step). Never throws for a failing run: it is the run's status.
CompareResult run_compare(const ComparePlan& plan, const BatchOptions& options,
                          bool keep_nominal_results = false);

/// The metrics of a compared run, in column order: position_rsme, velocity_rsme,
/// max_position_error_after_settle, peak_force, rms_force, saturated_fraction, chattering,
/// peak_requested_force.
const std::vector<std::string>& compare_metric_names();

/// JSON (schema cpmsim-compare/1): the scenario, the laws, and `results`, one per entry: its
/// label, type, friction_compensation, gains, status and metrics on the scenario as written,
/// and with runs `montecarlo`: per metric n, mean, sd, p5, p50, p95, min, max over the runs that
/// ended ok, and the shares that stopped or were invalid.
nlohmann::json compare_json(const ComparePlan& plan, const CompareResult& result);

/// CSV: one line per run, the nominal ones first (run empty), then the Monte Carlo runs by
/// entry and run: controller, type, friction_compensation, run, status, the metrics, message.
std::string compare_csv(const ComparePlan& plan, const CompareResult& result);

}  // namespace cpmsim
