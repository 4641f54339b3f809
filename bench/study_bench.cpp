// Studies at scale: the cost of reading a scenario with overrides (done once per job), and the
// throughput of sweep/montecarlo jobs on 1 and 2 threads in one process, so that the speed-up is
// a ratio of one run. build/bench/cpmsim_bench --benchmark_filter='Study|ParseScenario'
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/retime.hpp"
#include "cpmsim/study/stability.hpp"
#include "cpmsim/study/study.hpp"

namespace {

std::string read(const char* name) {
  std::ifstream in(std::string(CPMSIM_SOURCE_DIR) + "/scenarios/" + name);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One job's reading: the paper's scenario with a drawn payload, validated as a file is, with
// (arg 1) and without (arg 0) the trajectory's reachability at every step time; a study whose
// keys cannot change it (StudyPlan::check_reachability_per_job false) reads its jobs without.
void BM_ParseScenarioWithOverride(benchmark::State& state) {
  const std::string text = read("paper_circle.toml");
  const std::vector<cpmsim::Override> o = {cpmsim::parse_override("robot.m4=1.3")};
  cpmsim::ScenarioChecks checks;
  checks.uncertainty = false;
  checks.reachability = state.range(0) != 0;
  for (auto _ : state) {
    cpmsim::Scenario sc = cpmsim::parse_scenario(text, "paper_circle.toml", o, checks);
    benchmark::DoNotOptimize(sc.robot.m4);
  }
}
BENCHMARK(BM_ParseScenarioWithOverride)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// The cost of validating a scenario (parse_scenario, the trajectory's reachability included):
// the paper's scenario (arg 0, 40001 points of a circle) against the worst plans the limits
// allow (check_trajectory's budget: 200000 points, fewer for heavier trajectories and a plant of
// other lengths), the ratios that the fuzzer bounds by 25 and test/sim/robustness_test.cpp by
// counting points.
void BM_ValidateScenario(benchmark::State& state) {
  static const char* const kPlans[] = {
      "",
      "[trajectory]\nduration = 400\n",
      "[trajectory]\nduration = 400\n[plant]\nL1 = 0.49\n",
      "[trajectory]\nduration = 400\n[uncertainty]\n\"trajectory.radius\" = {uniform = [0.1, 0.2]}\n"
      "\"plant.L1\" = {uniform = [0.49, 0.51]}\n\"robot.m4\" = {uniform = [0.2, 0.4]}\n",
      // 20 harmonics over 100 s (built as in robustness_test's FourierOf).
      nullptr,
  };
  std::string text;
  if (kPlans[state.range(0)] != nullptr) {
    text = kPlans[state.range(0)];
  } else {
    std::string a = "[", b = "[";
    for (int i = 0; i < 3; ++i) {
      a += i ? ", [" : "[";
      b += i ? ", [" : "[";
      for (int l = 0; l < 20; ++l) {
        a += (l ? ", " : "") + std::string(l < 19 ? "0.0005" : "-0.0095");
        b += l ? ", 0" : "0";
      }
      a += "]";
      b += "]";
    }
    text = "[trajectory]\ntype = \"fourier\"\ncenter = [0.45, 0.42, 0.35]\nbase_frequency = 0.01\n"
           "a = " + a + "]\nb = " + b + "]\n[plant]\nL1 = 0.49\n";
  }
  for (auto _ : state) {
    cpmsim::Scenario sc = cpmsim::parse_scenario(text, "plan.toml");
    benchmark::DoNotOptimize(sc.robot.m4);
  }
}
BENCHMARK(BM_ValidateScenario)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// Monte Carlo jobs of scenarios/montecarlo_payload.toml (4 s runs of the paper's circle, payload
// and slider masses drawn): 16 jobs an iteration, on 1 and 2 threads.
void BM_StudyMonteCarlo(benchmark::State& state) {
  const cpmsim::StudyPlan plan =
      cpmsim::plan_study(read("montecarlo_payload.toml"), "montecarlo_payload.toml", {}, {}, 16, 1);
  std::vector<std::size_t> jobs(16);
  for (std::size_t k = 0; k < jobs.size(); ++k) jobs[k] = k;
  cpmsim::BatchOptions opt;
  opt.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    std::vector<cpmsim::StudyOutcome> out;
    cpmsim::run_study(plan, jobs, out, opt);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(jobs.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StudyMonteCarlo)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The figure: 1000 Monte Carlo runs of the paper's scenario with a payload spread, on
// 2 threads (one iteration).
void BM_StudyMonteCarlo1000(benchmark::State& state) {
  const cpmsim::StudyPlan plan = cpmsim::plan_study(read("montecarlo_payload.toml"),
                                                    "montecarlo_payload.toml", {}, {}, 1000, 1);
  std::vector<std::size_t> jobs(1000);
  for (std::size_t k = 0; k < jobs.size(); ++k) jobs[k] = k;
  cpmsim::BatchOptions opt;
  opt.threads = 2;
  for (auto _ : state) {
    std::vector<cpmsim::StudyOutcome> out;
    cpmsim::run_study(plan, jobs, out, opt);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["runs_per_s"] = benchmark::Counter(1000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StudyMonteCarlo1000)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

// The frozen-time stability analysis (cpmsim stability) at its default 50 points, margins
// included: the paper's scenario (arg 0: continuous computed torque, its delay margin from the
// held loop's return ratio) and the pick-and-place loop (arg 1: 1 kHz sampled, 2 ms lag,
// difference velocity, the margins by bisection on exact maps).
void BM_Stability(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "paper_circle.toml" : "pick_and_place.toml";
  const cpmsim::Scenario sc = cpmsim::parse_scenario(read(name), name);
  for (auto _ : state) {
    const cpmsim::StabilityReport r = cpmsim::analyze_stability(sc);
    benchmark::DoNotOptimize(r.gain_margin);
  }
}
BENCHMARK(BM_Stability)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// `retime` of the paper's circle on 200 grid cells (the target: under 20 ms), without
// (arg 0) and with (arg 1) Stribeck friction on the sliders, whose fixed point repeats the
// solution: the whole command's work, the check at 10 points a cell and the uniform scaling
// (inverse dynamics at every RK4 step of the original run) included.
void BM_Retime(benchmark::State& state) {
  cpmsim::Scenario sc = cpmsim::parse_scenario(read("paper_circle.toml"), "paper_circle.toml");
  if (state.range(0) == 1) {
    sc.plant.friction.coulomb = Eigen::Vector3d(3.0, 3.0, 4.0);
    sc.plant.friction.breakaway = Eigen::Vector3d(4.0, 4.0, 5.0);
    sc.plant.friction.viscous = Eigen::Vector3d(10.0, 10.0, 12.0);
  }
  for (auto _ : state) {
    const cpmsim::RetimeResult r = cpmsim::retime(sc, cpmsim::RetimeOptions{});
    benchmark::DoNotOptimize(r.optimal_duration);
  }
}
BENCHMARK(BM_Retime)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();
