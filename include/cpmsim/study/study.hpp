#pragma once
/// \file study.hpp
/// Studies at scale: one base scenario, a list of jobs, each the base with overrides (the
/// values of a sweep's dimensions, the draws of a Monte Carlo run), run in parallel with results
/// by job index, and written as CSV or JSON rows that are the same bytes whatever the threads,
/// shards or ranks that ran them.
///
/// Job order: the first dimension varies fastest (the jobs of `--set controller.type=a,b
/// --range robot.m4=0.3:2.3:5` are a@0.3, b@0.3, a@0.8, ...); with Monte Carlo draws the run
/// varies fastest of all: job = point x runs + run. Run k draws the same values at every point
/// (common random numbers), keyed by (seed, k, key).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/batch.hpp"

namespace cpmsim {

/// One swept key and its values (TOML text each).
struct StudyDimension {
  std::string key;
  std::vector<std::string> values;
  std::string flag;  ///< "--set" or "--range", for messages: "--set controller.type=pd"
};

/// What a study runs. Built by plan_study, which checks it.
struct StudyPlan {
  std::string text;    ///< the base scenario's TOML
  std::string source;  ///< its file name
  std::vector<Override> overrides;         ///< fixed, applied before the dimensions
  std::vector<StudyDimension> dimensions;  ///< the first varies fastest
  std::size_t runs = 0;     ///< Monte Carlo runs per point (draws from [uncertainty]); 0: none
  std::uint64_t seed = 1;   ///< of the draws
  Scenario base;            ///< the base with the fixed overrides and every dimension's first value
  /// (its notes: those of the fixed overrides and of every value of the dimensions, each once)
  bool draws_per_point = false;  ///< a dimension sets [uncertainty] itself
  /// Some swept or drawn key can change whether the trajectory is reachable (a length, the
  /// posture, the trajectory, the simulation options, ...): each job's scenario is checked for
  /// it. Otherwise the base's check holds for every job and is not repeated.
  bool check_reachability_per_job = true;
};

/// Checks and returns the plan: every value of every dimension read with the base scenario
/// (the other dimensions at their first value), draws only from a scenario with [uncertainty]
/// and never of a swept key. Throws InputError naming the flag and the value at fault.
StudyPlan plan_study(std::string text, std::string source, std::vector<Override> overrides,
                     std::vector<StudyDimension> dimensions, std::size_t runs, std::uint64_t seed);

std::size_t study_points(const StudyPlan& plan);
/// points x max(runs, 1)
std::size_t study_jobs(const StudyPlan& plan);

/// What a study keeps of a job.
struct StudyOutcome {
  bool ran = false;
  /// status_name of the run's status, "invalid" (the job's scenario is not valid, e.g. a
  /// negative drawn mass) or "error" (the run failed otherwise, e.g. the plant could not be
  /// built)
  std::string status;
  std::string message;  ///< empty for "ok"
  Metrics metrics;      ///< absent (zero) for invalid and error
  double peak_requested_force = 0.0;  ///< [N]
  /// Health::label() of the run (health.hpp): "healthy" or the violations joined by "+"; empty
  /// for invalid and error.
  std::string health;
};

/// The job's overrides (the fixed ones, the point's values, the run's draws) and, if asked, its
/// drawn values in the order of the [uncertainty] keys.
std::vector<Override> study_job_overrides(const StudyPlan& plan, std::size_t job,
                                          std::vector<double>* draws = nullptr);
/// The [uncertainty] keys the job draws (empty without runs).
std::vector<std::string> study_draw_keys(const StudyPlan& plan, std::size_t job);

/// Runs one job; never throws: an invalid scenario or a failing run is the outcome's status.
/// `result`, if given, receives the whole run (trace included).
StudyOutcome run_study_job(const StudyPlan& plan, std::size_t job, SimulationResult* result = nullptr);

/// The lane width run_study takes for the plan's jobs and options.lanes (batch.hpp): 1 when
/// options.lanes is 1 or a swept or drawn key moves the trajectory or the step plan, else
/// options.lanes (0: the widest this machine runs). Throws InputError (key "--lanes") for a
/// width this machine cannot run.
int study_lane_width(const StudyPlan& plan, const BatchOptions& options);
/// Why the plan's job would run one at a time even in lanes (lanes_unsupported of batch.hpp for
/// its scenario; empty: the lanes take it, or its scenario is invalid, which its run reports).
std::string study_job_lanes_unsupported(const StudyPlan& plan, std::size_t job);

/// Runs the listed jobs in parallel (parallel_for: cancellable, progress bar) into
/// outcomes[job] (resized to study_jobs); returns how many ran. `done`, if set, is called with
/// each job's index once its outcome is in place (from the worker threads: it must be
/// thread-safe, e.g. StudyJournal::append). With options.lanes other than 1, when no swept or
/// drawn key moves the trajectory or the step plan, the jobs run in lanes of that width
/// (sim/lanes.hpp) where they can, the others one at a time: the same outcomes, bit for bit.
std::size_t run_study(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                      std::vector<StudyOutcome>& outcomes, const BatchOptions& options = {},
                      const std::function<void(std::size_t)>& done = {});

/// The jobs of shard `index` of `count`: job mod count == index, minus those already done.
std::vector<std::size_t> study_shard(const StudyPlan& plan, std::size_t index, std::size_t count,
                                     const std::vector<StudyOutcome>& done);

/// CSV: a header line (job, the dimensions' keys, [run and the drawn keys], status, the
/// metrics, message) and one line per job that ran, in job order. Full round-trip precision.
std::string study_csv(const StudyPlan& plan, const std::vector<StudyOutcome>& outcomes);
/// study_csv's header line and the line of one job that ran (without their newline).
std::string study_csv_header(const StudyPlan& plan);
std::string study_csv_row(const StudyPlan& plan, std::size_t job, const StudyOutcome& outcome);
/// Reads study_csv rows lines[first..] into outcomes[job] (ran = true), checking each row's job
/// fields against the plan; `what` names the file in messages (line numbers from 1). Throws
/// InputError for a row of another study.
void read_study_csv_rows(const StudyPlan& plan, const std::vector<std::string>& lines,
                         std::size_t first, const std::string& what,
                         std::vector<StudyOutcome>& outcomes);

/// JSON (schema `schema`): the study's description and "results", one row per job that ran.
nlohmann::json study_json(const StudyPlan& plan, const std::vector<StudyOutcome>& outcomes,
                          const char* schema);

/// The outcomes a results file (CSV or JSON, as study_csv / study_json write them) holds for
/// this plan, into outcomes[job] (ran = true). Throws InputError if the file is of another
/// study (other columns, another scenario, a row whose values are not its job's).
void read_study_results(const StudyPlan& plan, const std::filesystem::path& path,
                        std::vector<StudyOutcome>& outcomes);

/// Joins results files (shards, a resumed file) of one study into the file one process would
/// write: the same header, the rows by job, each once. Throws InputError for files of different
/// studies or two different rows of one job. `missing` receives the jobs absent (JSON, which
/// knows the count; CSV up to its last row).
std::string merge_study_files(const std::vector<std::filesystem::path>& paths,
                              std::vector<std::size_t>* missing = nullptr);

/// Summary of a list of runs (a Monte Carlo study's, a compared law's): "runs", "ok", the shares
/// of the runs that "stopped" on a safety status and that were "invalid" (status "invalid" or
/// "error"; both null without runs), and "metrics": per metric names[i], over the runs that
/// ended ok, "n", "mean", "sd" (n - 1; 0 for one value), "p5", "p50", "p95" (linear between
/// order statistics), "min" and "max" (null without values). statuses[r] is run r's status,
/// values[r] its metrics in the order of names (read only when the run is ok).
nlohmann::json summarize_runs(const std::vector<std::string>& statuses,
                              const std::vector<std::vector<double>>& values,
                              const std::vector<std::string>& names);

/// Spearman's rank correlation of the pairs (x[i], y[i]): Pearson's correlation of their ranks,
/// ties at their mean rank. NaN for fewer than three pairs or a side whose values are all equal.
double rank_correlation(const std::vector<double>& x, const std::vector<double>& y);

/// The rank correlation of each metric with each drawn key over the runs that ended ok:
/// {names[i]: {keys[k]: rho, or null where undefined}}. statuses and values as summarize_runs;
/// draws[r] run r's drawn values in the order of keys.
nlohmann::json rank_correlation_table(const std::vector<std::string>& statuses,
                                      const std::vector<std::vector<double>>& values,
                                      const std::vector<std::string>& names,
                                      const std::vector<std::vector<double>>& draws,
                                      const std::vector<std::string>& keys);

/// Summary of the rows of a study (JSON rows as study_json writes them): summarize_runs of
/// their statuses and study_metric_names, with "spec" and "meeting_spec": per metric the count,
/// mean, standard deviation (n - 1), 5/50/95th percentiles (linear between order statistics) over
/// the runs that ended ok; the shares of runs that meet `spec` (ok and max error after settle <
/// spec; null without a spec), that stopped on a safety status, and that were invalid, with
/// "invalid_by_key": the share of the runs whose draw was invalid, by the drawn key its message
/// names first ("other" when none; {} without invalid draws): invalid draws are in no statistic.
/// Rows with draws (a Monte Carlo study's) add "rank_correlation" (rank_correlation_table of the
/// metrics against the keys of the first row's draws).
nlohmann::json summarize_study_rows(const nlohmann::json& rows, std::optional<double> spec);

/// The metrics a study writes per row, in column order: position_rsme, velocity_rsme,
/// max_position_error_after_settle, peak_force (the max over the actuators), saturated_fraction,
/// peak_requested_force (over every evaluation, the max over the actuators), then per actuator
/// x, y, z its sizing figures over the run as "<axis>.<figure>" (the first eight of
/// sizing_names, json.hpp; the per-period works are simulate's and compare's only). A CSV
/// column has the name itself; a JSON row holds "<axis>.<figure>" as
/// "actuators": {"<axis>": {"<figure>": ...}} (study_row_value).
const std::vector<std::string>& study_metric_names();

/// The value of a study_metric_names() entry in a JSON row (nested under "actuators" for an
/// actuator's figure); the const form throws nlohmann's out_of_range when absent.
nlohmann::json& study_row_value(nlohmann::json& row, const std::string& name);
const nlohmann::json& study_row_value(const nlohmann::json& row, const std::string& name);

}  // namespace cpmsim
