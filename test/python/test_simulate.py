"""Runs: the same numbers as the CLI, a trace of views that outlive the result, Python laws."""
import csv
import gc
import os
import subprocess
import weakref

import numpy as np
import pytest

import cpmsim


def test_table3_equals_the_cli(cli_json):
    cli = cli_json("table3")
    rows = cpmsim.table3()
    assert rows == cli["results"]  # every key, every number bit for bit
    assert rows[0]["controller"] == "pd"


def test_table3_does_not_depend_on_threads():
    assert cpmsim.table3(threads=1) == cpmsim.table3(threads=2)


def test_simulate_equals_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/pd_circle.toml"
    cli = cli_json("simulate", str(path))
    r = cpmsim.simulate(cpmsim.load_scenario(path))
    assert r.json == cli
    assert r.metrics == cli["metrics"] and r.status == cli["status"]
    assert r.steps == cli["steps"] and r.complete == cli["complete"]


@pytest.mark.parametrize("name, duration", [("zoh_500hz", None), ("adaptive_payload", 1.0)])
def test_trace_equals_the_cli_csv(source_dir, tmp_path, name, duration):
    """Every column of the CLI's CSV, the adaptive law's estimates too, is the trace's."""
    cli = os.environ.get("CPMSIM_CLI")
    if not cli:
        pytest.skip("CPMSIM_CLI is not set")
    path = source_dir / f"scenarios/{name}.toml"
    out = tmp_path / "trace.csv"
    sets = ["--set", f"simulation.duration={duration}"] if duration else []
    subprocess.run([cli, "simulate", str(path), "--csv", str(out), *sets], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out) as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = np.array([[float(v) for v in row] for row in reader]).T
    scenario = cpmsim.load_scenario(path)
    if duration:
        scenario.set("simulation.duration", duration)
    trace = cpmsim.simulate(scenario).trace
    for column_name, column in zip(header, columns):
        np.testing.assert_array_equal(trace[column_name], column, err_msg=column_name)
    if name == "adaptive_payload":
        assert "E_hat" in header and trace["law_state"].shape == (len(columns[0]), 10)
        np.testing.assert_array_equal(trace["law_state"][:, 3], trace["E_hat"])


def test_trace_arrays_are_views_that_outlive_the_result():
    s = cpmsim.Scenario().set("simulation.duration", 1.0)
    r = cpmsim.simulate(s)
    trace = r.trace
    q, x, e, th12, sat = trace["q"], trace["x"], trace["e"], trace["th12"], trace["saturated"]
    expected = {name: np.array(a) for name, a in trace.items()}  # copies, for later
    # Views of one C++ trace: no copy, read-only, no data of their own.
    assert np.shares_memory(q, x) and x.strides == (24,) and q.strides == (24, 8)
    assert np.shares_memory(th12, trace["theta2"])
    assert not q.flags.owndata and not q.flags.writeable
    with pytest.raises(ValueError):
        q[0, 0] = 1.0
    assert sat.dtype == np.bool_ and sat.shape == (1001, 3)
    alive = weakref.ref(r)
    del r, trace
    gc.collect()
    assert alive() is None  # the Python result is gone; its arrays keep the C++ trace
    for _ in range(3):  # reuse the freed memory, if any were freed
        cpmsim.simulate(s).trace
        np.ones((1001, 3)) * 7.0
    for name, a in {"q": q, "x": x, "e": e, "th12": th12, "saturated": sat}.items():
        np.testing.assert_array_equal(a, expected[name], err_msg=name)
    assert e.base is not None


def test_trace_columns_are_consistent():
    r = cpmsim.simulate(cpmsim.Scenario().set("simulation.duration", 0.5))
    tr = r.trace
    np.testing.assert_array_equal(tr["e"], tr["q_des"] - tr["q"])
    np.testing.assert_array_equal(tr["t"], (np.arange(501) * 10) * 1e-4)  # step k dt
    assert r.metrics["samples"] == 501
    # The metrics of eq. 48 from the arrays.
    assert r.metrics["position_rsme"] == pytest.approx(np.sqrt(np.mean(np.sum(tr["e"] ** 2, axis=1))),
                                                       rel=1e-12)


def test_trace_has_what_the_law_read_and_the_desired_acceleration():
    """q_sensed, qd_sensed and qdd_des are what a Python law is given at each tick (an encoder of
    1 um and velocity by difference, control at 500 Hz, samples at 1 kHz: each tick's values held
    over two samples)."""
    seen = []

    def law(t, q, qd, q_d, qd_d, qdd_d):
        seen.append((t, np.array(q), np.array(qd), np.array(qdd_d)))
        return 400.0 * (q_d - q) + 40.0 * (qd_d - qd)

    s = cpmsim.Scenario().with_({"simulation.duration": 0.2, "simulation.control_rate": 500.0,
                                 "sensors.position_resolution": 1e-6, "sensors.velocity": "difference"})
    tr = cpmsim.simulate(s, controller=law).trace
    assert len(seen) == 101 and len(tr["t"]) == 201
    for k in range(201):
        t, q, qd, qdd = seen[k // 2]
        assert t == tr["t"][k - k % 2]
        np.testing.assert_array_equal(tr["q_sensed"][k], q)
        np.testing.assert_array_equal(tr["qd_sensed"][k], qd)
        if k % 2 == 0:
            np.testing.assert_array_equal(tr["qdd_des"][k], qdd)
    # The encoder: whole micrometres, within half a count of the plant's position at the ticks.
    counts = tr["q_sensed"] / 1e-6
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert np.abs(tr["q_sensed"][::2] - tr["q"][::2]).max() <= 0.5e-6 + 1e-15
    assert tr["ax_d"] is not None and np.shares_memory(tr["ax_d"], tr["qdd_des"])


def pd_law(kp, kd):
    def law(t, q, qd, q_d, qd_d, qdd_d):
        return kp * (q_d - q) + kd * (qd_d - qd)
    return law


def test_python_pd_reproduces_the_builtin_pd():
    s = cpmsim.paper_scenario("pd").set("simulation.duration", 1.0)
    builtin = cpmsim.simulate(s)
    python = cpmsim.simulate(s, controller=pd_law(12691.0, 436.0))
    assert python.status["code"] == "ok" and python.controller_evaluations == builtin.controller_evaluations
    for name in ("q", "qd", "e", "force", "requested", "theta1"):
        np.testing.assert_allclose(python.trace[name], builtin.trace[name], rtol=0, atol=1e-12, err_msg=name)
    for key, value in builtin.metrics.items():
        if key == "actuators":  # each actuator's sizing figures (None: no whole period)
            for a, figures in value.items():
                for k, v in figures.items():
                    got = python.metrics[key][a][k]
                    assert (got is None and v is None) or got == pytest.approx(v, rel=1e-12, abs=1e-12), (a, k)
        elif value is None:
            assert python.metrics[key] is None, key
        else:
            assert python.metrics[key] == pytest.approx(value, rel=1e-12, abs=1e-12), key


def test_python_pd_with_a_sampled_controller():
    s = cpmsim.paper_scenario("pd").set("simulation.duration", 0.5).set("simulation.control_rate", 1000.0)
    builtin = cpmsim.simulate(s)
    python = cpmsim.simulate(s, controller=pd_law(np.full(3, 12691.0), np.full(3, 436.0)))
    assert python.controller_evaluations == builtin.controller_evaluations == 501
    np.testing.assert_allclose(python.trace["q"], builtin.trace["q"], rtol=0, atol=1e-12)


def test_an_exception_in_the_law_ends_the_run_and_is_raised():
    s = cpmsim.Scenario().set("simulation.duration", 1.0)
    calls = []

    def law(t, q, qd, q_d, qd_d, qdd_d):
        calls.append(t)
        if t >= 0.25:
            raise ZeroDivisionError("the law failed at t = %g" % t)
        return np.zeros(3)

    with pytest.raises(ZeroDivisionError, match="the law failed") as err:
        cpmsim.simulate(s, controller=law)
    partial = err.value.cpmsim_result
    assert partial.status["code"] == "non_finite" and not partial.complete
    assert partial.status["time"] == pytest.approx(0.25, abs=1e-4)
    assert partial.trace["t"][-1] <= 0.25 and calls[-1] >= 0.25
    assert len(calls) == partial.controller_evaluations  # no call after the failure


@pytest.mark.parametrize("returned", [[1.0, 2.0], "force", None, np.zeros((3, 1))])
def test_a_law_returning_no_three_forces_raises(returned):
    with pytest.raises((ValueError, TypeError)):
        cpmsim.simulate(cpmsim.Scenario(), controller=lambda *args: returned)


def test_a_law_returning_nan_stops_the_run():
    r = cpmsim.simulate(cpmsim.Scenario(), controller=lambda *args: [0.0, float("nan"), 0.0])
    assert r.status["code"] == "non_finite" and not r.complete


def test_controller_must_be_callable():
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.simulate(cpmsim.Scenario(), controller=3)
    assert err.value.key == "controller"


def test_sizing_and_moves_from_the_trace(source_dir):
    # The figures of docs/sizing.md, recomputed from the run's own numpy trace.
    r = cpmsim.simulate(cpmsim.load_scenario(source_dir / "scenarios/waypoints.toml"))
    tr = r.trace
    t, F, v, e = tr["t"], tr["force"], tr["qd"], np.linalg.norm(tr["e"], axis=1)
    for i, a in enumerate("xyz"):
        s = r.metrics["actuators"][a]
        p = F[:, i] * v[:, i]
        assert s["peak_force"] == pytest.approx(np.abs(F[:, i]).max(), rel=1e-9)
        assert s["rms_force"] == pytest.approx(np.sqrt(np.mean(F[:, i] ** 2)), rel=1e-9)
        assert s["peak_power"] == pytest.approx(np.abs(p).max(), rel=1e-9)
        assert s["net_work"] == pytest.approx(np.sum(np.diff(t) * (p[1:] + p[:-1]) / 2),
                                              rel=1e-9, abs=1e-12)
    moves = r.moves
    assert moves == r.json["moves"] and r.cycle_time == r.json["cycle_time"]
    assert len(moves) >= 1
    for m in moves:
        k = int(np.argmin(np.abs(t - m["arrival"])))
        assert m["arrival_error"] == pytest.approx(e[k], rel=1e-12)
