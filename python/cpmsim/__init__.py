"""cpmsim: model, control and simulation of the 3-PRRR Cartesian Parallel Manipulator.

The Python face of the C++ library (names as in C++, numbers and dictionary keys as in the
CLI's JSON):

- ``Model(**robot_keys)``: the robot (defaults: the paper's, Tables 1-2), its parameters as
  attributes;
- ``inverse_kinematics``, ``inverse_dynamics``, ``forward_dynamics``, ``dynamics_terms``,
  ``joint_forces`` (the forces at the passive joints, docs/joint-forces.md): on one state
  (arrays of shape (3,)) or many (shape (N, 3)), looping in C++;
- ``load_scenario(path)``, ``parse_scenario(text)``, ``paper_scenario(controller)``, and
  ``Scenario.set(key, value)`` to change a key before a run;
- ``simulate(scenario, controller=None)``: a ``SimulationResult`` with ``status``, ``metrics``
  and ``trace`` (numpy views of the C++ trace, named as the CSV's columns); ``controller`` may
  be a Python function ``f(t, q, qd, q_d, qd_d, qdd_d) -> F`` (slow: one Python call per
  evaluation, about 10^5 per second of simulated time with the paper's settings);
- ``table3()`` (the rows of ``cpmsim table3 --json``), ``run_table3()`` (the runs, with
  traces), ``tune``, ``postures``, ``feasibility``, ``retime`` (the time-optimal timing, with the
  retimed scenario), ``size`` (the smallest force limit), ``stability``, ``sweep``, ``montecarlo`` (the CLI's JSON as
  dicts), each releasing the GIL and honouring ``threads=``; ``merge`` joins results files.

Bad input raises ``InputError``, a ``ValueError`` whose ``key`` names the input at fault.
"""

from ._core import (  # noqa: F401
    InputError,
    Model,
    Scenario,
    SimulationResult,
    dynamics_terms,
    feasibility,
    forward_dynamics,
    inverse_dynamics,
    inverse_kinematics,
    joint_forces,
    load_scenario,
    merge,
    montecarlo,
    paper_scenario,
    parse_scenario,
    postures,
    retime,
    run_table3,
    simulate,
    size,
    stability,
    sweep,
    tune,
)

CONTROLLERS = ("pd", "pd_gravity", "pd_feedforward", "computed_torque")


def table3(threads=0, dt=1e-4, sample_rate=1000.0, plant="model", link2="lumped"):
    """Table 3, reproduced: the rows of ``cpmsim table3 --json`` (``results``) as dicts.

    threads: worker threads (0: one per hardware thread); the numbers do not depend on it.
    """
    return [run.json for run in run_table3(threads, dt, sample_rate, plant, link2)]


__all__ = [
    "CONTROLLERS", "InputError", "Model", "Scenario", "SimulationResult", "dynamics_terms",
    "feasibility", "forward_dynamics", "inverse_dynamics", "inverse_kinematics", "joint_forces",
    "load_scenario", "merge", "montecarlo", "paper_scenario", "parse_scenario", "postures",
    "retime", "run_table3", "simulate", "size", "stability", "sweep", "table3", "tune",
]
