// Batch runner throughput: the same eight 4 s runs of the paper's experiment (the four
// controllers at two gain sets) on 1 and on 2 threads, in one process, so that the speed-up is a
// ratio measured in one run. Report it with: build/bench/cpmsim_bench --benchmark_filter=Batch
#include <benchmark/benchmark.h>

#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/tuning.hpp"

namespace {

std::vector<cpmsim::BatchJob> jobs() {
  std::vector<cpmsim::BatchJob> out;
  for (double scale : {1.0, 1.1}) {
    for (cpmsim::ControllerType t : cpmsim::kAllControllers) {
      const cpmsim::Scenario sc = cpmsim::paper_scenario(t);
      cpmsim::BatchJob j{sc.robot, sc.trajectory, sc.controller, sc.simulation};
      j.controller.kp *= scale;
      out.push_back(j);
    }
  }
  return out;
}

void BM_Batch(benchmark::State& state) {
  const std::vector<cpmsim::BatchJob> js = jobs();
  cpmsim::BatchOptions opt;
  opt.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    std::vector<cpmsim::BatchOutcome> out = cpmsim::run_batch(js, opt);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(js.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_TunePaperAll(benchmark::State& state) {
  cpmsim::TuneOptions opt;
  opt.batch.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    for (cpmsim::ControllerType t : cpmsim::kAllControllers) {
      cpmsim::TuneResult r =
          cpmsim::tune(cpmsim::paper_scenario(t), t, cpmsim::TuneObjective::paper, opt);
      benchmark::DoNotOptimize(r.kp);
    }
  }
}
BENCHMARK(BM_TunePaperAll)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(4.0);

}  // namespace
