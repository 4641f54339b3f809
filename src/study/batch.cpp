#include "cpmsim/study/batch.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

namespace cpmsim {

namespace {

// A one-line progress bar with an estimate of the time left, drawn on stderr at most ten times
// a second, and only when stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar(std::size_t total, bool wanted)
      : total_(total), enabled_(wanted && total > 0 && isatty(fileno(stderr)) != 0),
        start_(std::chrono::steady_clock::now()) {}

  void advance() {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    const auto now = std::chrono::steady_clock::now();
    if (done_ < total_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    const int width = 30;
    const int filled = static_cast<int>(width * done_ / total_);
    std::fprintf(stderr, "\r  [%.*s%.*s] %3d%%  %zu/%zu  %.1f s left ", filled,
                 "##############################", width - filled,
                 "..............................", static_cast<int>(100 * done_ / total_), done_,
                 total_, left);
    if (done_ == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

  void finish() {
    if (enabled_ && done_ < total_) {
      std::fprintf(stderr, "\n");
      std::fflush(stderr);
    }
  }

 private:
  std::size_t total_;
  bool enabled_;
  std::size_t done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
  std::mutex mutex_;
};

}  // namespace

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

SimulationResult simulate(const BatchJob& job) {
  const Model model(job.robot);
  if (job.plant.kind == PlantKind::analytic && !job.plant.robot && !job.plant.friction.any()) {
    // The same model on both sides: the simulator owns the plant and the controller.
    return simulate(model, job.trajectory, job.controller, job.options, job.actuators);
  }
  const std::unique_ptr<Plant> plant = make_plant(
      job.plant, model, job.options.start_position(job.trajectory), job.options, job.actuators);
  Controller law(model, job.controller);
  return simulate(*plant, law, job.trajectory, job.options, job.actuators);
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
  ProgressBar bar(n, options.progress);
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
        job(i);
        ran.fetch_add(1);
        bar.advance();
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
  bar.finish();
  if (error) std::rethrow_exception(error);
  return ran.load();
}

std::vector<BatchOutcome> run_batch(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                                    bool keep_traces) {
  std::vector<BatchOutcome> out(jobs.size());
  parallel_for(
      jobs.size(),
      [&](std::size_t i) {
        SimulationResult r = simulate(jobs[i]);
        BatchOutcome& o = out[i];
        o.ran = true;
        o.status = r.status;
        o.metrics = r.metrics;
        o.controller_evaluations = r.controller_evaluations;
        o.saturated_evaluations = r.saturated_evaluations;
        o.peak_requested_force = r.peak_requested_force;
        if (keep_traces) o.trace = std::move(r.trace);
      },
      options);
  return out;
}

}  // namespace cpmsim
