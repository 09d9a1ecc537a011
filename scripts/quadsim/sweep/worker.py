"""The worker side of a sweep (``quadsim.sweep``): flies one (run, algorithm) pair.

Runs in a Dask worker process (or in-process for ``sweep.run_sweep(..., client=None)``). The
FMUs are known by the SHA-256 of their bytes: :func:`install` records where this process has
them (the Dask worker plugin of ``quadsim.sweep.ship`` writes the bytes it was sent into the
worker's own local directory and calls it), and :func:`fly_task` keeps ONE
:class:`quadsim.master.CoSimulation` per (controller, plant) pair for the life of the process,
so the FMUs are extracted and instantiated once and every later run reuses the instances
(``fmi2Reset``): a run costs its flight. After an FMU error the pair is closed and the next run
makes fresh instances (the FMUs may be left in their error state), as ``quadsim.runner`` does.
"""

from __future__ import annotations

import math
import os
import threading
import time

from .. import metrics as M
from ..master import CoSimulation, FmuError, Slave
from ..scenarios import AXES

RECORD_PLANT = ["x_true", "y_true", "z_true", "d_x", "d_y", "d_z"]
RECORD_CONTROLLER = ["x_d", "y_d", "z_d", "d_hat_x", "d_hat_y", "d_hat_z"]
"""What :func:`quadsim.metrics.compute` needs, and nothing more (the recording is cheap, not free)."""
EFFORT_PLANT = ["rotors_at_limit"]
EFFORT_CONTROLLER = ["u1", "phi_d", "theta_d"]
EFFORT_ESO_RBF = ["g_hat_x", "g_hat_y", "g_hat_z"]
"""What the effort metrics (:func:`quadsim.metrics.effort`) need on top, for a task with
``"full": true`` (the campaigns of ``quadsim.campaign``)."""
FULL_KEYS = ("rmse_after_onset", "mean_abs_error_after_onset", "mean_abs_error")

_FMU_PATHS: dict[str, str] = {}
_SIMS: dict[tuple[int, str, str], CoSimulation] = {}
"""(thread, controller hash, plant hash) -> instances: a worker with several threads gives each
its own pair (one thread per worker process, the default, is the efficient setup: the loop
holds the GIL)."""


def install(paths_by_hash: dict) -> None:
    """Makes FMU files known to this process by the SHA-256 of their content."""
    for h, path in paths_by_hash.items():
        if not os.path.isfile(path):
            raise FileNotFoundError(f"FMU {h[:12]} is not at {path}")
        _FMU_PATHS[h] = path


def close_all() -> None:
    """Frees every cached instance pair (and fmpy's extraction folders)."""
    while _SIMS:
        _, sim = _SIMS.popitem()
        try:
            sim.close()
        except Exception:
            pass


def _sim(key: tuple[int, str, str]) -> CoSimulation:
    sim = _SIMS.get(key)
    if sim is None:
        missing = [h[:12] for h in key[1:] if h not in _FMU_PATHS]
        if missing:
            raise RuntimeError(f"this worker was not sent FMU {missing[0]} (no sweep plugin on it?)")
        # The instance names are the plain "controller" and "plant": they appear in the FMUs' error
        # messages, which must not depend on where a flight ran.
        sim = CoSimulation(_FMU_PATHS[key[1]], _FMU_PATHS[key[2]])
        _SIMS[key] = sim
    return sim


def _drop(key) -> None:
    sim = _SIMS.pop(key, None)
    if sim is not None:
        try:
            sim.close()
        except Exception:
            pass


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _read_back(slave: Slave, name: str, kind: str) -> object:
    v = slave.variables[name]
    if kind == "Integer":
        return int(slave.fmu.getInteger([v.valueReference])[0])
    return float(slave.fmu.getReal([v.valueReference])[0])


def fly_task(task: dict) -> dict:
    """Flies one (run, algorithm) pair; returns its row as plain values (the client formats it).

    ``task``: ``run``, ``algorithm``, ``duration``, ``step``, ``onset``, ``controller_params``,
    ``plant_params``, ``fmus`` (controller and plant content hashes), ``coupling`` (the master's
    coupling order; default gauss-seidel) and ``varied``: a list of
    ``[unit, name, type, value]`` read back from the FMU after the flight and compared with the
    value set (a mismatch is an FMU error: the FMU did not fly with the value recorded).

    Status: ``ok``; ``fmu_error`` (an FMU call failed: setting a parameter, initialising or a
    step; the message is the FMU's); ``diverged`` (the flight finished but the error is
    non-finite, or its RMS over the last tenth of the flight is above
    :data:`quadsim.metrics.LOST_THRESHOLD` on some axis: ``metrics.compute``'s ``lost``).
    ``max_error_after_onset`` (per axis) tells the excursions: an ok flight above the threshold
    there left the 2 m corridor and came back.
    """
    t0 = time.perf_counter()
    row = {
        "run": task["run"],
        "algorithm": task["algorithm"],
        "status": "ok",
        "message": "",
        "rmse": {a: None for a in AXES},
        "max_error": {a: None for a in AXES},
        "max_error_after_onset": {a: None for a in AXES},
        "wall_seconds": 0.0,
    }
    key = (threading.get_ident(), *task["fmus"])
    full = bool(task.get("full"))
    record_plant, record_controller = RECORD_PLANT, RECORD_CONTROLLER
    if full:
        record_plant = RECORD_PLANT + EFFORT_PLANT
        record_controller = RECORD_CONTROLLER + EFFORT_CONTROLLER
        if task["algorithm"] == "eso_rbf":
            record_controller = record_controller + EFFORT_ESO_RBF
    try:
        sim = _sim(key)
        t0 = time.perf_counter()  # the flight's cost: the instances' one-time load is left out
        result = sim.run(
            task["duration"],
            task["step"],
            controller_params=task["controller_params"],
            plant_params=task["plant_params"],
            record_plant=record_plant,
            record_controller=record_controller,
            coupling=task.get("coupling", "gauss-seidel"),
        )
    except FmuError as e:  # raised while instantiating, setting parameters or initialising
        _drop(key)
        row.update(status="fmu_error", message=_one_line(e), wall_seconds=time.perf_counter() - t0)
        return row
    if result.error is not None:
        _drop(key)
        row.update(status="fmu_error", message=_one_line(result.error), wall_seconds=time.perf_counter() - t0)
        return row
    for unit, name, kind, value in task.get("varied", []):
        slave = sim.plant if unit == "plant" else sim.controller
        try:
            got = _read_back(slave, name, kind)
        except Exception as e:
            got = f"unreadable ({_one_line(e)})"
        if got != value:
            _drop(key)
            row.update(
                status="fmu_error",
                message=f"{unit}.{name} read back from the FMU as {got!r}, not the {value!r} set",
                wall_seconds=time.perf_counter() - t0,
            )
            return row
    m = M.compute(result, task["algorithm"], task["duration"], task["step"], task["onset"], task.get("limits"))
    row["rmse"] = {a: m["rmse"][a] for a in AXES}
    row["max_error"] = {a: m["max_abs_error"][a] for a in AXES}
    row["max_error_after_onset"] = {a: m["max_abs_error_after_onset"][a] for a in AXES}
    if full:
        for k in FULL_KEYS:
            row[k] = {a: m[k][a] for a in AXES}
        row["effort"] = {k: m[k] for k in M.EFFORT_KEYS}
        row["lost"] = m["lost"]
        row["excursion"] = m["excursion"]
    finite = all(math.isfinite(v) for v in list(row["rmse"].values()) + list(row["max_error"].values()))
    if not finite:
        row.update(status="diverged", message="the tracking error is not finite")
    elif m["lost"]:
        row.update(
            status="diverged",
            message=(
                f"lost: RMS error {m['rms_error_last_tenth']:.4g} m over the last tenth of the flight "
                f"(above {M.LOST_THRESHOLD:g} m)"
            ),
        )
    row["wall_seconds"] = time.perf_counter() - t0
    return row
