#include "mpi_study.hpp"

#include <cstdlib>
#include <string>

#ifdef CPMSIM_WITH_MPI
#include <mpi.h>

#include <iterator>

#include <nlohmann/json.hpp>

#include "cpmsim/io/json.hpp"
#endif

namespace cpmsim::cli {

#ifndef CPMSIM_WITH_MPI

void mpi_start(int&, char**&, bool) {}
void mpi_stop() {}
int mpi_size() { return 1; }
int mpi_rank() { return 0; }
std::size_t run_study_mpi(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                          std::vector<StudyOutcome>& outcomes,
                          const std::function<void(std::size_t)>& done) {
  return run_study(plan, jobs, outcomes, {}, done);
}

#else

namespace {

bool g_started = false;
int g_size = 1;
int g_rank = 0;

constexpr int kTag = 7;
// Messages to rank 0: "R" (a request for a job) or "D<job>\n<outcome as JSON>" (a finished job,
// which is also a request for the next), "F" (done: every answer received). Answers from rank
// 0: the job index as a long long, -1 for none left.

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
  return "D" + std::to_string(job) + "\n" + j.dump();
}

std::size_t decode(const std::string& msg, StudyOutcome& o) {
  const std::size_t nl = msg.find('\n');
  const std::size_t job = std::stoull(msg.substr(1, nl - 1));
  const nlohmann::json j = nlohmann::json::parse(msg.substr(nl + 1));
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

int mpi_size() { return g_size; }
int mpi_rank() { return g_rank; }

std::size_t run_study_mpi(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                          std::vector<StudyOutcome>& outcomes,
                          const std::function<void(std::size_t)>& done) {
  outcomes.resize(study_jobs(plan));
  std::size_t ran = 0;
  if (g_rank != 0) {
    // Two requests in flight: the next job is on its way while this one runs.
    int outstanding = 2;
    send_text("R");
    send_text("R");
    bool finished = false;
    while (outstanding > 0) {
      long long job = -1;
      MPI_Recv(&job, 1, MPI_LONG_LONG, 0, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      --outstanding;
      if (job < 0) {
        finished = true;
        continue;
      }
      if (finished) continue;  // cannot happen: rank 0 answers -1 only once none are left
      const StudyOutcome o = run_study_job(plan, jobs[static_cast<std::size_t>(job)]);
      send_text(encode(jobs[static_cast<std::size_t>(job)], o));
      ++outstanding;
      ++ran;
    }
    send_text("F");
  } else {
    std::size_t next = 0;
    int workers_left = g_size - 1;
    std::string buf;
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
          if (buf[0] == 'D') {
            StudyOutcome o;
            const std::size_t job = decode(buf, o);
            outcomes[job] = o;
            if (done) done(job);
            ++ran;
          }
          long long answer = next < jobs.size() ? static_cast<long long>(next++) : -1;
          MPI_Send(&answer, 1, MPI_LONG_LONG, st.MPI_SOURCE, kTag, MPI_COMM_WORLD);
        }
        if (block) return;
      }
    };
    for (;;) {
      serve(false);
      if (next < jobs.size()) {
        const std::size_t job = jobs[next++];
        outcomes[job] = run_study_job(plan, job);
        if (done) done(job);
        ++ran;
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
