#pragma once
/// \file batch.hpp
/// A batch runner for studies of many simulations (gain grids, parameter variations,
/// postures): jobs spread over threads, results stored by job index so that they are identical,
/// bit for bit, whatever the thread count; cancellable; an optional progress bar on a terminal.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/sim/lanes.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/progress.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

class BatchMemo;  // below

struct BatchOptions {
  unsigned threads = 0;   ///< worker threads; 0 = one per hardware thread
  bool progress = false;  ///< draw a progress bar with the time left on stderr, if a terminal
  /// The whole command's bar (progress.hpp): each finished job advances it, and no bar of the
  /// batch's own is drawn. Not owned; nullptr: none.
  Progress* overall = nullptr;
  /// The label of job i on the overall bar, set as the job starts (only when the bar draws).
  std::function<std::string(std::size_t)> job_label;
  /// When it becomes true, no new job starts; running jobs finish.
  const std::atomic<bool>* cancel = nullptr;
  /// Runs a batch of lanes takes at once (sim/lanes.hpp), for the studies that use them
  /// (run_study): 1 one at a time (the scalar Simulator), 4 (AVX2) or 8 (AVX-512F); 0 the widest
  /// this machine runs. The results are the same bits whatever the width.
  int lanes = 1;
  /// A memo of runs (journal.hpp's RunJournal, for tune and postures): run_batch takes a job's
  /// outcome from it when it holds the job, and records there each job it runs. Not owned;
  /// nullptr: none.
  BatchMemo* memo = nullptr;
};

/// Number of threads options.threads resolves to (at least 1).
unsigned batch_threads(const BatchOptions& options);

/// Runs job(i) for every i in [0, n) on a pool of threads. Each job must write only its own
/// results (slot i). Returns how many jobs ran (fewer than n after a cancellation). An exception
/// thrown by a job stops the batch and is rethrown (the one of the lowest job index).
std::size_t parallel_for(std::size_t n, const std::function<void(std::size_t)>& job,
                         const BatchOptions& options = {});

/// One simulation of a batch: the paper's controller designed on `robot` (the controller's
/// model) driving the plant `plant` of the same robot, through the actuators.
struct BatchJob {
  RobotParams robot;
  Trajectory trajectory;
  ControllerParams controller;
  SimulationOptions options;
  ActuatorParams actuators;
  PlantSpec plant;
};

/// The job of a scenario as it stands (its robot, trajectory, controller, actuators, options and
/// plant).
BatchJob job_from_scenario(const Scenario& scenario);

/// Builds the job's plant and controller and runs the closed loop (throws InputError for an
/// invalid job, a plant that cannot be built or placed at the start); `recording`: what the
/// result keeps of the samples.
SimulationResult simulate(const BatchJob& job, Recording recording = Recording::trace);

/// The job in the lane engine's form (sim/lanes.hpp): the plant's robot (PlantSpec::robot_for),
/// its friction, the controller's model, the law and the actuators.
LaneRun lane_run_from(const BatchJob& job);
/// Why the job cannot run in lanes (empty: it can): a MuJoCo plant, or lanes_unsupported's
/// reasons for its run and options. Such a job runs by simulate(job).
std::string lanes_unsupported(const BatchJob& job);

/// What a batch keeps of a run: everything but the trace, unless asked for.
struct BatchOutcome {
  bool ran = false;  ///< false if the batch was cancelled before this job started
  SimulationStatus status;
  Metrics metrics;
  std::int64_t controller_evaluations = 0;
  std::int64_t saturated_evaluations = 0;
  double peak_requested_force = 0.0;  ///< [N], before saturation
  Trace trace;                        ///< empty unless keep_traces
};

/// Runs that finished before (a journal's): run_batch asks it before it runs a job, and tells it
/// each job it ran, from the worker threads (record must be thread-safe).
class BatchMemo {
 public:
  virtual ~BatchMemo() = default;
  /// The outcome of a run of `job` finished before, into `outcome`; false when there is none.
  virtual bool find(const BatchJob& job, BatchOutcome& outcome) const = 0;
  /// A run of `job` that just finished.
  virtual void record(const BatchJob& job, const BatchOutcome& outcome) = 0;
};

/// Runs the jobs, each by simulate(job) (InputError is rethrown); with options.memo, a job the
/// memo holds is not run again (unless keep_traces: the memo keeps no trace).
std::vector<BatchOutcome> run_batch(const std::vector<BatchJob>& jobs,
                                    const BatchOptions& options = {}, bool keep_traces = false);

}  // namespace cpmsim
