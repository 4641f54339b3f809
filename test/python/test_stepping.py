"""cpmsim.Simulator: the closed loop stepped from Python, against simulate() and the dynamics."""
import numpy as np
import pytest

import cpmsim


def run_to_end(sim, n=1):
    while sim.step(n):
        pass
    return sim.result()


@pytest.mark.parametrize("name, duration", [("paper_circle", None), ("robot_payload_friction", None),
                                            ("adaptive_payload", 1.0), ("pick_and_place", 0.5)])
def test_stepping_a_whole_run_is_simulate_bit_for_bit(source_dir, name, duration):
    sc = cpmsim.load_scenario(source_dir / f"scenarios/{name}.toml")
    if duration:
        sc.set("simulation.duration", duration)
    reference = cpmsim.simulate(sc)
    sim = cpmsim.Simulator(sc)
    assert not sim.done and sim.state["t"] == 0.0
    stepped = run_to_end(sim)
    assert sim.done and not sim.step()  # no step after the end
    for key, column in reference.trace.items():
        assert np.array_equal(stepped.trace[key], column), key
    assert stepped.json["metrics"] == reference.json["metrics"]
    assert stepped.json["status"] == reference.json["status"]
    assert stepped.steps == reference.steps
    # In chunks, and again after reset(): the same bytes.
    sim.reset()
    assert not sim.done and sim.state["t"] == 0.0
    again = run_to_end(sim, 7)
    for key, column in reference.trace.items():
        assert np.array_equal(again.trace[key], column), key


def test_the_adaptive_laws_estimates_are_in_the_state(source_dir):
    sc = cpmsim.load_scenario(source_dir / "scenarios/adaptive_payload.toml").with_("simulation.duration", 0.2)
    sim = cpmsim.Simulator(sc)
    start = sim.state["law"]
    assert set(start) == {"A_hat", "B_hat", "C_hat", "E_hat", "fv_x_hat", "fv_y_hat", "fv_z_hat",
                          "FC_x_hat", "FC_y_hat", "FC_z_hat"}
    run = run_to_end(sim)
    # The state at the end is the trace's last sample of the estimates.
    assert sim.state["law"]["E_hat"] == run.trace["E_hat"][-1] != start["E_hat"]


def test_an_external_force_that_cancels_gravity_holds_the_platform(source_dir):
    sc = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    sim = cpmsim.Simulator(sc, controller="external")
    q0 = np.array([0.5, 0.4, 0.3])
    sim.reset(q0=q0, qd0=[0.0, 0.0, 0.0])
    assert np.array_equal(sim.state["q"], q0)
    # At rest, M q'' = F - K(q): F = K(q0) (the inverse dynamics at rest) keeps it there.
    hold = cpmsim.inverse_dynamics(sc.model, q0, np.zeros(3), np.zeros(3))
    sim.set_force(hold)
    sim.step(2000)
    s = sim.state
    assert s["t"] == pytest.approx(0.2)
    assert np.abs(s["q"] - q0).max() < 1e-12 and np.abs(s["qd"]).max() < 1e-10
    assert np.array_equal(s["force"], hold) and np.array_equal(s["requested"], hold)
    # A force above it accelerates the platform as the forward dynamics say, to O(dt^2).
    extra = np.array([1.0, -2.0, 3.0])
    sim.reset(q0=q0, qd0=[0.0, 0.0, 0.0])
    sim.set_force(hold + extra)
    sim.step(1)
    qdd = cpmsim.forward_dynamics(sc.model, q0, np.zeros(3), hold + extra)
    assert np.allclose(sim.state["qd"] / sim.dt, qdd, rtol=1e-3, atol=1e-6)


def test_a_python_law_steps_as_it_simulates(source_dir):
    sc = cpmsim.load_scenario(source_dir / "scenarios/line.toml")
    kp, kd = 2000.0, 90.0
    law = lambda t, q, qd, q_d, qd_d, qdd_d: kp * (q_d - q) + kd * (qd_d - qd)  # noqa: E731
    reference = cpmsim.simulate(sc, law)
    stepped = run_to_end(cpmsim.Simulator(sc, law), 50)
    for key, column in reference.trace.items():
        assert np.array_equal(stepped.trace[key], column), key


def test_bad_calls_say_what_was_expected(source_dir):
    sc = cpmsim.load_scenario(source_dir / "scenarios/paper_circle.toml")
    with pytest.raises(cpmsim.InputError, match="controller=\"external\""):
        cpmsim.Simulator(sc).set_force([0.0, 0.0, 0.0])
    with pytest.raises(cpmsim.InputError, match="3 finite forces"):
        cpmsim.Simulator(sc, "external").set_force([0.0, np.nan, 0.0])
    with pytest.raises(cpmsim.InputError, match="expected None"):
        cpmsim.Simulator(sc, "outside")
    with pytest.raises(cpmsim.InputError, match="n = 0"):
        cpmsim.Simulator(sc).step(0)
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.Simulator(sc).reset(q0=[5.0, 5.0, 5.0])  # out of reach
    assert err.value.key == "simulation.initial_position"
