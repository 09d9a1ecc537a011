"""Flies a scenario for a set of algorithms and writes DIR/metrics.json and DIR/<algorithm>.csv.

Engines:

* ``master`` -- :class:`quadsim.master.CoSimulation` (Gauss-Seidel, the controller first), one
  pair of instances reused across the algorithms with fmi2Reset (fresh instances after an FMU
  error);
* ``ssp`` -- ``build/fmu/QuadrotorSystem.ssp`` through ``fmpy.ssp.simulate_ssp`` (Jacobi; see
  :mod:`quadsim.ssp`). Its ``wall_seconds`` is the whole ``simulate_ssp`` call (fmpy loads and
  initialises the FMUs inside it); its time series are those of ``master`` with ``coupling =
  fmpy-jacobi``, bit for bit (the same metrics).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import metrics as M
from . import modeldesc
from .master import CoSimulation, FmuError, Result
from .record import RECORD
from .scenarios import AXES, Scenario

# CSV columns, in order: time; reference; true state; measured position; attitude (and its
# command); control (requested, achieved); true disturbance; estimate; wind; network; payload;
# rotor thrusts and the number of rotors at a limit.
CSV_COLUMNS = [
    "time",
    "x_d",
    "y_d",
    "z_d",
    "x_true",
    "y_true",
    "z_true",
    "vx",
    "vy",
    "vz",
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "phi_d",
    "theta_d",
    "psi_d",
    "phi_dot",
    "theta_dot",
    "psi_dot",
    "u1",
    "u2",
    "u3",
    "u4",
    "u1_actual",
    "u2_actual",
    "u3_actual",
    "u4_actual",
    "d_x",
    "d_y",
    "d_z",
    "d_hat_x",
    "d_hat_y",
    "d_hat_z",
    "wind_x",
    "wind_y",
    "wind_z",
    "x_hat",
    "y_hat",
    "z_hat",
    "vx_hat",
    "vy_hat",
    "vz_hat",
    "g_hat_x",
    "g_hat_y",
    "g_hat_z",
    "weight_norm",
    "payload_x",
    "payload_y",
    "payload_z",
    "cable_tension",
    "rotor_thrust_1",
    "rotor_thrust_2",
    "rotor_thrust_3",
    "rotor_thrust_4",
    "rotors_at_limit",
]
CSV_UNITS = {
    "time": "s",
    "u1": "N",
    "u2": "N",
    "u3": "N",
    "u4": "N.m",
    "u1_actual": "N",
    "u2_actual": "N",
    "u3_actual": "N",
    "u4_actual": "N.m",
    "cable_tension": "N",
    "weight_norm": "1/kg (eso_rbf: network weights) or m/s2 (adfoc: switching gains)",
    "rotor_thrust_1": "N",
    "rotor_thrust_2": "N",
    "rotor_thrust_3": "N",
    "rotor_thrust_4": "N",
    "rotors_at_limit": "rotors",
}


def unit_of(col: str) -> str:
    if col in CSV_UNITS:
        return CSV_UNITS[col]
    if col.startswith(("phi", "theta", "psi")):
        return "rad/s" if col.endswith("_dot") else "rad"
    if col.startswith(("vx", "vy", "vz")):
        return "m/s"
    if col.startswith(("d_x", "d_y", "d_z", "d_hat")):
        return "m/s2"
    if col.startswith("wind"):
        return "m/s (dryden, constant) or m/s2 (paper_white_noise)"
    if col.startswith("g_hat"):
        return "1/kg"
    return "m"


@dataclass
class AlgorithmRun:
    algorithm: str
    metrics: dict | None = None
    error: FmuError | None = None
    data: dict = field(default_factory=dict)  # the CSV's columns (decimated), for the figures
    zoom: dict = field(default_factory=dict)  # full-rate columns over runner.zoom_window


@dataclass
class ScenarioRun:
    scenario: Scenario
    duration: float
    step: float
    seed: int
    engine: str
    out_dir: str
    runs: dict = field(default_factory=dict)  # algorithm -> AlgorithmRun
    metrics: dict = field(default_factory=dict)
    csv_stride: int = 1
    controller_fmu: str | None = None  # the algorithms' order and colours are this FMU's
    coupling: str = "gauss-seidel"

    @property
    def errors(self) -> dict:
        return {a: r.error for a, r in self.runs.items() if r.error is not None}


def csv_text(data: dict, n: int) -> str:
    """The CSV, deterministic: fixed columns, %.10g."""
    header = ",".join(CSV_COLUMNS)
    cols = [data[c] for c in CSV_COLUMNS]
    mat = np.column_stack(cols) if n else np.zeros((0, len(cols)))
    lines = [header]
    fmt = ",".join(["%.10g"] * len(cols))
    lines.extend(fmt % tuple(row) for row in mat.tolist())
    return "\n".join(lines) + "\n"


CSV_MERGED = {
    "wind_x": "wind_acc_x",
    "wind_y": "wind_acc_y",
    "wind_z": "wind_acc_z",
    "weight_norm": "switching_gain_norm",
}
"""CSV columns filled from two FMU variables, one quantity each, of which a flight uses one
(they are never both non-zero): the plant's wind velocity ``wind_x`` (dryden, constant) or its
white-noise wind acceleration ``wind_acc_x`` (paper_white_noise); the controller's network
weights ``weight_norm`` (eso_rbf) or switching gains ``switching_gain_norm`` (adfoc). The CSV
keeps its one column (and its bytes) from before the FMUs separated them; :func:`unit_of` says
which unit a row has."""


def csv_column(result, col: str) -> np.ndarray:
    """The CSV column ``col`` of a recording: the variable of that name, or for the columns of
    :data:`CSV_MERGED` whichever of its two variables is non-zero."""
    a = np.asarray(result[col])
    other = CSV_MERGED.get(col)
    if other is None:
        return a
    b = np.asarray(result[other])
    return np.where(b != 0.0, b, a)


def _columns(result, stride: int, duration: float, step: float) -> tuple[dict, int]:
    keep = M.sample_mask(result.time, duration, step)
    idx = np.nonzero(keep)[0][::stride]
    data = {"time": result.time[idx]}
    for c in CSV_COLUMNS[1:]:
        data[c] = csv_column(result, c)[idx]
    return data, len(idx)


ZOOM_SECONDS = 5.0


def zoom_window(duration: float, onset: float) -> tuple[float, float]:
    """The 5 s window the zoomed figures show at full rate: from 5 s after the onset when the
    run is long enough, else the last 5 s."""
    t0 = onset + 5.0 if onset + 5.0 + ZOOM_SECONDS <= duration else max(0.0, duration - ZOOM_SECONDS)
    return t0, min(duration, t0 + ZOOM_SECONDS)


def _zoom(result, duration, step, onset) -> dict:
    t0, t1 = zoom_window(duration, onset)
    keep = M.sample_mask(result.time, duration, step) & (result.time >= t0 - 1e-9) & (result.time <= t1 + 1e-9)
    return {c: np.array(csv_column(result, c) if c != "time" else result.time)[keep] for c in CSV_COLUMNS}


def _bound(v: Any, key: str) -> float | None:
    """The variable's declared ``min``/``max`` (its own, else its declared type's), or None."""
    b = getattr(v, key, None)
    if b is None and v.declaredType is not None:
        b = getattr(v.declaredType, key, None)
    return None if b is None else float(b)


INT32 = (-(2**31), 2**31 - 1)


def check_value(unit: str, v: Any, value: Any) -> str | None:
    """Why ``value`` cannot be set to the FMU variable ``v`` (fmpy's ModelVariable) of ``unit``
    (one clause, no subject), or None when it can: its type (Real: a finite number, Integer: an
    integer, Boolean: true/false, Enumeration: an item name or an item's value) and its declared
    range ``[min, max]``, as the FMU itself would check it at ``fmi2Set*`` (FMI 3.0: ``Float64`` is a
    Real, ``Int32`` an Integer)."""
    name = f"{unit}.{v.name}"
    if v.type == "Enumeration":
        items = {i.name: int(i.value) for i in v.declaredType.items}
        listed = ", ".join(items)
        if isinstance(value, str):
            return None if value in items else f"{value!r} is not one of {listed}"
        if isinstance(value, int) and not isinstance(value, bool):
            if value in items.values():
                return None
            return f"{value} is not the value of any item ({', '.join(f'{k} = {i}' for k, i in items.items())})"
        return f"{name} takes one of {listed}, not {value!r}"
    if v.type == "Boolean":
        return None if isinstance(value, bool) else f"{name} takes true or false, not {value!r}"
    if v.type in ("Integer", "Int32"):
        if not isinstance(value, int) or isinstance(value, bool):
            return f"{name} takes an integer, not {value!r}"
        lo, hi = _bound(v, "min"), _bound(v, "max")
        lo_ = INT32[0] if lo is None else lo
        hi_ = INT32[1] if hi is None else hi
        if not lo_ <= value <= hi_:
            return f"{value} is outside the FMU's declared range [{int(lo_)}, {int(hi_)}]"
        return None
    if v.type in ("Real", "Float64"):
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
            return f"{name} takes a finite number, not {value!r}"
        lo, hi = _bound(v, "min"), _bound(v, "max")
        unit_text = f" {v.unit}" if getattr(v, "unit", None) else ""
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            rng = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]{unit_text}"
            return f"{value:g} is outside the FMU's declared range {rng}"
        return None
    return f"{name}: variables of type {v.type} cannot be set from here"


def check_parameters(controller_md, plant_md, scenario: Scenario, algorithms, sets, seed: int | None = None) -> None:
    """Raises ValueError (one line) before anything flies for: an algorithm the scenario names
    (paper values, algorithm_params) that the controller FMU does not have; a parameter either
    FMU does not have; a value of the wrong type, an enumeration item the FMU does not know, or a
    value outside the variable's declared ``min``/``max`` (see :func:`check_value`). The message
    says where the value came from: ``--set UNIT.NAME=VALUE``, ``--seed``/``--onset``, or the
    scenario file."""
    known = [i.name for v in controller_md.modelVariables if v.name == "algorithm" for i in v.declaredType.items]
    where = os.path.basename(scenario.path) if scenario.path else scenario.name
    if scenario.vehicle:
        where += f" with vehicle {scenario.vehicle}"
    if scenario.parameter_set:
        where += f" with parameter set {scenario.parameter_set}"
    for what, named in (("paper values", scenario.paper), ("algorithm_params", scenario.algorithm_params)):
        for alg in named:
            if alg not in known:
                raise ValueError(
                    f"{where}: {what} for unknown algorithm {alg!r} (the controller FMU has {', '.join(known)})"
                )
    sets = sets or {}
    for alg in algorithms:
        cp, pp = scenario.parameters(alg, seed, sets)
        for md, params, unit in ((controller_md, cp, "controller"), (plant_md, pp, "plant")):
            variables = {v.name: v for v in md.modelVariables}
            for name, value in params.items():
                if name in sets.get(unit, {}):
                    source = f"--set {unit}.{name}={json.dumps(value)}"
                elif (unit, name) == ("plant", "seed"):
                    source = f"--seed {value}" if seed is not None else f"{where}: seed {value}"
                elif (unit, name) == ("plant", "disturbance_onset"):
                    source = f"onset {value:g} s (--onset, else {where})"
                else:
                    per_alg = name in scenario.algorithm_params.get(alg, {}).get(unit, {})
                    source = f"{where}: {unit}.{name} = {json.dumps(value)}" + (
                        f" (algorithm_params of {alg})" if per_alg else ""
                    )
                v = variables.get(name)
                if v is None or v.causality != "parameter":
                    raise ValueError(f"{source}: the {unit} FMU has no parameter {name!r}")
                why = check_value(unit, v, value)
                if why is not None:
                    raise ValueError(f"{source}: {why}")


def controller_limits(controller_md, controller_params: dict) -> dict:
    """The controller's max_tilt, g_hat_min, g_hat_max (rad, 1/kg, 1/kg) for the effort
    metrics: the run's parameters, else the FMU's start values (None if it has none)."""
    starts = {v.name: v.start for v in controller_md.modelVariables if v.name in M.LIMIT_PARAMETERS}
    out = {}
    for name in M.LIMIT_PARAMETERS:
        v = controller_params.get(name, starts.get(name))
        out[name] = None if v is None else float(v)
    return out


def _fmu_error_dict(err: FmuError, algorithm: str) -> dict:
    return {
        "algorithm": algorithm,
        "unit": err.unit,
        "function": err.function,
        "time": None if err.time is None or (isinstance(err.time, float) and math.isnan(err.time)) else float(err.time),
        "message": err.messages[-1] if err.messages else str(err),
        "messages": list(err.messages),
    }


def run_scenario(
    scenario: Scenario,
    algorithms: list,
    controller_fmu: str,
    plant_fmu: str,
    out_dir: str,
    duration: float | None = None,
    step: float | None = None,
    seed: int | None = None,
    engine: str = "master",
    sets: dict | None = None,
    csv_step: float = 0.01,
    ssp_path: str | None = None,
    log=None,
    coupling: str = "gauss-seidel",
    on_result: Callable[[str, Result], None] | None = None,
) -> ScenarioRun:
    """Flies ``algorithms`` on ``scenario`` and writes ``out_dir`` (see the module docstring).
    ``on_result(algorithm, result)``, when given, sees each flight's full-rate recording (every
    recorded variable at every communication point, as the master returned it) before the CSV
    and the metrics are made from it; a flight that failed before its first step has none."""
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    duration = scenario.duration if duration is None else duration
    step = scenario.step if step is None else step
    seed = scenario.seed if seed is None else seed
    stride = max(1, int(round(csv_step / step))) if csv_step and csv_step > 0 else 1
    os.makedirs(out_dir, exist_ok=True)
    sr = ScenarioRun(scenario, duration, step, seed, engine, out_dir, csv_stride=stride, controller_fmu=controller_fmu)
    sr.coupling = "fmpy-jacobi (fmpy.ssp.simulate_ssp)" if engine == "ssp" else coupling
    sim = None
    try:
        for alg in algorithms:
            cp, pp = scenario.parameters(alg, seed, sets)
            run = AlgorithmRun(alg)
            sr.runs[alg] = run
            t0 = time.perf_counter()
            try:
                if engine == "ssp":
                    from .ssp import fly_ssp

                    extra = [("plant", "disturbance_onset", scenario.onset)]  # --onset may move it
                    extra += [("controller", k, v) for k, v in (sets or {}).get("controller", {}).items()]
                    extra += [("plant", k, v) for k, v in (sets or {}).get("plant", {}).items()]
                    if ssp_path is None:
                        raise ValueError("engine ssp needs ssp_path")
                    result = fly_ssp(ssp_path, scenario, alg, duration, step, seed, extra)
                else:
                    if sim is None:
                        sim = CoSimulation(controller_fmu, plant_fmu)
                    result = sim.run(
                        duration,
                        step,
                        controller_params=cp,
                        plant_params=pp,
                        record_plant=RECORD["plant"],
                        record_controller=RECORD["controller"],
                        coupling=coupling,
                    )
            except FmuError as e:  # raised while setting parameters or initialising
                result = None
                run.error = e
            if result is not None and result.error is not None:
                run.error = result.error
            if run.error is not None:
                where = (
                    f"t = {run.error.time:.6g} s"
                    if isinstance(run.error.time, float) and not math.isnan(run.error.time)
                    else "t unknown"
                )
                msg = run.error.messages[-1] if run.error.messages else str(run.error)
                log(f"  {alg}: FMU ERROR in {run.error.unit}.{run.error.function} at {where}: {msg}")
                if sim is not None:  # the instances may be in the error state: start afresh
                    sim.close()
                    sim = None
            if result is not None and on_result is not None:
                on_result(alg, result)
            if result is not None and len(result.time):
                data, n = _columns(result, stride, duration, step)
                run.data = data
                run.zoom = _zoom(result, duration, step, scenario.onset)
                with open(os.path.join(out_dir, f"{alg}.csv"), "w", newline="\n") as f:
                    f.write(csv_text(data, n))
                if run.error is None:
                    limits = controller_limits(modeldesc.model_description(controller_fmu), cp)
                    run.metrics = M.compute(result, alg, duration, step, scenario.onset, limits)
                    log(
                        f"  {alg}: {duration:g} s in {result.wall_seconds:.2f} s (loop), "
                        f"{time.perf_counter() - t0:.2f} s in all; rmse "
                        + " ".join(f"{a}={run.metrics['rmse'][a]:.4f}" for a in AXES)
                    )
            del result
    finally:
        if sim is not None:
            sim.close()
    sr.metrics = metrics_document(sr, sets)
    with open(os.path.join(out_dir, "metrics.json"), "w") as f:
        json.dump(sr.metrics, f, indent=2, sort_keys=False)
        f.write("\n")
    return sr


def metrics_document(sr: ScenarioRun, sets: dict | None) -> dict:
    sc = sr.scenario
    algs = {a: r.metrics for a, r in sr.runs.items() if r.metrics is not None}
    metric = sc.metric
    ours = {a: m[metric] for a, m in algs.items()}
    # A flight that ends at or before the onset (--allow-undisturbed) is not compared with the paper.
    undisturbed = sc.undisturbed(sr.duration)
    paper = {} if undisturbed else sc.paper
    cp = dict(sc.controller, **(sets or {}).get("controller", {}))
    pp = dict(sc.plant, disturbance_onset=sc.onset, seed=int(sr.seed), **(sets or {}).get("plant", {}))
    doc = {
        "scenario": sc.name,
        "parameter_set": sc.parameter_set,
        "vehicle": sc.vehicle,
        "duration": float(sr.duration),
        "step": float(sr.step),
        "seed": int(sr.seed),
        "algorithms": algs,
        "paper": paper,
        "paper_metric": metric,
        "paper_source": sc.table.get("source", ""),
        "title": sc.title,
        "engine": sr.engine,
        "coupling": sr.coupling,
        "onset": float(sc.onset),
        "scenario_onset": float(sc.file_onset if sc.file_onset is not None else sc.onset),
        "undisturbed": undisturbed,
        "ordering": M.compare_ordering(ours, paper),
        # the same ranking on the after-onset window (free of the start transient), against the
        # paper's whole-run numbers, which are all the paper gives
        "ordering_after_onset": M.compare_ordering(
            {a: m["rmse_after_onset" if metric == "rmse" else metric] for a, m in algs.items()}, paper
        ),
        "errors": {a: _fmu_error_dict(r.error, a) for a, r in sr.runs.items() if r.error is not None},
        "csv_step": float(sr.step * sr.csv_stride),
        "controller_parameters": cp,
        "plant_parameters": pp,
        "algorithm_parameters": sc.algorithm_params,
        "overrides": sets or {},
        "choices": sc.choices,
        "lost_threshold_m": M.LOST_THRESHOLD,
        "ideal": sc.ideal,
    }
    return M.json_ready(doc)
