"""The studies: the CLI's JSON numbers, independent of the thread count."""
import pytest

import cpmsim


def without_wall_time(j):
    j = dict(j)
    j.pop("wall_time", None)
    return j


def test_feasibility_equals_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/paper_circle.toml"
    assert cpmsim.feasibility(cpmsim.load_scenario(path)) == cli_json("feasibility", str(path))


def test_stability_equals_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/pick_and_place.toml"
    py = cpmsim.stability(cpmsim.load_scenario(path), points=5)
    assert py == cli_json("stability", str(path), "--points", "5")
    assert py["stable"] and py["gain_margin"] > 2 and len(py["results"]) == 5
    # Gains past the margin: unstable at every point.
    s = cpmsim.load_scenario(path)
    k = 1.05 * py["gain_margin"]
    s.set("controller.kp", 40000.0 * k).set("controller.kd", 800.0 * k)
    bad = cpmsim.stability(s, points=5, margins=False)
    assert not bad["stable"] and "gain_margin" not in bad


def test_retime_equals_the_cli_and_its_scenario_runs(cli_json, source_dir):
    path = source_dir / "scenarios/line.toml"
    py = cpmsim.retime(cpmsim.load_scenario(path))
    retimed = py.pop("retimed_scenario")
    assert py == cli_json("retime", str(path))
    assert py["optimal_duration"] <= py["written_duration"] < py["uniform_duration"]
    run = cpmsim.simulate(retimed)
    # the run covers the written trajectory (and the rest line.toml keeps after it)
    assert run.ok and run.trace["t"][-1] >= py["written_duration"] - 1e-12
    # the forces the written timing asks for, within max_force: no sample saturated
    assert run.metrics["saturated_fraction"] == 0.0


def test_size_equals_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/paper_circle.toml"
    # The paper's scenario with PD and feedforward at Table 3's gains, as --set gives them.
    s = cpmsim.paper_scenario("pd_feedforward")
    s.set("simulation.duration", 2.0)
    py = cpmsim.size(s, threads=2)
    args = ["--set", "controller.type=pd_feedforward", "--set", "simulation.duration=2.0"]
    cli = cli_json("size", str(path), *args)
    tried = lambda d: [(p["max_force"], p["meets"]) for p in d["probes"]]
    assert py["max_force"] == cli["max_force"] and tried(py) == tried(cli)
    assert py["at"]["meets"] and not py["below"]["meets"]


def test_postures_equal_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/line.toml"
    py = cpmsim.postures(cpmsim.load_scenario(path), threads=2)
    assert py == cli_json("postures", str(path))
    assert py == cpmsim.postures(cpmsim.load_scenario(path), threads=1)


def test_tune_equals_the_cli(cli_json, source_dir):
    path = source_dir / "scenarios/paper_circle.toml"
    py = cpmsim.tune(cpmsim.load_scenario(path), controller="computed_torque", threads=2)
    cli = cli_json("tune", str(path), "--controller", "computed_torque")
    assert without_wall_time(py) == without_wall_time(cli)
    one = cpmsim.tune(cpmsim.load_scenario(path), controller="computed_torque", threads=1)
    assert without_wall_time(one) == without_wall_time(py)


def test_study_arguments_are_checked():
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.tune(cpmsim.Scenario(), controller="pid")
    assert err.value.key == "controller"
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.tune(cpmsim.Scenario(), objective="fast")
    assert err.value.key == "objective"


def test_compare_is_the_cli_json(cli_json, source_dir):
    """compare() returns `cpmsim compare --json`'s document, per-law overrides included."""
    path = source_dir / "scenarios/compare_payload.toml"
    doc = cpmsim.compare(path, controllers="pd,computed_torque+fc,sliding_mode",
                         set={"simulation.duration": 1.0, "sliding_mode:controller.phi": 0.01})
    cli = cli_json("compare", str(path), "--controllers", "pd,computed_torque+fc,sliding_mode",
                   "--set", "simulation.duration=1.0", "--set", "sliding_mode:controller.phi=0.01")
    assert doc == cli
    # A law named alone is both its entries (without and with friction compensation).
    assert [r["controller"] for r in doc["results"]] == ["pd", "pd+fc", "computed_torque+fc", "sliding_mode"]
    with pytest.raises(cpmsim.InputError):
        cpmsim.compare(path, controllers="pd,no_such_law")


def test_identify_is_the_cli_json_on_the_same_data(cli_json, source_dir, tmp_path):
    """identify() on a run, on its arrays and on its CSV gives `cpmsim identify --json` bit for bit."""
    import os
    import subprocess
    path = source_dir / "scenarios/identification_experiment.toml"
    run = cpmsim.simulate(path)
    csv = tmp_path / "run.csv"
    subprocess.run([os.environ["CPMSIM_CLI"], "simulate", str(path), "--csv", str(csv)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    cli = cli_json("identify", str(csv), "--scenario", str(path))
    from_csv = cpmsim.identify(csv, scenario=path)
    assert from_csv == cli
    arrays = {"t": run.trace["t"], "q": run.trace["q"], "F": run.trace["force"]}
    for data in (run, arrays):
        doc = cpmsim.identify(data, scenario=path)
        assert doc.pop("source") != cli["source"]
        assert doc == {k: v for k, v in cli.items() if k != "source"}
    with pytest.raises(cpmsim.InputError, match="no 'F'"):
        cpmsim.identify({"t": arrays["t"], "q": arrays["q"]})


def test_export_mjcf_is_the_cli_file(source_dir, tmp_path):
    import os
    import subprocess
    cli = os.environ.get("CPMSIM_CLI")
    if not cli:
        pytest.skip("CPMSIM_CLI is not set")
    path = source_dir / "scenarios/robot_payload.toml"
    out = tmp_path / "m.xml"
    subprocess.run([cli, "export-mjcf", str(path), "-o", str(out), "--link2", "rod",
                    "--integrator", "implicit"], check=True, stdout=subprocess.DEVNULL)
    assert cpmsim.export_mjcf(path, link2="rod", integrator="implicit") == out.read_text()
    with pytest.raises(cpmsim.InputError, match="integrator"):
        cpmsim.export_mjcf(path, integrator="rk4")


def test_workspace_is_the_cli_json_and_csv(cli_json, source_dir, tmp_path):
    import os
    import subprocess
    import numpy as np
    path = source_dir / "scenarios/paper_circle.toml"
    args = ("--resolution", "0.05", "--margin", "0.2", "--refine", "2")
    py = cpmsim.workspace(path, resolution=0.05, margin=0.2, refine=2)
    points = py.pop("points")
    samples = py.pop("path_samples")
    assert py == cli_json("workspace", str(path), *args)
    # The points are the CLI's CSV, column for column (17 digits: the same doubles).
    csv = tmp_path / "w.csv"
    subprocess.run([os.environ["CPMSIM_CLI"], "workspace", str(path), *args, "--csv", str(csv)],
                   check=True, stdout=subprocess.DEVNULL)
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert points["q"].shape == (py["usable_points"], 3) and rows.shape[0] == py["usable_points"]
    np.testing.assert_array_equal(points["q"], rows[:, 0:3])
    np.testing.assert_array_equal(points["min_measure"], rows[:, 3])
    np.testing.assert_array_equal(points["min_limb"], rows[:, 4].astype(np.int64))
    np.testing.assert_array_equal(points["mass_condition"], rows[:, 5])
    np.testing.assert_array_equal(points["holding_force"], rows[:, 6:9])
    np.testing.assert_array_equal(points["force_capability"], rows[:, 9])
    assert points["min_measure"].min() >= 0.2
    # The path samples run over the scenario's circle, of radius 0.175 m about (0.425, 0.425,
    # 0.3) m, from its start P1 = (0.6, 0.425, 0.3) m, once round.
    assert samples.shape == (400, 3)
    np.testing.assert_allclose(np.linalg.norm(samples - [0.425, 0.425, 0.3], axis=1), 0.175,
                               rtol=1e-12)
    np.testing.assert_allclose(samples[0], [0.6, 0.425, 0.3], atol=1e-12)
    np.testing.assert_allclose(samples.mean(axis=0)[:2], [0.425, 0.425], atol=2e-3)
    assert "points" not in cpmsim.workspace(path, resolution=0.1, points=False)
    with pytest.raises(cpmsim.InputError, match="resolution"):
        cpmsim.workspace(path, resolution=0.0)


def test_design_is_the_cli_json(cli_json, source_dir):
    path = source_dir / "scenarios/paper_circle.toml"
    py = cpmsim.design(path, vary={"robot.L1": (0.35, 0.65), "robot.L2": (0.25, 0.5)},
                       objectives=["workspace_volume", "peak_force"], population=8, generations=2)
    scenarios = py.pop("front_scenarios")
    cli = cli_json("design", str(path), "--vary", "robot.L1=0.35:0.65", "--vary", "robot.L2=0.25:0.5",
                   "--objectives", "workspace_volume,peak_force", "--population", "8",
                   "--generations", "2")
    assert py == cli
    # Each front member's Scenario has the member's lengths, and its volume is workspace()'s.
    assert len(scenarios) == len(py["front"]) >= 1
    for s, m in zip(scenarios, py["front"]):
        robot = s.to_dict()["robot"]
        assert (robot["L1"], robot["L2"]) == (m["design"]["robot.L1"], m["design"]["robot.L2"])
    w = cpmsim.workspace(scenarios[0], resolution=0.04, refine=2, points=False)
    assert w["volume"] == py["front"][0]["objectives"]["workspace_volume"]
    with pytest.raises(cpmsim.InputError, match="objectives speed"):
        cpmsim.design(path, vary={"robot.L1": (0.4, 0.6)}, objectives="speed")


def test_design_resumes_from_a_truncated_journal(source_dir, tmp_path):
    # A search with a journal, the journal cut part-way as a kill leaves it (its last line cut
    # short), and the same call again: the result of the uninterrupted search without a journal,
    # every key and every number, with the kept evaluations read instead of computed.
    path = source_dir / "scenarios/paper_circle.toml"
    kw = dict(vary={"robot.L1": (0.35, 0.65), "robot.L2": (0.25, 0.5)},
              objectives=["workspace_volume", "peak_force"], population=8, generations=3,
              resolution=0.08, threads=2)
    whole = cpmsim.design(path, **kw)
    journal = tmp_path / "design.partial"
    first = cpmsim.design(path, resume=journal, **kw)
    assert first.pop("resumed_evaluations") == 0 and first == whole
    lines = journal.read_text().splitlines(keepends=True)
    assert lines[0].startswith("# cpmsim design journal 1: ")
    assert lines[1] == "robot.L1,robot.L2,feasible,violation,workspace_volume,peak_force\n"
    evaluations = len(lines) - 2
    assert evaluations == whole["evaluations"] == 8 * 4 + 1
    kept = evaluations // 2
    cut = lines[2 + kept]
    journal.write_text("".join(lines[:2 + kept]) + cut[:len(cut) // 2])
    resumed = cpmsim.design(path, resume=journal, **dict(kw, threads=1))
    read = resumed.pop("resumed_evaluations")
    assert kept <= read < evaluations, read
    assert resumed == whole
    # The journal stays, whole again: the same call reads every evaluation from it.
    again = cpmsim.design(path, resume=journal, **kw)
    assert again.pop("resumed_evaluations") == evaluations and again == whole
    with pytest.raises(cpmsim.InputError, match="design.partial"):
        cpmsim.design(path, resume=journal, **dict(kw, seed=2))


def test_excite_is_the_cli_json_and_its_scenario_the_cli_file(cli_json, source_dir, tmp_path):
    import os
    import subprocess
    path = source_dir / "scenarios/identification_fourier.toml"
    args = {"duration": 5.0, "harmonics": 3, "restarts": 0, "max_evaluations": 300}
    py = cpmsim.excite(path, **args)
    scenario = py.pop("scenario")
    cli_args = ("--duration", "5", "--harmonics", "3", "--restarts", "0", "--max-evaluations", "300")
    assert py == cli_json("excite", str(path), *cli_args)
    # The scenario runs the excitation that -o writes: the same [trajectory], key for key.
    out = tmp_path / "e.toml"
    subprocess.run([os.environ["CPMSIM_CLI"], "excite", str(path), *cli_args, "-o", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    assert scenario.to_dict()["trajectory"] == cpmsim.load_scenario(out).to_dict()["trajectory"]
    assert scenario.to_dict()["trajectory"] == py["trajectory"]
    with pytest.raises(cpmsim.InputError, match="harmonics"):
        cpmsim.excite(path, duration=5.0, harmonics=1)


def test_train_anfis_is_the_cli_json_and_model_on_the_same_data(cli_json, source_dir, tmp_path):
    """train_anfis() on a run's CSV writes `cpmsim train-anfis -o`'s model file byte for byte and
    returns its --json (the same evaluations); from the run itself only 'source' differs."""
    import os
    import subprocess
    train = source_dir / "test/anfis/train.toml"
    circle = source_dir / "test/anfis/circle_pd.toml"
    csv = tmp_path / "train.csv"
    subprocess.run([os.environ["CPMSIM_CLI"], "simulate", str(train), "--csv", str(csv)], check=True,
                   stdout=subprocess.DEVNULL)
    cli_model = tmp_path / "cli_model.json"
    cli = cli_json("train-anfis", str(csv), "-o", str(cli_model), "--epochs", "4", "--membership", "3",
                   "--evaluate", str(circle))
    model = tmp_path / "py_model.json"
    doc = cpmsim.train_anfis(csv, model, epochs=4, membership=3, evaluate=[circle])
    assert model.read_bytes() == cli_model.read_bytes()
    assert doc.pop("model") == str(model) and cli.pop("model") == str(cli_model)
    assert doc == cli
    assert doc["evaluations"][0]["scenario"] == str(circle)
    # The same data from the run in memory, and a scenario object to evaluate along.
    from_run = cpmsim.train_anfis(cpmsim.simulate(train), tmp_path / "m2.json", epochs=4, membership=3,
                                  evaluate=[cpmsim.load_scenario(circle)])
    assert from_run.pop("source") != doc["source"]
    assert from_run.pop("model") == str(tmp_path / "m2.json")
    assert from_run == {k: v for k, v in doc.items() if k != "source"}
    with pytest.raises(cpmsim.InputError, match="--membership = 0") as e:
        cpmsim.train_anfis(csv, tmp_path / "m3.json", membership=0)
    assert e.value.key == "membership"
    with pytest.raises(cpmsim.InputError, match="inputs = all"):
        cpmsim.train_anfis(csv, tmp_path / "m3.json", inputs="all")
    assert not (tmp_path / "m3.json").exists()


def _without_timings(doc):
    """A validate document without its wall times (seconds, seconds_ours, seconds_mujoco)."""
    if isinstance(doc, dict):
        return {k: _without_timings(v) for k, v in doc.items() if not k.startswith("seconds")}
    if isinstance(doc, list):
        return [_without_timings(v) for v in doc]
    return doc


def test_validate_is_the_cli_json(cli_json, source_dir):
    """validate() gives `cpmsim validate --json` (every number but the wall times)."""
    if not hasattr(cpmsim, "validate"):
        pytest.skip("no validate")
    path = source_dir / "scenarios/robot_friction.toml"
    sets = ["plant.friction.breakaway=[3,3,4]", "simulation.duration=0.3"]
    args = [a for s in sets for a in ("--set", s)]
    cli = cli_json("validate", str(path), "--controller", "scenario", *args)
    scenario = cpmsim.load_scenario(path).with_({"plant.friction.breakaway": [3, 3, 4],
                                                 "simulation.duration": 0.3})
    doc = cpmsim.validate(scenario, controller="scenario")
    assert doc["schema"] == "cpmsim-validate/2" and "friction" in doc
    # The scenario's source and its --set notes say how it was made; the rest is the same.
    for d in (doc, cli):
        d.pop("scenario")
    assert _without_timings(doc) == _without_timings(cli)
    with pytest.raises(cpmsim.InputError, match="controller = some"):
        cpmsim.validate(scenario, controller="some")
