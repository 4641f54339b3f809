// Throughput of a sweep as a user runs it: the whole `cpmsim sweep` command (process start,
// reading the plan, the runs, writing the CSV), on 1 and 2 threads of one process (arg 0 = 0)
// and on 1 and 2 MPI ranks under mpirun (arg 0 = 1), so that the 2-way / 1-way ratios of
// threads and of ranks come from one run of the suite. Each iteration is one command, timed from
// its spawn to its exit (manual time). Every configuration must write the bytes the first one
// wrote, or the benchmark stops with an error: a faster sweep that computes something else is
// no result.
//   build/bench/cpmsim_bench --benchmark_filter=BM_SweepCommand
// Also the whole `cpmsim montecarlo` of 1000 draws of scenarios/montecarlo_payload.toml on 2
// threads, in SIMD lanes (the default) and one run at a time (--lanes 1), writing the same bytes
// (BM_MonteCarloCommand).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

// arg 2: the number of runs, 800 of the paper's 4 s circle with the payload m4 swept (~15 s on
// one core of this machine), or 2: the cost of the command without its runs (process and MPI
// start, reading the plan, writing the file), measured in the same run, so that the scaling of
// the runs themselves can be told from that of the whole command.

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs argv with stdout and stderr to /dev/null; returns the exit status (-1: not started or
// killed by a signal).
int run_quietly(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void BM_SweepCommand(benchmark::State& state) {
  const bool mpi = state.range(0) != 0;
  const int ways = static_cast<int>(state.range(1));
  const int runs = static_cast<int>(state.range(2));
#ifndef CPMSIM_BENCH_MPIEXEC
  if (mpi) {
    state.SkipWithError("cpmsim was built without MPI (CPMSIM_WITH_MPI=OFF)");
    return;
  }
#endif
  // The CSV of the first configuration run, for each number of runs.
  static std::optional<std::string> first_bytes[2];
  std::optional<std::string>& first = first_bytes[runs > 2 ? 1 : 0];
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("cpmsim_bench_sweep_" + std::to_string(getpid()) + "_" +
                            std::to_string(state.range(0)) + std::to_string(ways) + "_" +
                            std::to_string(runs) + ".csv"))
                              .string();
  std::vector<std::string> cmd;
#ifdef CPMSIM_BENCH_MPIEXEC
  if (mpi) {
    cmd = {CPMSIM_BENCH_MPIEXEC, "--oversubscribe", "-np", std::to_string(ways)};
    if (geteuid() == 0) cmd.push_back("--allow-run-as-root");
  }
#endif
  const std::vector<std::string> sweep = {
      CPMSIM_BENCH_CLI, "sweep", std::string(CPMSIM_SOURCE_DIR) + "/scenarios/paper_circle.toml",
      "--range", "robot.m4=0.3:2.3:" + std::to_string(runs),
      "--threads", std::to_string(mpi ? 1 : ways), "--csv", csv};
  cmd.insert(cmd.end(), sweep.begin(), sweep.end());
  double seconds = 0.0;
  for (auto _ : state) {
    std::filesystem::remove(csv);
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_quietly(cmd);
    const auto t1 = std::chrono::steady_clock::now();
    if (code != 0) {
      state.SkipWithError(("the sweep exited with " + std::to_string(code)).c_str());
      break;
    }
    const std::string bytes = slurp(csv);
    if (!first) first = bytes;
    if (bytes.empty() || bytes != *first) {
      state.SkipWithError("the sweep wrote other bytes than the first configuration");
      break;
    }
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    seconds += s;
  }
  std::filesystem::remove(csv);
  // Runs per second of wall time (a rate counter would divide by this process's CPU time, which
  // is not the sweep's).
  if (seconds > 0.0) {
    state.counters["runs_per_s"] =
        static_cast<double>(runs) * static_cast<double>(state.iterations()) / seconds;
  }
}
BENCHMARK(BM_SweepCommand)
    ->ArgsProduct({{0, 1}, {1, 2}, {800, 2}})
    ->ArgNames({"mpi", "ways", "runs"})
    ->Unit(benchmark::kSecond)
    ->UseManualTime()
    ->Iterations(1)
    // More repetitions than the suite's 5: a one-way run on this shared machine moves by up to
    // 50% from one repetition to the next (12.4 to 18.8 s in one run), a two-way one by 10%.
    ->Repetitions(7);

// arg 0: the lane width (0: the widest this CPU runs, the default; 1: one run at a time).
void BM_MonteCarloCommand(benchmark::State& state) {
  const long lanes = state.range(0);
  static std::optional<std::string> first;
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("cpmsim_bench_montecarlo_" + std::to_string(getpid()) + "_" +
                            std::to_string(lanes) + ".csv"))
                              .string();
  const std::vector<std::string> cmd = {
      CPMSIM_BENCH_CLI, "montecarlo",
      std::string(CPMSIM_SOURCE_DIR) + "/scenarios/montecarlo_payload.toml", "--runs", "1000",
      "--threads", "2", "--lanes", std::to_string(lanes), "--csv", csv};
  double seconds = 0.0;
  for (auto _ : state) {
    std::filesystem::remove(csv);
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_quietly(cmd);
    const auto t1 = std::chrono::steady_clock::now();
    if (code != 0) {
      state.SkipWithError(("the montecarlo exited with " + std::to_string(code)).c_str());
      break;
    }
    const std::string bytes = slurp(csv);
    if (!first) first = bytes;
    if (bytes.empty() || bytes != *first) {
      state.SkipWithError("the montecarlo wrote other bytes than the first configuration");
      break;
    }
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    seconds += s;
  }
  std::filesystem::remove(csv);
  if (seconds > 0.0) {
    state.counters["runs_per_s"] = 1000.0 * static_cast<double>(state.iterations()) / seconds;
  }
}
BENCHMARK(BM_MonteCarloCommand)
    ->Arg(0)
    ->Arg(1)
    ->ArgNames({"lanes"})
    ->Unit(benchmark::kSecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
