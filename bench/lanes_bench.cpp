// The lane engine (sim/lanes.hpp) against the scalar Simulator, in one process so that the
// ratios are measured in one run, on one thread:
//   - the paper's 4 s run (scenarios/montecarlo_payload.toml as it stands: PD + gravity on the
//     circle, its plant's slider friction at the base values) 8 times: 8 scalar runs
//     (BM_Paper8Scalar) against 8 identical copies in lanes of width 1, 4 and 8
//     (BM_Paper8Lanes/W);
//   - 64 Monte Carlo draws of the same scenario (tool and slider masses, Coulomb and viscous
//     friction), their jobs read once beforehand: one scalar run each (BM_MonteCarloScalar)
//     against the lanes (BM_MonteCarloLanes/W);
//   - 32 Monte Carlo draws of scenarios/compare_montecarlo.toml (computed torque on the 10 s
//     circle, 1 kHz control, 1 um encoders, velocity by difference: the law's own terms at the
//     sensed state; plant masses and friction drawn): BM_MonteCarloSensorsScalar against
//     BM_MonteCarloSensorsLanes/W;
//   - 32 Monte Carlo draws of scenarios/sliding_mode_payload.toml and adaptive_payload.toml
//     (1 kHz control, 4 s of the circle; plant masses and friction drawn by the [uncertainty]
//     below): BM_MonteCarloSlidingModeScalar against BM_MonteCarloSlidingModeLanes/W, and
//     BM_MonteCarloAdaptiveScalar against BM_MonteCarloAdaptiveLanes/W.
// Both sides keep what a study keeps of a run (Recording::metrics: the metrics accumulated as
// it runs, no trace); BM_Paper8ScalarTrace and BM_Paper8LanesTrace/W keep every sample, as
// `cpmsim simulate` does, for the trace's cost.
// A width this CPU cannot run is reported as skipped. Run with:
//   build/bench/cpmsim_bench --benchmark_filter='Paper8|MonteCarlo' --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <filesystem>

#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/lanes.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/study.hpp"

namespace {

const std::filesystem::path kScenario =
    std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios" / "montecarlo_payload.toml";

const cpmsim::BatchJob& paper_job() {
  static const cpmsim::BatchJob job = cpmsim::job_from_scenario(cpmsim::load_scenario(kScenario));
  return job;
}

const std::filesystem::path kSensorScenario =
    std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios" / "compare_montecarlo.toml";

// The study's jobs of `runs` Monte Carlo draws of a scenario (with `extra` text, overrides),
// read once.
std::vector<cpmsim::BatchJob> draws_of(const std::filesystem::path& scenario, std::size_t runs,
                                       const std::string& extra = "",
                                       const std::vector<cpmsim::Override>& overrides = {}) {
  const cpmsim::StudyPlan plan = cpmsim::plan_study(cpmsim::read_scenario_text(scenario) + extra,
                                                    scenario.string(), overrides, {}, runs, 1);
  std::vector<cpmsim::BatchJob> out;
  for (std::size_t j = 0; j < cpmsim::study_jobs(plan); ++j) {
    cpmsim::ScenarioChecks checks;
    checks.uncertainty = false;
    checks.reachability = plan.check_reachability_per_job;
    out.push_back(cpmsim::job_from_scenario(cpmsim::parse_scenario(
        plan.text, plan.source, cpmsim::study_job_overrides(plan, j), checks)));
  }
  return out;
}

const std::vector<cpmsim::BatchJob>& draws() {
  static const std::vector<cpmsim::BatchJob> jobs = draws_of(kScenario, 64);
  return jobs;
}

const std::vector<cpmsim::BatchJob>& sensor_draws() {
  static const std::vector<cpmsim::BatchJob> jobs = draws_of(kSensorScenario, 32);
  return jobs;
}

// The draws of the laws of Slotine and Li: the plant's masses and friction.
std::vector<cpmsim::BatchJob> slotine_li_draws(const char* scenario) {
  return draws_of(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios" / scenario, 32,
                  "\n[uncertainty]\n"
                  "\"plant.m4\" = {truncated_normal = [1.3, 0.4, 0.3, 2.5]}\n"
                  "\"plant.m3\" = {uniform = [0.15, 0.25]}\n"
                  "\"plant.friction.coulomb\" = {uniform = [0, 5]}\n"
                  "\"plant.friction.viscous\" = {uniform = [0, 15]}\n",
                  {cpmsim::make_override("trajectory.duration", "4.0", "bench")});
}

const std::vector<cpmsim::BatchJob>& sliding_mode_draws() {
  static const std::vector<cpmsim::BatchJob> jobs = slotine_li_draws("sliding_mode_payload.toml");
  return jobs;
}

const std::vector<cpmsim::BatchJob>& adaptive_draws() {
  static const std::vector<cpmsim::BatchJob> jobs = slotine_li_draws("adaptive_payload.toml");
  return jobs;
}

void run_scalar(benchmark::State& state, const std::vector<cpmsim::BatchJob>& jobs,
                cpmsim::Recording recording = cpmsim::Recording::metrics) {
  for (auto _ : state) {
    for (const cpmsim::BatchJob& j : jobs) {
      cpmsim::SimulationResult r = cpmsim::simulate(j, recording);
      benchmark::DoNotOptimize(r.metrics.position_rsme);
    }
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(jobs.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void run_lanes(benchmark::State& state, const std::vector<cpmsim::BatchJob>& jobs,
               cpmsim::Recording recording = cpmsim::Recording::metrics) {
  const int width = static_cast<int>(state.range(0));
  if (!cpmsim::lane_width_supported(width)) {
    state.SkipWithError("this CPU cannot run the width");
    return;
  }
  std::vector<cpmsim::LaneRun> runs;
  for (const cpmsim::BatchJob& j : jobs) runs.push_back(cpmsim::lane_run_from(j));
  for (auto _ : state) {
    std::vector<cpmsim::SimulationResult> r =
        cpmsim::simulate_lanes(jobs.front().trajectory, jobs.front().options, runs, width,
                               recording);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(jobs.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Paper8Scalar(benchmark::State& state) {
  run_scalar(state, std::vector<cpmsim::BatchJob>(8, paper_job()));
}
BENCHMARK(BM_Paper8Scalar)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_Paper8Lanes(benchmark::State& state) {
  run_lanes(state, std::vector<cpmsim::BatchJob>(8, paper_job()));
}
BENCHMARK(BM_Paper8Lanes)
    ->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_Paper8ScalarTrace(benchmark::State& state) {
  run_scalar(state, std::vector<cpmsim::BatchJob>(8, paper_job()), cpmsim::Recording::trace);
}
BENCHMARK(BM_Paper8ScalarTrace)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_Paper8LanesTrace(benchmark::State& state) {
  run_lanes(state, std::vector<cpmsim::BatchJob>(8, paper_job()), cpmsim::Recording::trace);
}
BENCHMARK(BM_Paper8LanesTrace)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_MonteCarloScalar(benchmark::State& state) { run_scalar(state, draws()); }
BENCHMARK(BM_MonteCarloScalar)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloLanes(benchmark::State& state) { run_lanes(state, draws()); }
BENCHMARK(BM_MonteCarloLanes)
    ->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloSensorsScalar(benchmark::State& state) { run_scalar(state, sensor_draws()); }
BENCHMARK(BM_MonteCarloSensorsScalar)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloSensorsLanes(benchmark::State& state) { run_lanes(state, sensor_draws()); }
BENCHMARK(BM_MonteCarloSensorsLanes)
    ->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloSlidingModeScalar(benchmark::State& state) {
  run_scalar(state, sliding_mode_draws());
}
BENCHMARK(BM_MonteCarloSlidingModeScalar)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloSlidingModeLanes(benchmark::State& state) {
  run_lanes(state, sliding_mode_draws());
}
BENCHMARK(BM_MonteCarloSlidingModeLanes)
    ->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloAdaptiveScalar(benchmark::State& state) { run_scalar(state, adaptive_draws()); }
BENCHMARK(BM_MonteCarloAdaptiveScalar)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_MonteCarloAdaptiveLanes(benchmark::State& state) { run_lanes(state, adaptive_draws()); }
BENCHMARK(BM_MonteCarloAdaptiveLanes)
    ->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
