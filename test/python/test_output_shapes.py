"""One shape per key: outside `scenario` (which mirrors the TOML file's tables) and a study's
`summary`, a key of the CLI's JSON documents (which the Python functions return) whose value is
a quantity is always a number, always a triple [x, y, z], always a string or always a bool,
wherever it appears (docs/outputs.md, "JSON and CSV outputs"). Keys that group others (objects,
lists) and the generic bounds `min` and `max` are not quantities.

The documents are the CLI's own, of every command on short runs; the test fails naming the key,
its shapes and the commands where each appears."""
import collections

import pytest

SHORT = ("--set", "simulation.duration=0.3")


# Keys whose meaning is their parent's: the bounds of a box ([x, y, z]) or of a varied key (a
# number), the least and largest of a statistic.
GENERIC = {"min", "max"}


def _shape(value):
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, (int, float)) or value in ("inf", "-inf"):  # JSON has no infinity
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        if len(value) == 3 and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
            return "triple"
        return "list"
    return "object"


def _walk(doc, command, shapes):
    if isinstance(doc, dict):
        for key, value in doc.items():
            if key in ("scenario", "summary") and isinstance(value, dict):
                # The scenario file's tables and keys, as written in TOML; a study's summary,
                # whose keys name kinds of runs with their count or share, and each metric's
                # statistics.
                continue
            shape = _shape(value)
            # null stands for "none" in any shape; an object or a list groups other keys.
            if value is not None and shape not in ("object", "list") and key not in GENERIC:
                shapes[key][shape].add(command)
            _walk(value, command, shapes)
    elif isinstance(doc, list):
        for value in doc:
            _walk(value, command, shapes)


def test_every_key_has_one_shape(cli_json, source_dir, tmp_path):
    circle = str(source_dir / "scenarios/paper_circle.toml")
    friction = str(source_dir / "scenarios/robot_friction.toml")
    commands = {
        "table3": ("table3",),
        "simulate": ("simulate", circle, *SHORT),
        "simulate mujoco": ("simulate", circle, "--plant", "mujoco", *SHORT),
        "tune": ("tune", circle, "--controller", "pd", *SHORT),
        "postures": ("postures", circle, *SHORT),
        "feasibility": ("feasibility", friction),
        "stability": ("stability", circle, "--points", "5"),
        "kinematics": ("kinematics", "0.5", "0.45", "0.35"),
        "retime": ("retime", circle),
        "size": ("size", circle, "--spec", "1e-4", "--step", "10", "--set", "simulation.duration=1"),
        "validate": ("validate", friction, "--controller", "scenario", "--set",
                     "plant.friction.breakaway=[3,3,4]", *SHORT),
        "excite": ("excite", circle, "--duration", "2", "--harmonics", "2", "--max-evaluations", "60",
                   "--restarts", "0", "-o", str(tmp_path / "excite.toml")),
        "compare": ("compare", circle, "--controllers", "pd,computed_torque", *SHORT),
        "sweep": ("sweep", circle, "--set", "robot.m4=0.3,0.5", *SHORT),
        "montecarlo": ("montecarlo", str(source_dir / "scenarios/montecarlo_payload.toml"), "--runs", "3",
                       *SHORT),
        "workspace": ("workspace", circle, "--resolution", "0.1", "--refine", "0"),
        "design": ("design", circle, "--vary", "robot.L2=0.35:0.4", "--objectives",
                   "workspace_volume,peak_force", "--population", "8", "--generations", "1",
                   "--resolution", "0.1", "--refine", "0"),
    }
    shapes = collections.defaultdict(lambda: collections.defaultdict(set))
    for name, args in commands.items():
        try:
            doc = cli_json(*args)
        except FileNotFoundError:
            if name in ("simulate mujoco", "validate"):
                continue  # a build without MuJoCo
            raise
        assert doc.get("schema", "").startswith("cpmsim-"), (name, doc.get("schema"))
        _walk(doc, name, shapes)
    assert len(shapes) > 150  # the walk saw the documents' keys
    mixed = {key: {shape: sorted(where) for shape, where in by.items()}
             for key, by in shapes.items() if len(by) > 1}
    assert not mixed, mixed
    # The keys the rule was made for, as they now are.
    assert set(shapes["peak_force"]) == {"number"}
    assert set(shapes["peak_force_per_actuator"]) == {"triple"}
    assert set(shapes["kp"]) == {"triple"} and set(shapes["kd"]) == {"triple"}
    # A run's status is an object {"code", "message", ...} in every document but the study rows
    # (sweep, montecarlo, compare), where it is the code alone beside the CSV's columns; here the
    # leaves of the objects are held to one shape ("code": a string).
    assert set(shapes["code"]) == {"string"}
