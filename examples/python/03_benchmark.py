"""The cost of the bindings, measured in one run: inverse dynamics on 10^6 states from Python
against the C++ kernel's rate (BM_InverseDynamics of build/bench/cpmsim_bench, Google Benchmark,
run by this script), simulate() of the paper's run against the same run timed in C++,
Scenario.with_ and one Simulator.step() per call, identify() of a 60 s experiment sampled at
1 kHz against `cpmsim identify` on the same CSV (the CLI's process included), and the speed-up of
montecarlo() in SIMD lanes (lanes=0 against lanes=1, one thread) against the CLI's (`--lanes 0`
against `--lanes 1`) on the same draws. Prints the rates and the ratios; with --check exits 1
when one misses its bound: the Python rate below half the kernel's, the run above 1.2 times the
C++ run, with_ above 0.2 ms, a step above 2 us, identify above 1.2 times the CLI, Python's lanes
speed-up more than 10% from the CLI's.
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/03_benchmark.py [--states N] [--check]
"""
import argparse
import json
import pathlib
import subprocess
import sys
import time

import numpy as np

import cpmsim


def best_of(repeats, f):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=10**6)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--bench", default=str(pathlib.Path(__file__).parents[2] / "build/bench/cpmsim_bench"),
                        help="the Google Benchmark binary of the C++ kernels")
    parser.add_argument("--cli", default=str(pathlib.Path(__file__).parents[2] / "build/cpmsim"),
                        help="the cpmsim command, for identify's comparison")
    parser.add_argument("--check", action="store_true", help="exit 1 if a ratio misses its bound")
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    n = args.states
    phi = rng.uniform(0, 2 * np.pi, n)
    q = np.stack([0.425 + 0.175 * np.cos(phi), 0.425 + 0.175 * np.sin(phi), np.full(n, 0.3)], axis=1)
    qd, qdd = rng.normal(0, 0.3, (n, 3)), rng.normal(0, 2.0, (n, 3))
    model = cpmsim.Model()

    py_s = best_of(args.repeats, lambda: cpmsim.inverse_dynamics(model, q, qd, qdd))
    bench = subprocess.run([args.bench, "--benchmark_filter=^BM_InverseDynamics$",
                            "--benchmark_repetitions=3", "--benchmark_format=json"],
                           check=True, capture_output=True, text=True)
    runs = [b for b in json.loads(bench.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    cpp_rate = max(b["items_per_second"] for b in runs)
    py_rate = n / py_s
    id_ratio = py_rate / cpp_rate
    print(f"inverse_dynamics, {n} states: Python {py_rate / 1e6:.2f} M states/s ({py_s * 1e3:.1f} ms), "
          f"C++ kernel (BM_InverseDynamics) {cpp_rate / 1e6:.2f} M states/s: Python at {id_ratio:.2f} "
          f"of the kernel's rate")

    scenario = cpmsim.paper_scenario()
    sim_py = best_of(args.repeats, lambda: cpmsim.simulate(scenario).trace)
    sim_cpp = min(cpmsim._core._simulate_seconds(scenario) for _ in range(args.repeats))
    sim_ratio = sim_py / sim_cpp
    print(f"simulate, the paper's run (40000 RK4 steps, 4001 samples): Python {sim_py * 1e3:.1f} ms, "
          f"C++ {sim_cpp * 1e3:.1f} ms: {sim_ratio:.3f}x")

    # Scenario.with_: one key changed, the text parsed and validated again (the trajectory's
    # reachability at every step time included), per call.
    calls = 200
    with_s = best_of(args.repeats, lambda: [scenario.with_("robot.m4", 0.3 + 1e-3 * k) for k in range(calls)])
    with_ms = with_s / calls * 1e3
    print(f"Scenario.with_('robot.m4', ...): {with_ms:.3f} ms a call")

    # One step from Python: the closed loop advanced by dt, the GIL released and taken again.
    sim = cpmsim.Simulator(scenario)
    steps = 20000

    def stepping():
        sim.reset()
        for _ in range(steps):
            sim.step()
    step_s = best_of(args.repeats, stepping)
    step_us = step_s / steps * 1e6
    print(f"Simulator.step(): {step_us:.3f} us a call ({steps} calls)")

    # identify of 60 s at 1 kHz: the measurements of a simulated identification experiment (the
    # CLI's simulate writes them), read and identified by Python and by the CLI's process.
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(__file__).parents[2]
        long = cpmsim.load_scenario(root / "scenarios/identification_experiment.toml")
        long = long.with_("simulation.duration", 60.0)
        toml = pathlib.Path(tmp) / "s.toml"
        toml.write_text(long.text)
        csv = pathlib.Path(tmp) / "m.csv"
        subprocess.run([args.cli, "simulate", str(toml), "--csv", str(csv)], check=True, capture_output=True)
        samples = sum(1 for _ in open(csv)) - 1
        py_id = best_of(args.repeats, lambda: cpmsim.identify(str(csv), long))
        cli_id = best_of(args.repeats, lambda: subprocess.run(
            [args.cli, "identify", str(csv), "--scenario", str(toml)], check=True, capture_output=True))
    identify_ratio = py_id / cli_id
    print(f"identify, {samples} samples (60 s at 1 kHz): Python {py_id * 1e3:.1f} ms, "
          f"CLI {cli_id * 1e3:.1f} ms: {identify_ratio:.3f}x")

    # Monte Carlo in lanes: the speed-up of lanes=0 over lanes=1 from Python and from the CLI, on
    # the same 128 draws of montecarlo_payload.toml, one thread, measured alternately.
    root = pathlib.Path(__file__).parents[2]
    mc_file = root / "scenarios/montecarlo_payload.toml"
    mc = cpmsim.load_scenario(mc_file)
    mc_runs = 128
    py_times: dict[int, float] = {}
    cli_times: dict[int, float] = {}
    for lanes in (1, 0):
        py_times[lanes] = best_of(args.repeats, lambda: cpmsim.montecarlo(mc, runs=mc_runs, threads=1, lanes=lanes))
        cli_times[lanes] = best_of(args.repeats, lambda: subprocess.run(
            [args.cli, "montecarlo", str(mc_file), "--runs", str(mc_runs), "--threads", "1",
             "--lanes", str(lanes)], check=True, capture_output=True))
    py_speedup = py_times[1] / py_times[0]
    cli_speedup = cli_times[1] / cli_times[0]
    lanes_ratio = py_speedup / cli_speedup
    print(f"montecarlo, {mc_runs} draws, one thread: Python {py_times[0]:.2f} s in lanes, "
          f"{py_times[1]:.2f} s at lanes=1 ({py_speedup:.2f}x); CLI {cli_times[0]:.2f} s and "
          f"{cli_times[1]:.2f} s ({cli_speedup:.2f}x): Python's speed-up {lanes_ratio:.3f} of the CLI's")
    if args.check and (id_ratio < 0.5 or sim_ratio > 1.2 or with_ms > 0.2 or step_us > 2.0
                       or identify_ratio > 1.2 or abs(lanes_ratio - 1.0) > 0.1):
        print("benchmark: a figure misses its bound (>= 0.5 of the kernel's rate, <= 1.2x the run, "
              "with_ <= 0.2 ms, step <= 2 us, identify <= 1.2x the CLI, the lanes' speed-up "
              "within 10% of the CLI's)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
