"""Scenarios: files and text parsed as the CLI does, keys set and validated like the file."""
import pytest

import cpmsim


def test_load_scenario_equals_the_defaults(source_dir):
    s = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    def meaning(scenario):
        d = scenario.to_dict()
        assert d.pop("source") == scenario.source
        return d

    assert meaning(s) == meaning(cpmsim.Scenario()) == meaning(cpmsim.paper_scenario())
    assert s.source.endswith("paper_circle.toml")


def test_parse_scenario_reports_file_line_and_key():
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.parse_scenario("[robot]\nm4 = -2.0\n", "mine.toml")
    assert err.value.key == "robot.m4"
    assert str(err.value) == "mine.toml:2:6: robot.m4 = -2.0: must be a finite number > 0 [kg]"


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.load_scenario(tmp_path / "none.toml")
    assert "no such file" in str(err.value)


def test_set_replaces_in_place_and_keeps_the_lines(source_dir):
    s = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    before = s.text.splitlines()
    s.set("robot.m4", 1.3).set("controller.kp", [2000, 2100.5, 2200])
    after = s.text.splitlines()
    assert len(after) == len(before)
    assert s.to_dict()["robot"]["m4"] == 1.3
    assert s.to_dict()["controller"]["kp"] == [2000.0, 2100.5, 2200.0]
    assert s.model.m4 == 1.3
    # A later error is located on the file's own line.
    with pytest.raises(cpmsim.InputError) as err:
        s.set("robot.m3", -1.0)
    line = next(i for i, l in enumerate(before, 1) if l.startswith("m3"))
    assert str(err.value).startswith(f"{s.source}:{line}:")


def test_set_adds_keys_and_tables():
    s = cpmsim.Scenario()
    s.set("plant.type", "model").set("simulation.duration", 1.0).set("robot.posture", (1, 1, 1))
    d = s.to_dict()
    assert d["simulation"]["duration"] == 1.0 and d["robot"]["posture"] == [1, 1, 1]
    s.set("simulation.dt", 2e-4)  # an existing key of an added table
    assert s.to_dict()["simulation"]["dt"] == 2e-4 and s.to_dict()["simulation"]["duration"] == 1.0


@pytest.mark.parametrize("key, value, message", [
    ("robot.m4", -1.0, "robot.m4 = -1.0: must be a finite number > 0 [kg]"),
    ("robot.mass", 1.0, "unknown key 'robot.mass'"),
    ("simulation.dt", 3e-4, "simulation.sample_rate"),
    ("controller.type", "pid", "controller.type = 'pid': expected"),
    ("controller.kp", [1, 2], "controller.kp"),
    ("trajectory.radius", 5.0, ""),
    ("robots.m4", 1.0, "unknown key 'robots'"),
    ("robot..m4", 1.0, "expected a dotted key"),
])
def test_set_rejects_bad_keys_and_leaves_the_scenario(key, value, message):
    s = cpmsim.Scenario()
    text = s.text
    with pytest.raises(cpmsim.InputError) as err:
        s.set(key, value)
    assert message in str(err.value)
    assert err.value.key.split("[")[0] in (key, "trajectory", "simulation.sample_rate", "robots",
                                           "controller.kp")
    assert s.text == text and s.to_dict() == cpmsim.Scenario().to_dict()


def test_set_key_error_names_the_key():
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.Scenario().set("actuators.max_force", -5)
    assert err.value.key == "actuators.max_force"


def test_copy_is_independent():
    a = cpmsim.Scenario()
    b = a.copy().set("robot.m4", 2.0)
    assert a.to_dict()["robot"]["m4"] == 0.3 and b.to_dict()["robot"]["m4"] == 2.0


@pytest.mark.parametrize("scenario, law, dropped", [
    # PD + gravity's gains in N/m are no computed-torque gains (1/s^2): dropped, Table 3's taken.
    ("spline.toml", "computed_torque", ["kp", "kd"]),
    # Sliding mode's own settings are no PD's.
    ("sliding_mode_payload.toml", "pd", ["rho", "eta", "phi"]),
])
def test_set_controller_type_drops_the_old_laws_keys_as_the_cli_does(cli_json, source_dir, scenario, law, dropped):
    path = source_dir / "scenarios" / scenario
    s = cpmsim.load_scenario(path)
    before = s.text
    with pytest.warns(UserWarning) as record:
        s.set("controller.type", law)
    messages = " ".join(str(w.message) for w in record)
    assert f"set('controller.type', '{law}')" in messages
    # "the scenario's controller.kd and kp, gains of ...": each key named once.
    named = messages.split("the scenario's ")[1].split(", gains")[0].split(", settings")[0]
    assert sorted(named.replace("controller.", "").replace(" and ", ", ").split(", ")) == sorted(dropped), named
    for key in dropped:
        assert not any(l.split("=")[0].strip() == key for l in s.text.splitlines()), key
    # The other lines are kept as written.
    kept = [l for l in before.splitlines() if l.split("=")[0].strip() not in dropped + ["type"]]
    assert [l for l in s.text.splitlines() if not l.startswith("type")] == kept
    # The scenario is what the command line's --set makes of the file (its notes say the same).
    cli = cli_json("simulate", path, "--set", f"controller.type={law}", "--set", "simulation.duration=0.05")
    s.set("simulation.duration", 0.05)
    assert cpmsim.simulate(s).json["scenario"] == {**cli["scenario"], "source": s.source}


def test_set_controller_type_to_the_same_law_or_gains_afterwards_warns_nothing(source_dir):
    import warnings
    s = cpmsim.load_scenario(source_dir / "scenarios/spline.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.set("controller.type", "pd_gravity")  # the same law: its gains stay
        assert s.to_dict()["controller"]["kp"] == [8507.0, 8507.0, 8507.0]
    with pytest.warns(UserWarning):
        s.set("controller.type", "computed_torque")
    s.set("controller.kp", 400.0)  # then the new law's own gains
    assert s.to_dict()["controller"]["kp"] == [400.0, 400.0, 400.0]


def test_with_returns_a_changed_copy_and_leaves_the_scenario(source_dir):
    s = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    text = s.text
    t = s.with_("plant.m4", 1.3)
    assert s.text == text and s.to_dict()["plant"]["m4"] == 0.3
    assert t.to_dict()["plant"]["m4"] == 1.3 and t != s
    # The dict form sets the keys in order, as set() one after the other would.
    u = s.with_({"plant.m4": 1.3, "controller.kd": 90})
    v = s.copy()
    v.set("plant.m4", 1.3).set("controller.kd", 90)
    assert u == v and u.text == v.text
    # A bad value raises as set() does, and nothing changes.
    with pytest.raises(cpmsim.InputError) as err:
        s.with_("robot.m4", -1.0)
    assert err.value.key == "robot.m4" and s.text == text


def test_scenarios_compare_by_meaning(source_dir):
    s = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    # The defaults written out or left out, comments, another source: the same scenario.
    assert s == cpmsim.Scenario() == cpmsim.parse_scenario("# nothing set\n", "other.toml")
    assert s != s.with_("simulation.dt", 2e-4)
    with pytest.raises(TypeError):
        hash(s)  # mutable (set), so not hashable


def test_scenarios_and_models_pickle_and_copy(source_dir):
    import copy
    import pickle
    s = cpmsim.load_scenario(source_dir / "scenarios/robot_payload_friction.toml").with_(
        "controller.kd", 95.5)
    for t in (pickle.loads(pickle.dumps(s)), copy.deepcopy(s), copy.copy(s)):
        assert t == s and t.text == s.text and t.source == s.source
        assert cpmsim.simulate(t).json["metrics"] == cpmsim.simulate(s).json["metrics"]
    for m in (cpmsim.Model(), cpmsim.Model(L1=0.55, m4=1.0 / 3.0, posture=[1, 1, -1], viscous=[1, 2, 3]),
              cpmsim.Model(A=1.9, B=0.12, C=6.3, E=37.1, gravity=[0.0, 9.81, 0.0])):
        back = pickle.loads(pickle.dumps(m))
        assert back == m and repr(back) == repr(m)
        assert back.E == m.E and back.from_base_parameters == m.from_base_parameters
        assert copy.deepcopy(m) == m


def test_functions_take_a_scenario_files_path(source_dir):
    import pathlib
    path = source_dir / "scenarios/line.toml"
    by_path = cpmsim.simulate(str(path))
    by_scenario = cpmsim.simulate(cpmsim.load_scenario(path))
    assert by_path.json == by_scenario.json
    assert cpmsim.simulate(pathlib.Path(path)).json == by_scenario.json
    assert cpmsim.feasibility(path) == cpmsim.feasibility(cpmsim.load_scenario(path))
    with pytest.raises(cpmsim.InputError):
        cpmsim.simulate(source_dir / "scenarios/no_such.toml")


def test_paper_scenario_for_every_law():
    for law in ("pd", "pd_gravity", "pd_feedforward", "computed_torque", "adaptive", "sliding_mode"):
        s = cpmsim.paper_scenario(law)
        assert s.to_dict()["controller"]["type"] == law
        # The same scenario as the paper's with the type set (Table 3's gains or the law's defaults).
        assert s == cpmsim.Scenario().with_("controller.type", law)
    with pytest.raises(cpmsim.InputError, match="anfis_model"):
        cpmsim.paper_scenario("anfis_pd")
    with pytest.raises(cpmsim.InputError):
        cpmsim.paper_scenario("pid")


def test_trajectory_is_the_circle_and_the_runs_desired_motion(source_dir):
    import numpy as np
    sc = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    tr = sc.trajectory
    assert (tr.type, tr.duration, tr.period) == ("circle", 4.0, 0.0)
    # The closed form of the file's circle: centre (0.425, 0.425, 0.3) m, radius 0.175 m,
    # omega = pi / 2 rad/s, phase 0.
    t = np.linspace(0.0, 4.0, 41)
    w, r = np.pi / 2, 0.175
    d = tr.at(t)
    assert d["q"].shape == d["qd"].shape == d["qdd"].shape == (41, 3)
    np.testing.assert_allclose(d["q"][:, 0], 0.425 + r * np.cos(w * t), atol=1e-15)
    np.testing.assert_allclose(d["q"][:, 1], 0.425 + r * np.sin(w * t), atol=1e-15)
    np.testing.assert_allclose(d["qd"][:, 0], -r * w * np.sin(w * t), atol=1e-15)
    np.testing.assert_allclose(d["qdd"][:, 1], -r * w * w * np.sin(w * t), atol=1e-15)
    np.testing.assert_array_equal(d["q"][:, 2], 0.3)
    one = tr.at(1.0)
    assert one["q"].shape == (3,)
    np.testing.assert_array_equal(one["q"], d["q"][10])
    # The run's desired positions are the trajectory's at the trace's times, bit for bit.
    run = cpmsim.simulate(sc)
    np.testing.assert_array_equal(tr.at(run.trace["t"])["q"], run.trace["q_des"])
    with pytest.raises(cpmsim.InputError, match="t\\[1\\] = nan"):
        tr.at([0.0, float("nan")])


def test_with_checks_the_reach_only_for_keys_that_can_move_it():
    # A mass cannot move the reach: its other checks still run. A length can: the trajectory
    # check runs again and refuses a link 2 too short for the circle.
    sc = cpmsim.paper_scenario()
    with pytest.raises(cpmsim.InputError, match=r"robot.m4 = -1.0: must be a finite number > 0"):
        sc.with_("robot.m4", -1.0)
    with pytest.raises(cpmsim.InputError, match="cannot follow the scenario's motion"):
        sc.with_("robot.L2", 0.2)
    with pytest.raises(cpmsim.InputError, match="stroke"):
        sc.with_("robot.stroke", [0.5, 0.6])
    # What it skips is what the base passed: the changed scenario equals the one read whole.
    heavy = sc.with_("robot.m4", 1.3)
    assert heavy == cpmsim.parse_scenario(heavy.text)
