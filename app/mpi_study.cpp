#include "mpi_study.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef CPMSIM_WITH_MPI
#include <mpi.h>

#include <algorithm>
#include <cstddef>
#include <iterator>

#include <nlohmann/json.hpp>

#include "cpmsim/io/json.hpp"
#endif

namespace cpmsim::cli {

#ifndef CPMSIM_WITH_MPI

void mpi_start(int&, char**&, bool) {}
void mpi_stop() {}
void mpi_abort_on_error(int) {}
int mpi_size() { return 1; }
int mpi_rank() { return 0; }
std::size_t run_study_mpi(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                          std::vector<StudyOutcome>& outcomes, const BatchOptions& options,
                          const std::function<void(std::size_t)>& done) {
  return run_study(plan, jobs, outcomes, options, done);
}

#else

namespace {

bool g_started = false;
int g_size = 1;
int g_rank = 0;

constexpr int kTag = 7;
// The unit handed out is a chunk: `width` consecutive entries of the job list (the lane width,
// the same on every rank: run_study runs a chunk as one group of lanes). Messages to rank 0:
// "R" (a request for a chunk) or "D" followed by "<job>\n<outcome as JSON>\n" for each job of
// a finished chunk that ran (also a request for the next chunk), "F" (done: every answer
// received). Answers from rank 0: the chunk index as a long long, -1 for none left.

std::string encode(std::size_t job, const StudyOutcome& o) {
  // Every sizing figure of each actuator (ActuatorSizing, sizing_names' order).
  nlohmann::json a = nlohmann::json::array();
  for (const ActuatorSizing& s : o.metrics.actuators) {
    for (std::size_t k = 0; k < sizing_names().size(); ++k) a.push_back(sizing_value(s, k));
  }
  nlohmann::json j = {{"status", o.status},
                      {"a", a},
                      {"periods", {o.metrics.period, o.metrics.periods}},
                      {"health", o.health},
                      {"message", o.message},
                      {"m", {o.metrics.position_rsme, o.metrics.velocity_rsme,
                             o.metrics.max_position_error_after_settle, o.metrics.peak_force,
                             o.metrics.saturated_fraction, o.peak_requested_force,
                             o.metrics.saturated_fraction_after_settle,
                             o.metrics.force_step_after_settle}},
                      {"samples", {o.metrics.samples, o.metrics.samples_after_settle}}};
  // dump() escapes control characters in strings: the JSON is one line.
  return std::to_string(job) + "\n" + j.dump() + "\n";
}

// One job's outcome from `msg` at `pos` (encode's two lines); advances pos past them.
std::size_t decode(const std::string& msg, std::size_t& pos, StudyOutcome& o) {
  const std::size_t nl = msg.find('\n', pos);
  const std::size_t end = msg.find('\n', nl + 1);
  const std::size_t job = std::stoull(msg.substr(pos, nl - pos));
  const nlohmann::json j = nlohmann::json::parse(msg.substr(nl + 1, end - nl - 1));
  pos = end + 1;
  o.ran = true;
  o.status = j["status"];
  o.health = j["health"];
  o.message = j["message"];
  const auto& m = j["m"];
  o.metrics.position_rsme = m[0];
  o.metrics.velocity_rsme = m[1];
  o.metrics.max_position_error_after_settle = m[2];
  o.metrics.peak_force = m[3];
  o.metrics.saturated_fraction = m[4];
  o.peak_requested_force = m[5];
  o.metrics.saturated_fraction_after_settle = m[6];
  o.metrics.force_step_after_settle = m[7];
  const auto& a = j["a"];
  for (std::size_t i = 0; i < 3; ++i) {
    ActuatorSizing& s = o.metrics.actuators[i];
    double* fields[] = {&s.peak_force,    &s.rms_force,  &s.peak_requested_force,
                        &s.rms_requested_force, &s.peak_speed, &s.peak_power,
                        &s.positive_work, &s.net_work,   &s.positive_work_per_period,
                        &s.net_work_per_period};
    for (std::size_t k = 0; k < std::size(fields); ++k) *fields[k] = a[i * std::size(fields) + k];
  }
  o.metrics.period = j["periods"][0];
  o.metrics.periods = j["periods"][1];
  o.metrics.samples = j["samples"][0];
  o.metrics.samples_after_settle = j["samples"][1];
  return job;
}

void send_text(const std::string& s) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, 0, kTag, MPI_COMM_WORLD);
}

}  // namespace

void mpi_start(int& argc, char**& argv, bool wanted) {
  // Only under a launcher: a plain run never initialises MPI (a singleton MPI_Init is slow).
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr ||
                        std::getenv("PMI_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
  if (!wanted || !launched) return;
  MPI_Init(&argc, &argv);
  g_started = true;
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
}

void mpi_stop() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

void mpi_abort_on_error(int code) {
  if (!g_started || g_size <= 1) return;
  // The other ranks may be waiting for this one (in the job list's broadcast, for a chunk or a
  // result): MPI_Finalize would wait for them in turn. The error is printed already.
  std::fflush(stdout);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, code);
}

int mpi_size() { return g_size; }
int mpi_rank() { return g_rank; }

std::size_t run_study_mpi(const StudyPlan& plan, const std::vector<std::size_t>& rank_jobs,
                          std::vector<StudyOutcome>& outcomes, const BatchOptions& options,
                          const std::function<void(std::size_t)>& done) {
  outcomes.resize(study_jobs(plan));
  // The job list is rank 0's (only it reads what a resumed study has done): chunk c means the
  // same jobs on every rank.
  unsigned long long count = rank_jobs.size();
  MPI_Bcast(&count, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  std::vector<unsigned long long> list(rank_jobs.begin(), rank_jobs.end());
  list.resize(static_cast<std::size_t>(count));
  MPI_Bcast(list.data(), static_cast<int>(count), MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  const std::vector<std::size_t> jobs(list.begin(), list.end());
  // Each rank runs a chunk on one thread, as one group of lanes (the ranks are the parallelism).
  const std::size_t width = static_cast<std::size_t>(study_lane_width(plan, options));
  BatchOptions chunk_options = options;
  chunk_options.threads = 1;
  chunk_options.progress = false;
  chunk_options.overall = nullptr;
  chunk_options.job_label = nullptr;
  const std::size_t chunks = (jobs.size() + width - 1) / width;
  const auto cancelled = [&] { return options.cancel != nullptr && options.cancel->load(); };
  // Runs chunk c; calls each_ran with every job of it that ran (all but after a cancellation).
  std::vector<std::size_t> chunk_jobs;
  const auto run_chunk = [&](std::size_t c, const auto& each_ran) {
    const std::size_t first = c * width;
    chunk_jobs.assign(jobs.begin() + static_cast<std::ptrdiff_t>(first),
                      jobs.begin() + static_cast<std::ptrdiff_t>(std::min(first + width, jobs.size())));
    run_study(plan, chunk_jobs, outcomes, chunk_options, {});
    for (const std::size_t job : chunk_jobs) {
      if (outcomes[job].ran) each_ran(job);
    }
  };
  std::size_t ran = 0;
  if (g_rank != 0) {
    // Two requests in flight: the next chunk is on its way while this one runs.
    int outstanding = 2;
    send_text("R");
    send_text("R");
    std::string msg;
    while (outstanding > 0) {
      long long chunk = -1;
      MPI_Recv(&chunk, 1, MPI_LONG_LONG, 0, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      --outstanding;
      // Rank 0 answers -1 to every request once none are left. After a cancellation (mpirun
      // sends SIGTERM to every rank) no chunk starts and no more are asked for: rank 0's
      // output says which jobs did not run.
      if (chunk < 0 || cancelled()) continue;
      msg = "D";
      run_chunk(static_cast<std::size_t>(chunk), [&](std::size_t job) {
        msg += encode(job, outcomes[job]);
        ++ran;
      });
      send_text(msg);
      ++outstanding;
    }
    send_text("F");
  } else {
    std::size_t next = 0;  // the next chunk to hand out
    int workers_left = g_size - 1;
    std::string buf;
    const auto finished = [&](std::size_t job) {
      if (done) done(job);
      ++ran;
    };
    const auto serve = [&](bool block) {
      for (;;) {
        int flag = 0;
        MPI_Status st;
        if (block) {
          MPI_Probe(MPI_ANY_SOURCE, kTag, MPI_COMM_WORLD, &st);
          flag = 1;
        } else {
          // Asked twice: OpenMPI's MPI_Iprobe looks for a match before it makes progress, so a
          // message that arrived during a job is seen only by a second call. With one call rank
          // 0 answered a job late about one time in two: over 400 jobs of the paper's circle on
          // 2 ranks, the worker waited 75 times for a whole job (0.3-0.6 s in MPI_Recv) and ran
          // 160 jobs to rank 0's 240; with two calls it waits 0.01 s in all.
          MPI_Iprobe(MPI_ANY_SOURCE, kTag, MPI_COMM_WORLD, &flag, &st);
          if (flag == 0) MPI_Iprobe(MPI_ANY_SOURCE, kTag, MPI_COMM_WORLD, &flag, &st);
        }
        if (flag == 0) return;
        int count = 0;
        MPI_Get_count(&st, MPI_CHAR, &count);
        buf.assign(static_cast<std::size_t>(count), '\0');
        MPI_Recv(buf.data(), count, MPI_CHAR, st.MPI_SOURCE, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (buf == "F") {
          --workers_left;
        } else {
          for (std::size_t pos = 1; buf[0] == 'D' && pos < buf.size();) {
            StudyOutcome o;
            const std::size_t job = decode(buf, pos, o);
            outcomes[job] = std::move(o);
            finished(job);
          }
          if (cancelled()) next = chunks;  // hand out nothing more
          long long answer = next < chunks ? static_cast<long long>(next++) : -1;
          MPI_Send(&answer, 1, MPI_LONG_LONG, st.MPI_SOURCE, kTag, MPI_COMM_WORLD);
        }
        if (block) return;
      }
    };
    for (;;) {
      serve(false);
      if (cancelled()) next = chunks;
      if (next < chunks) {
        run_chunk(next++, finished);
      } else if (workers_left > 0) {
        serve(true);
      } else {
        break;
      }
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return ran;
}

#endif

}  // namespace cpmsim::cli
