"""sweep, montecarlo and merge: the documents of the CLI's --json, whatever the thread count; the
realistic plant's keys through Scenario.set. The oracle is the CLI (CPMSIM_CLI) run on the same
inputs."""
import json
import os
import subprocess

import pytest

import cpmsim


@pytest.fixture(scope="session")
def cli(source_dir):
    """Runs `cpmsim ARGS` and returns the completed process (skips without the CLI)."""
    exe = os.environ.get("CPMSIM_CLI")
    if not exe:
        pytest.skip("CPMSIM_CLI is not set (the tests under ctest set it)")

    def run(*args):
        return subprocess.run([exe, *map(str, args)], cwd=source_dir, capture_output=True, text=True)

    return run


def cli_error(cli, *args):
    """The message of `cpmsim ARGS` failing with exit code 2 (bad input)."""
    p = cli(*args)
    assert p.returncode == 2, p.stderr
    prefix = "cpmsim: error: "
    line = next(l for l in p.stderr.splitlines() if l.startswith(prefix))
    return line[len(prefix):]


@pytest.fixture(scope="session")
def circle(source_dir):
    return str(source_dir / "scenarios/paper_circle.toml")


@pytest.fixture(scope="session")
def payload(source_dir):
    return str(source_dir / "scenarios/montecarlo_payload.toml")


def test_a_swept_controller_type_drops_the_old_gains_with_a_warning_as_set_does(source_dir):
    """The rule of Scenario.set (and --set) for controller.type holds for each swept value: the
    file's gains, in another law's units, are dropped, said once per value; the run is the one
    of the scenario changed by with_."""
    pd = cpmsim.load_scenario(source_dir / "scenarios/pd_circle.toml").with_("simulation.duration", 0.5)
    with pytest.warns(UserWarning) as swept:
        doc = cpmsim.sweep(pd, set={"controller.type": ["pd", "computed_torque", "pd_gravity"]})
    with pytest.warns(UserWarning) as changed:
        ct = pd.with_("controller.type", "computed_torque")
    notes = [str(w.message) for w in swept]
    assert len(notes) == 2, notes  # computed_torque and pd_gravity; pd is the file's own law
    assert "gains of pd (in its units), are not carried over to computed_torque" in notes[0]
    assert "not carried over to pd_gravity" in notes[1]
    assert str(changed[0].message).split(": ", 1)[1] == notes[0].split(": ", 3)[3]
    assert doc["results"][1]["position_rsme"] == cpmsim.simulate(ct).metrics["position_rsme"]


def test_sweep_equals_the_cli(cli_json, circle):
    cli = cli_json("sweep", circle, "--set", "controller.type=pd,pd_gravity", "--range",
                   "robot.m4=0.3:1.3:3")
    with pytest.warns(UserWarning, match="gains of computed_torque .* are not carried over to pd"):
        py = cpmsim.sweep(circle, set={"controller.type": ["pd", "pd_gravity"]},
                          ranges={"robot.m4": (0.3, 1.3, 3)}, threads=2)  # the CLI's note
    assert py == cli  # every key, every number bit for bit
    assert [r["values"] for r in py["results"][:3]] == [
        {"controller.type": "pd", "robot.m4": 0.3}, {"controller.type": "pd_gravity", "robot.m4": 0.3},
        {"controller.type": "pd", "robot.m4": 0.8}]
    # A Scenario of the same file, ranges as text, one thread: the same document.
    with pytest.warns(UserWarning):
        assert cpmsim.sweep(cpmsim.load_scenario(circle), set={"controller.type": ("pd", "pd_gravity")},
                            ranges={"robot.m4": "0.3:1.3:3"}, threads=1) == cli


@pytest.mark.filterwarnings("ignore:cpmsim. note")
def test_sweep_of_the_plant_keys_equals_the_cli(cli_json, circle):
    cli = cli_json("sweep", circle, "--set", "plant.m4=0.3,1.3", "--set", "controller.type=pd,pd_gravity")
    py = cpmsim.sweep(circle, set={"plant.m4": [0.3, 1.3], "controller.type": ["pd", "pd_gravity"]})
    assert py == cli
    assert py["results"][1]["values"] == {"plant.m4": 1.3, "controller.type": "pd"}
    # The plant's payload is not the controller's: the runs differ from the nominal ones.
    assert py["results"][0]["position_rsme"] != py["results"][1]["position_rsme"]


def test_sweep_with_monte_carlo_draws_equals_the_cli(cli_json, payload):
    cli = cli_json("sweep", payload, "--set", "controller.type=pd_gravity,pd_feedforward", "--runs", "2",
                   "--seed", "5")
    one = cpmsim.sweep(payload, set={"controller.type": ["pd_gravity", "pd_feedforward"]}, runs=2, seed=5,
                       threads=1)
    two = cpmsim.sweep(payload, set={"controller.type": ["pd_gravity", "pd_feedforward"]}, runs=2, seed=5,
                       threads=2)
    assert one == two == cli
    assert len(one["results"]) == 4 and set(one["results"][0]["draws"]) == {
        "plant.m4", "plant.m3", "plant.friction.coulomb", "plant.friction.viscous"}


def test_montecarlo_equals_the_cli(cli_json, payload):
    cli = cli_json("montecarlo", payload, "--runs", "6", "--seed", "7")
    one = cpmsim.montecarlo(payload, runs=6, seed=7, threads=1)
    two = cpmsim.montecarlo(cpmsim.load_scenario(payload), runs=6, seed=7, threads=2)
    assert one == two == cli
    assert one["summary"]["runs"] == 6 and one["summary"]["spec"] == 3e-4  # the paper's, pd_gravity


def test_montecarlo_spec_and_overrides_equal_the_cli(cli_json, payload):
    cli = cli_json("montecarlo", payload, "--runs", "4", "--seed", "3", "--spec", "4e-4", "--set",
                   "controller.type=pd_feedforward", "--set", "plant.friction.breakaway_velocity=0.02")
    py = cpmsim.montecarlo(payload, runs=4, seed=3, spec=4e-4,
                           set={"controller.type": "pd_feedforward",
                                "plant.friction.breakaway_velocity": 0.02})
    assert py == cli
    assert py["overrides"] == ["--set controller.type=pd_feedforward",
                               "--set plant.friction.breakaway_velocity=0.02"]


def test_merge_equals_the_cli(cli, circle, tmp_path):
    args = [circle, "--set", "controller.type=pd,computed_torque", "--range", "robot.m4=0.3:2.3:2"]
    for i in range(2):
        assert cli("sweep", *args, "--shard", f"{i}/2", "--json", tmp_path / f"{i}.json",
                   "--csv", tmp_path / f"{i}.csv").returncode == 0
    for ext in ("json", "csv"):
        out = tmp_path / f"merged.{ext}"
        assert cli("merge", tmp_path / f"0.{ext}", tmp_path / f"1.{ext}", "-o", out).returncode == 0
        py = cpmsim.merge([tmp_path / f"0.{ext}", str(tmp_path / f"1.{ext}")])
        assert py == (json.loads(out.read_text()) if ext == "json" else out.read_text())
    with pytest.warns(UserWarning, match="2 jobs are in none of the files"):
        assert len(cpmsim.merge([tmp_path / "0.json"])["results"]) == 2


def test_set_of_the_plant_keys_equals_the_cli_override(cli_json, circle, payload):
    s = cpmsim.load_scenario(circle).set("plant.m4", 1.3)
    assert cpmsim.simulate(s).json == cli_json("simulate", circle, "--set", "plant.m4=1.3")
    # [plant] made only by [plant.friction]: the key goes to [plant], not to [plant.friction].
    s = cpmsim.load_scenario(payload)
    s.set("plant.m4", 1.3).set("plant.friction.coulomb", [3, 3, 4]).set("plant.actuators.time_constant", 0.002)
    s.set("simulation.control_rate", 1000).set("sensors.position_resolution", 1e-6)
    s.set("sensors.velocity", "difference").set('uncertainty."plant.m3"', {"uniform": [0.1, 0.3]})
    cli = cli_json("simulate", payload, "--set", "plant.m4=1.3", "--set", "plant.friction.coulomb=[3,3,4]",
                   "--set", "plant.actuators.time_constant=0.002", "--set", "simulation.control_rate=1000",
                   "--set", "sensors.position_resolution=1e-6", "--set", "sensors.velocity=difference",
                   "--set", 'uncertainty."plant.m3"={uniform=[0.1,0.3]}')
    assert cpmsim.simulate(s).json == cli
    assert cli["scenario"]["plant"]["m4"] == 1.3


def test_parse_scenario_reads_the_plant_sections(cli_json, source_dir):
    path = source_dir / "scenarios/robot_payload_friction.toml"
    s = cpmsim.parse_scenario(path.read_text(), str(path))
    r = cpmsim.simulate(s)
    assert r.json == cli_json("simulate", str(path))
    assert abs(r.trace["F_fric_z"]).max() > 0


@pytest.mark.parametrize("kwargs, cli_args, key", [
    (dict(set={"robot.m4": [0.3, -1.0]}), ["--set", "robot.m4=0.3,-1.0"], "robot.m4"),
    (dict(set={"robot.mass": [1.0, 2.0]}), ["--set", "robot.mass=1.0,2.0"], "robot.mass"),
    (dict(ranges={"robot.m4": "0.3:1.3"}), ["--range", "robot.m4=0.3:1.3"], "robot.m4"),
    (dict(set={"controller.type": ["pd", "pid"]}), ["--set", "controller.type=pd,pid"], "controller.type"),
    (dict(set={"robot.m4": [0.3]}, runs=3), ["--set", "robot.m4=0.3", "--runs", "3"], "runs"),
])
def test_sweep_rejects_bad_input_with_the_cli_message(cli, circle, kwargs, cli_args, key):
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.sweep(circle, **kwargs)
    assert err.value.key == key
    assert str(err.value) == cli_error(cli, "sweep", circle, *cli_args)


def test_montecarlo_rejects_bad_input(cli, circle, payload):
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.montecarlo(circle, runs=3)  # no [uncertainty]
    assert err.value.key == "runs" and str(err.value) == cli_error(cli, "montecarlo", circle, "--runs", "3")
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.montecarlo(payload, runs=0)
    assert err.value.key == "runs"
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.montecarlo(payload, runs=2, set={"plant.m4": -1.0})
    assert err.value.key == "plant.m4"
    assert str(err.value) == cli_error(cli, "montecarlo", payload, "--runs", "2", "--set", "plant.m4=-1.0")


def test_study_arguments_are_checked(tmp_path):
    for call, key in [(lambda: cpmsim.sweep(cpmsim.Scenario()), "set"),
                      (lambda: cpmsim.sweep(42, set={"robot.m4": [1.0]}), "scenario"),
                      (lambda: cpmsim.sweep(tmp_path / "none.toml", set={"robot.m4": [1.0]}), "scenario"),
                      (lambda: cpmsim.sweep(cpmsim.Scenario(), ranges={"robot.m4": (1, 2)}), "robot.m4"),
                      (lambda: cpmsim.sweep(cpmsim.Scenario(), set={"robot..m4": [1.0]}), "robot..m4"),
                      (lambda: cpmsim.sweep(cpmsim.Scenario(), set={"robot.m4": []}), "robot.m4"),
                      (lambda: cpmsim.sweep(cpmsim.Scenario(), set={"robot.m4": [1.0]}, runs=-1), "runs")]:
        with pytest.raises(cpmsim.InputError) as err:
            call()
        assert err.value.key == key


def test_ctrl_c_stops_a_study(payload):
    """SIGINT during the runs (GIL released) raises KeyboardInterrupt between jobs, promptly."""
    import signal
    import sys
    import time
    code = ("import signal, sys, cpmsim\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "print('ready', flush=True)\n"
            "try:\n"
            f"    cpmsim.montecarlo({payload!r}, runs=5000, threads=1)\n"
            "except KeyboardInterrupt:\n"
            "    sys.exit(42)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline() == "ready\n"
    time.sleep(1.0)  # in the runs by now (5000 of them take minutes)
    p.send_signal(signal.SIGINT)
    t = time.monotonic()
    assert p.wait(timeout=30) == 42
    assert time.monotonic() - t < 10


def test_results_as_columns_and_grids(source_dir, tmp_path):
    """columns() are the CLI's CSV columns; grid() puts each job at its dimensions' values."""
    import csv
    import os
    import subprocess
    import numpy as np
    from cpmsim import results
    path = source_dir / "scenarios/paper_circle.toml"
    doc = cpmsim.sweep(path, set={"controller.type": ["pd", "pd_gravity", "computed_torque"]},
                       ranges={"plant.m4": (0.3, 1.3, 2), "simulation.duration": (1.0, 2.0, 2)})
    cols = results.columns(doc)
    cli = os.environ.get("CPMSIM_CLI")
    if cli:
        out = tmp_path / "s.csv"
        subprocess.run([cli, "sweep", str(path), "--set", "controller.type=pd,pd_gravity,computed_torque",
                        "--range", "plant.m4=0.3:1.3:2", "--range", "simulation.duration=1:2:2",
                        "--csv", str(out)], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        for name in rows[0]:
            if name in ("status", "health", "message", "controller.type"):
                assert [r[name] for r in rows] == list(cols[name]), name
            else:
                np.testing.assert_array_equal(np.array([float(r[name]) for r in rows]), cols[name],
                                              err_msg=name)
    g = results.grid(doc, "position_rsme")
    assert g.shape == (3, 2, 2)
    laws = doc["dimensions"][0]["values"]
    masses = doc["dimensions"][1]["values"]
    durations = doc["dimensions"][2]["values"]
    for r in doc["results"]:
        i = laws.index(r["values"]["controller.type"])
        j = masses.index(r["values"]["plant.m4"])
        k = durations.index(r["values"]["simulation.duration"])
        assert g[i, j, k] == r["position_rsme"]
    mc = cpmsim.montecarlo(source_dir / "scenarios/montecarlo_payload.toml", runs=5, seed=2,
                           set={"simulation.duration": 1.0})
    assert results.columns(mc)["plant.m4"].shape == (5,)
    assert results.grid(mc, "position_rsme").shape == (5,)


def test_studies_in_simd_lanes_give_the_same_documents(payload, circle):
    """montecarlo and sweep run in SIMD lanes by default (lanes=0, the widest the CPU runs), and
    the document is the same whatever the width and the threads (the lanes compute each run's
    bits: test/sim/lanes_test.cpp)."""
    one = cpmsim.montecarlo(payload, runs=12, seed=3, threads=1, lanes=1)
    assert cpmsim.montecarlo(payload, runs=12, seed=3, threads=2) == one
    for width in (4, 8):
        try:
            assert cpmsim.montecarlo(payload, runs=12, seed=3, threads=1, lanes=width) == one
        except cpmsim.InputError as e:  # a CPU without AVX2 / AVX-512F
            assert "this machine runs lanes of" in str(e)
    sweep = dict(set={"controller.kd": [300.0, 436.0]}, ranges={"robot.m4": (0.3, 1.3, 3)})
    assert cpmsim.sweep(circle, **sweep, threads=1, lanes=1) == cpmsim.sweep(circle, **sweep, threads=2)
    with pytest.raises(cpmsim.InputError, match="--lanes 2: this machine runs lanes of"):
        cpmsim.montecarlo(payload, runs=2, lanes=2)
