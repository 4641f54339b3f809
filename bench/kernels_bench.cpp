// Benchmarks of the hot path, kernel by kernel, up to whole runs; the machine's own scalar
// floating-point throughput (the bound of a dynamics evaluation); and main(), which records the
// compiler and flags in the output's context. MuJoCo's mj_step and mj_forward on the exported
// model are in mujoco_bench.cpp, in the same binary, so that ratios come from one run.
//
// Inputs cycle through 1024 states along the paper's circle, perturbed off it, so that nothing is
// hoisted out of the loop and the controllers' caches of the reference never hit (their worst
// case).
#include <random>
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

#ifndef CPMSIM_BENCH_COMPILER
#define CPMSIM_BENCH_COMPILER "unknown"
#endif
#ifndef CPMSIM_BENCH_FLAGS
#define CPMSIM_BENCH_FLAGS "unknown"
#endif

namespace {

constexpr std::size_t kStates = 1024;  // a power of two: index & (kStates - 1)

struct States {
  std::vector<Eigen::Vector3d> q, qd, qdd;
  std::vector<cpmsim::TrajectoryPoint> ref;
  std::vector<cpmsim::KinematicsData> kin;
  std::vector<cpmsim::DynamicsTerms> terms;
  std::vector<Eigen::Vector3d> force;
};

const cpmsim::Model& model() {
  static const cpmsim::Model m{cpmsim::RobotParams{}};
  return m;
}

// Platform states near the paper's circle: the reference at 1024 times over the 4 s, moved off
// it by up to 5 mm and 0.05 m/s, with the model's terms and the inverse-dynamics forces there.
const States& states() {
  static const States s = [] {
    States out;
    const cpmsim::CircleTrajectory circle;
    for (std::size_t k = 0; k < kStates; ++k) {
      const double t = 4.0 * static_cast<double>(k) / kStates;
      const cpmsim::TrajectoryPoint p = circle.at(t);
      const double a = 2.399963 * static_cast<double>(k);  // golden angle: spread offsets
      const Eigen::Vector3d off(std::cos(a), std::sin(a), std::cos(1.7 * a));
      out.ref.push_back(p);
      out.q.push_back(p.q + 5e-3 * off);
      out.qd.push_back(p.qd + 5e-2 * off);
      out.qdd.push_back(p.qdd);
      cpmsim::DynamicsData d;
      Eigen::Vector3d f;
      cpmsim::inverse_dynamics(model(), out.q.back(), out.qd.back(), p.qdd, d, f);
      out.kin.push_back(d.kin);
      out.terms.push_back(d.terms);
      out.force.push_back(f);
    }
    return out;
  }();
  return s;
}

void per_call(benchmark::State& state) { state.SetItemsProcessed(state.iterations()); }

void BM_InverseKinematics(benchmark::State& state) {
  const States& s = states();
  cpmsim::KinematicsData kin;
  std::size_t i = 0;
  for (auto _ : state) {
    cpmsim::inverse_kinematics(model(), s.q[i++ & (kStates - 1)], kin);
    benchmark::DoNotOptimize(kin);
  }
  per_call(state);
}
BENCHMARK(BM_InverseKinematics);

void BM_GammaDotTimesQd(benchmark::State& state) {
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    Eigen::Vector3d v = cpmsim::gamma_dot_times_qd(model(), s.kin[k], s.qd[k]);
    benchmark::DoNotOptimize(v);
  }
  per_call(state);
}
BENCHMARK(BM_GammaDotTimesQd);

// M, G q_dot and K from kinematics already solved.
void BM_DynamicsTermsFromKinematics(benchmark::State& state) {
  const States& s = states();
  cpmsim::DynamicsTerms terms;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    cpmsim::dynamics_terms(model(), s.kin[k], s.qd[k], terms);
    benchmark::DoNotOptimize(terms);
  }
  per_call(state);
}
BENCHMARK(BM_DynamicsTermsFromKinematics);

// One dynamics evaluation at (q, q_dot): inverse kinematics, Gamma, dGamma/dt q_dot, M, G q_dot,
// K. The kernel whose operation count BENCHMARKS.md states.
void BM_DynamicsEvaluation(benchmark::State& state) {
  const States& s = states();
  cpmsim::DynamicsData data;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    cpmsim::compute_dynamics(model(), s.q[k], s.qd[k], data);
    benchmark::DoNotOptimize(data);
  }
  per_call(state);
}
BENCHMARK(BM_DynamicsEvaluation);

void BM_InverseDynamics(benchmark::State& state) {
  const States& s = states();
  cpmsim::DynamicsData data;
  Eigen::Vector3d f;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    cpmsim::inverse_dynamics(model(), s.q[k], s.qd[k], s.qdd[k], data, f);
    benchmark::DoNotOptimize(f);
  }
  per_call(state);
}
BENCHMARK(BM_InverseDynamics);

void BM_ForwardDynamics(benchmark::State& state) {
  const States& s = states();
  cpmsim::DynamicsData data;
  Eigen::Vector3d qdd;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    cpmsim::forward_dynamics(model(), s.q[k], s.qd[k], s.force[k], data, qdd);
    benchmark::DoNotOptimize(qdd);
  }
  per_call(state);
}
BENCHMARK(BM_ForwardDynamics);

// The solve alone: q_ddot = M^-1 (F - G q_dot - K) from computed terms.
void BM_ForwardSolve(benchmark::State& state) {
  const States& s = states();
  Eigen::Vector3d qdd;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    cpmsim::forward_dynamics_from_terms(s.terms[k], s.force[k], qdd);
    benchmark::DoNotOptimize(qdd);
  }
  per_call(state);
}
BENCHMARK(BM_ForwardSolve);

void BM_CircleReference(benchmark::State& state) {
  const cpmsim::CircleTrajectory circle;
  const cpmsim::Trajectory traj{circle};
  double t = 0.0;
  for (auto _ : state) {
    cpmsim::TrajectoryPoint p = traj.at(t);
    benchmark::DoNotOptimize(p);
    t += 1e-4;
    if (t > 4.0) t = 0.0;
  }
  per_call(state);
}
BENCHMARK(BM_CircleReference);

// One controller evaluation with the controller's own model evaluations (computed torque at the
// state, pd_gravity / pd_feedforward at the reference; a new reference each call).
void BM_Controller(benchmark::State& state) {
  const States& s = states();
  const auto type = cpmsim::kAllControllers[static_cast<std::size_t>(state.range(0))];
  cpmsim::ControllerParams p = cpmsim::paper_scenario(type).controller;
  cpmsim::Controller c(model(), p);
  const cpmsim::ActuatorParams actuators;
  cpmsim::ActuatorOutput out;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kStates - 1);
    // The law and the actuators' saturation, as the loop evaluates them.
    const cpmsim::ControlStatus st =
        c.compute(0.0, s.ref[k], s.q[k], s.qd[k], nullptr, out.requested);
    cpmsim::saturate(actuators, out);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(out.force);
  }
  per_call(state);
  state.SetLabel(cpmsim::controller_name(type));
}
BENCHMARK(BM_Controller)->DenseRange(0, 3);

cpmsim::SimulationOptions paper_options(bool hold) {
  cpmsim::SimulationOptions o;  // dt = 1e-4 s, 1 kHz samples, as `cpmsim table3`
  if (hold) o.control_rate = 1.0 / o.dt;
  return o;
}

// One RK4 step of the closed loop, as a run takes it: four plant evaluations (inverse
// kinematics, dynamics terms, forward solve, safety checks), the controller at each stage
// (continuous; range(1) = 1: once per step, held, as MuJoCo's controls are), the reference at
// t + h/2 and t + h, and every tenth step a trace sample. At the end of the 4 s the run starts
// again (reset, amortised over 40000 steps).
void BM_Rk4Step(benchmark::State& state) {
  const auto type = cpmsim::kAllControllers[static_cast<std::size_t>(state.range(0))];
  const bool hold = state.range(1) != 0;
  const cpmsim::Scenario sc = cpmsim::paper_scenario(type);
  cpmsim::Simulator sim(model(), sc.trajectory, sc.controller, paper_options(hold));
  sim.reset();
  for (auto _ : state) {
    if (!sim.step()) sim.reset();
    benchmark::DoNotOptimize(sim.position());
  }
  per_call(state);
  state.SetLabel(std::string(cpmsim::controller_name(type)) + (hold ? ", held" : ", continuous"));
}
BENCHMARK(BM_Rk4Step)->ArgsProduct({{0, 1, 2, 3}, {0}})->Args({3, 1});

// One step of the loop on the real robot (computed torque at 1 kHz, held): range(0) = 0, the
// plant equal to the model and exact sensing (the reference); 1, Stribeck friction; 2, LuGre
// friction; 3, all of it: a 1.3 kg tool, Stribeck friction, a 2 ms lag and 1 ms delay, 1 um
// encoders with 1 um noise and velocity by difference low-passed at 200 Hz.
void BM_RealPlantStep(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const cpmsim::Scenario sc = cpmsim::paper_scenario(cpmsim::ControllerType::computed_torque);
  cpmsim::RobotParams real = sc.robot;
  cpmsim::FrictionParams f;
  cpmsim::ActuatorParams a;
  cpmsim::SimulationOptions o = paper_options(false);
  o.control_rate = 1000.0;
  if (which > 0) {
    f.model = which == 2 ? cpmsim::FrictionModel::lugre : cpmsim::FrictionModel::stribeck;
    f.coulomb = {3, 3, 4};
    f.breakaway = {4, 4, 5};
    f.viscous = {10, 10, 12};
  }
  if (which == 3) {
    real.m4 = 1.3;
    a.time_constant = 2e-3;
    a.delay = 1e-3;
    o.sensors.position_resolution = 1e-6;
    o.sensors.position_noise = 1e-6;
    o.sensors.velocity = cpmsim::VelocitySensing::difference;
    o.sensors.velocity_cutoff = 200.0;
  }
  cpmsim::AnalyticPlant plant(cpmsim::Model(real), f);
  cpmsim::Controller law(model(), sc.controller);
  cpmsim::Simulator sim(plant, law, sc.trajectory, o, a);
  sim.reset();
  for (auto _ : state) {
    if (!sim.step()) sim.reset();
    benchmark::DoNotOptimize(sim.position());
  }
  per_call(state);
  static const char* const labels[] = {"exact plant", "Stribeck friction", "LuGre friction",
                                       "payload, friction, lag, delay, sensors"};
  state.SetLabel(labels[which]);
}
BENCHMARK(BM_RealPlantStep)->DenseRange(0, 3);

// The Stribeck friction of the three sliders at the speeds of a motion (|v| up to 0.2 m/s, a
// Stribeck peak on every slider): range(0) = 0, cpmsim's stribeck_forces (SLEEF's tanh and exp
// with AVX2 and FMA, one call of each for the three; what the plant calls); 1, the closed form
// with libm's std::tanh and std::exp value by value (the code before SLEEF), for the ratio.
void BM_StribeckFriction(benchmark::State& state) {
  cpmsim::FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = {4, 4, 5};
  f.viscous = {10, 10, 12};
  std::vector<Eigen::Vector3d> v(1024);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> speed(-0.2, 0.2);
  for (Eigen::Vector3d& x : v) x = {speed(rng), speed(rng), 0.1 * speed(rng)};
  const bool libm = state.range(0) == 1;
  std::size_t k = 0;
  Eigen::Vector3d out;
  for (auto _ : state) {
    const Eigen::Vector3d& qd = v[k++ & 1023];
    if (libm) {
      for (int i = 0; i < 3; ++i) {
        const double x = qd[i] / (1.4142135623730951 * f.breakaway_velocity[i]);
        const double y = qd[i] / (0.1 * f.breakaway_velocity[i]);
        const double peak = std::abs(x) < 8.5 ? 2.3316439815971242 * (f.breakaway[i] - f.coulomb[i]) *
                                                    std::exp(-x * x) * x
                                              : 0.0;
        const double c = std::abs(y) < 19.5 ? f.coulomb[i] * std::tanh(y)
                                            : (y > 0.0 ? f.coulomb[i] : -f.coulomb[i]);
        out[i] = peak + c + f.viscous[i] * qd[i];
      }
    } else {
      cpmsim::stribeck_forces(f, qd, out);
    }
    benchmark::DoNotOptimize(out);
  }
  state.SetLabel(libm ? "libm, value by value" : "cpmsim (SLEEF, three at once)");
}
BENCHMARK(BM_StribeckFriction)->Arg(0)->Arg(1);

// A whole 4 s run (40000 RK4 steps, 4001 samples, metrics) of each controller.
void BM_Run(benchmark::State& state) {
  const auto type = cpmsim::kAllControllers[static_cast<std::size_t>(state.range(0))];
  const cpmsim::Scenario sc = cpmsim::paper_scenario(type);
  cpmsim::Simulator sim(model(), sc.trajectory, sc.controller, paper_options(false));
  for (auto _ : state) {
    const cpmsim::SimulationResult& r = sim.run();
    benchmark::DoNotOptimize(r.metrics);
  }
  state.SetLabel(cpmsim::controller_name(type));
}
BENCHMARK(BM_Run)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// The library's part of `cpmsim table3`: four validated runs (set-up, trajectory check, run), on
// 1 and on 2 threads.
void BM_Table3(benchmark::State& state) {
  const auto threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    std::vector<cpmsim::Table3Result> r = cpmsim::run_table3({}, threads);
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_Table3)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- The machine's scalar floating-point throughput ------------------------------------------
// Eight independent chains of one operation (more than latency x ports in flight), kept scalar
// and apart by an empty asm barrier, as the kernels above are compiled (SSE2 scalar: no FMA, no
// vectors in the baseline x86-64 flags). Items = operations.

#define CPMSIM_BARRIER8(a, b, c, d, e, f, g, h) \
  asm volatile("" : "+x"(a), "+x"(b), "+x"(c), "+x"(d), "+x"(e), "+x"(f), "+x"(g), "+x"(h))

template <typename Op>
void machine_throughput(benchmark::State& state, Op op, double start) {
  constexpr int kRounds = 64;
  double x0 = start, x1 = start * 1.01, x2 = start * 1.02, x3 = start * 1.03, x4 = start * 1.04,
         x5 = start * 1.05, x6 = start * 1.06, x7 = start * 1.07;
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      x0 = op(x0);
      x1 = op(x1);
      x2 = op(x2);
      x3 = op(x3);
      x4 = op(x4);
      x5 = op(x5);
      x6 = op(x6);
      x7 = op(x7);
      CPMSIM_BARRIER8(x0, x1, x2, x3, x4, x5, x6, x7);
    }
  }
  benchmark::DoNotOptimize(x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7);
  state.SetItemsProcessed(state.iterations() * kRounds * 8);
}

void BM_MachineAdd(benchmark::State& state) {
  machine_throughput(state, [](double x) { return x + 1e-9; }, 1.0);
}
BENCHMARK(BM_MachineAdd);

void BM_MachineMul(benchmark::State& state) {
  machine_throughput(state, [](double x) { return x * 0.99999999; }, 1.0);
}
BENCHMARK(BM_MachineMul);

// Multiplications and additions together: six chains of each (twelve in flight; the sixteen
// SSE registers hold them and the two constants). Items = operations (half of each kind): do
// the two kinds run on separate units?
void BM_MachineMulAndAdd(benchmark::State& state) {
  constexpr int kRounds = 64;
  double m0 = 1.0, m1 = 1.01, m2 = 1.02, m3 = 1.03, m4 = 1.04, m5 = 1.05;
  double a0 = 1.0, a1 = 1.01, a2 = 1.02, a3 = 1.03, a4 = 1.04, a5 = 1.05;
  const double f = 0.99999999;
  const double d = 1e-9;
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      m0 *= f;
      a0 += d;
      m1 *= f;
      a1 += d;
      m2 *= f;
      a2 += d;
      m3 *= f;
      a3 += d;
      m4 *= f;
      a4 += d;
      m5 *= f;
      a5 += d;
      asm volatile("" : "+x"(m0), "+x"(m1), "+x"(m2), "+x"(m3), "+x"(m4), "+x"(m5));
      asm volatile("" : "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5));
    }
  }
  benchmark::DoNotOptimize(m0 + m1 + m2 + m3 + m4 + m5 + a0 + a1 + a2 + a3 + a4 + a5);
  state.SetItemsProcessed(state.iterations() * kRounds * 12);
}
BENCHMARK(BM_MachineMulAndAdd);

void BM_MachineDiv(benchmark::State& state) {
  machine_throughput(state, [](double x) { return 1.37 / x; }, 1.0);
}
BENCHMARK(BM_MachineDiv);

void BM_MachineSqrt(benchmark::State& state) {
  // sqrt(3.7 x) has the fixed point 3.7; one multiplication (another unit) per item.
  machine_throughput(state, [](double x) { return std::sqrt(3.7 * x); }, 2.0);
}
BENCHMARK(BM_MachineSqrt);

}  // namespace

#if defined(CPMSIM_WITH_MUJOCO)
const char* mujoco_bench_version();  // mujoco_bench.cpp
#endif

int main(int argc, char** argv) {
#if defined(CPMSIM_WITH_MUJOCO)
  benchmark::AddCustomContext("mujoco_version", mujoco_bench_version());
#endif
  benchmark::AddCustomContext("cpmsim_compiler", CPMSIM_BENCH_COMPILER);
  benchmark::AddCustomContext("cpmsim_flags", CPMSIM_BENCH_FLAGS);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
