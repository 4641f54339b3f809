#pragma once
/// \file compare.hpp
/// A benchmark of the control laws on one scenario's plant (`cpmsim compare`, issue 14): the
/// paper's four laws, each without and with friction compensation ("+fc"), then `adaptive`,
/// `sliding_mode` and (given an ANFIS model) `anfis_pd`, on the scenario as written and, with
/// runs > 0, on the robots its [uncertainty] draws (the same draws for every law: run k is the
/// same robot for all of them). Built on the studies of study.hpp: each compared law is an
/// entry, the scenario with the entry's own overrides (`controller.type`, and
/// `controller.friction_compensation` for the paper's four) applied as --set applies them, so a
/// law takes the scenario's gains when it is the scenario's own law and its documented defaults
/// otherwise (Table 3's for the paper's four, control/adaptive.hpp's and
/// control/sliding_mode.hpp's; the override rule of io/overrides_toml.hpp drops the scenario's
/// gains and the keys the new law rejects). Results are stored by job, so that every output is
/// the same bytes whatever the number of threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {

/// The laws `cpmsim compare` runs (and `--controllers all` means), in this order. A new law
/// (a ControllerType that make_control_law builds and the scenario reader knows by name) joins
/// the benchmark by being added here. anfis_pd runs only with a model file (plan_compare).
inline constexpr std::array<ControllerType, 7> kComparedControllers{
    ControllerType::pd,         ControllerType::pd_gravity,   ControllerType::pd_feedforward,
    ControllerType::computed_torque, ControllerType::adaptive, ControllerType::sliding_mode,
    ControllerType::anfis_pd};

/// Whether compare runs the law also with friction compensation ("+fc"): the paper's four.
/// adaptive and sliding_mode reject controller.friction_compensation (adaptive adapts the
/// friction itself); anfis_pd's networks learn it from the data.
bool compared_with_friction_compensation(ControllerType type);

/// Chattering of the applied force as compare reports it: chattering(trace, settle_time) of
/// sim/chattering.hpp summed over the three actuators, i.e. the total variation per second
///   sum_i sum_k |F_i(t_k+1) - F_i(t_k)| / (t_last - t_first)
/// over the samples with t >= settle_time (as the error metrics count them, to 1e-12 s) [N/s].
/// A constant force scores 0 and a smooth a sin(w t) 2 a w / pi per actuator (the paper's
/// circle needs about 4 N at pi/2 rad/s on x and y: 8 N/s in all), while a force that flips by
/// 2 F_C at every sample of a 1 kHz loop scores 2000 F_C per actuator. 0 with fewer than two
/// samples after settle_time.
double force_chattering(const Trace& trace, double settle_time);

/// RMS of the applied force's norm over the three actuators, sqrt(mean_k |F(t_k)|^2) over every
/// sample [N]: not one motor's figure (ActuatorSizing::rms_force is, per actuator).
double force_rms(const Trace& trace);

/// One compared law: a controller type (by name), with or without friction compensation, and
/// the overrides that make it from the scenario.
struct CompareEntry {
  std::string type;                    ///< controller.type, e.g. "computed_torque"
  bool friction_compensation = false;  ///< controller.friction_compensation
  /// Applied after the fixed overrides: controller.type, controller.friction_compensation (the
  /// paper's four), controller.anfis_model (anfis_pd with --anfis-model).
  std::vector<Override> overrides;
  /// "computed_torque" or "computed_torque+fc".
  std::string label() const { return friction_compensation ? type + "+fc" : type; }
};

/// The laws of `--controllers`.
struct CompareSelection {
  std::vector<std::string> types;  ///< in kComparedControllers' order for "all"
  bool all = false;                ///< "all": anfis_pd is left out (with a note) without a model
};

/// "all" (kComparedControllers) or names separated by commas, each a law of
/// kComparedControllers, once; a law run without and with friction compensation (the paper's
/// four) runs both entries, and its entry's label ("computed_torque+fc", the tables' name) the
/// compensated entry alone. Throws InputError naming the unknown or repeated name (a law and its
/// +fc entry together are one entry twice).
CompareSelection parse_compare_controllers(const std::string& list);

/// What compare runs. Entry e is job e of the run (nominal[e]: the scenario as written with the
/// entry's overrides) and, with runs, jobs E + e x runs + k (run k of montecarlo[e]'s draws).
struct ComparePlan {
  std::vector<CompareEntry> entries;  ///< the paper's four each without, then with +fc; the others
  std::vector<StudyPlan> nominal;     ///< by entry
  std::vector<StudyPlan> montecarlo;  ///< by entry; empty without runs
  std::size_t runs = 0;               ///< Monte Carlo runs per entry
  std::uint64_t seed = 1;             ///< of the draws
  /// What the plan decided that the user should hear (anfis_pd left out, and how to include it).
  std::vector<std::string> notes;
};

/// Checks and returns the plan: the base scenario (text and its source name, with the fixed
/// overrides) read with every entry's keys. anfis_pd takes the model file `anfis_model` (a path
/// as given on the command line: relative to the working directory) or, when that is empty,
/// the scenario's own controller.anfis_model; without either it is left out of "all" (a note
/// says so) and an InputError when named. Throws InputError (an unknown law, runs > 0 without
/// [uncertainty], a key the scenario rejects, a bad model file).
/// `per_law`: overrides for one law only (`--set computed_torque:controller.kp=40000`), applied
/// after that law's own overrides: `law` is a type (every entry of it, +fc included) or an
/// entry's label ("computed_torque+fc": that entry alone). A law that is not compared is an
/// InputError; a key the law rejects is too, its message naming the override's origin (the law).
struct LawOverride {
  std::string law;
  Override override;
};
ComparePlan plan_compare(std::string text, std::string source, std::vector<Override> overrides,
                         const CompareSelection& controllers, std::size_t runs,
                         std::uint64_t seed, const std::string& anfis_model = {},
                         const std::vector<LawOverride>& per_law = {});

/// Splits `--set LAW:KEY=VALUE` into its law and override when the text before the first ':'
/// (itself before the first '=') names a law (controller_from_name, with an optional "+fc");
/// std::nullopt for a plain `--set KEY=VALUE`. Throws InputError as parse_override.
std::optional<LawOverride> parse_law_override(const std::string& argument);

/// Jobs of the plan: entries x (1 + runs).
std::size_t compare_jobs(const ComparePlan& plan);

/// One run of a compared law.
struct CompareRun {
  StudyOutcome outcome;   ///< status, message, the metrics of simulate
  double rms_force = 0.0;   ///< force_rms [N]
  double chattering = 0.0;  ///< force_chattering [N/s]
};

struct CompareResult {
  std::vector<CompareRun> nominal;     ///< by entry
  std::vector<CompareRun> montecarlo;  ///< by entry and run: e x runs + k
  /// The nominal runs whole (traces), by entry, when run_compare was asked to keep them.
  std::vector<SimulationResult> nominal_results;
  std::size_t ran = 0;  ///< jobs that ran (fewer after a cancellation)
};

/// A journal's hooks (the CLI's RunJournal, study/journal.hpp): `find(job, run)` gives a job's
/// run finished before (false: none; a nominal job whose trace is kept runs again), `record(job,
/// run)` is called with each job as it finishes, from the worker threads. Either may be empty.
struct CompareJournalHooks {
  std::function<bool(std::size_t, CompareRun&)> find;
  std::function<void(std::size_t, const CompareRun&)> record;
};

/// Runs every job of both plans (parallel_for: threads, cancel, the overall progress bar, one
/// job a step), job i being nominal[i] for i < entries, else montecarlo[(i - entries) / runs]'s
/// run (i - entries) % runs. Never throws for a failing run: it is the run's status.
CompareResult run_compare(const ComparePlan& plan, const BatchOptions& options,
                          bool keep_nominal_results = false,
                          const CompareJournalHooks& journal = {});

/// The metrics of a compared run, in column order: position_rsme, velocity_rsme,
/// max_position_error_after_settle, peak_force (the max over the actuators), rms_force (the
/// norm over the actuators, force_rms), saturated_fraction, chattering, peak_requested_force
/// (the max over the actuators), then per actuator x, y, z its sizing figures over the run as
/// "<axis>.<figure>" (the first eight of sizing_names, json.hpp): CSV columns, and the keys of
/// a Monte Carlo summary's metrics; a JSON result row holds them as "actuators" (sizing_to_json,
/// with the per-period works).
const std::vector<std::string>& compare_metric_names();

/// JSON (schema cpmsim-compare/2): the scenario (as the first entry runs it), the laws, and
/// `results`, one per entry: its label, type, friction_compensation, gains (kp, kd; lambda for
/// adaptive and sliding_mode, whose kp is lambda kd), status and metrics on the scenario as written,
/// and with runs `montecarlo` (null when none of the law's draws ran: an interrupted compare;
/// else summarize_runs of study.hpp over those that ran): per metric n, mean, sd, p5, p50,
/// p95, min, max over the runs that ended ok, the shares that stopped or were invalid, and
/// "rank_correlation": each metric's with each drawn key over those runs (rank_correlation_table).
nlohmann::json compare_json(const ComparePlan& plan, const CompareResult& result);

/// CSV: one line per run, the nominal ones first (run empty), then the Monte Carlo runs by
/// entry and run: controller, type, friction_compensation, run, status, the metrics, message.
std::string compare_csv(const ComparePlan& plan, const CompareResult& result);

}  // namespace cpmsim
