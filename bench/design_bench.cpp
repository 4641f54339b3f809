// The design questions' costs: the usable workspace of the paper's robot at 5 mm with its
// measures (cpmsim workspace --resolution 0.005) and at the design search's grid without them,
// and the design search itself on 1 and 2 threads, per evaluation, so that the time of a larger
// search (population x generations evaluations) can be predicted and the second core's gain read
// as a ratio of one run. build/bench/cpmsim_bench --benchmark_filter='Workspace|Design'
#include <benchmark/benchmark.h>

#include "cpmsim/study/design.hpp"
#include "cpmsim/io/paper.hpp"
#include "cpmsim/study/workspace.hpp"

namespace {

// arg 0: resolution in mm; arg 1: 1 with the measures at every usable point, 0 the volume alone
// (the design search's setting, with refine 2).
void BM_Workspace(benchmark::State& state) {
  const cpmsim::RobotParams robot;
  cpmsim::WorkspaceOptions o;
  o.resolution = 1e-3 * static_cast<double>(state.range(0));
  o.measures = state.range(1) != 0;
  o.refine = o.measures ? 3 : 2;
  o.keep_points = false;
  o.threads = 1;
  std::int64_t points = 0;
  for (auto _ : state) {
    const cpmsim::WorkspaceResult w = cpmsim::compute_workspace(robot, 120.0, o);
    points = w.grid_points;
    benchmark::DoNotOptimize(w.volume);
  }
  state.counters["grid_points"] = static_cast<double>(points);
}
BENCHMARK(BM_Workspace)->Args({5, 1})->Args({20, 1})->Args({40, 0})->Unit(benchmark::kMillisecond);

// The search of the example (L1 and L2 for the volume and the peak force of the paper's
// circle), population 16 over 2 generations: 49 evaluations; arg: threads.
void BM_DesignSearch(benchmark::State& state) {
  const cpmsim::Scenario sc = cpmsim::paper_scenario();
  cpmsim::DesignOptions o;
  o.vary = {cpmsim::parse_design_variable("robot.L1=0.35:0.65"),
            cpmsim::parse_design_variable("robot.L2=0.25:0.5")};
  o.objectives = {cpmsim::DesignObjective::workspace_volume, cpmsim::DesignObjective::peak_force};
  o.population = 16;
  o.generations = 2;
  o.threads = static_cast<unsigned>(state.range(0));
  std::uint64_t evaluations = 0;
  for (auto _ : state) {
    const cpmsim::DesignResult r = cpmsim::optimise_design(sc, o);
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r.front.size());
  }
  // Per evaluation: the counter's rate inverted (seconds per evaluation).
  state.counters["evaluations"] = static_cast<double>(evaluations);
  state.counters["s_per_evaluation"] = benchmark::Counter(
      static_cast<double>(evaluations), benchmark::Counter::kIsIterationInvariantRate |
                                            benchmark::Counter::kInvert);
}
BENCHMARK(BM_DesignSearch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
