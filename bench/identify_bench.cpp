// Identification at scale (issue 13): cpmsim identify's work on 60 s of 1 kHz data, from
// measurements in memory and from the CSV text (parse_measurements_csv first, as the command
// does). The data: 12 periods of the default Fourier excitation, forces by inverse dynamics of a
// plant with a 1.3 kg tool and friction plus 0.5 N noise, positions rounded to 1 um.
//   build/bench/cpmsim_bench --benchmark_filter=Identify --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace {

struct Data {
  cpmsim::Measurements m;
  std::string csv;
};

const Data& data60s() {
  static const Data d = [] {
    Data out;
    cpmsim::RobotParams plant;
    plant.m4 = 1.3;
    const cpmsim::Model model(plant);
    const Eigen::Vector3d coulomb(3.0, 3.0, 4.0), viscous(10.0, 10.0, 12.0);
    const cpmsim::FourierTrajectory base;
    const cpmsim::FourierTrajectory f(base.center(), base.base_frequency(), 12, base.a(), base.b());
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 0.5);
    cpmsim::DynamicsData dyn;
    out.m.dt = 1e-3;
    out.csv = "t,x,y,z,F_x,F_y,F_z\n";
    for (int k = 0; k <= 60000; ++k) {
      const double t = 1e-3 * k;
      const cpmsim::TrajectoryPoint p = f.at(t);
      Eigen::Vector3d F;
      cpmsim::inverse_dynamics(model, p.q, p.qd, p.qdd, dyn, F);
      for (int i = 0; i < 3; ++i) {
        const double v = p.qd[i];
        F[i] += viscous[i] * v + coulomb[i] * (v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0) + noise(rng);
      }
      const Eigen::Vector3d q = (p.q / 1e-6).array().round().matrix() * 1e-6;
      out.m.t.push_back(t);
      out.m.q.push_back(q);
      out.m.force.push_back(F);
      out.csv += fmt::format("{},{},{},{},{},{},{}\n", t, q.x(), q.y(), q.z(), F.x(), F.y(), F.z());
    }
    return out;
  }();
  return d;
}

void BM_Identify60s(benchmark::State& state) {
  const Data& d = data60s();
  const cpmsim::Model model;
  for (auto _ : state) {
    const cpmsim::IdentificationResult r = cpmsim::identify(model, d.m);
    benchmark::DoNotOptimize(r.wls.theta[0]);
  }
  state.counters["samples"] = static_cast<double>(d.m.t.size());
}
BENCHMARK(BM_Identify60s)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Identify60sFromCsvText(benchmark::State& state) {
  const Data& d = data60s();
  const cpmsim::Model model;
  for (auto _ : state) {
    const cpmsim::Measurements m = cpmsim::parse_measurements_csv(d.csv, "bench.csv");
    const cpmsim::IdentificationResult r = cpmsim::identify(model, m);
    benchmark::DoNotOptimize(r.wls.theta[0]);
  }
  state.counters["csv_bytes"] = static_cast<double>(d.csv.size());
}
BENCHMARK(BM_Identify60sFromCsvText)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
