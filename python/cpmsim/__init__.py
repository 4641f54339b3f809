"""cpmsim: model, control and simulation of the 3-PRRR Cartesian Parallel Manipulator.

The Python face of the C++ library (names as in C++, numbers and dictionary keys as in the
CLI's JSON):

- ``Model(**robot_keys)``: the robot (defaults: the paper's, Tables 1-2), its parameters as
  attributes;
- ``inverse_kinematics``, ``inverse_dynamics``, ``forward_dynamics``, ``dynamics_terms``,
  ``regressor`` (the identification's Y, theta = ``base_parameters(model)``), ``joint_forces``
  (the forces at the passive joints, docs/joint-forces.md): on one state
  (arrays of shape (3,)) or many (shape (N, 3); a (3,) argument is broadcast), looping in C++;
  ``on_error="nan"`` puts NaN in the rows outside the workspace instead of raising, and
  ``reachable(model, q)`` says which rows are in it;
- ``identify(data, scenario=None, ...)``: the base parameters from measurements (a CSV path, a
  ``SimulationResult`` or arrays), as ``cpmsim identify --json``; ``train_anfis(data, output,
  ...)`` the ANFIS feedforward from the same, as ``cpmsim train-anfis --json``;
- ``load_scenario(path)``, ``parse_scenario(text)``, ``paper_scenario(controller)``,
  ``Scenario.set(key, value)`` to change a key in place and ``Scenario.with_(key, value)`` for a
  changed copy; scenarios and models pickle, copy and compare by what they mean;
- every function taking a scenario also takes the path of a scenario file;
- ``Simulator(scenario, controller=None)``: the same loop stepped from Python (``reset``,
  ``step(n)``, ``state``, ``set_force`` with ``controller="external"``, ``result()``);
- ``simulate(scenario, controller=None)``: a ``SimulationResult`` with ``status``, ``metrics``
  and ``trace`` (numpy views of the C++ trace, named as the CSV's columns); ``controller`` may
  be a Python function ``f(t, q, qd, q_d, qd_d, qdd_d) -> F`` (slow: one Python call per
  evaluation, about 10^5 per second of simulated time with the paper's settings);
- ``table3()`` (the rows of ``cpmsim table3 --json``), ``run_table3()`` (the runs, with
  traces), ``tune``, ``postures``, ``feasibility``, ``retime`` (the time-optimal timing, with the
  retimed scenario), ``size`` (the smallest force limit), ``stability``, ``sweep``, ``montecarlo``, ``compare``,
  ``validate`` (against MuJoCo), ``workspace``, ``design``, ``excite`` (the CLI's JSON as dicts), each releasing the GIL and honouring ``threads=``; ``merge`` joins results files.

``results.columns(doc)`` and ``results.grid(doc, name)`` turn a study's rows into numpy columns
and a sweep's metric into an array shaped by its dimensions (``results.to_pandas`` with pandas).

Bad input raises ``InputError``, a ``ValueError`` whose ``key`` names the input at fault.
"""

import functools
import os
import typing
import warnings

from ._core import (  # noqa: F401
    __version__,
    InputError,
    Model,
    Scenario,
    SimulationResult,
    base_parameters,
    compare,
    Simulator,
    Trajectory,
    dynamics_terms,
    design,
    excite,
    export_mjcf,
    workspace,
    feasibility,
    forward_dynamics,
    identify,
    inverse_dynamics,
    inverse_kinematics,
    joint_forces,
    load_scenario,
    merge,
    montecarlo,
    paper_scenario,
    parse_scenario,
    postures,
    reachable,
    regressor,
    retime,
    run_table3,
    simulate,
    size,
    stability,
    sweep,
    train_anfis,
    tune,
    validate,
)

from . import results  # noqa: E402  (columns and grids of the studies' documents)

CONTROLLERS = ("pd", "pd_gravity", "pd_feedforward", "computed_torque")


_F = typing.TypeVar("_F", bound=typing.Callable[..., typing.Any])


def _scenario_or_path(function: _F) -> _F:
    """`function` taking a Scenario first, taking also the path of a scenario file (str or
    os.PathLike), read with load_scenario, as sweep and montecarlo do."""
    @functools.wraps(function)
    def wrapper(scenario, *args, **kwargs):
        if isinstance(scenario, (str, os.PathLike)):
            scenario = load_scenario(scenario)
        return function(scenario, *args, **kwargs)
    return typing.cast(_F, wrapper)


class _Kinematics(dict):
    """inverse_kinematics' dict: its "M" (the elbow joints M_i, not a mass matrix) is "elbows" now;
    reading "M" still works, with a DeprecationWarning, until a later release."""

    def __getitem__(self, key):
        if key == "M":
            warnings.warn('inverse_kinematics(...)["M"] holds the elbow joints M_i (not the mass '
                          'matrix): read "elbows"; "M" goes in a later release',
                          DeprecationWarning, stacklevel=2)
        return super().__getitem__(key)


_inverse_kinematics = inverse_kinematics


@functools.wraps(_inverse_kinematics)
def inverse_kinematics(model, q, on_error="raise"):  # type: ignore[no-redef]
    return _Kinematics(_inverse_kinematics(model, q, on_error))


simulate = _scenario_or_path(simulate)
tune = _scenario_or_path(tune)
postures = _scenario_or_path(postures)
feasibility = _scenario_or_path(feasibility)
retime = _scenario_or_path(retime)
export_mjcf = _scenario_or_path(export_mjcf)
workspace = _scenario_or_path(workspace)
design = _scenario_or_path(design)
excite = _scenario_or_path(excite)
size = _scenario_or_path(size)
stability = _scenario_or_path(stability)
validate = _scenario_or_path(validate)


def table3(threads=0, dt=1e-4, sample_rate=1000.0, plant="model", link2="lumped"):
    """Table 3, reproduced: the rows of ``cpmsim table3 --json`` (``results``) as dicts.

    threads: worker threads (0: one per hardware thread); the numbers do not depend on it.
    """
    return [run.json for run in run_table3(threads, dt, sample_rate, plant, link2)]


__all__ = [
    "__version__", "CONTROLLERS", "InputError", "Model", "Scenario", "SimulationResult", "Simulator", "Trajectory",
    "base_parameters", "dynamics_terms", "identify", "reachable", "regressor",
    "export_mjcf", "feasibility", "forward_dynamics", "inverse_dynamics", "inverse_kinematics", "joint_forces",
    "compare", "load_scenario", "merge", "montecarlo", "paper_scenario", "parse_scenario", "postures",
    "results", "retime", "run_table3", "simulate", "size", "stability", "sweep", "table3", "tune",
    "design", "excite", "train_anfis", "validate", "workspace",
]
