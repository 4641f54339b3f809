// Writes BENCHMARKS.md from one run of cpmsim_bench (Google Benchmark JSON with repetitions and
// aggregates), the floating-point operation count of the compiled dynamics evaluation
// (scripts/benchmarks.sh counts it in the disassembly) and the wall times of `cpmsim table3`.
// Every figure of the file comes from those inputs; ratios are of medians from the same run.
//
//   benchmarks_md --json run.json --ops ops.txt --machine machine.txt [--table3-ms "41 40 ..."]
//                 [--startup-ms "8 9 ..."] [--processes p1.json,p2.json,...] --out BENCHMARKS.md
// --processes: runs of the headline benchmarks in separate processes (the target figures are
// also given as their median and range over those).
// ops.txt: lines "key value" (mul, add, div, sqrt, neg, functions, backward_jumps).
// machine.txt: free text lines (CPU, kernel, versions), copied as a list.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace {

struct Args {
  std::string json, ops, machine, out, table3_ms, startup_ms, processes;
};

struct Figure {
  double median_ns = 0.0;   // real time per iteration [ns]
  double cv = 0.0;          // coefficient of variation of the repetitions
  double items_per_s = 0.0;
  int repetitions = 0;
  std::map<std::string, double> counters;
};

double to_ns(double t, const std::string& unit) {
  if (unit == "ns") return t;
  if (unit == "us") return t * 1e3;
  if (unit == "ms") return t * 1e6;
  if (unit == "s") return t * 1e9;
  throw std::runtime_error("unknown time unit " + unit);
}

std::map<std::string, Figure> read_figures(const nlohmann::json& j) {
  std::map<std::string, Figure> out;
  for (const auto& b : j.at("benchmarks")) {
    if (b.value("run_type", "") != "aggregate") continue;
    // Google Benchmark puts a benchmark's own minimum time and repetitions in its name
    // ("BM_Batch/1/min_time:2.000/real_time", ".../repeats:7/manual_time"): leave them out.
    std::string name = b.at("run_name").get<std::string>();
    for (const char* own : {"/min_time:", "/repeats:"}) {
      const std::size_t mt = name.find(own);
      if (mt != std::string::npos) {
        const std::size_t end = name.find('/', mt + 1);
        name.erase(mt, end == std::string::npos ? std::string::npos : end - mt);
      }
    }
    const std::string agg = b.at("aggregate_name").get<std::string>();
    Figure& f = out[name];
    f.repetitions = b.value("repetitions", 0);
    if (agg == "median") {
      f.median_ns = to_ns(b.at("real_time").get<double>(), b.at("time_unit").get<std::string>());
      f.items_per_s = b.value("items_per_second", 0.0);
      for (const auto& [key, value] : b.items()) {
        static const std::vector<std::string> known{
            "name", "family_index", "per_family_instance_index", "run_name", "run_type",
            "repetitions", "threads", "aggregate_name", "aggregate_unit", "iterations",
            "real_time", "cpu_time", "time_unit", "items_per_second", "label"};
        if (value.is_number() &&
            std::find(known.begin(), known.end(), key) == known.end()) {
          f.counters[key] = value.get<double>();
        }
      }
    } else if (agg == "cv") {
      f.cv = b.at("real_time").get<double>();
    }
  }
  return out;
}

std::map<std::string, std::string> read_ops(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::map<std::string, std::string> out;
  std::string key, value;
  while (in >> key >> value) out[key] = value;
  for (const char* k : {"mul", "add", "div", "sqrt", "neg", "functions", "backward_jumps"}) {
    if (!out.count(k)) throw std::runtime_error(fmt::format("{}: no '{}' line", path, k));
  }
  return out;
}

std::vector<double> sorted_times(const std::string& text, const char* option) {
  std::istringstream in(text);
  std::vector<double> ms;
  double v;
  while (in >> v) ms.push_back(v);
  if (ms.empty() || !in.eof()) {
    throw std::runtime_error(fmt::format("{} \"{}\": expected times in ms", option, text));
  }
  std::sort(ms.begin(), ms.end());
  return ms;
}

std::string time_text(double ns) {
  if (ns < 1e3) return fmt::format("{:.1f} ns", ns);
  if (ns < 1e6) return fmt::format("{:.2f} us", ns / 1e3);
  if (ns < 1e9) return fmt::format("{:.2f} ms", ns / 1e6);
  return fmt::format("{:.2f} s", ns / 1e9);
}

const Figure& need(const std::map<std::string, Figure>& f, const std::string& name) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.median_ns <= 0.0) {
    throw std::runtime_error("the benchmark run has no median for " + name);
  }
  return it->second;
}

// What each benchmark measures, in the order of the table.
const std::vector<std::pair<std::string, std::string>>& descriptions() {
  static const std::vector<std::pair<std::string, std::string>> d{
      {"BM_InverseKinematics", "inverse kinematics: both link directions of 3 limbs, Gamma"},
      {"BM_GammaDotTimesQd", "dGamma/dt q_dot from solved kinematics"},
      {"BM_DynamicsTermsFromKinematics", "M, G q_dot, K from solved kinematics"},
      {"BM_DynamicsEvaluation", "one dynamics evaluation: inverse kinematics + M, G q_dot, K"},
      {"BM_InverseDynamics", "inverse dynamics F(q, q_dot, q_ddot)"},
      {"BM_ForwardDynamics", "forward dynamics q_ddot(q, q_dot, F)"},
      {"BM_ForwardSolve", "q_ddot = M^-1 (F - G q_dot - K) from the terms"},
      {"BM_CircleReference", "the circle's q_d, q_d_dot, q_d_ddot at one time"},
      {"BM_Controller/0", "controller step, PD"},
      {"BM_Controller/1", "controller step, PD + gravity (model at q_d)"},
      {"BM_Controller/2", "controller step, PD + feedforward (model at q_d, q_d_dot)"},
      {"BM_Controller/3", "controller step, computed torque (model at q, q_dot)"},
      {"BM_Rk4Step/0/0", "one RK4 step of the closed loop, PD, controller at every stage"},
      {"BM_Rk4Step/1/0", "one RK4 step, PD + gravity, continuous"},
      {"BM_Rk4Step/2/0", "one RK4 step, PD + feedforward, continuous"},
      {"BM_Rk4Step/3/0", "one RK4 step, computed torque, continuous"},
      {"BM_Rk4Step/3/1", "one RK4 step, computed torque held over the step (as MuJoCo's)"},
      {"BM_Run/0", "whole 4 s run (40000 steps, 4001 samples), PD"},
      {"BM_Run/1", "whole 4 s run, PD + gravity"},
      {"BM_Run/2", "whole 4 s run, PD + feedforward"},
      {"BM_Run/3", "whole 4 s run, computed torque"},
      {"BM_Table3/1/real_time", "the four runs of Table 3 (library), 1 thread"},
      {"BM_Table3/2/real_time", "the four runs of Table 3 (library), 2 threads"},
      {"BM_Batch/1/real_time", "batch of eight 4 s runs, 1 thread"},
      {"BM_Batch/2/real_time", "batch of eight 4 s runs, 2 threads"},
      {"BM_TunePaperAll/1/real_time", "tuner, paper procedure, all four controllers, 1 thread"},
      {"BM_TunePaperAll/2/real_time", "tuner, paper procedure, all four controllers, 2 threads"},
      {"BM_StribeckFriction/0", "the Stribeck friction of the three sliders (SLEEF's tanh and exp, three at once where more than one is wanted)"},
      {"BM_StribeckFriction/1", "the same with libm's tanh and exp value by value (the code before SLEEF)"},
      {"BM_RealPlantStep/0", "one step on the real robot, computed torque at 1 kHz: plant = model, exact sensing"},
      {"BM_RealPlantStep/1", "one step on the real robot, Stribeck friction"},
      {"BM_RealPlantStep/2", "one step on the real robot, LuGre friction"},
      {"BM_RealPlantStep/3", "one step on the real robot: 1.3 kg tool, Stribeck, 2 ms lag, 1 ms delay, 1 um encoders"},
      {"BM_ParseScenarioWithOverride/1", "reading the paper's scenario with one override, reachability checked"},
      {"BM_ParseScenarioWithOverride/0", "the same without the reachability check (a study's job)"},
      {"BM_ValidateScenario/0", "validating the paper's scenario (40001 circle points)"},
      {"BM_ValidateScenario/1", "validating a 400 s circle (the point budget)"},
      {"BM_ValidateScenario/2", "validating a 400 s circle on a plant of other lengths"},
      {"BM_ValidateScenario/3", "validating a 400 s circle with [uncertainty] entries that move the reach"},
      {"BM_ValidateScenario/4", "validating a 20-harmonic Fourier motion of 100 s on a plant of other lengths"},
      {"BM_StudyMonteCarlo/1/real_time", "16 Monte Carlo jobs (payload drawn), 1 thread"},
      {"BM_StudyMonteCarlo/2/real_time", "16 Monte Carlo jobs (payload drawn), 2 threads"},
      {"BM_StudyMonteCarlo1000/iterations:1/real_time", "1000 Monte Carlo runs of the paper's scenario, 2 threads"},
      {"BM_SweepCommand/mpi:0/ways:1/runs:800/iterations:1/manual_time", "the `cpmsim sweep` command, 800 runs, 1 thread"},
      {"BM_SweepCommand/mpi:0/ways:1/runs:2/iterations:1/manual_time", "the `cpmsim sweep` command, 2 runs, 1 thread (the command's fixed cost)"},
      {"BM_SweepCommand/mpi:0/ways:2/runs:800/iterations:1/manual_time", "the `cpmsim sweep` command, 800 runs, 2 threads"},
      {"BM_SweepCommand/mpi:0/ways:2/runs:2/iterations:1/manual_time", "the `cpmsim sweep` command, 2 runs, 2 threads (the command's fixed cost)"},
      {"BM_SweepCommand/mpi:1/ways:1/runs:800/iterations:1/manual_time", "`mpirun -np 1 cpmsim sweep`, 800 runs"},
      {"BM_SweepCommand/mpi:1/ways:1/runs:2/iterations:1/manual_time", "`mpirun -np 1 cpmsim sweep`, 2 runs (the command's fixed cost)"},
      {"BM_SweepCommand/mpi:1/ways:2/runs:800/iterations:1/manual_time", "`mpirun -np 2 cpmsim sweep`, 800 runs"},
      {"BM_SweepCommand/mpi:1/ways:2/runs:2/iterations:1/manual_time", "`mpirun -np 2 cpmsim sweep`, 2 runs (the command's fixed cost)"},
      {"BM_Paper8Scalar/real_time", "the paper's 4 s run 8 times, one scalar run after another, 1 thread, keeping what a study keeps (the metrics, no trace)"},
      {"BM_Paper8Lanes/1/real_time", "the same 8 runs in the lane engine, lanes of 1"},
      {"BM_Paper8Lanes/4/real_time", "the same 8 runs in SIMD lanes of 4 (AVX2)"},
      {"BM_Paper8Lanes/8/real_time", "the same 8 runs in SIMD lanes of 8 (AVX-512)"},
      {"BM_Paper8ScalarTrace/real_time", "the 8 scalar runs keeping every sample (the trace `cpmsim simulate` writes)"},
      {"BM_Paper8LanesTrace/8/real_time", "the 8 runs in lanes of 8 keeping every sample"},
      {"BM_MonteCarloScalar/real_time", "64 Monte Carlo draws of montecarlo_payload.toml, scalar runs, 1 thread, keeping the metrics"},
      {"BM_MonteCarloLanes/1/real_time", "the same 64 draws in the lane engine, lanes of 1"},
      {"BM_MonteCarloLanes/4/real_time", "the same 64 draws in SIMD lanes of 4 (AVX2)"},
      {"BM_MonteCarloLanes/8/real_time", "the same 64 draws in SIMD lanes of 8 (AVX-512)"},
      {"BM_MonteCarloSensorsScalar/real_time", "32 Monte Carlo draws of compare_montecarlo.toml (computed torque, 1 kHz, 1 um encoders, velocity by difference), scalar runs, 1 thread"},
      {"BM_MonteCarloSensorsLanes/8/real_time", "the same 32 draws in SIMD lanes of 8 (AVX-512)"},
      {"BM_MonteCarloSlidingModeScalar/real_time", "32 Monte Carlo draws of a sliding-mode run (sliding_mode_payload.toml's law, 4 s), scalar runs, 1 thread"},
      {"BM_MonteCarloSlidingModeLanes/8/real_time", "the same 32 draws in SIMD lanes of 8 (AVX-512)"},
      {"BM_MonteCarloAdaptiveScalar/real_time", "32 Monte Carlo draws of an adaptive run (adaptive_payload.toml's law, 4 s), scalar runs, 1 thread"},
      {"BM_MonteCarloAdaptiveLanes/8/real_time", "the same 32 draws in SIMD lanes of 8 (AVX-512)"},
      {"BM_MonteCarloCommand/lanes:0/iterations:1/manual_time", "the `cpmsim montecarlo` command, 1000 draws, 2 threads, in lanes (the default)"},
      {"BM_MonteCarloCommand/lanes:1/iterations:1/manual_time", "the same command one run at a time (`--lanes 1`)"},
      {"BM_Identify60s/real_time", "identification from 60 s of 1 kHz measurements"},
      {"BM_Identify60sFromCsvText/real_time", "the same, the measurements parsed from CSV text"},
      {"BM_Workspace/5/1", "the paper robot's usable workspace at 5 mm with the measures at every usable point (`cpmsim workspace --resolution 0.005`), 1 thread"},
      {"BM_Workspace/20/1", "the same at 20 mm (`cpmsim workspace`'s default)"},
      {"BM_Workspace/40/0", "the design search's workspace volume: 40 mm, refine 2, no measures"},
      {"BM_DesignSearch/1/real_time", "`cpmsim design` of L1 and L2 for volume and peak force, 16 designs x 2 generations (49 evaluations), 1 thread"},
      {"BM_DesignSearch/2/real_time", "the same search, 2 threads"},
      {"BM_MujocoStep", "MuJoCo mj_step, closed chain, RK4, dt = 1e-4 s (+ our controller)"},
      {"BM_MujocoForward", "MuJoCo mj_forward, closed chain"},
      {"BM_MachineAdd", "machine: scalar double additions, 8 independent chains"},
      {"BM_MachineMul", "machine: scalar double multiplications, 8 chains"},
      {"BM_MachineMulAndAdd", "machine: 6 multiplication and 6 addition chains together"},
      {"BM_MachineDiv", "machine: scalar double divisions, 8 chains"},
      {"BM_MachineSqrt", "machine: scalar double square roots (+1 multiplication), 8 chains"},
  };
  return d;
}

nlohmann::json load_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not Google Benchmark JSON: " + e.what());
  }
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The figures of the targets from one run.
struct Headline {
  bool has_mujoco = false;
  double step_ns = 0, held_ns = 0, mujoco_ns = 0, step_ratio = 0, held_ratio = 0;
  double n_mul = 0, n_add = 0, n_div = 0, n_sqrt = 0;
  double add_rate = 0, mul_rate = 0, mixed_rate = 0, div_rate = 0, sqrt_rate = 0;
  double t_mul = 0, t_add = 0, t_mixed = 0, t_divider = 0, bound = 0, dyn_ns = 0, dyn_ratio = 0;
};

Headline headline(const std::map<std::string, Figure>& figs,
                  const std::map<std::string, std::string>& ops) {
  Headline h;
  h.step_ns = need(figs, "BM_Rk4Step/3/0").median_ns;
  h.held_ns = need(figs, "BM_Rk4Step/3/1").median_ns;
  h.has_mujoco = figs.count("BM_MujocoStep") > 0;
  if (h.has_mujoco) {
    h.mujoco_ns = need(figs, "BM_MujocoStep").median_ns;
    h.step_ratio = h.mujoco_ns / h.step_ns;
    h.held_ratio = h.mujoco_ns / h.held_ns;
  }
  h.n_mul = std::stod(ops.at("mul"));
  h.n_add = std::stod(ops.at("add"));
  h.n_div = std::stod(ops.at("div"));
  h.n_sqrt = std::stod(ops.at("sqrt"));
  h.add_rate = need(figs, "BM_MachineAdd").items_per_s;
  h.mul_rate = need(figs, "BM_MachineMul").items_per_s;
  h.mixed_rate = need(figs, "BM_MachineMulAndAdd").items_per_s;
  h.div_rate = need(figs, "BM_MachineDiv").items_per_s;
  h.sqrt_rate = need(figs, "BM_MachineSqrt").items_per_s;
  h.t_mul = h.n_mul / h.mul_rate * 1e9;
  h.t_add = h.n_add / h.add_rate * 1e9;
  h.t_mixed = (h.n_mul + h.n_add) / h.mixed_rate * 1e9;
  h.t_divider = (h.n_div / h.div_rate + h.n_sqrt / h.sqrt_rate) * 1e9;
  h.bound = std::max({h.t_mul, h.t_add, h.t_mixed, h.t_divider});
  h.dyn_ns = need(figs, "BM_DynamicsEvaluation").median_ns;
  h.dyn_ratio = h.dyn_ns / h.bound;
  return h;
}

std::string render(const Args& a, const nlohmann::json& j) {
  const auto figs = read_figures(j);
  const auto ops = read_ops(a.ops);
  const nlohmann::json& ctx = j.at("context");
  std::ostringstream md;
  md << "# Benchmarks\n\n"
     << "Written by `scripts/benchmarks.sh` from one run of `build/bench/cpmsim_bench` (Google "
        "Benchmark); do not edit by hand. Every time is the median over repetitions of the "
        "real time per iteration, every ratio is of two medians of the same run.\n\n";
  md << "## Machine and build\n\n";
  md << fmt::format("- date of the run: {}\n", ctx.value("date", "?"));
  {
    std::ifstream in(a.machine);
    if (!in) throw std::runtime_error(a.machine + ": cannot read");
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty()) md << "- " << line << "\n";
    }
  }
  md << fmt::format("- CPUs seen by Google Benchmark: {} at a nominal {} MHz\n",
                    ctx.value("num_cpus", 0), ctx.value("mhz_per_cpu", 0));
  md << fmt::format("- compiler: {}; flags of the library and benchmarks: `{}`\n",
                    ctx.value("cpmsim_compiler", "?"), ctx.value("cpmsim_flags", "?"));
  if (ctx.contains("mujoco_version")) {
    md << fmt::format("- MuJoCo {} (Debian's libmujoco-dev), the model of `cpmsim export-mjcf` "
                      "(lumped link 2, RK4, timestep 1e-4 s)\n",
                      ctx.value("mujoco_version", "?"));
  }
  md << fmt::format("- Google Benchmark reports its own library built as `{}` (Debian's "
                    "package); this does not affect the code measured\n",
                    ctx.value("library_build_type", "?"));
  md << "\n## Method\n\n"
        "Kernels cycle through 1024 states near the paper's circle (off it by up to 5 mm and "
        "0.05 m/s), so nothing is hoisted out of the loop and the controllers' caches of the "
        "reference never hit. A step benchmark advances the paper's simulation (dt = 1e-4 s, "
        "1 kHz trace samples) one RK4 step per iteration and starts it again after 4 s. "
        "MuJoCo steps its closed chain along the same circle under computed torque (cpmsim's "
        "controller, one call per step, about 0.1% of the step). Repetitions are interleaved "
        "at random (`--benchmark_enable_random_interleaving`), so that a slow phase of the "
        "shared machine falls on all benchmarks alike; `cv` is the coefficient of variation "
        "over the repetitions.";
  if (!a.processes.empty()) {
    md << fmt::format(
        " Timings can also depend on where the system places a process's memory, which changes "
        "from process to process (before cpmsim aligned its hot structures to cache lines, one "
        "layout in two made an RK4 step 1.35x slower): the benchmarks of the targets were "
        "therefore run again in {} separate processes, and their ratios are given with the "
        "median and range over those.",
        split_list(a.processes).size());
  }
  md << "\n\n";

  // Headline figures: of the main run, and of each separate process run (a new address
  // layout each: the machine's timings depend on it, see the method).
  const Headline h = headline(figs, ops);
  std::vector<Headline> hs;
  for (const std::string& file : split_list(a.processes)) hs.push_back(headline(read_figures(load_json(file)), ops));
  const auto spread = [&](double Headline::*field, const char* fmt_one) -> std::string {
    if (hs.empty()) return "";
    std::vector<double> v;
    for (const Headline& x : hs) v.push_back(x.*field);
    std::sort(v.begin(), v.end());
    return fmt::format("; over {} separate processes: median {}, from {} to {}", v.size(),
                       fmt::format(fmt::runtime(fmt_one), v[v.size() / 2]),
                       fmt::format(fmt::runtime(fmt_one), v.front()),
                       fmt::format(fmt::runtime(fmt_one), v.back()));
  };
  const auto median_of = [&](double Headline::*field, double fallback) {
    if (hs.empty()) return fallback;
    std::vector<double> v;
    for (const Headline& x : hs) v.push_back(x.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  md << "## Results against the targets\n\n| target | measured | |\n|---|---|---|\n";
  if (h.has_mujoco) {
    const double r = median_of(&Headline::step_ratio, h.step_ratio);
    md << fmt::format(
        "| one RK4 step with computed torque >= 50x faster than MuJoCo's mj_step | {} vs {}: "
        "**{:.0f}x** (controller at every stage); {:.0f}x with it held over the step{} | {} |\n",
        time_text(h.step_ns), time_text(h.mujoco_ns), h.step_ratio, h.held_ratio,
        spread(&Headline::step_ratio, "{:.0f}x"), r >= 50.0 && h.step_ratio >= 50.0 ? "met" : "NOT met");
  }
  const double n_mul = h.n_mul, n_add = h.n_add, n_div = h.n_div, n_sqrt = h.n_sqrt;
  const double add_rate = h.add_rate, mul_rate = h.mul_rate, mixed_rate = h.mixed_rate;
  const double div_rate = h.div_rate, sqrt_rate = h.sqrt_rate;
  const double t_mul = h.t_mul, t_add = h.t_add, t_mixed = h.t_mixed, t_divider = h.t_divider;
  const double bound = h.bound;
  const double dyn_ratio = h.dyn_ratio;
  const Figure& dyn = need(figs, "BM_DynamicsEvaluation");
  const double dyn_median = median_of(&Headline::dyn_ratio, dyn_ratio);
  md << fmt::format(
      "| one dynamics evaluation (M, G q_dot, K) within 3x of its operation-count bound | {} "
      "vs a bound of {:.1f} ns: **{:.2f}x**{} | {} |\n",
      time_text(dyn.median_ns), bound, dyn_ratio, spread(&Headline::dyn_ratio, "{:.2f}x"),
      dyn_ratio <= 3.0 && dyn_median <= 3.0 ? "met" : "NOT met");
  if (!a.table3_ms.empty()) {
    const std::vector<double> ms = sorted_times(a.table3_ms, "--table3-ms");
    const double med = ms[ms.size() / 2];
    std::string startup;
    if (!a.startup_ms.empty()) {
      const std::vector<double> st = sorted_times(a.startup_ms, "--startup-ms");
      startup = fmt::format("; of it, the start-up of the process (`cpmsim --version`, median) "
                            "{:.1f} ms",
                            st[st.size() / 2]);
    }
    md << fmt::format(
        "| `cpmsim table3` well under 100 ms of wall time | median {:.1f} ms over {} runs of the "
        "whole command (min {:.1f}, max {:.1f}){}; {:.0f}% of the 100 ms | {} |\n",
        med, ms.size(), ms.front(), ms.back(), startup, med, med < 100.0 ? "under" : "NOT under");
  }
  // The sweep command's throughput (BM_SweepCommand, whole commands): 2-way against 1-way,
  // for threads and for MPI ranks. Absent from a build without the CLI; the MPI pair from one
  // without MPI.
  const auto sweep_row = [&](const char* what, const std::string& mode) {
    const auto name = [&](int ways, int runs) {
      return fmt::format("BM_SweepCommand/{}/ways:{}/runs:{}/iterations:1/manual_time", mode, ways, runs);
    };
    if (!figs.count(name(1, 800)) || !figs.count(name(2, 800))) return;
    const double t1 = need(figs, name(1, 800)).median_ns / 1e9;
    const double t2 = need(figs, name(2, 800)).median_ns / 1e9;
    const double r = t1 / t2;
    std::string net;
    if (figs.count(name(1, 2)) && figs.count(name(2, 2))) {
      const double f1 = need(figs, name(1, 2)).median_ns / 1e9;
      const double f2 = need(figs, name(2, 2)).median_ns / 1e9;
      net = fmt::format("; the command's fixed cost (the same with 2 runs) {:.2f} s and {:.2f} s, "
                        "the 798 runs beyond it {:.2f}x",
                        f1, f2, (t1 - f1) / (t2 - f2));
    }
    md << fmt::format(
        "| `cpmsim sweep`, {}: 2-way at least 1.8x the 1-way | {:.2f} s vs {:.2f} s for 800 runs "
        "of the paper's circle (the whole command, same bytes written): **{:.2f}x**{}; cv {:.1f}% "
        "and {:.1f}% over {} repetitions | {} |\n",
        what, t1, t2, r, net, 100.0 * need(figs, name(1, 800)).cv,
        100.0 * need(figs, name(2, 800)).cv, need(figs, name(1, 800)).repetitions,
        r >= 1.8 ? "met" : "NOT met");
  };
  sweep_row("2 threads against 1", "mpi:0");
  sweep_row("2 MPI ranks against 1", "mpi:1");
  // The lane engine (lanes_bench.cpp, one thread): the widest width this CPU ran against the
  // scalar runs of the same jobs; and the whole montecarlo command in lanes (sweep_bench.cpp).
  const auto widest = [&](const char* family) -> std::pair<std::string, int> {
    for (const int w : {8, 4}) {
      const std::string n = fmt::format("{}/{}/real_time", family, w);
      if (figs.count(n) && figs.at(n).median_ns > 0.0) return {n, w};
    }
    return {"", 0};
  };
  const auto lanes_row = [&](const char* target, const char* family, const char* scalar,
                             const char* what, double at_least) {
    const auto [lanes, width] = widest(family);
    if (lanes.empty() || !figs.count(scalar)) return;
    const double t_s = need(figs, scalar).median_ns, t_l = need(figs, lanes).median_ns;
    const double r = t_s / t_l;
    md << fmt::format("| {}: at least {:.0f}x | {} vs {} for {} (lanes of {}, one thread): "
                      "**{:.2f}x**; cv {:.1f}% and {:.1f}% | {} |\n",
                      target, at_least, time_text(t_l), time_text(t_s), what, width, r,
                      100.0 * need(figs, lanes).cv, 100.0 * need(figs, scalar).cv,
                      r >= at_least ? "met" : "NOT met");
  };
  lanes_row("the paper's 4 s run, 8 identical copies in SIMD lanes against 8 scalar runs",
            "BM_Paper8Lanes", "BM_Paper8Scalar/real_time", "the 8 runs", 5.0);
  lanes_row("Monte Carlo of `montecarlo_payload.toml`, the runs per second in lanes against "
            "`--lanes 1`",
            "BM_MonteCarloLanes", "BM_MonteCarloScalar/real_time", "64 draws", 4.0);
  {
    const std::string lanes = "BM_MonteCarloCommand/lanes:0/iterations:1/manual_time";
    const std::string one = "BM_MonteCarloCommand/lanes:1/iterations:1/manual_time";
    if (figs.count(lanes) && figs.count(one)) {
      const double t = need(figs, lanes).median_ns / 1e9, t1 = need(figs, one).median_ns / 1e9;
      md << fmt::format(
          "| `cpmsim montecarlo scenarios/montecarlo_payload.toml --runs 1000 --threads 2` under "
          "5 s | {:.2f} s in lanes (the whole command, median of {}; cv {:.1f}%), against {:.2f} s "
          "one run at a time (`--lanes 1`, same bytes written): {:.2f}x | {} |\n",
          t, need(figs, lanes).repetitions, 100.0 * need(figs, lanes).cv, t1, t1 / t,
          t < 5.0 ? "under" : "NOT under");
    }
  }
  md << "| whole runs allocate nothing after set-up | `test/allocation_test.cpp` (counting "
        "operator new), run by CI | tested |\n\n";

  md << "## Operation count of one dynamics evaluation\n\n"
     << fmt::format(
            "Counted in the compiled code (`objdump -d` of `{}`): every floating-point "
            "arithmetic instruction, a packed one as two. These functions have {} backward "
            "jumps (no loops), so each instruction runs at most once per evaluation; the count "
            "is exact for a reachable state.\n\n",
            ops.at("functions"), ops.at("backward_jumps"))
     << "| operation | count | machine throughput (this run) | time at that throughput |\n"
        "|---|---|---|---|\n"
     << fmt::format("| multiplication | {:.0f} | {:.2f} G/s | {:.1f} ns |\n", n_mul,
                    mul_rate / 1e9, t_mul)
     << fmt::format("| addition, subtraction | {:.0f} | {:.2f} G/s | {:.1f} ns |\n", n_add,
                    add_rate / 1e9, t_add)
     << fmt::format("| both kinds together | {:.0f} | {:.2f} G/s | {:.1f} ns |\n",
                    n_mul + n_add, mixed_rate / 1e9, t_mixed)
     << fmt::format("| division | {:.0f} | {:.3f} G/s | {:.1f} ns |\n", n_div, div_rate / 1e9,
                    n_div / div_rate * 1e9)
     << fmt::format("| square root | {:.0f} | {:.3f} G/s | {:.1f} ns |\n", n_sqrt,
                    sqrt_rate / 1e9, n_sqrt / sqrt_rate * 1e9)
     << fmt::format("| sign changes (xor, not counted as flops) | {} | | |\n", ops.at("neg"))
     << fmt::format(
            "\n{:.0f} floating-point operations. The bound is the largest of the times the "
            "operations need on their units at the machine's measured throughput: "
            "multiplications {:.1f} ns, additions {:.1f} ns, both together {:.1f} ns, the "
            "divide/square-root unit (shared) {:.1f} ns: **{:.1f} ns**. Measured: {}, "
            "{:.2f}x the bound.{}\n\n",
            n_mul + n_add + n_div + n_sqrt, t_mul, t_add, t_mixed, t_divider, bound,
            time_text(dyn.median_ns), dyn_ratio,
            ops.count("instructions")
                ? fmt::format(
                      " The arithmetic is {:.0f} of the {} instructions on the evaluation's "
                      "path; the others (register copies of the two-operand SSE2 code, loads "
                      "and stores of the kinematics and terms, the reachability checks) share "
                      "the core's issue slots, and each limb's square root and divisions form a "
                      "dependent chain.",
                      n_mul + n_add + n_div + n_sqrt, ops.at("instructions"))
                : std::string());

  md << "## All benchmarks\n\n| benchmark | what | median | cv | items/s | counters |\n"
        "|---|---|---|---|---|---|\n";
  for (const auto& [name, what] : descriptions()) {
    const auto it = figs.find(name);
    if (it == figs.end()) continue;
    const Figure& f = it->second;
    std::string counters;
    for (const auto& [k, v] : f.counters) counters += fmt::format("{} = {:.4g} ", k, v);
    md << fmt::format("| `{}` | {} | {} | {:.1f}% | {} | {} |\n", name, what,
                      time_text(f.median_ns), 100.0 * f.cv,
                      f.items_per_s > 0.0 ? fmt::format("{:.4g}", f.items_per_s) : "",
                      counters);
  }
  md << "\n## Ratios\n\n| ratio | value |\n|---|---|\n";
  const auto ratio = [&](const std::string& what, const std::string& num,
                         const std::string& den) {
    if (!figs.count(num) || !figs.count(den)) return;
    md << fmt::format("| {} | {:.2f} |\n", what, need(figs, num).median_ns / need(figs, den).median_ns);
  };
  ratio("mj_step / our RK4 step, computed torque, continuous", "BM_MujocoStep", "BM_Rk4Step/3/0");
  ratio("mj_step / our RK4 step, computed torque, held", "BM_MujocoStep", "BM_Rk4Step/3/1");
  ratio("mj_forward / our forward dynamics", "BM_MujocoForward", "BM_ForwardDynamics");
  ratio("our RK4 step / our dynamics evaluation (4 stages + the rest)", "BM_Rk4Step/3/0",
        "BM_DynamicsEvaluation");
  ratio("Table 3 library runs, 1 thread / 2 threads", "BM_Table3/1/real_time",
        "BM_Table3/2/real_time");
  ratio("batch, 1 thread / 2 threads", "BM_Batch/1/real_time", "BM_Batch/2/real_time");
  ratio("tuner, 1 thread / 2 threads", "BM_TunePaperAll/1/real_time",
        "BM_TunePaperAll/2/real_time");
  ratio("Monte Carlo jobs, 1 thread / 2 threads", "BM_StudyMonteCarlo/1/real_time",
        "BM_StudyMonteCarlo/2/real_time");
  ratio("sweep command, 800 runs, 1 thread / 2 threads",
        "BM_SweepCommand/mpi:0/ways:1/runs:800/iterations:1/manual_time",
        "BM_SweepCommand/mpi:0/ways:2/runs:800/iterations:1/manual_time");
  ratio("sweep command, 800 runs, 1 MPI rank / 2 MPI ranks",
        "BM_SweepCommand/mpi:1/ways:1/runs:800/iterations:1/manual_time",
        "BM_SweepCommand/mpi:1/ways:2/runs:800/iterations:1/manual_time");
  ratio("design search, 1 thread / 2 threads", "BM_DesignSearch/1/real_time",
        "BM_DesignSearch/2/real_time");
  ratio("reading a scenario, reachability checked / not",
        "BM_ParseScenarioWithOverride/1", "BM_ParseScenarioWithOverride/0");
  ratio("validating the worst plan / the paper's scenario", "BM_ValidateScenario/4",
        "BM_ValidateScenario/0");
  md << "\nSee docs/performance.md for what these mean for a control loop.\n";
  return md.str();
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) throw std::runtime_error(k + ": missing value");
    const std::string v = argv[++i];
    if (k == "--json") a.json = v;
    else if (k == "--ops") a.ops = v;
    else if (k == "--machine") a.machine = v;
    else if (k == "--out") a.out = v;
    else if (k == "--table3-ms") a.table3_ms = v;
    else if (k == "--startup-ms") a.startup_ms = v;
    else if (k == "--processes") a.processes = v;
    else throw std::runtime_error("unknown option " + k);
  }
  if (a.json.empty() || a.ops.empty() || a.machine.empty() || a.out.empty()) {
    throw std::runtime_error(
        "usage: benchmarks_md --json FILE --ops FILE --machine FILE [--table3-ms \"T ...\"] "
        "[--startup-ms \"T ...\"] [--processes FILE,FILE...] --out FILE");
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    const nlohmann::json j = load_json(a.json);
    const std::string text = render(a, j);
    // All or nothing: a temporary beside the target, renamed.
    const std::string tmp = a.out + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << text;
      if (!out.flush()) throw std::runtime_error(a.out + ": cannot write");
    }
    std::filesystem::rename(tmp, a.out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "benchmarks_md: " << e.what() << "\n";
    return 2;
  }
}
