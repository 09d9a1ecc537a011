"""The Python half of ``scripts/bench``, ``python -m quadsim.bench`` (with ``scripts/``
on ``PYTHONPATH``): the co-simulation master against its floor, whole Case 2 flights per
algorithm, scaling, and the plain Python reference implementation; merged with the native
figures of ``cargo bench -p closed_loop --bench fmu_step`` into ONE table, printed and written as
JSON (with the machine) to ``build/bench.json``.

This machine is shared and noisy, so every comparison is made within one run, interleaved
(A, B, A, B, ...), and the figures are medians over the repetitions; ratios are medians of the
per-repetition ratios.

Figures
  master vs floor  µs per macro step of ``quadsim.master.CoSimulation`` flying Case 2 (controller
                   trajectory = case2, eso_rbf; plant payload_model = paper_case2, wind_model =
                   paper_white_noise, disturbance_onset = 25 s; 60 s at 1 ms), beside the floor: a
                   minimal Python loop making exactly the same six FMI calls per step
                   (fmi2GetReal plant outputs, fmi2SetReal controller inputs, fmi2DoStep
                   controller, fmi2GetReal controller outputs, fmi2SetReal plant inputs,
                   fmi2DoStep plant) on the same FMU instances, with every argument a
                   preallocated ctypes object and nothing else in the loop (no status check, no
                   recording). The master's loop is ``quadsim.master.run_steps``, the one
                   stepping loop of the package; to say where the master's time goes, that loop
                   is also flown on the floor's buffers without recording, and with the calls
                   made through argtypes prototypes or through fmpy's per-call Python wrappers.
  real-time factor the whole Case 2 (60 s at 1 kHz) per algorithm through the master: 60 s
                   divided by the master's loop time (``Result.wall_seconds``).
  scaling          Monte Carlo runs (Case 2 with a different seed each) per second with 1 and 2
                   workers: the Dask sweep of ``scripts/quadsim/sweep/`` on local
                   clusters of 1 and 2 workers when it exists and works, and beside it (or
                   instead, said so in the table) a ``concurrent.futures`` process pool of 1 and 2
                   processes, each running independent co-simulations; with the CPU the machine's
                   other processes took meanwhile (the machine is shared). And a run's cost against
                   its duration (5, 10, 20, 40 s) and its communication step (1, 2, 5, 10 ms,
                   20 s flights; the controller keeps its 1 ms sample period), with least-squares
                   lines and R²; the disturbances are on from t = 0 there so that the cost per
                   simulated second does not change in the middle of a run.
  Python baseline  tests/python/reference_impl.py (the same closed loop in plain Python/numpy)
                   flying Case 2 with its disturbances on: µs per 1 ms step beside the FMUs'.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import ctypes
import datetime
import importlib
import importlib.util
import itertools
import json
import multiprocessing
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any, cast

import numpy as np

from . import modeldesc
from .build import CONTROLLER_FMU, PLANT_FMU
from .master import CoSimulation, Slave, StepCalls, run_steps

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE_DIR = ROOT / "tests" / "python"  # reference_impl.py, the plain Python closed loop

CASE2_CONTROLLER = {"algorithm": "eso_rbf", "trajectory": "case2"}
CASE2_PLANT = {"payload_model": "paper_case2", "wind_model": "paper_white_noise", "disturbance_onset": 25.0}
# For the cost-against-size fits: the same, disturbed from the start (a stationary cost).
STATIONARY_PLANT = {**CASE2_PLANT, "disturbance_onset": 0.0}


def log(msg: str) -> None:
    print(f"bench: {msg}", file=sys.stderr, flush=True)


# ---- the floor and its variants ------------------------------------------------------------


def _plain(slave: Slave, name: str) -> Callable[..., int]:
    """A ctypes function object of our own for one FMI function of the slave's library (the
    library fmpy loaded: dlopen returns the same handle), without argtypes: every argument is
    passed as a ready ctypes object, so ctypes converts nothing per call."""
    lib = ctypes.CDLL(slave.fmu.dll._name)
    f = getattr(lib, name)
    f.restype = ctypes.c_int
    return cast("Callable[..., int]", f)


def _prepare(sim: CoSimulation, duration: float, step: float, controller_params: dict, plant_params: dict) -> int:
    """Resets and initializes the master's own instances for a flight, as the master does."""
    c, p = sim.controller, sim.plant
    n = int(round(duration / step))
    stop = n * step
    c.reset()
    p.reset()
    c.set_values(controller_params)
    p.set_values(plant_params)
    c.initialize(0.0, stop)
    p.initialize(0.0, stop)
    return n


def floor_run(
    sim: CoSimulation,
    duration: float,
    step: float,
    controller_params: dict,
    plant_params: dict,
    variant: str = "floor",
) -> tuple[float, int, list[float]]:
    """One flight on the master's own instances, connections only (nothing else recorded).

    ``variant`` "floor" is the floor: the six bare FMI calls per step, written out here, every
    argument a preallocated ctypes object, no status check, no recording, one buffer per
    direction. The others fly the master's own loop (:func:`quadsim.master.run_steps`) on that
    floor's buffers, to say what the master's loop costs beside its recording:
      "shared_loop"   the master's loop and call setup (:meth:`StepCalls.raw`: functions without
                      argtypes, ctypes arguments), no recording: the status checks and the
                      loop's per-step arguments;
      "argtypes"      the same loop with the calls through ctypes prototypes with argtypes, the
                      arguments plain Python ints (addresses) and floats converted per call;
      "fmpy_calls"    the same loop with the calls through fmpy's own Python wrappers
                      (``fmu.fmi2GetReal`` ...).
    The master itself (:func:`master_run`) is the same loop recording into its rows.
    Returns (seconds of the loop alone, number of steps, final plant outputs)."""
    n = _prepare(sim, duration, step, controller_params, plant_params)
    c, p = sim.controller, sim.plant
    to_c, to_p = sim.to_controller, sim.to_plant
    n_p, n_c = len(to_c), len(to_p)
    vrs_p_out, vrs_c_in = [p.vr(v) for v in to_c], [c.vr(v) for v in to_c]
    vrs_c_out, vrs_p_in = [c.vr(v) for v in to_p], [p.vr(v) for v in to_p]
    vr_p_out = (ctypes.c_uint * n_p)(*vrs_p_out)
    vr_c_in = (ctypes.c_uint * n_p)(*vrs_c_in)
    vr_c_out = (ctypes.c_uint * n_c)(*vrs_c_out)
    vr_p_in = (ctypes.c_uint * n_c)(*vrs_p_in)
    buf_p = (ctypes.c_double * n_p)()
    buf_c = (ctypes.c_double * n_c)()
    size_p, size_c = ctypes.c_size_t(n_p), ctypes.c_size_t(n_c)
    cc, pc = ctypes.c_void_p(c.fmu.component), ctypes.c_void_p(p.fmu.component)
    h, one = ctypes.c_double(step), ctypes.c_int(1)
    times = [ctypes.c_double(k * step) for k in range(n)]
    p_get, p_set, p_step = (_plain(p, f) for f in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
    c_get, c_set, c_step = (_plain(c, f) for f in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))

    if variant == "floor":
        t0 = time.perf_counter()
        for t in times:
            p_get(pc, vr_p_out, size_p, buf_p)
            c_set(cc, vr_c_in, size_p, buf_p)
            c_step(cc, t, h, one)
            c_get(cc, vr_c_out, size_c, buf_c)
            p_set(pc, vr_p_in, size_c, buf_c)
            p_step(pc, t, h, one)
        wall = time.perf_counter() - t0
        failed = None
    else:
        step_times: list[Any] = times
        bp: Any = buf_p
        bc: Any = buf_c
        if variant == "shared_loop":
            calls = StepCalls.raw(c.fmu, p.fmu, vrs_p_out, vrs_c_in, vrs_c_out, vrs_p_in, step)
        elif variant == "argtypes":
            gs = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
            ds = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
            pd, cd = p.fmu.dll, c.fmu.dll
            calls = StepCalls(
                p_get=gs(("fmi2GetReal", pd)), c_set=gs(("fmi2SetReal", cd)), c_step=ds(("fmi2DoStep", cd)),
                c_get=gs(("fmi2GetReal", cd)), p_set=gs(("fmi2SetReal", pd)), p_step=ds(("fmi2DoStep", pd)),
                plant=p.fmu.component, controller=c.fmu.component,
                vr_p_out=ctypes.addressof(vr_p_out), n_p_out=n_p, vr_c_in=ctypes.addressof(vr_c_in), n_c_in=n_p,
                vr_c_out=ctypes.addressof(vr_c_out), n_c_out=n_c, vr_p_in=ctypes.addressof(vr_p_in), n_p_in=n_c,
                h=step, no_set_prior=1,
            )  # fmt: skip
            step_times = [k * step for k in range(n)]
            bp, bc = ctypes.addressof(buf_p), ctypes.addressof(buf_c)
        elif variant == "fmpy_calls":
            cf, pf = c.fmu, p.fmu
            calls = StepCalls(
                p_get=pf.fmi2GetReal, c_set=cf.fmi2SetReal, c_step=cf.fmi2DoStep,
                c_get=cf.fmi2GetReal, p_set=pf.fmi2SetReal, p_step=pf.fmi2DoStep,
                plant=pf.component, controller=cf.component,
                vr_p_out=vr_p_out, n_p_out=n_p, vr_c_in=vr_c_in, n_c_in=n_p,
                vr_c_out=vr_c_out, n_c_out=n_c, vr_p_in=vr_p_in, n_p_in=n_c,
                h=step, no_set_prior=1,
            )  # fmt: skip
            step_times = [k * step for k in range(n)]
            dptr = ctypes.POINTER(ctypes.c_double)
            bp, bc = ctypes.cast(buf_p, dptr), ctypes.cast(buf_c, dptr)
        else:
            raise ValueError(variant)
        rep = itertools.repeat  # one iterator per argument: zip draws from each once per step
        t0 = time.perf_counter()
        failed = run_steps(calls, step_times, rep(bp, n), rep(bp, n), rep(bc, n), rep(bc, n))
        wall = time.perf_counter() - t0
    if failed is not None:
        raise RuntimeError(f"{variant}: an FMI call failed (statuses {failed[1]})")
    p_get(pc, vr_p_out, size_p, buf_p)
    final = list(buf_p)
    for s in (c, p):
        s.fmu.terminate()
    return wall, n, final


def master_run(
    sim: CoSimulation, duration: float, step: float, controller_params: dict, plant_params: dict
) -> tuple[float, int, list[float]]:
    res = sim.run(duration, step, controller_params=controller_params, plant_params=plant_params)
    if res.error is not None:
        raise RuntimeError(f"the master's flight failed: {res.error}")
    final = [res[v][-1] for v in sim.to_controller]
    return res.wall_seconds, int(round(duration / step)), final


# ---- scaling workers -------------------------------------------------------------------------

_WORKER_SIM = None


def _worker_init(controller_fmu, plant_fmu) -> None:
    global _WORKER_SIM
    _WORKER_SIM = CoSimulation(controller_fmu, plant_fmu)


def _worker_run(args: tuple[float, int]) -> tuple[bool, float, float]:
    duration, seed = args
    assert _WORKER_SIM is not None, "the pool's initializer makes the instances"
    res = _WORKER_SIM.run(
        duration, 1e-3, controller_params=CASE2_CONTROLLER, plant_params={**CASE2_PLANT, "seed": seed}
    )
    return res.error is None, float(res["x"][-1]), res.wall_seconds


def _cpu_busy() -> float:
    """Seconds of CPU time all cores have spent busy (user, nice, system, irq, softirq, steal)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / os.sysconf("SC_CLK_TCK")


def _cpu_of(pids: list[int]) -> float:
    """CPU seconds (user + system) used so far by the given processes."""
    total = 0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])
        except OSError:
            pass
    return total / os.sysconf("SC_CLK_TCK")


# ---- statistics ----------------------------------------------------------------------------


def fit_line(x: Any, y: Any) -> tuple[float, float, float]:
    """Least squares y = a + b x; returns (a, b, R²)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    r2 = 1.0 - float(res @ res) / float(((y - y.mean()) ** 2).sum())
    return float(a), float(b), r2


def machine_info() -> dict[str, Any]:
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True, timeout=30).stdout.strip()
    except Exception:
        rustc = "unknown"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "kernel": platform.release(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "rustc": rustc,
        "load_average_start": list(os.getloadavg()),
    }


# ---- the table -------------------------------------------------------------------------------


class Table:
    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    def add(self, figure, value, unit, target=None, *, op=None, goal=None, detail=None, fmt=None) -> None:
        """``op`` "<=" or ">=" with ``goal`` makes a target (ratio = value/goal, verdict);
        ``target`` alone is free text (e.g. "linear")."""
        ratio = verdict = None
        if op is not None:
            target = f"{op} {goal:g} {unit}".strip()
            ratio = value / goal
            ok = value <= goal if op == "<=" else value >= goal
            verdict = "met" if ok else "MISSED"
        self.rows.append(
            {
                "figure": figure,
                "value": value,
                "unit": unit,
                "target": target,
                "ratio": ratio,
                "verdict": verdict,
                "detail": detail,
                "fmt": fmt,
            }
        )

    def verdict(self, verdict) -> None:
        self.rows[-1]["verdict"] = verdict

    def render(self) -> str:
        def fmt(v: Any) -> str:
            if v is None:
                return ""
            if isinstance(v, str):
                return v
            a = abs(v)
            if a != 0 and (a >= 1e5 or a < 1e-2):
                return f"{v:.3g}"
            return f"{v:.4g}" if a < 100 else f"{v:.1f}"

        cols = ["figure", "value", "target", "ratio", "verdict"]
        cells = []
        for r in self.rows:
            value = (format(r["value"], r["fmt"]) if r.get("fmt") else fmt(r["value"])) + (
                f" {r['unit']}" if r["unit"] else ""
            )
            ratio = "" if r["ratio"] is None else f"{r['ratio']:.3g}"
            cells.append([r["figure"], value, r["target"] or "", ratio, r["verdict"] or ""])
        widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
        line = "  ".join(c.ljust(w) for c, w in zip(cols, widths))
        out = [line, "  ".join("-" * w for w in widths)]
        for row in cells:
            out.append(
                "  ".join((c.ljust(w) if i in (0, 2, 4) else c.rjust(w)) for i, (c, w) in enumerate(zip(row, widths)))
            )
        return "\n".join(out)


# ---- the sections ----------------------------------------------------------------------------


# The targets, against figures measured on this machine (AMD EPYC, 2 cores) with the host's
# maths library and per-stage sin/cos: the figure each target improves on is shown beside it.
# (value, goal) in ns; a goal of None shows the reference figure only.
NATIVE_TARGETS: dict[str, tuple[float, float | None]] = {
    "controller eso_rbf": (471.0, 400.0),
    "plant none": (1512.0, None),
    "plant paper_case1+white_noise": (2023.0, 1600.0),
    "plant paper_case2+white_noise": (2023.0, 1600.0),
    "plant pendulum": (2243.0, None),
    "plant dryden": (1893.0, None),
    "plant all_on": (3716.0, 2500.0),
}
"""Same-machine reference figures and targets of the native step costs, ns."""

RTF_REFERENCE = (294.0, 340.0)
"""The Case 2 real-time factors measured on this machine with the host's maths library (lowest,
highest over the algorithms): no algorithm's may fall below the lowest."""


def _native_row(table, key: str, figure: str, value: float, detail: str) -> None:
    ref, goal = NATIVE_TARGETS.get(key, (None, None))
    if ref is not None:
        detail = f"{detail}; reference {ref:.0f} ns ({value / ref:.2f}x)"
    if goal is not None:
        table.add(figure, value, "ns", op="<=", goal=goal, detail=detail)
    else:
        table.add(figure, value, "ns", detail=detail)


def native_rows(table, native) -> None:
    """The cargo bench figures (ns) into the table."""
    for c in native.get("controller", []):
        alg, s, g = c["algorithm"], c["do_step"], c["do_step_set_get"]
        detail = f"p10 {s['p10_ns']:.0f}, p90 {s['p90_ns']:.0f} ns; n = {s['n']}"
        _native_row(table, f"controller {alg}", f"controller {alg}: fmi2DoStep, 1 ms sample", s["median_ns"], detail)
        table.add(
            f"controller {alg}: doStep + set 9 / get 4",
            g["median_ns"],
            "ns",
            detail=f"p10 {g['p10_ns']:.0f}, p90 {g['p90_ns']:.0f} ns; batch mean {c['batch_mean_ns']:.0f} ns",
        )
    for p in native.get("plant", []):
        name, s, g = p["disturbance"], p["do_step"], p["do_step_set_get"]
        detail = f"p10 {s['p10_ns']:.0f}, p90 {s['p90_ns']:.0f} ns; +set 4/get 9 {g['median_ns']:.0f} ns"
        if "@" not in name:
            _native_row(table, f"plant {name}", f"plant {name}: fmi2DoStep, 1 ms", s["median_ns"], detail)
        else:
            base, h = name.split("@")
            table.add(f"  plant {base}, solver_step {h} s", s["median_ns"], "ns", detail=detail)
    for a in native.get("adfoc_memory", []):
        s = a["do_step"]
        table.add(
            f"adfoc, memory {a['memory_length']}: fmi2DoStep",
            s["median_ns"],
            "ns",
            detail=f"p10 {s['p10_ns']:.0f}, p90 {s['p90_ns']:.0f} ns (memory full)",
        )
    for a in native.get("adfoc_soe_memory", []):
        s = a["do_step"]
        table.add(
            f"adfoc (sum of exponentials), memory {a['memory_length']}: fmi2DoStep",
            s["median_ns"],
            "ns",
            detail=f"p10 {s['p10_ns']:.0f}, p90 {s['p90_ns']:.0f} ns (memory full)",
        )
    f = native.get("adfoc_memory_fit")
    if f:
        table.add(
            "adfoc cost per memory sample (fit, 3 axes)",
            f["slope_ns_per_sample"],
            "ns",
            "linear",
            detail=f"{f['intercept_ns']:.0f} ns + {f['slope_ns_per_sample']:.3f} ns x length",
        )
        table.add("adfoc cost vs memory length: R²", f["r2"], "", fmt=".5f")


VARIANTS = [
    ("shared_loop", "the master's loop (run_steps), no recording"),
    ("argtypes", "run_steps, calls via argtypes prototypes (ints, floats)"),
    ("fmpy_calls", "run_steps, calls via fmpy's Python wrappers"),
]
"""floor_run's variants: the master's one loop on the floor's buffers, three ways."""


def native_step_us(native: dict) -> float | None:
    """One macro step's native work (µs) from the cargo bench figures: the eso_rbf controller's
    and the Case 2 plant's doStep with their set/get, or None."""
    ctrl = next((c for c in native.get("controller", []) if c["algorithm"] == "eso_rbf"), None)
    plant = next((p for p in native.get("plant", []) if p["disturbance"] == "paper_case2+white_noise"), None)
    if ctrl and plant:
        return (ctrl["do_step_set_get"]["median_ns"] + plant["do_step_set_get"]["median_ns"]) / 1e3
    return None


def master_vs_floor(
    table: Table, raw: dict, sim: CoSimulation, duration: float, reps: int, native: dict
) -> dict[str, float]:
    """Each round: floor, master, every variant, floor again; every figure is taken relative to
    the faster of its round's two floors (a noisy moment only ever slows a run down), so the
    machine's slow drifts cancel; the figures are the medians over the rounds."""
    order = ["floor", "master"] + [v for v, _ in VARIANTS] + ["floor"]
    per: dict[str, list[float]] = {v: [] for v in ["floor", "master"] + [v for v, _ in VARIANTS]}
    rel: dict[str, list[float]] = {v: [] for v in per}
    finals: dict[str, list[float]] = {}
    sim.run(0.05, 1e-3, controller_params=CASE2_CONTROLLER, plant_params=CASE2_PLANT)  # warm up
    for r in range(reps):
        this: dict[str, list[float]] = {}
        for v in order:
            if v == "master":
                wall, n, final = master_run(sim, duration, 1e-3, CASE2_CONTROLLER, CASE2_PLANT)
            else:
                wall, n, final = floor_run(sim, duration, 1e-3, CASE2_CONTROLLER, CASE2_PLANT, v)
            this.setdefault(v, []).append(wall / n * 1e6)
            finals.setdefault(v, final)
        floor = min(this["floor"])
        for v in per:
            x = floor if v == "floor" else this[v][0]
            per[v].append(x)
            rel[v].append(x / floor)
        log(
            f"master vs floor, round {r + 1}/{reps}: master {per['master'][-1]:.2f} µs/step, "
            f"floor {this['floor'][0]:.2f} and {this['floor'][1]:.2f}"
        )
    same = all(np.array_equal(finals[v], finals["floor"]) for v in per)
    med = {v: statistics.median(x) for v, x in per.items()}
    ratio = {v: statistics.median(x) for v, x in rel.items()}
    raw["master_vs_floor"] = {
        "us_per_step": per,
        "relative_to_floor": rel,
        "median_us_per_step": med,
        "median_ratio": ratio,
        "same_final_state": same,
        "duration_s": duration,
    }
    table.add(
        "co-sim master, Case 2: per macro step",
        med["master"],
        "µs",
        detail=f"{reps} rounds of {duration:g} s; every loop ends in the same state: {same}",
    )
    table.add("floor (6 bare FMI calls), same rounds", med["floor"], "µs")
    nat = native_step_us(native)
    if nat is not None:
        table.add(
            "  of which native work (cargo bench figures)",
            nat,
            "µs",
            detail=f"the rest, {med['floor'] - nat:.2f} µs, is Python and ctypes for the six calls",
        )
    table.add("master / floor", ratio["master"], "x", op="<=", goal=1.2)
    for v, what in VARIANTS:
        table.add(
            f"  {what}",
            ratio[v],
            "x floor",
            detail=f"{med[v]:.2f} µs/step, {statistics.median(a - b for a, b in zip(per[v], per['floor'])):+.2f} µs vs floor",
        )
    return med


# Beside every algorithm at its defaults, for the discussion of the misses (no target):
# ADFOC with shorter fractional memories, and eso_rbf with the plant's substep at 5e-4 s.
RTF_EXTRAS: list[tuple[str, dict[str, Any], dict[str, Any]]] = [
    ("adfoc, exact GL sums (memory 5000)", {"algorithm": "adfoc", "adfoc_fractional_method": "exact"}, {}),
    (
        "adfoc, sum of exponentials (memory 5000)",
        {"algorithm": "adfoc", "adfoc_fractional_method": "sum_of_exponentials"},
        {},
    ),
    (
        "adfoc, exact GL sums, adfoc_memory_length 2000",
        {"algorithm": "adfoc", "adfoc_fractional_method": "exact", "adfoc_memory_length": 2000},
        {},
    ),
    ("eso_rbf, plant solver_step 5e-4 s", {"algorithm": "eso_rbf"}, {"solver_step": 5e-4}),
]


def real_time_factors(table, raw, sim, duration, reps) -> None:
    configs: list[tuple[str, dict[str, Any], dict[str, Any], bool]]
    configs = [(a, {"algorithm": a}, {}, True) for a in modeldesc.algorithm_names(CONTROLLER_FMU)]
    configs += [(name, c, p, False) for name, c, p in RTF_EXTRAS]
    walls: dict[str, list[float]] = {name: [] for name, _, _, _ in configs}
    for r in range(reps):
        for name, c, p, _ in configs:
            res = sim.run(
                duration, 1e-3, controller_params={**CASE2_CONTROLLER, **c}, plant_params={**CASE2_PLANT, **p}
            )
            if res.error is not None:
                raise RuntimeError(f"{name}: {res.error}")
            walls[name].append(res.wall_seconds)
        log(f"real-time factors, round {r + 1}/{reps}")
    raw["real_time_factor"] = {"duration_s": duration, "wall_seconds": walls}
    for name, _, _, targeted in configs:
        w = statistics.median(walls[name])
        detail = f"{duration:g} s in {w:.3f} s ({w / duration * 1e3:.2f} µs/step)"
        if targeted:
            table.add(
                f"Case 2 real-time factor, {name}",
                duration / w,
                "x",
                op=">=",
                goal=RTF_REFERENCE[0],
                detail=f"{detail}; reference {RTF_REFERENCE[0]:g}-{RTF_REFERENCE[1]:g}x",
            )
        else:
            table.add(f"  Case 2 real-time factor, {name}", duration / w, "x", detail=detail)


def _tree_pids(root: int) -> list[int]:
    """``root`` and all its descendants."""
    children: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
                children.setdefault(ppid, []).append(int(d))
            except OSError:
                pass
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        out.append(pid)
        todo.extend(children.get(pid, []))
    return out


class _CpuWatch:
    """Cores kept busy by processes outside this one's tree over an interval."""

    def __enter__(self) -> _CpuWatch:
        self.pids = _tree_pids(os.getpid())
        self.busy, self.ours, self.t = _cpu_busy(), _cpu_of(self.pids), time.perf_counter()
        self.main = _cpu_of([os.getpid()])
        return self

    def __exit__(self, *exc: object) -> None:
        dt = time.perf_counter() - self.t
        pids = sorted(set(self.pids) | set(_tree_pids(os.getpid())))
        self.others = max(0.0, (_cpu_busy() - self.busy) - (_cpu_of(pids) - self.ours)) / dt
        # This process's own share (for Dask: the scheduler and the client live here).
        self.main = (_cpu_of([os.getpid()]) - self.main) / dt


class _PoolRunner:
    """Batches of runs on a concurrent.futures process pool of 1 and 2 processes, each process
    keeping one CoSimulation. With the sweep present (``same_flights``) the pool flies the very
    tasks of the Dask batches (``quadsim.sweep.bench.pool_batch``: the same task dicts through
    ``quadsim.sweep.worker.fly_task``), so that the two are compared on the same flights."""

    name = "process pool"

    def __init__(self, same_flights: bool = False) -> None:
        self.same = same_flights
        if same_flights:
            from . import scenarios as S
            from . import sweep as SW
            from .sweep import bench as SB

            self.SW, self.SB, self.sc = SW, SB, S.load("case2")
            warm = SW.Sweep(self.sc, ["eso_rbf"], 2, 0.05, 1e-3, 999, [], CONTROLLER_FMU, PLANT_FMU)
            self.pools = {w: SB.pool(w, warm) for w in (1, 2)}
            tasks = [SW.task(warm, r, a) for r, a in SW.pairs(warm)]
            for pool in self.pools.values():  # start the processes (a 0.05 s flight "diverges": unchecked)
                list(pool.map(SB.pool_fly, tasks))
            return
        ctx = multiprocessing.get_context("spawn")
        self.pools = {
            w: concurrent.futures.ProcessPoolExecutor(
                max_workers=w, mp_context=ctx, initializer=_worker_init, initargs=(CONTROLLER_FMU, PLANT_FMU)
            )
            for w in (1, 2)
        }
        for w, pool in self.pools.items():  # start the workers (FMUs extracted, instances made)
            list(pool.map(_worker_run, [(0.05, 0)] * w))

    def batch(self, w: int, n_runs: int, duration: float, seed: int) -> tuple[float, float, float]:
        """Returns (runs/s of the flights, runs/s of the whole call, mean loop time of one flight
        inside its worker, s)."""
        if self.same:
            sw = self.SW.Sweep(self.sc, ["eso_rbf"], n_runs, duration, 1e-3, seed, [], CONTROLLER_FMU, PLANT_FMU)
            rows: list = []
            rps = self.SB.pool_batch(sw, self.pools[w], rows)
            return rps, rps, statistics.fmean(r["wall_seconds"] for r in rows)
        tasks = [(duration, seed + i) for i in range(n_runs)]
        t0 = time.perf_counter()
        out = list(self.pools[w].map(_worker_run, tasks, chunksize=1))
        dt = time.perf_counter() - t0
        if not all(ok for ok, _, _ in out):
            raise RuntimeError("a Monte Carlo run failed")
        return n_runs / dt, n_runs / dt, statistics.fmean(w for _, _, w in out)

    def close(self) -> None:
        for pool in self.pools.values():
            pool.shutdown()


class _DaskRunner:
    """Sweeps of scripts/quadsim/sweep/ on LocalClusters of 1 and 2 Dask workers:
    Case 2 flown by eso_rbf, one seed per run. The figure is the sweep's flight phase: the time
    between its log lines "sweep ...: ... to fly on K Dask worker(s)" (right before the flights)
    and "flew N flights in T s" (right after), leaving out shipping the FMUs and writing the
    report; each cluster is warmed up by a small sweep first."""

    name = "Dask sweep"

    def __init__(self) -> None:
        import tempfile

        from distributed import Client

        from . import scenarios as S
        from . import sweep as SW

        self.SW, self.sc = SW, S.load("case2")
        self.tmp = tempfile.mkdtemp(prefix="bench-sweep-")
        self.clusters, self.clients = {}, {}
        try:
            for w in (1, 2):
                self.clusters[w] = SW.local_cluster(w)
                self.clients[w] = Client(self.clusters[w], set_as_default=False)
            for w in (1, 2):
                sw = SW.Sweep(self.sc, ["eso_rbf"], w, 0.5, 1e-3, 999, [], CONTROLLER_FMU, PLANT_FMU)
                SW.run_sweep(
                    sw, os.path.join(self.tmp, f"warm{w}"), client=self.clients[w], progress=False, log=lambda m: None
                )
        except BaseException:
            self.close()
            raise
        self.count = 0

    def batch(self, w: int, n_runs: int, duration: float, seed: int) -> tuple[float, float, float]:
        import re

        SW = self.SW
        self.count += 1
        lines = []
        sw = SW.Sweep(self.sc, ["eso_rbf"], n_runs, duration, 1e-3, seed, [], CONTROLLER_FMU, PLANT_FMU)
        t0 = time.perf_counter()
        out = os.path.join(self.tmp, f"s{self.count}")
        me = [os.getpid()]
        SW.run_sweep(
            sw,
            out,
            client=self.clients[w],
            progress=False,
            log=lambda msg: lines.append((time.perf_counter(), msg, _cpu_of(me))),
        )
        dt = time.perf_counter() - t0
        import csv

        with open(os.path.join(out, "runs.csv")) as f:
            flight = statistics.fmean(float(row["wall_seconds"]) for row in csv.DictReader(f))
        start = next(((t, c) for t, x, c in lines if x.startswith("sweep ")), None)
        end = next(((t, x, c) for t, x, c in lines if x.startswith("flew ")), None)
        m = re.search(r"flew (\d+) flights", end[1]) if end else None
        if start is None or end is None or m is None or int(m.group(1)) != n_runs:
            raise RuntimeError(f"unexpected sweep log: {[x for _, x, _ in lines]}")
        if "failed" in end[1]:
            raise RuntimeError(f"a flight failed: {end[1]}")
        # This process (scheduler, client, the sweep's bookkeeping) during the flight phase.
        self.main_cores = (end[2] - start[1]) / (end[0] - start[0])
        return n_runs / (end[0] - start[0]), n_runs / dt, flight

    def close(self) -> None:
        import logging
        import shutil

        logging.getLogger("distributed").setLevel(logging.ERROR)
        for c in self.clients.values():
            c.close()
        for c in self.clusters.values():
            c.close()
        shutil.rmtree(self.tmp, ignore_errors=True)


def scaling(table, raw, n_runs, duration, reps) -> None:
    """Monte Carlo runs per second with 1 and 2 workers: the Dask sweep of scripts/quadsim/sweep/ when
    scripts/quadsim/sweep/ is there (and works), and a plain process pool beside it, their
    batches interleaved (Dask 1, Dask 2, pool 1, pool 2, ...) so that both see the same machine.
    The machine is shared: every batch also records the CPU other processes took meanwhile, and
    the speed-ups are given over all rounds (the figure) and over the quiet rounds alone."""
    raw["scaling"] = {"runs_per_batch": n_runs, "run_duration_s": duration}
    runners: list[_DaskRunner | _PoolRunner] = []
    dask_error: str | None = None
    if importlib.util.find_spec(f"{__package__}.sweep") is not None:
        try:
            runners.append(_DaskRunner())
        except Exception as e:  # another engineer's module, still being written: never fatal here
            dask_error = f"{type(e).__name__}: {e}"
            log(f"the Dask sweep could not be started ({dask_error}); measuring the process pool only")
    else:
        dask_error = "scripts/quadsim/sweep/ absent"
    runners.append(_PoolRunner(same_flights=dask_error is None))
    res: dict[str, dict[int, dict[str, list[float]]]] = {
        r.name: {w: {"rps": [], "whole": [], "flight_s": [], "others": [], "main": []} for w in (1, 2)} for r in runners
    }
    seed = 1
    try:
        for k in range(reps):
            for r in list(runners):
                for w in (1, 2):
                    try:
                        with _CpuWatch() as cw:
                            rps, whole, flight = r.batch(w, n_runs, duration, seed)
                    except Exception as e:
                        if r.name != "Dask sweep":
                            raise
                        dask_error = f"{type(e).__name__}: {e}"
                        log(f"the Dask sweep failed ({dask_error}); measuring the process pool only")
                        runners.remove(r)
                        r.close()
                        del res[r.name]
                        break
                    seed += n_runs
                    d = res[r.name][w]
                    d["rps"].append(rps)
                    d["whole"].append(whole)
                    d["flight_s"].append(flight)
                    d["others"].append(cw.others)
                    d["main"].append(getattr(r, "main_cores", cw.main))
            log(
                f"scaling, round {k + 1}/{reps}: "
                + "; ".join(f"{n}: {v[1]['rps'][-1]:.2f} and {v[2]['rps'][-1]:.2f} runs/s" for n, v in res.items())
            )
    finally:
        for r in runners:
            r.close()
    raw["scaling"].update({"dask_error": dask_error, "results": res})
    if "Dask sweep" in res and "process pool" in res:
        # The Dask path against a plain process pool on the same flights, batch by batch
        # (each Dask batch and the pool batch right after it).
        for w in (1, 2):
            dr, pr = res["Dask sweep"][w]["rps"], res["process pool"][w]["rps"]
            vs = [a / b for a, b in zip(dr, pr)]
            table.add(
                f"Dask sweep / process pool flights/s, {w} worker{'s' if w > 1 else ''}",
                statistics.median(vs),
                "x",
                op=">=",
                goal=0.95,
                detail=", ".join(f"{x:.2f}" for x in vs)
                + f" per round; the same {n_runs} flights of {duration:g} s through both",
            )
    for name, v in res.items():
        dask = name == "Dask sweep"
        unit, units = ("Dask worker", "Dask workers") if dask else ("pool process", "pool processes")
        # Each 2-worker batch against the mean of the 1-worker batches just before and just after
        # it (the next round's), so that a slow drift of the machine cancels.
        one, two = v[1]["rps"], v[2]["rps"]
        ratios = [b / statistics.fmean(one[k : k + 2]) for k, b in enumerate(two)]
        quiet = [q for k, q in enumerate(ratios) if max(v[2]["others"][k], *v[1]["others"][k : k + 2]) < 0.1]
        targeted = dask or dask_error is not None
        how = (
            "scripts/quadsim/sweep/ on LocalClusters"
            if dask
            else "concurrent.futures process pool"
            + (f" (no Dask figure: {dask_error})" if dask_error else ", for comparison")
        )
        table.add(
            f"Monte Carlo runs/s, 1 {unit}",
            statistics.median(v[1]["rps"]),
            "1/s",
            detail=f"{how}; {n_runs} Case 2 runs of {duration:g} s per batch, {len(ratios)} rounds",
        )
        table.add(f"Monte Carlo runs/s, 2 {units}", statistics.median(v[2]["rps"]), "1/s")
        fig = f"speed-up with 2 {units}"
        detail = (
            ", ".join(f"{x:.2f}" for x in ratios)
            + " per round (2-worker batch / mean of the 1-worker batches around it)"
        )
        if targeted:
            table.add(fig, statistics.median(ratios), "x", op=">=", goal=1.8, detail=detail)
        else:
            table.add("  " + fig, statistics.median(ratios), "x", detail=detail)
        if quiet:
            table.add(
                f"  {fig}, quiet rounds only ({len(quiet)})",
                statistics.median(quiet),
                "x",
                detail="rounds where other processes took < 0.1 core",
            )
        slow = statistics.median(b / a for a, b in zip(v[1]["flight_s"], v[2]["flight_s"]))
        table.add(
            f"  one flight's own time, 2 vs 1 {units}",
            slow,
            "x",
            detail=f"{statistics.median(v[1]['flight_s']):.3f} s vs {statistics.median(v[2]['flight_s']):.3f} s "
            "inside the worker: both cores busy slow each flight down",
        )
        table.add(
            f"  other processes' CPU during the 2-{unit.split()[-1]} batches (median)",
            round(statistics.median(v[2]["others"]), 2),
            "cores",
        )
        if dask:
            table.add(
                "  Dask scheduler + client (this process) CPU, 2 workers",
                round(statistics.median(v[2]["main"]), 2),
                "cores",
                detail=f"during the flights; {statistics.median(v[1]['main']):.2f} with 1 worker; "
                "it shares the 2 cores with the workers",
            )


def cost_fits(table, raw, sim, durations, steps, step_duration, reps) -> None:
    by_d: dict[float, list[float]] = {d: [] for d in durations}
    by_h: dict[float, list[float]] = {h: [] for h in steps}
    for r in range(reps):
        for d in durations:
            res = sim.run(d, 1e-3, controller_params=CASE2_CONTROLLER, plant_params=STATIONARY_PLANT)
            assert res.error is None, res.error
            by_d[d].append(res.wall_seconds)
        for h in steps:
            res = sim.run(step_duration, h, controller_params=CASE2_CONTROLLER, plant_params=STATIONARY_PLANT)
            if res.error is not None:
                raise RuntimeError(f"h = {h}: {res.error}")
            by_h[h].append(res.wall_seconds)
        log(f"cost fits, round {r + 1}/{reps}")
    wd = [statistics.median(by_d[d]) for d in durations]
    a, b, r2 = fit_line(durations, wd)
    table.add(
        "run cost vs duration: slope",
        b * 1e3,
        "ms/s",
        "linear",
        detail="durations "
        + ", ".join(f"{d:g}" for d in durations)
        + " s: "
        + ", ".join(f"{w * 1e3:.0f}" for w in wd)
        + f" ms; intercept {a * 1e3:.2f} ms",
    )
    table.add("run cost vs duration: R²", r2, "", ">= 0.99 (linear)", fmt=".5f")
    table.verdict("met" if r2 >= 0.99 else "MISSED")
    nsteps = [round(step_duration / h) for h in steps]
    wh = [statistics.median(by_h[h]) for h in steps]
    a2, b2, r22 = fit_line(nsteps, wh)
    table.add(
        f"run cost vs comm. step ({step_duration:g} s): per macro step",
        b2 * 1e6,
        "µs",
        "linear",
        detail="h = "
        + ", ".join(f"{h * 1e3:g}" for h in steps)
        + " ms: "
        + ", ".join(f"{w * 1e3:.0f}" for w in wh)
        + f" ms; intercept (step-independent work) {a2 * 1e3:.1f} ms",
    )
    table.add("run cost vs number of macro steps: R²", r22, "", ">= 0.99 (linear)", fmt=".5f")
    table.verdict("met" if r22 >= 0.99 else "MISSED")
    raw["cost_vs_duration"] = {
        "durations_s": durations,
        "wall_seconds": by_d,
        "fit": {"intercept_s": a, "slope": b, "r2": r2},
    }
    raw["cost_vs_step"] = {
        "steps_s": steps,
        "duration_s": step_duration,
        "wall_seconds": {str(h): v for h, v in by_h.items()},
        "fit": {"intercept_s": a2, "slope_s_per_step": b2, "r2": r22},
    }


def python_baseline(table, raw, duration, reps, master_us, native) -> None:
    if str(REFERENCE_DIR) not in sys.path:
        sys.path.insert(0, str(REFERENCE_DIR))
    reference_impl: Any = importlib.import_module("reference_impl")
    per = []
    for _ in range(reps):
        t0 = time.perf_counter()
        reference_impl.fly(duration, payload=True, wind=True, onset=0.0)
        per.append((time.perf_counter() - t0) / (duration / reference_impl.DT) * 1e6)
    us = statistics.median(per)
    raw["python_reference"] = {"duration_s": duration, "us_per_step": per}
    table.add(
        "Python reference (plain numpy): per 1 ms step",
        us,
        "µs",
        detail=f"tests/python/reference_impl.py, Case 2 disturbed, {reps} x {duration:g} s",
    )
    table.add("  Python reference / FMU co-sim (master)", us / master_us, "x")
    nat = native_step_us(native)
    if nat is not None:
        table.add(
            "  Python reference / native FMUs (in-process)",
            us / nat,
            "x",
            detail=f"native eso_rbf + plant paper_case2 steps with set/get: {nat:.2f} µs",
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--native",
        default=str(ROOT / "build" / "bench-native.json"),
        help="JSON written by `cargo bench -p closed_loop --bench fmu_step -- --json PATH`",
    )
    ap.add_argument("--out", default=str(ROOT / "build" / "bench.json"))
    ap.add_argument("--quick", action="store_true", help="short flights, few repetitions (a smoke test)")
    args = ap.parse_args()

    machine = machine_info()
    try:
        native = json.loads(pathlib.Path(args.native).read_text())
    except (OSError, ValueError) as e:
        log(f"no native figures ({e}); the table has the Python part only")
        native = {}
    q = args.quick
    table = Table()
    raw: dict[str, Any] = {}
    native_rows(table, native)
    with CoSimulation(CONTROLLER_FMU, PLANT_FMU) as sim:
        med = master_vs_floor(table, raw, sim, duration=10.0 if q else 60.0, reps=2 if q else 7, native=native)
        real_time_factors(table, raw, sim, duration=10.0 if q else 60.0, reps=1 if q else 3)
        cost_fits(
            table,
            raw,
            sim,
            durations=[5.0, 10.0, 20.0, 40.0] if not q else [1.0, 2.0, 4.0, 8.0],
            steps=[1e-3, 2e-3, 5e-3, 10e-3],
            step_duration=4.0 if q else 20.0,
            reps=1 if q else 5,
        )
    # 120 flights per batch: one 20-run sweep of six controllers. With the native stepping
    # loop a 20 s flight takes about 60 ms, so a batch of 20 flights (0.6 s on 2 workers)
    # measures the batch's start and end more than the sweep (Dask / pool 0.79-0.85 with 20
    # flights, 0.97-0.98 with 80).
    scaling(table, raw, n_runs=8 if q else 120, duration=5.0 if q else 20.0, reps=1 if q else 3)
    python_baseline(table, raw, duration=0.5 if q else 2.0, reps=1 if q else 3, master_us=med["master"], native=native)

    machine["load_average_end"] = list(os.getloadavg())
    text = table.render()
    head = (
        f"Benchmarks on {machine['cpu']}, {machine['cores']} cores, {machine['date']}; "
        f"load average {machine['load_average_start'][0]:.2f} at start, {machine['load_average_end'][0]:.2f} at end"
    )
    print(head)
    print(text)
    out = {"machine": machine, "quick": q, "rows": table.rows, "native": native, "python": raw, "table": text}
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(args.out).write_text(json.dumps(out, indent=2, default=float) + "\n")
    print(f"written to {os.path.relpath(args.out, ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
