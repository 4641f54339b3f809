"""The rows of a study's document (sweep, montecarlo, compare) as numpy columns and grids.

The documents are the CLI's JSON as dicts, one row per job in ``results``. ``columns(doc)``
gives them column by column, named as the CLI's CSV names them (``job``, each swept key, ``run``,
each drawn key, ``status``, ``health``, the metrics, ``x.peak_force`` ..., ``message``), and
``grid(doc, name)`` shapes one column of a sweep by its dimensions.
"""
import math
import typing

import numpy as np

__all__ = ["columns", "grid", "to_pandas"]


def _flatten(row: dict) -> dict:
    out: dict = {}
    for key, value in row.items():
        if key in ("values", "draws") and isinstance(value, dict):
            out.update(value)  # the swept and drawn keys, as the CSV's columns
        elif key == "actuators" and isinstance(value, dict):
            for axis, figures in value.items():
                for name, v in figures.items():
                    out[f"{axis}.{name}"] = v
        elif isinstance(value, dict):
            for name, v in value.items():
                out[f"{key}.{name}"] = v
        else:
            out[key] = value
    return out


def columns(doc: dict) -> typing.Dict[str, np.ndarray]:
    """The document's rows (``doc["results"]``) as a dict of columns, in the rows' order (job order
    for sweep and montecarlo): numbers as float64 arrays (NaN where a row has none, as an invalid
    draw's metrics), ``job`` and ``run`` as int64, text (status, health, message, controller) as
    object arrays."""
    rows = [_flatten(r) for r in doc["results"]]
    names: typing.List[str] = []
    for r in rows:
        names.extend(k for k in r if k not in names)
    out: typing.Dict[str, np.ndarray] = {}
    for name in names:
        values = [r.get(name) for r in rows]
        present = [v for v in values if v is not None]
        if name in ("job", "run") and all(isinstance(v, int) for v in present):
            out[name] = np.array(values, dtype=np.int64)
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            out[name] = np.array([math.nan if v is None else float(v) for v in values])
        else:
            out[name] = np.array(values, dtype=object)
    return out


def grid(doc: dict, name: str) -> np.ndarray:
    """Column ``name`` of a sweep (or a Monte Carlo study with dimensions) shaped by its
    dimensions: axis k is ``doc["dimensions"][k]``, its index the value's position in that
    dimension's ``values``; with runs, the run is the last axis. Jobs that did not run (a
    cancelled study) are NaN. The job order it undoes: job = point x max(runs, 1) + run, the
    first dimension varying fastest."""
    dims = [len(d["values"]) for d in doc["dimensions"]]
    runs = int(doc.get("runs", 0))
    total = int(doc["jobs"])
    flat = np.full(total, math.nan)
    col = columns(doc)
    if name not in col:
        raise KeyError(f"{name}: not a column of this document (columns: {', '.join(col)})")
    values = col[name]
    if values.dtype == object:
        raise TypeError(f"{name}: a text column; grid() shapes numbers")
    flat[col["job"]] = values
    # C order over (n_d, ..., n_1, runs) is job order; reverse the axes to (n_1, ..., n_d, runs).
    shape = list(reversed(dims)) + ([runs] if runs > 0 else [])
    g = flat.reshape(shape)
    order = list(range(len(dims)))[::-1] + ([len(dims)] if runs > 0 else [])
    return np.transpose(g, order)


def to_pandas(doc: dict):
    """columns(doc) as a pandas DataFrame (pandas, e.g. Debian's python3-pandas, must be
    installed)."""
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("cpmsim.results.to_pandas needs pandas (apt-get install python3-pandas)") from e
    return pandas.DataFrame(columns(doc))
