#include "cpmsim/study/batch.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

namespace cpmsim {

BatchJob job_from_scenario(const Scenario& sc) {
  BatchJob j;
  j.robot = sc.robot;
  j.trajectory = sc.trajectory;
  j.controller = sc.controller;
  j.options = sc.simulation;
  j.actuators = sc.actuators;
  j.plant = sc.plant;
  return j;
}

SimulationResult simulate(const BatchJob& job, Recording recording) {
  const Model model(job.robot);
  if (job.plant.kind == PlantKind::analytic && !job.plant.robot && !job.plant.friction.any()) {
    // The same model on both sides: the simulator owns the plant and the controller.
    return simulate(model, job.trajectory, job.controller, job.options, job.actuators,
                    recording);
  }
  const std::unique_ptr<Plant> plant = make_plant(
      job.plant, model, job.options.start_position(job.trajectory), job.options.dt, job.actuators);
  const std::unique_ptr<ControlLaw> law = make_control_law(model, job.controller);
  return simulate(*plant, *law, job.trajectory, job.options, job.actuators, recording);
}

LaneRun lane_run_from(const BatchJob& job) {
  LaneRun run;
  run.plant = job.plant.robot_for(job.robot);
  run.friction = job.plant.friction;
  run.model = job.robot;
  run.controller = job.controller;
  run.actuators = job.actuators;
  return run;
}

std::string lanes_unsupported(const BatchJob& job) {
  if (job.plant.kind != PlantKind::analytic) {
    return std::string("plant.type = ") + plant_kind_name(job.plant.kind) +
           ": the lanes run the analytic plant";
  }
  return lanes_unsupported(lane_run_from(job), job.options);
}

unsigned batch_threads(const BatchOptions& options) {
  if (options.threads > 0) return options.threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? hw : 1;
}

std::size_t parallel_for(std::size_t n, const std::function<void(std::size_t)>& job,
                         const BatchOptions& options) {
  if (n == 0) return 0;
  const unsigned threads = static_cast<unsigned>(std::min<std::size_t>(batch_threads(options), n));
  // The command's bar, or one of this batch's own.
  Progress own(stderr);
  Progress* bar = options.overall;
  if (bar == nullptr && options.progress && own.enabled()) {
    own.begin(n);
    bar = &own;
  }
  const bool labels = bar != nullptr && bar->enabled() && options.job_label;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> ran{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::size_t error_index = n;

  const auto worker = [&] {
    for (;;) {
      if (failed.load() || (options.cancel != nullptr && options.cancel->load())) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        if (labels) bar->set_label(options.job_label(i));
        job(i);
        ran.fetch_add(1);
        if (bar != nullptr) bar->advance();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        failed.store(true);
      }
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  if (bar == &own) own.finish();
  if (error) std::rethrow_exception(error);
  return ran.load();
}

std::vector<BatchOutcome> run_batch(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                                    bool keep_traces) {
  std::vector<BatchOutcome> out(jobs.size());
  parallel_for(
      jobs.size(),
      [&](std::size_t i) {
        BatchOutcome& o = out[i];
        BatchMemo* memo = keep_traces ? nullptr : options.memo;
        if (memo != nullptr && memo->find(jobs[i], o)) {
          o.ran = true;
          return;
        }
        SimulationResult r =
            simulate(jobs[i], keep_traces ? Recording::trace : Recording::metrics);
        o.ran = true;
        o.status = r.status;
        o.metrics = r.metrics;
        o.controller_evaluations = r.controller_evaluations;
        o.saturated_evaluations = r.saturated_evaluations;
        o.peak_requested_force = r.peak_requested_force;
        if (keep_traces) o.trace = std::move(r.trace);
        if (memo != nullptr) memo->record(jobs[i], o);
      },
      options);
  return out;
}

}  // namespace cpmsim
